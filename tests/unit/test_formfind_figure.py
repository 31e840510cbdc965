"""The form-finding figure, as a new user reads it: views named for the structure's own up
axis, muscles drawn unlike cables, the colour bar clear of the 3-D panel's labels."""

from __future__ import annotations

import matplotlib

matplotlib.use('Agg')

import pytest  # noqa: E402

from tensegrity_formfind.actuation import Actuation  # noqa: E402
from tensegrity_formfind.solver import form_find  # noqa: E402
from tensegrity_formfind.structure import Structure  # noqa: E402
from tensegrity_formfind.structure_library import resolve_structure  # noqa: E402


def _load(name: str) -> Structure:
    return Structure.load(resolve_structure(name))


@pytest.mark.parametrize(
    'name, up',
    [('rig.yaml', 1), ('rig_one_cell.yaml', 1), ('prism3.yaml', 2), ('snelson_x.yaml', 2)],
)
def test_the_up_axis_is_the_one_the_structure_stands_on(name, up):
    assert _load(name).up_axis() == up


def test_a_structure_turned_on_its_side_stands_on_its_new_axis():
    s = _load('rig.yaml')
    turned = s.positions[:, [1, 2, 0]]  # y -> x: the rig lying along x
    s2 = Structure(**{**s.__dict__, 'positions': turned, 'actuation': Actuation()})
    assert s2.up_axis() == 0  # derived from the supports, as without a gravity key
    assert s2.gravity_vector().tolist() == [-9.81, 0.0, 0.0]
    # The file's gravity, where it gives one, is the up axis.
    stated = Structure(**{**s.__dict__, 'actuation': Actuation(gravity=(0.0, 0.0, -9.81))})
    assert stated.up_axis() == 2


@pytest.fixture(scope='module')
def rig_figure():
    import matplotlib.pyplot as plt

    fig = form_find(_load('rig.yaml')).plot()
    yield fig
    plt.close(fig)


def test_the_rigs_views_are_a_plan_and_two_elevations_with_y_up(rig_figure):
    ax3d, *views = [a for a in rig_figure.axes if a.get_label() != '<colorbar>']
    assert ax3d.get_zlabel() == 'y [m]'  # the rig's up axis drawn vertical
    assert [v.get_title() for v in views] == [
        'plan, from above (z-x)',
        'elevation (z-y)',
        'elevation (x-y)',
    ]
    assert [v.get_ylabel() for v in views] == ['x [m]', 'y [m]', 'y [m]']


def test_muscles_are_dashed_and_cables_are_not(rig_figure):
    s = _load('rig.yaml')
    elevation = rig_figure.axes[2]
    lines = elevation.get_lines()
    assert len(lines) == s.num_members
    dashed = [line.get_linestyle() != '-' for line in lines]
    assert dashed == list(s.kinds == 'actuated')
    assert sum(dashed) == 4
    legend = [t.get_text() for t in rig_figure.axes[0].get_legend().get_texts()]
    assert legend == ['strut', 'muscle', 'cable']


@pytest.mark.parametrize('name', ['rig.yaml', 'prism3.yaml'])
def test_the_colour_bar_is_clear_of_the_3d_panels_labels(name):
    """At least 0.3 inch between the 3-D panel with its labels and the colour bar with its
    own (54-66 px at 100 dpi here; before, 9-21 px, the z label touching the bar's ticks)."""
    import matplotlib.pyplot as plt

    fig = form_find(_load(name)).plot()
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        ax3d = fig.axes[0]
        bar = next(a for a in fig.axes if a.get_label() == '<colorbar>')
        gap = bar.get_tightbbox(renderer).x0 - ax3d.get_tightbbox(renderer).x1
        assert gap >= 0.3 * fig.dpi
    finally:
        plt.close(fig)
