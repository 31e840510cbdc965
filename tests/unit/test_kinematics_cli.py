"""tensegrity-kinematics, and the shipped kinematic controller file."""

from __future__ import annotations

import json
import re

import numpy as np

from tensegrity_control.analysis.kinematic_transforms import kinematic_transforms
from tensegrity_control.cli.demand_cli import main as demand_main
from tensegrity_control.cli.kinematics_cli import main, transforms_yaml
from tensegrity_control.demand.pose_demand import pose_demand, pose_from_user_units
from tensegrity_control.law.supervisor import settings_from_parameters
from tensegrity_control.law.transforms import rig_transforms, transforms_from_files
from tensegrity_control.offline.scenario import run_pose_demand
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.plant import Plant
from tensegrity_tools.parameter_files import node_parameters


def test_forward_then_inverse_in_user_units(capsys):
    assert main(['forward', 'rig.yaml', '3.2', '3.55', '4.1', '4.7']) == 0
    fwd = json.loads(capsys.readouterr().out)
    assert fwd['stable'] and fwd['within_limits']
    x, _, z, _, ry, _ = fwd['pose_mm_deg']
    force = float(np.mean(fwd['muscle_force_N']))
    code = main(
        [
            'inverse',
            'rig.yaml',
            '--pose',
            str(x),
            'nan',
            str(z),
            'nan',
            str(ry),
            'nan',
            '--force',
            str(force),
        ]
    )
    inv = json.loads(capsys.readouterr().out)
    assert code == 0 and inv['reachable']
    np.testing.assert_allclose(inv['pressure_bar'], [3.2, 3.55, 4.1, 4.7], atol=2e-3)
    assert main(['inverse', 'rig.yaml', '--pose', '300', 'nan', '0', 'nan', '0', 'nan']) == 1
    assert json.loads(capsys.readouterr().out)['reachable'] is False
    assert main(['forward', 'rig.yaml', '1', '2']) == 2
    assert 'expected 4 pressures' in capsys.readouterr().err


def test_a_load_on_the_plate_lowers_it(capsys):
    assert main(['forward', 'rig.yaml', '4', '4', '4', '4']) == 0
    free = json.loads(capsys.readouterr().out)['pose_mm_deg'][1]
    loads = [f'--load={n}=0,-5,0' for n in ('A2', 'B2', 'C2')]
    assert main(['forward', 'rig.yaml', '4', '4', '4', '4', *loads]) == 0
    loaded = json.loads(capsys.readouterr().out)['pose_mm_deg'][1]
    assert loaded < free - 0.01  # 15 N down: the plate sinks
    assert main(['forward', 'rig.yaml', '4', '4', '4', '4', '--load', 'A2=1,2']) == 2
    assert 'NODE=FX,FY,FZ' in capsys.readouterr().err


#: The file's numbers have 9 significant digits (``%.9g``: 5e-10 relative rounding); the
#: regenerated ones differ from one CPU's BLAS kernels to another's by about 1e-12, so a
#: shipped digit may round the other way. 1e-8 relative is both, with margin.
FILE_RTOL = 1e-8
_NUMBER = re.compile(r'-?\d+\.?\d*(?:e[-+]?\d+)?')


def test_the_shipped_kinematic_controller_file_is_current_and_valid(repo):
    shipped = (repo / 'config' / 'controller_kinematic.yaml').read_text()
    regenerated = transforms_yaml('rig.yaml')  # regenerate: tensegrity-kinematics transforms
    assert _NUMBER.sub('#', shipped) == _NUMBER.sub('#', regenerated)  # all but the numbers
    np.testing.assert_allclose(
        [float(v) for v in _NUMBER.findall(shipped)],
        [float(v) for v in _NUMBER.findall(regenerated)],
        rtol=FILE_RTOL,
    )
    values = node_parameters(
        [repo / 'config' / 'controller.yaml', repo / 'config' / 'controller_kinematic.yaml'],
        '/tensegrity/controller',
    )
    for key in ('C', 'D'):
        values.setdefault(key, [])
    settings = settings_from_parameters(values)  # P C positive definite, shapes right
    t, _ = kinematic_transforms(
        ActuatedStatics(Plant(Structure.load(resolve_structure('rig.yaml'))))
    )
    np.testing.assert_allclose(settings.config.transforms.P, t.P, rtol=FILE_RTOL)
    np.testing.assert_allclose(settings.config.transforms.C, t.C, rtol=FILE_RTOL)


def test_a_pose_demand_is_in_the_coordinates_of_the_controller_it_commands(repo, capsys):
    """The README's kinematic controller and its pose (x 20 mm, z 0, 1 degree of twist):
    the demand in its coordinates brings the plate there offline; the thesis's P (what
    both tools sent whatever the controller, before) sent it to x -12.5, z 17.2 mm."""
    files = [str(repo / 'config' / f) for f in ('controller.yaml', 'controller_kinematic.yaml')]
    pose = ['--pose', '20', 'nan', '0', 'nan', '1', 'nan', '--force', '200']
    assert main(['inverse', 'rig.yaml', *pose, '--controller-config', *files]) == 0
    out = json.loads(capsys.readouterr().out)
    assert 'controller_kinematic.yaml' in out['demand_transforms']
    assert demand_main(['constant', *pose, '--dry-run', '--controller-config', *files]) == 0
    printed = capsys.readouterr().out
    assert 'demand in the transforms of /tensegrity/controller started with' in printed
    sent = json.loads(printed.split('demand: position ')[1].split(' mm')[0])
    np.testing.assert_allclose(sent, out['demand_position_mm'], atol=1e-4)

    statics = ActuatedStatics(Plant(Structure.load(resolve_structure('rig.yaml'))))
    kinematic = transforms_from_files(files)
    eq = statics.forward(np.asarray(out['pressure_bar']) * 1e5)
    np.testing.assert_allclose(sent, kinematic.P @ eq.displacement / 1e-3, atol=1e-3)
    requested = pose_from_user_units([20, np.nan, 0, np.nan, 1, np.nan])
    for made_with, lands_there in ((kinematic, True), (rig_transforms(), False)):
        demand = pose_demand(statics, requested, 200.0, made_with)
        _, end = run_pose_demand(statics, demand, kinematic)  # the kinematic controller
        error = np.hypot(end[0] - 0.020, end[2])
        assert bool(error < 1e-3) is lands_there, f'plate at {end[:3]} m'


def test_over_pressure_is_outside_the_limits(capsys):
    assert main(['forward', 'rig.yaml', '3', '3', '3', '99']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['within_limits'] is False
    assert 'pressure' in ' '.join(out['limits_exceeded'])
    assert main(['forward', 'rig.yaml', '3', '3', '3', '5']) == 0
    assert json.loads(capsys.readouterr().out)['within_limits'] is True
