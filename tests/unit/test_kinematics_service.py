"""The kinematics service's request handling (no ROS)."""

from __future__ import annotations

import math

import numpy as np

from tensegrity_pneumatics.kinematics_service import KinematicsRequest, KinematicsSolver

NAN = math.nan


def test_forward_then_inverse_recovers_the_pressures():
    solver = KinematicsSolver()
    fwd = solver.solve(KinematicsRequest(pressures=[3.2e5, 3.55e5, 4.1e5, 4.7e5]))
    assert fwd.success and fwd.reachable and fwd.equilibrium.stable, fwd.message
    eq = fwd.equilibrium
    want = [eq.pose[0], NAN, eq.pose[2], NAN, eq.pose[4], NAN]
    inv = solver.solve(
        KinematicsRequest(inverse=True, pose=want, mean_force=float(eq.muscle_forces.mean()))
    )
    assert inv.success and inv.reachable, inv.message
    np.testing.assert_allclose(inv.equilibrium.pressures, eq.pressures, rtol=1e-4)
    assert np.abs(inv.pose_error).max() < 1e-5
    assert fwd.node_labels[6:] == ['A2', 'B2', 'C2']


def test_bad_requests_are_answered_and_the_solver_keeps_serving():
    solver = KinematicsSolver()
    for req, words in [
        (KinematicsRequest(pressures=[1e5] * 3), 'expected 4 pressures'),
        (KinematicsRequest(pressures=[1e5, -2.0, 1e5, 1e5]), '>= 0'),
        (KinematicsRequest(structure_path='no_such.yaml', pressures=[1e5] * 4), 'no_such'),
        (KinematicsRequest(inverse=True, pose=[0.0] * 3), '6 entries'),
        (KinematicsRequest(inverse=True, pose=[NAN] * 6), 'at least one'),
        (KinematicsRequest(inverse=True, pose=[0.01] + [NAN] * 5, mean_force=-1), 'mean_force'),
    ]:
        reply = solver.solve(req)
        assert not reply.success and words in reply.message, (req, reply.message)
    assert solver.solve(KinematicsRequest(pressures=[4e5] * 4)).success


def test_an_unreachable_pose_is_answered_with_the_nearest():
    reply = KinematicsSolver().solve(
        KinematicsRequest(inverse=True, pose=[0.3, NAN, 0.0, NAN, NAN, NAN], mean_force=200.0)
    )
    assert reply.success and not reply.reachable and 'unreachable' in reply.message
    assert 0.05 < reply.equilibrium.pose[0] < 0.3


def test_pressures_above_the_limit_are_not_reachable():
    """70 bar was answered 'reachable' (stroke and force were checked, pressure not)."""
    reply = KinematicsSolver().solve(KinematicsRequest(pressures=[7e6, 4e5, 4e5, 4e5]))
    assert reply.success and not reply.reachable
    assert 'muscle 0: pressure 7e+06 Pa above the limit' in reply.message


def test_an_unstable_nearest_pose_says_so():
    """x = 300 mm is out of reach; the nearest pose within the limits is an unstable
    equilibrium (smallest eigenvalue about -11 N/m), and the answer now says it."""
    reply = KinematicsSolver().solve(
        KinematicsRequest(inverse=True, pose=[0.3, NAN, 0.0, NAN, NAN, NAN], mean_force=200.0)
    )
    assert not reply.equilibrium.stable and not reply.reachable
    assert 'UNSTABLE (smallest stiffness eigenvalue' in reply.message


def test_a_relative_structure_path_is_not_read_from_the_nodes_working_directory(
    tmp_path, monkeypatch
):
    from tensegrity_formfind.structure_library import resolve_structure

    (tmp_path / 'mine.yaml').write_text(resolve_structure('rig.yaml').read_text())
    monkeypatch.chdir(tmp_path)
    reply = KinematicsSolver().solve(
        KinematicsRequest(structure_path='mine.yaml', pressures=[4e5] * 4)
    )
    assert not reply.success and 'not found' in reply.message
    absolute = KinematicsRequest(structure_path=str(tmp_path / 'mine.yaml'), pressures=[4e5] * 4)
    assert KinematicsSolver().solve(absolute).success
