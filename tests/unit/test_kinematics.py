"""Forward and inverse kinematics of the rig: against the settled plant, finite
differences, and the closed loop on the plant."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tensegrity_control.analysis.kinematic_transforms import kinematic_transforms
from tensegrity_control.demand.pose_demand import pose_demand, pose_from_user_units
from tensegrity_control.law.transforms import rig_transforms
from tensegrity_control.offline.scenario import run_pose_demand
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.force_table import bilinear_force
from tensegrity_pneumatics.kinematics import ActuatedStatics, top_plate_pose
from tensegrity_pneumatics.plant import Plant

REPO = Path(__file__).resolve().parents[2]
NAN = np.nan
#: Pressures off the force table's grid lines [Pa] (the law is bilinear per cell: a
#: finite difference across a grid line sees two slopes).
OFF_GRID = np.array([3.2e5, 3.55e5, 4.1e5, 4.7e5])


@pytest.fixture(scope='module')
def plant() -> Plant:
    return Plant(Structure.load(resolve_structure('rig.yaml')))


@pytest.fixture(scope='module')
def statics(plant) -> ActuatedStatics:
    return ActuatedStatics(plant)


def reachable_poses(statics, n, seed):
    """Poses the rig reaches (FK at random pressures): the request (x, z, twist about y)
    and the mean force, with the equilibrium they came from."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        eq = statics.forward(rng.uniform(3e5, 5e5, 4))
        yield np.array([eq.pose[0], NAN, eq.pose[2], NAN, eq.pose[4], NAN]), eq


def test_the_top_plate_is_the_top_layer_and_the_pose_of_a_rigid_motion_is_exact(statics):
    assert statics.labels == ['A2', 'B2', 'C2']
    X0 = statics.neutral
    rot = np.array([[np.cos(0.1), 0, np.sin(0.1)], [0, 1, 0], [-np.sin(0.1), 0, np.cos(0.1)]])
    c0 = X0[statics.top].mean(axis=0)
    moved = (X0 - c0) @ rot.T + c0 + [0.01, -0.002, 0.003]
    pose = top_plate_pose(moved, X0, statics.top)
    np.testing.assert_allclose(pose, [0.01, -0.002, 0.003, 0.0, 0.1, 0.0], atol=1e-12)


def test_the_plate_rotation_equals_scipys_align_vectors(statics):
    """A second method: scipy's Kabsch, for random rotations up to 1.5 rad and noise."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(2)
    X0 = statics.neutral
    top = X0[statics.top] - X0[statics.top].mean(axis=0)
    for _ in range(50):
        rv = rng.normal(size=3)
        rv *= rng.uniform(0, 1.5) / np.linalg.norm(rv)
        moved = X0.copy()
        moved[statics.top] = top @ Rotation.from_rotvec(rv).as_matrix().T
        moved[statics.top] += rng.normal(scale=1e-3, size=top.shape)  # not quite rigid
        x = moved[statics.top] - moved[statics.top].mean(axis=0)
        ref, _ = Rotation.align_vectors(x, top)
        got = top_plate_pose(moved, X0, statics.top)[3:]
        np.testing.assert_allclose(got, ref.as_rotvec(), atol=1e-12)


def test_the_force_law_is_the_plants_and_its_slopes_are_its_derivatives(statics, plant):
    t = plant.table
    lengths = plant.fitting + plant.cfg.pneumatics.muscle.nominal_length * (
        1 - np.array([0.06, 0.11, 0.17, 0.21])
    )
    f, df_dp, df_dL = statics.model.muscle_law(OFF_GRID, lengths)
    c = 1 - (lengths - plant.fitting) / plant.cfg.pneumatics.muscle.nominal_length
    ref = [
        bilinear_force(t.pressures, t.contractions, t.forces, p, cc)[0]
        for p, cc in zip(OFF_GRID, c)
    ]
    np.testing.assert_allclose(f, ref, rtol=1e-12)
    h = 1.0
    fd_p = (
        statics.model.muscle_law(OFF_GRID + h, lengths)[0]
        - statics.model.muscle_law(OFF_GRID - h, lengths)[0]
    ) / (2 * h)
    fd_L = (
        statics.model.muscle_law(OFF_GRID, lengths + 1e-7)[0]
        - statics.model.muscle_law(OFF_GRID, lengths - 1e-7)[0]
    ) / 2e-7
    np.testing.assert_allclose(df_dp, fd_p, rtol=1e-9)
    np.testing.assert_allclose(df_dL, fd_L, rtol=1e-6)


def test_forward_kinematics_is_where_the_plant_comes_to_rest_for_20_valve_settings(plant, statics):
    """Valves pulsed (supply or discharge, up to 0.4 s per muscle), then held: the
    plant at rest is the FK equilibrium at its pressures. Claimed: 1e-8 m, 1e-8 rad."""
    rng = np.random.default_rng(7)
    worst = np.zeros(2)
    seen = []
    for _ in range(20):
        plant.reset()
        plant.advance([1, 1, 1, 1], 0.25)  # about 4 bar: a working prestress
        for j, pulse in enumerate(rng.uniform(-0.4, 0.4, 4)):
            u = np.zeros(4, dtype=int)
            u[j] = 1 if pulse > 0 else -1
            plant.advance(u, round(abs(pulse), 2))
        plant.advance([0, 0, 0, 0], 4.0)
        eq = statics.forward(plant.gauge_pressure())
        assert eq.stable and eq.residual < 1e-6
        err = statics.pose(plant.X) - eq.pose
        worst = np.maximum(worst, [np.abs(err[:3]).max(), np.abs(err[3:]).max()])
        np.testing.assert_allclose(eq.displacement, plant.displacement(), atol=1e-8)
        seen.append(eq.displacement)
    assert worst[0] < 1e-8 and worst[1] < 1e-8, worst
    spread = np.ptp(seen, axis=0)
    assert spread.min() > 0.01  # the settings span more than 10 mm of every muscle's stroke


def test_warm_start_converges_in_fewer_iterations(statics):
    eq = statics.forward(OFF_GRID)
    near = statics.forward(OFF_GRID + 2e3, start=eq)
    cold = statics.forward(OFF_GRID + 2e3)
    assert near.iterations < cold.iterations
    np.testing.assert_allclose(near.positions, cold.positions, atol=1e-12)


def test_the_jacobian_matches_finite_differences_to_1e_6(statics):
    eq = statics.forward(OFF_GRID)
    J_p, J_L = statics.jacobian(eq)
    h = 10.0  # [Pa], stays inside each table cell
    fd_p, fd_L = np.zeros((6, 4)), np.zeros((4, 4))
    for j in range(4):
        step = np.zeros(4)
        step[j] = h
        plus, minus = statics.forward(OFF_GRID + step, eq), statics.forward(OFF_GRID - step, eq)
        fd_p[:, j] = (plus.pose - minus.pose) / (2 * h)
        fd_L[:, j] = (plus.muscle_lengths - minus.muscle_lengths) / (2 * h)
    assert np.abs(J_p - fd_p).max() < 1e-6 * np.abs(J_p).max()
    by_lengths = fd_p @ np.linalg.inv(fd_L)
    assert np.abs(J_L - by_lengths).max() < 1e-6 * np.abs(J_L).max()


def test_inverse_kinematics_recovers_20_reachable_poses(statics):
    for requested, eq in reachable_poses(statics, 20, seed=11):
        r = statics.inverse(requested, mean_force=eq.muscle_forces.mean())
        assert r.reachable, r.message
        assert np.abs(r.error[:3]).max() < 1e-5 and np.abs(r.error[3:]).max() < 1e-4
        np.testing.assert_allclose(r.pressures, eq.pressures, rtol=1e-4)


def test_an_unreachable_pose_is_answered_with_the_nearest_within_the_limits(statics):
    r = statics.inverse([0.25, NAN, 0.0, NAN, 0.0, NAN], mean_force=200.0)  # 250 mm sideways
    assert not r.reachable and 'unreachable' in r.message
    assert statics.within_limits(r.equilibrium)
    assert np.abs(r.equilibrium.displacement).max() == pytest.approx(statics.stroke, abs=1e-5)
    assert 0.05 < r.equilibrium.pose[0] < 0.25  # as far as the stroke allows


@pytest.mark.parametrize(
    'bad, match',
    [([1e5] * 3, 'expected 4 pressures'), ([1e5, -1.0, 1e5, 1e5], '>= 0'), ([NAN] * 4, 'finite')],
)
def test_bad_pressures_are_refused(statics, bad, match):
    with pytest.raises(ValueError, match=match):
        statics.forward(bad)


def test_bad_requests_are_refused(statics):
    with pytest.raises(ValueError, match='6 coordinates'):
        statics.inverse([0.0, 0.0])
    with pytest.raises(ValueError, match='at least one'):
        statics.inverse([NAN] * 6)
    with pytest.raises(ValueError, match='mean_force'):
        statics.inverse([0.01, NAN, NAN, NAN, NAN, NAN], mean_force=900.0)
    with pytest.raises(ValueError, match='6 numbers'):
        pose_from_user_units([10, 0, 0])


def test_the_shape_a_controllers_demands_hold_is_the_one_they_came_from(statics):
    """FK at 20 random pressures -> the demands P d, Q f of the rig's and the kinematic
    transforms -> :meth:`holding` from the operating point finds that equilibrium again:
    a square problem, solved to the least squares' 1e-12 (nodes to 1e-9 m)."""
    rng = np.random.default_rng(5)
    for transforms in (rig_transforms(), kinematic_transforms(statics)[0]):
        P, Q = transforms.P, transforms.Q
        for _ in range(10):
            eq = statics.forward(rng.uniform(2.5e5, 5e5, 4))
            r = statics.holding(P, Q, P @ eq.displacement, Q @ eq.muscle_forces)
            assert r.reachable, r.message
            np.testing.assert_allclose(r.pressures, eq.pressures, rtol=1e-6)
            assert np.abs(r.equilibrium.positions - eq.positions).max() < 1e-9


def test_the_demands_of_a_pose_hold_that_pose(statics):
    """A second route: a pose's demands by inverse kinematics (:func:`pose_demand`),
    then the shape those demands hold has the requested pose (the IK's 1e-5 m)."""
    t = rig_transforms()
    for requested, eq in reachable_poses(statics, 5, seed=3):
        demand = pose_demand(statics, requested, eq.muscle_forces.mean(), t)
        r = statics.holding(t.P, t.Q, demand.position, demand.force)
        assert r.reachable, r.message
        got = r.equilibrium.pose
        assert np.abs(got[[0, 2]] - requested[[0, 2]]).max() < 1e-5
        assert abs(got[4] - requested[4]) < 1e-4


def test_demands_past_the_stroke_hold_the_nearest_shape_within_the_limits(statics):
    t = rig_transforms()
    r = statics.holding(t.P, t.Q, [0.06, 0.0, 0.0], [200.0])  # 60 mm of bend: 2 x stroke
    assert not r.reachable and 'nearest' in r.message
    assert statics.within_limits(r.equilibrium)
    # Bent as far as the pressure limit allows (two muscles at 6 bar, within their stroke).
    assert r.pressures.max() == pytest.approx(statics.pressure_limit, abs=1.0)
    assert 0.03 < r.error[0] + 0.06 < 0.06


def test_bad_demands_are_refused(statics):
    t = rig_transforms()
    with pytest.raises(ValueError, match='do not fit 4 muscles'):
        statics.holding(t.P[:, :3], t.Q[:, :3], [0.0] * 3, [200.0])
    with pytest.raises(ValueError, match='3 position and 1 force'):
        statics.holding(t.P, t.Q, [0.0] * 2, [200.0])
    with pytest.raises(ValueError, match='finite'):
        statics.holding(t.P, t.Q, [0.0, NAN, 0.0], [200.0])


def _closed_loop_errors(statics, transforms, n, seed, at_rest=True):
    errors = []
    for requested, eq in reachable_poses(statics, n, seed):
        demand = pose_demand(statics, requested, eq.muscle_forces.mean(), transforms)
        assert demand.reachable
        run, pose = run_pose_demand(statics, demand, transforms)
        if at_rest:  # the valves held for the last second
            assert not np.abs(run.u[-100:]).any()
        err = pose - requested
        errors.append([np.abs(err[[0, 2]]).max(), abs(err[4])])
    return np.array(errors)


def test_the_controller_brings_the_plant_to_20_poses_from_inverse_kinematics(statics):
    """IK -> demands (P d, Q f) -> the dead-band controller (B = 0.3 mm) on the plant: the
    top plate within 1 mm and 0.5 degrees, the issue's bound (measured, bench/kinematics.py:
    worst 0.42 mm, 0.030 degrees, each command 2 ms after its sample; asserted 0.6 mm,
    0.1 degrees: where in the band a DOF stops moves with any detail of the run)."""
    err = _closed_loop_errors(statics, rig_transforms(), 20, seed=5)
    assert err[:, 0].max() < 0.6e-3 and np.degrees(err[:, 1].max()) < 0.1, err


def test_kinematic_transforms_map_muscle_motion_to_plate_motion(statics):
    kt, radius = kinematic_transforms(statics)
    assert radius == pytest.approx(statics.plate_radius())
    eq = statics.forward(np.full(4, 4e5))
    small = statics.forward(np.full(4, 4e5) + [3e3, -2e3, 1e3, 0.0], eq)
    predicted = kt.P @ (small.displacement - eq.displacement)
    moved = small.pose - eq.pose
    actual = np.array([moved[0], moved[2], radius * moved[4]])
    np.testing.assert_allclose(predicted, actual, atol=2e-3 * np.abs(actual).max())
    # (C = P^+ here: a run may still correct now and then after 7 s; not asserted. The
    # error: worst 0.88 mm / 0.037 deg, bench/kinematics.py; the bound 1 mm.)
    err = _closed_loop_errors(statics, kt, 20, seed=5, at_rest=False)
    assert err[:, 0].max() < 1.0e-3 and np.degrees(err[:, 1].max()) < 0.1, err


def test_tensegrity_demand_pose_sends_what_inverse_kinematics_gives(statics, capsys):
    from tensegrity_control.cli.demand_cli import main

    thesis = ['--controller-config', str(REPO / 'config' / 'controller.yaml')]
    assert (
        main(['constant', '--pose', '20', 'nan', '0', 'nan', '1', 'nan', '--dry-run', *thesis])
        == 0
    )
    out = capsys.readouterr().out
    assert out.startswith('reachable: pose x y z 20.00') and 'mean force 200.0 N' in out
    r = statics.inverse(pose_from_user_units([20, NAN, 0, NAN, 1, NAN]), mean_force=200.0)
    position = rig_transforms().P @ r.equilibrium.displacement
    line = next(x for x in out.splitlines() if x.startswith('demand: position'))
    sent = [float(v) for v in line.split('[')[1].split(']')[0].split(',')]
    np.testing.assert_allclose(sent, position * 1e3, atol=1e-4)  # mm, 4 decimals printed
    # Unreachable: refused (exit 2) with the nearest pose named, unless --nearest.
    assert (
        main(['constant', '--pose', '300', 'nan', '0', 'nan', '0', 'nan', '--dry-run', *thesis])
        == 2
    )
    err = capsys.readouterr().err
    assert 'unreachable' in err and 'not sent' in err
    assert (
        main(
            ['constant', '--pose', '300', 'nan', '0', 'nan', '0', 'nan', '--dry-run', '--nearest']
            + thesis
        )
        == 0
    )
    assert (
        main(['square', '--pose', '1', 'nan', '0', 'nan', '0', 'nan', '--dry-run', *thesis]) == 2
    )
