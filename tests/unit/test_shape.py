"""The structure's shape from measured pressures (tensegrity_pneumatics.shape) and its
figures (tensegrity_control.offline.shape_figures), against the simulated rig at rest."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.offline.shape_figures import (
    SensorRecord,
    frame_times,
    shape_figure,
    shapes_at,
    up_axis,
    write_animation,
)
from tensegrity_formfind.plotting import CMAP
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.shape import ShapeTracker

# The plant at rest and the statics solve the same equilibrium by different means (the
# plant integrates the damped dynamics for 3 s; Newton stops at FORCE_TOLERANCE of the
# largest tension): they agree to round-off, well within 0.1 um.
AT_REST = 1e-7  # [m]


@pytest.fixture(scope='module')
def plant_at_rest():
    """The simulated rig after a bend move, its valves held closed for 3 s."""
    plant = Plant(Structure.load(resolve_structure('rig.yaml')))
    plant.advance([1, 1, 1, 1], 0.3)
    plant.advance([1, 0, 0, 1], 0.15)
    plant.advance([0, 0, 0, 0], 3.0)
    return plant


@pytest.fixture
def tracker(plant_at_rest):
    return ShapeTracker(ActuatedStatics(plant_at_rest))


def test_the_shape_solved_from_the_pressures_is_the_plants_at_rest(plant_at_rest, tracker):
    p = plant_at_rest
    assert np.ptp(p.gauge_pressure()) > 1e4  # a bent shape, not the symmetric one
    s = tracker.solve(p.gauge_pressure(), p.displacement(), stamp=3.45)
    assert np.abs(s.positions - p.X).max() < AT_REST
    assert np.abs(s.mismatch).max() < AT_REST
    assert s.muscle_forces == pytest.approx(p.force, rel=1e-6)
    assert s.stable and s.stamp == 3.45


def test_a_sensor_off_by_a_millimetre_shows_as_the_mismatch(plant_at_rest, tracker):
    p = plant_at_rest
    measured = p.displacement() + np.array([0.001, 0.0, 0.0, 0.0])
    s = tracker.solve(p.gauge_pressure(), measured)
    assert s.mismatch == pytest.approx([-0.001, 0.0, 0.0, 0.0], abs=AT_REST)
    assert s.largest_mismatch == pytest.approx(0.001, abs=AT_REST)


def test_each_solve_starts_from_the_last_shape(plant_at_rest, tracker):
    """A sample 10 mbar from the last takes fewer Newton iterations than from neutral."""
    p = plant_at_rest.gauge_pressure()
    tracker.solve(p)
    warm = tracker.solve(p + 1e3).iterations
    tracker.reset()
    cold = tracker.solve(p + 1e3).iterations
    assert warm < cold


def test_bad_samples_are_refused_and_noise_below_atmospheric_is_solved_at_zero(tracker):
    with pytest.raises(ValueError, match='4 finite pressures'):
        tracker.solve([2e5, 2e5, float('nan'), 2e5])
    with pytest.raises(ValueError, match='4 finite pressures'):
        tracker.solve([2e5, 2e5, 2e5])
    with pytest.raises(ValueError, match='4 finite displacements'):
        tracker.solve([2e5] * 4, [0.0, 0.0, float('inf'), 0.0])
    s = tracker.solve([-500.0, 1e5, 1e5, 1e5])
    assert s.pressures[0] == 0.0
    assert np.isnan(s.largest_mismatch)  # nothing measured
    one = tracker.solve(s.pressures, [np.nan, np.nan, np.nan, s.displacement[3] + 0.002])
    assert one.largest_mismatch == pytest.approx(0.002, abs=AT_REST)  # the one measured


def _record(plant_at_rest) -> SensorRecord:
    """A 1 s record at 100 Hz: the rest pressures, then 20 kPa more on muscle 1 from 0.5 s."""
    t = np.arange(100) * 0.01
    p = np.tile(plant_at_rest.gauge_pressure(), (100, 1))
    p[50:, 0] += 2e4
    return SensorRecord(t, p, np.tile(plant_at_rest.displacement(), (100, 1)))


def test_a_record_gives_the_sample_nearest_each_time_and_refuses_times_outside_it(
    plant_at_rest,
):
    r = _record(plant_at_rest)
    assert [r.index_at(x) for x in (0.0, 0.004, 0.006, 0.99, 0.994)] == [0, 0, 1, 99, 99]
    with pytest.raises(ValueError, match='outside the run'):
        r.index_at(1.2)
    with pytest.raises(ValueError, match='sensor record'):
        SensorRecord([0.0, 0.01], [[1.0] * 4], [[0.0] * 4])
    assert frame_times(r, 10.0) == pytest.approx(np.arange(10) * 0.1)


def test_the_figure_draws_every_frame_on_one_force_scale(plant_at_rest, tracker, tmp_path):
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    r = _record(plant_at_rest)
    samples = shapes_at(tracker, r, [0.2, 0.8])
    up = up_axis(tracker.statics.model.gravity)
    assert up == 1  # the rig: gravity along -y
    fig = shape_figure(tracker.statics.structure, samples, 'two frames', up=up)
    axes = [ax for ax in fig.axes if ax.name == '3d']
    assert [axes[0].get_xlabel(), axes[0].get_ylabel(), axes[0].get_zlabel()] == [
        'z [m]',
        'x [m]',
        'y [m]',
    ]  # drawn upright, right-handed
    line = axes[0].lines[0]  # the first member, its ends on (z, x, y)
    a, b = tracker.statics.structure.connectivity[0]
    X = samples[0].positions
    assert list(line.get_data_3d()[2]) == pytest.approx([X[a, 1], X[b, 1]])
    members = tracker.statics.structure.num_members
    assert len(axes) == 2 and all(len(ax.lines) == members for ax in axes)
    # One scale for both: the largest |force| of either frame is the end of the scale.
    top = max(np.abs(s.member_forces).max() for s in samples)
    k, i = max(
        ((k, int(np.argmax(np.abs(s.member_forces)))) for k, s in enumerate(samples)),
        key=lambda ki: abs(samples[ki[0]].member_forces[ki[1]]),
    )
    end = 1.0 if samples[k].member_forces[i] > 0 else 0.0
    assert axes[k].lines[i].get_color() == pytest.approx(plt.get_cmap(CMAP)(end))
    bar = [ax for ax in fig.axes if ax.name != '3d']
    assert len(bar) == 1 and bar[0].get_ylabel() == 'member force [N] (tension +)'
    assert bar[0].get_ylim() == pytest.approx((-top, top))
    fig.savefig(tmp_path / 'shape.png')
    plt.close(fig)


def test_the_animation_has_a_frame_per_time(plant_at_rest, tracker, tmp_path):
    from PIL import Image

    r = _record(plant_at_rest)
    samples = shapes_at(tracker, r, frame_times(r, 5.0))
    gif = write_animation(tracker.statics.structure, samples, tmp_path / 'shape.gif', 5.0)
    with Image.open(gif) as im:
        assert im.n_frames == len(samples) == 5
    with pytest.raises(ValueError, match='positive'):
        frame_times(r, 0.0)
