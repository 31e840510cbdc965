"""tensegrity-kinematics, and the shipped kinematic controller file."""

from __future__ import annotations

import json

import numpy as np
import yaml

from tensegrity_control.kinematic_transforms import kinematic_transforms
from tensegrity_control.kinematics_cli import main, transforms_yaml
from tensegrity_control.supervisor import settings_from_parameters
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.plant import Plant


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


def test_the_shipped_kinematic_controller_file_is_current_and_valid(repo):
    shipped = (repo / 'config' / 'controller_kinematic.yaml').read_text()
    assert shipped == transforms_yaml('rig.yaml')  # regenerate: tensegrity-kinematics transforms
    base = yaml.safe_load((repo / 'config' / 'controller.yaml').read_text())
    values = base['/**']['ros__parameters']
    values.update(yaml.safe_load(shipped)['/**']['ros__parameters'])
    for key in ('C', 'D'):
        values.setdefault(key, [])
    settings = settings_from_parameters(values)  # P C positive definite, shapes right
    t, _ = kinematic_transforms(
        ActuatedStatics(Plant(Structure.load(resolve_structure('rig.yaml'))))
    )
    np.testing.assert_allclose(settings.config.transforms.P, t.P, rtol=1e-8)
    np.testing.assert_allclose(settings.config.transforms.C, t.C, rtol=1e-8)
