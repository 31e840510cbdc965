"""A structure file's gravity, top plate and controlled coordinates: stated or derived,
and checked before anything runs (issue #25, Part 1)."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.analysis.kinematic_transforms import (
    force_coordinates,
    kinematic_transforms,
    structure_transforms,
)
from tensegrity_control.law.transforms import rig_transforms
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics

RIGS = ['rig.yaml', 'rig_one_cell.yaml', 'rig_three_cell.yaml', 'rig_finite_nodes.yaml']


def _statics(name: str) -> ActuatedStatics:
    return ActuatedStatics.from_structure(Structure.load(resolve_structure(name)))


def _data(name: str) -> dict:
    return Structure.load(resolve_structure(name)).to_dict()


@pytest.mark.parametrize('name', RIGS)
def test_the_rigs_files_state_the_thesiss_transforms(name):
    statics = _statics(name)
    transforms, names = structure_transforms(statics)
    rig = rig_transforms()
    for key in 'PCQD':
        np.testing.assert_allclose(getattr(transforms, key), getattr(rig, key), atol=1e-15)
    assert names == ('bend', 'shear', 'twist')
    assert statics.structure.gravity_vector().tolist() == [0.0, -9.81, 0.0]
    top = statics.structure.actuation.top
    assert [statics.structure.node_labels[i] for i in statics.top] == list(top)


def test_a_prism_with_no_keys_gets_them_derived():
    """z up from its base, the top triangle, and the two tilts (the twist and the height
    move with the mean force, which the force loop holds)."""
    statics = _statics('prism3_muscles.yaml')
    s = statics.structure
    assert s.gravity_vector().tolist() == [0.0, 0.0, -9.81]
    assert statics.labels == ['t0', 't1', 't2']
    transforms, names = structure_transforms(statics)
    assert names == ('rx', 'ry')
    assert transforms.Q == pytest.approx(np.full((1, 3), 1 / 3))
    # The kinematic P: muscle displacements C [0.1 mm, 0] (by pressures from finite
    # differences of the statics, a second route) tilt the plate 0.1 mm of arc about x.
    eq = statics.forward(np.full(3, 4e5))
    step = transforms.C @ np.array([1e-4, 0.0])
    moved = statics.forward(eq.pressures + np.linalg.solve(_dd_dp(statics, eq), step), eq)
    arc = (moved.pose[3:5] - eq.pose[3:5]) * statics.plate_radius()
    assert arc == pytest.approx([1e-4, 0.0], abs=2e-6)  # to first order: 2 %


def _dd_dp(statics, eq):
    """d(displacement)/d(pressure) by central differences (a second route to the slopes)."""
    a, h = eq.pressures.size, 50.0
    cols = []
    for j in range(a):
        dp = np.zeros(a)
        dp[j] = h
        plus, minus = (
            statics.forward(eq.pressures + dp, eq),
            statics.forward(eq.pressures - dp, eq),
        )
        cols.append((plus.displacement - minus.displacement) / (2 * h))
    return np.array(cols).T


@pytest.mark.parametrize('d, a', [(1, 3), (2, 5), (3, 8), (6, 8)])
def test_force_coordinates_hold_the_mean_and_the_rest_of_the_null_space(d, a):
    rng = np.random.default_rng(d * 10 + a)
    P = rng.normal(size=(d, a))
    P -= P.mean(axis=1, keepdims=True) * 0.5  # not orthogonal to the mean either
    Q = force_coordinates(P)
    assert Q.shape == (a - d, a)
    assert Q[0] == pytest.approx(np.full(a, 1 / a))  # the mean force (eq. 4.17)
    assert np.abs(Q[1:] @ P.T).max() < 1e-12  # the others move no coordinate
    assert Q[1:] @ Q[1:].T == pytest.approx(np.eye(a - d - 1), abs=1e-12)
    assert np.linalg.matrix_rank(np.vstack([P, Q])) == a


def test_coordinates_the_muscles_cannot_hold_apart_from_the_prestress_are_refused():
    statics = _statics('prism3_muscles.yaml')
    with pytest.raises(ValueError, match='no force is left to hold the prestress'):
        kinematic_transforms(statics, ('rz',))  # equal contraction twists the prism
    rig = _statics('rig.yaml')
    with pytest.raises(ValueError, match=r"cannot move the coordinates \['rx', 'ry'\]"):
        kinematic_transforms(rig, ('rx', 'ry'))  # one and the same motion of the rig's plate


@pytest.mark.parametrize(
    'change, match',
    [
        ({'gravity': [0, 0, 0]}, 'gravity: expected 3 finite numbers, not all zero'),
        ({'gravity': [0, 1]}, 'gravity: expected 3 finite'),
        ({'top': ['A2', 'B2']}, 'at least 3 node labels'),
        ({'top': ['A2', 'B2', 'Z9']}, r"top: unknown node\(s\) \['Z9'\]"),
        ({'control': {'coordinates': ['x', 'q']}}, r"unknown \['q'\]"),
        ({'control': {'coordinates': ['x', 'y', 'z', 'rx']}}, '4 muscles hold 1 to 3'),
        ({'control': {'coordinates': ['x'], 'P': [[1, 0, 0, 0]]}}, 'not both'),
        ({'control': {'P': [[1, 0, 0]]}}, r'control.P: expected any x 4, got 1 x 3'),
        ({'control': {'P': [[1, -1, 0, 0]], 'Q': [[1, 1, 1, 1]]}}, 'expected 3 x 4'),
        ({'control': {'names': ['a', 'b'], 'coordinates': ['x']}}, 'expected 1 names'),
        ({'control': {'gain': 1}}, r"unknown key\(s\) \['gain'\]"),
    ],
)
def test_bad_keys_are_refused_with_the_key_and_the_reason(change, match):
    data = _data('rig.yaml')
    data.update(change)
    with pytest.raises(ValueError, match=match):
        Structure.from_dict(data)


def test_the_keys_survive_a_round_trip():
    s = Structure.load(resolve_structure('rig.yaml'))
    again = Structure.from_dict(s.to_dict())
    assert again.to_dict() == s.to_dict()
    assert again.actuation.control.names == ('bend', 'shear', 'twist')
    # Without its muscles the structure's P names nothing: it is dropped.
    passive = s.without_members(['A0C1'])
    assert not passive.actuation.control.given and passive.actuation.top == s.actuation.top
