"""The workspace map and its CLI."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import MIN_MUSCLE_FORCE, ActuatedStatics
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.workspace import map_workspace
from tensegrity_pneumatics.workspace_cli import main


@pytest.fixture(scope='module')
def statics() -> ActuatedStatics:
    return ActuatedStatics(Plant(Structure.load(resolve_structure('rig.yaml'))))


@pytest.fixture(scope='module')
def workspace(statics):
    return map_workspace(statics, levels=4)


def test_every_mapped_pose_is_within_the_limits_and_is_its_forward_kinematics(statics, workspace):
    w = workspace
    assert 0 < len(w.poses) <= w.tried == 4**4
    assert np.abs(w.displacements).max() <= statics.stroke + 1e-6
    assert w.forces.min() >= MIN_MUSCLE_FORCE - 1e-3 and w.forces.max() <= statics.force_limit
    for i in range(0, len(w.poses), 17):
        eq = statics.forward(w.pressures[i])
        np.testing.assert_allclose(eq.pose, w.poses[i], atol=1e-12)


def test_the_plate_stiffness_is_bounded_below_by_the_least_eigenvalue(statics, workspace):
    """A load spread over the plate's n nodes moves it at most as the softest mode allows:
    k >= n lambda_min of the tangent stiffness (Rayleigh: g^T K^-1 g <= |g|^2 / lambda_min,
    |g|^2 = 1/n)."""
    n = statics.top.size
    for i in range(0, len(workspace.poses), 23):
        eq = statics.forward(workspace.pressures[i])
        assert np.all(workspace.stiffness[i] >= n * eq.min_eigenvalue * (1 - 1e-9))


def test_a_small_load_on_the_plate_moves_it_by_load_over_stiffness(statics):
    """Forward kinematics with a load against the plate stiffness (a second method): 1 N
    spread over the three top nodes along x, z and y moves the centroid F / k."""
    from tensegrity_pneumatics.workspace import plate_stiffness

    p = np.array([3.2e5, 3.55e5, 4.1e5, 4.7e5])
    eq = statics.forward(p)
    k = plate_stiffness(statics, eq)
    model = statics.model
    for axis in range(3):
        force = np.zeros(3)
        force[axis] = 1e-2
        loads = {statics.structure.node_labels[i]: force / 3 for i in statics.top}
        loaded = ActuatedStatics(model, loads=loads).forward(p, start=eq)
        moved = loaded.pose[axis] - eq.pose[axis]
        assert moved == pytest.approx(force[axis] / k[axis], rel=1e-3), axis


def test_a_bad_load_is_refused(statics):
    with pytest.raises(ValueError, match='3 finite numbers'):
        ActuatedStatics(statics.model, loads={'A2': [1.0, 2.0]})
    with pytest.raises(ValueError):
        ActuatedStatics(statics.model, loads={'nowhere': [1.0, 0.0, 0.0]})


def test_the_workspace_is_symmetric_like_the_rig(workspace):
    """The rig's muscles sit symmetrically about the x-y plane: z reaches as far either way."""
    lo, hi = workspace.extents['z']
    assert lo == pytest.approx(-hi, rel=1e-6)


def test_the_cli_writes_the_map_in_user_units_and_a_figure(tmp_path, capsys, workspace):
    out, fig = tmp_path / 'ws.csv', tmp_path / 'ws.png'
    assert (
        main(['rig.yaml', '--levels', '4', '--out', str(out), '--plot', str(fig), '--json']) == 0
    )
    summary = json.loads(capsys.readouterr().out)
    assert summary['reachable'] == len(workspace.poses)
    rows = list(csv.DictReader(open(out)))
    assert len(rows) == len(workspace.poses)
    np.testing.assert_allclose(float(rows[0]['x_mm']), workspace.poses[0, 0] * 1e3, rtol=1e-5)
    np.testing.assert_allclose(
        float(rows[0]['p0_bar']), workspace.pressures[0, 0] * 1e-5, rtol=1e-5
    )
    assert summary['extents']['x_mm'][1] == pytest.approx(
        workspace.poses[:, 0].max() * 1e3, abs=1e-3
    )
    assert fig.stat().st_size > 10_000


def test_the_cli_refuses_bad_arguments(tmp_path, capsys):
    assert main(['rig.yaml', '--levels', '1', '--out', str(tmp_path / 'w.csv')]) == 2
    assert 'levels must be >= 2' in capsys.readouterr().err
    assert main(['no_such_structure.yaml', '--out', str(tmp_path / 'w.csv')]) == 2


def test_many_muscles_sample_the_pressures_instead_of_a_grid_of_levels_to_the_a():
    twelve = ActuatedStatics.from_structure(
        Structure.load(resolve_structure('rig_three_cell_12_muscles.yaml'))
    )
    with pytest.raises(ValueError, match=r'1\.38e\+10 points .* draw samples'):
        map_workspace(twelve, levels=7)
    w = map_workspace(twelve, samples=40, seed=3)
    again = map_workspace(twelve, samples=40, seed=3)
    assert w.tried == 40 and 0 < len(w.poses) <= 40
    np.testing.assert_array_equal(w.pressures, again.pressures)  # seeded: the same draws
    for k in (0, len(w.poses) - 1):  # each mapped pose is its pressures' equilibrium
        eq = twelve.forward(w.pressures[k])
        assert np.abs(eq.pose - w.poses[k]).max() < 1e-9


def test_the_figure_is_drawn_across_a_z_up_structures_own_axis(tmp_path):
    import matplotlib.pyplot as plt

    from tensegrity_pneumatics.workspace_cli import plot_workspace

    prism = ActuatedStatics.from_structure(
        Structure.load(resolve_structure('prism3_muscles.yaml'))
    )
    fig = plot_workspace(map_workspace(prism, levels=3), 'prism', prism.structure.up_axis())
    try:
        lateral, x_twist, _ = [a for a in fig.axes if a.get_label() != '<colorbar>']
        assert (lateral.get_xlabel(), lateral.get_ylabel()) == ('x [mm]', 'y [mm]')
        assert x_twist.get_ylabel() == 'twist about z [deg]'
    finally:
        plt.close(fig)
