"""The view's ghost: the target shape of a controller's demands, solved once per demand."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.demand.demand_shape import DemandShape
from tensegrity_control.law.transforms import Transforms, rig_transforms
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics


@pytest.fixture(scope='module')
def statics() -> ActuatedStatics:
    return ActuatedStatics.from_structure(Structure.load(resolve_structure('rig.yaml')))


def test_a_target_meets_its_demands_and_an_unchanged_demand_is_not_solved_again(statics):
    shape = DemandShape(statics, rig_transforms())
    t = shape.transforms
    first = shape.update([0.004, 0.001, 0.0], [180.0])
    eq = first.result.equilibrium
    assert first.reachable
    assert t.P @ eq.displacement == pytest.approx([0.004, 0.001, 0.0], abs=1e-6)
    assert t.Q @ eq.muscle_forces == pytest.approx([180.0], abs=0.01)
    assert shape.update([0.004, 0.001, 0.0], [180.0]) is first
    second = shape.update([0.006, 0.001, 0.0], [180.0])
    assert second is not first and second.reachable
    # Warm-started from the first (the same equilibrium as from the operating point).
    cold = DemandShape(statics, rig_transforms()).update([0.006, 0.001, 0.0], [180.0])
    assert np.abs(second.positions - cold.positions).max() < 1e-9


def test_bad_demands_keep_the_last_target_and_wrong_transforms_are_refused(statics):
    shape = DemandShape(statics, rig_transforms())
    good = shape.update([0.0, 0.0, 0.0], [200.0])
    with pytest.raises(ValueError, match='3 position and 1 force'):
        shape.update([0.0, 0.0], [200.0])
    with pytest.raises(ValueError, match='finite'):
        shape.update([0.0, float('nan'), 0.0], [200.0])
    assert shape.target is good
    P = np.array([[1.0, -1.0, 0.0]])
    three = Transforms(P, P.T, np.ones((2, 3)) / 3, np.ones((3, 2)))
    with pytest.raises(ValueError, match='3 actuators'):
        DemandShape(statics, three)


def test_the_views_ghost_takes_a_structures_own_transforms():
    """The view node's solver, from its parameters: without the controller's files, the
    structure's own transforms (the prism's 3 muscles, rx and ry; the rig's, the thesis's)."""
    from tensegrity_control.nodes.view_node import PARAMETERS, demand_shape

    defaults = {name: spec.default for name, spec in PARAMETERS.items()}
    prism = demand_shape({**defaults, 'structure_file': 'prism3_muscles.yaml'})
    assert (prism.transforms.num_actuators, prism.transforms.num_dofs) == (3, 2)
    assert prism.update([0.003, 0.0], [200.0]).reachable
    rig = demand_shape(defaults)
    assert rig.transforms.P == pytest.approx(rig_transforms().P)
