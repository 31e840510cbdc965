"""The run figures as a new reader sees them: legends off the data, a still DOF at a
fixed scale, titles that name the run."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from tensegrity_control.offline.run_figures import (  # noqa: E402
    MIN_POSITION_SPAN_MM,
    dead_band_figure,
    muscles_figure,
    response_figure,
    run_title,
    twin_figure,
)
from tensegrity_tools.bag import run_name  # noqa: E402

T = np.arange(0, 6, 0.01)


def _square_bend() -> tuple[np.ndarray, np.ndarray]:
    demand = np.zeros((T.size, 3))
    demand[:, 0] = 0.01 * np.sign(np.sin(2 * np.pi * T / 3))
    feedback = demand * 0.97
    feedback[:, 1] = 7.6e-6 * np.random.default_rng(0).integers(-1, 2, T.size)  # ADC noise
    return demand, feedback


def _outside(fig, ax) -> bool:
    """Whether the axis's legend is clear of every data axis of the figure."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = ax.get_legend().get_window_extent(renderer)
    return not any(a.get_window_extent(renderer).overlaps(box) for a in fig.axes)


@pytest.fixture
def response():
    demand, feedback = _square_bend()
    force = np.full(T.size, 199.0)
    fig = response_figure(T, demand, feedback, force, 200.0, run_title('demo_square10', 4e-4))
    yield fig
    plt.close(fig)


def test_the_legends_are_off_the_data(response):
    legends = [a for a in response.axes if a.get_legend() is not None]
    assert len(legends) == 2  # the DOFs' and the force's
    assert all(_outside(response, a) for a in legends)
    fig = muscles_figure(T, np.full((T.size, 4), 200.0), np.full((T.size, 4), 3e5),
                         np.zeros((T.size, 4)), 'run')  # fmt: skip
    dead = dead_band_figure(T, np.zeros((T.size, 4)), np.full((T.size, 4), 4e-4),
                            np.zeros((T.size, 4)), np.full((T.size, 4), 3.0), 'run')  # fmt: skip
    try:
        assert _outside(fig, fig.axes[0]) and _outside(dead, dead.axes[0])
    finally:
        plt.close(fig)
        plt.close(dead)


def test_a_dof_that_never_moved_is_drawn_at_a_fixed_scale(response):
    bend, shear, twist = response.axes[:3]
    for still in (shear, twist):  # noise of one ADC step, or nothing at all
        low, high = still.get_ylim()
        assert high - low == pytest.approx(MIN_POSITION_SPAN_MM)
    low, high = bend.get_ylim()
    assert high - low > 20.0  # the moving DOF keeps its own scale (+-10 mm and margins)


def test_the_title_names_the_run(response):
    assert response._suptitle.get_text() == 'demo_square10: B = 0.4 mm'
    assert run_name(Path('runs/demo_square10/bag')) == 'demo_square10'
    assert run_name(Path('runs/friction_step')) == 'friction_step'
    assert run_name(Path('runs/x/bag/bag_0.mcap')) == 'bag_0'


def test_the_twin_figure_shows_both_traces_of_every_muscle_and_their_forces():
    from types import SimpleNamespace

    n, a = T.size, 4
    ones = np.ones((n, a))
    recorded = SimpleNamespace(displacement=1e-3 * ones, pressure=3e5 * ones, force=200 * ones)
    twin = SimpleNamespace(displacement=1e-3 * ones, pressure=3e5 * ones, force=201 * ones)
    fig = twin_figure(T, recorded, twin, 'twin of demo_square10')
    try:
        axes = np.array(fig.axes).reshape(3, a)
        assert [ax.get_ylabel() for ax in axes[:, 0]] == [
            'displacement [mm]',
            'pressure [bar gauge]',
            'force [N]',
        ]
        for ax in axes.ravel():
            rec, model = ax.get_lines()
            # The recording under the twin, wider: where they agree both are seen.
            assert rec.get_linewidth() > 2 * model.get_linewidth()
            assert rec.get_zorder() <= model.get_zorder()
        assert axes[2, 0].get_lines()[1].get_ydata()[0] == pytest.approx(201.0)
    finally:
        plt.close(fig)
    recorded.force = None  # a bag without muscle/forces: the twin's forces alone, said so
    fig = twin_figure(T, recorded, twin, 'twin')
    try:
        axes = np.array(fig.axes).reshape(3, a)
        assert all(len(ax.get_lines()) == 1 for ax in axes[2])
        assert fig.legends[0].get_title().get_text() == 'no recorded forces in the bag'
    finally:
        plt.close(fig)
