"""The shape a controller's demands ask for: the view's ghost of the target.

A multi-axis controller (thesis Fig. 4.18) is asked for workspace positions ``P d`` and
virtual forces ``Q f`` (eqs. 4.16, 4.17), not for a shape. The equilibrium of the actuated
structure where its muscles' displacements and forces meet those demands
(:meth:`tensegrity_pneumatics.kinematics.ActuatedStatics.holding`) is the shape the
structure comes to once the controller holds them (to within its dead band): drawn beside
the live shape, it shows where the structure is going and how far it is from there.

:class:`DemandShape` solves it for each new demand, warm-started from the last one (a few
ms a demand on the rig; an unchanged demand costs nothing). No ROS here: the view node
feeds it the controller's state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_control.law.transforms import Transforms
from tensegrity_pneumatics.kinematics import ActuatedStatics, InverseResult

__all__ = ['DemandShape', 'DemandTarget']


@dataclass(frozen=True)
class DemandTarget:
    """The target shape of one demand (SI)."""

    position: np.ndarray  # (d,) the position demand [m]
    force: np.ndarray  # (a - d,) the force demand [N]
    result: InverseResult  # the equilibrium (nearest within the limits if not reachable)

    @property
    def positions(self) -> np.ndarray:
        """(n, 3) node positions of the target shape [m]."""
        return self.result.equilibrium.positions

    @property
    def reachable(self) -> bool:
        """Whether the demands are met within the limits at a stable equilibrium."""
        return self.result.reachable


class DemandShape:
    """Target shapes of a controller's demands, warm-started from demand to demand.

    Parameters
    ----------
    statics : ActuatedStatics
        The structure the controller drives.
    transforms : Transforms
        The controller's P, C, Q, D (its P and Q define what its demands mean).

    Raises
    ------
    ValueError
        If the transforms are for another number of muscles than the structure has.

    Examples
    --------
    >>> from tensegrity_formfind.structure import Structure
    >>> from tensegrity_formfind.structure_library import resolve_structure
    >>> from tensegrity_control.law.transforms import rig_transforms
    >>> statics = ActuatedStatics.from_structure(Structure.load(resolve_structure('rig.yaml')))
    >>> target = DemandShape(statics, rig_transforms()).update([0.005, 0.0, 0.0], [200.0])
    >>> bool(target.reachable), target.positions.shape == (statics.structure.num_nodes, 3)
    (True, True)
    """

    def __init__(self, statics: ActuatedStatics, transforms: Transforms):
        a = statics.muscle_members.size
        if transforms.num_actuators != a:
            raise ValueError(
                f'the controller has {transforms.num_actuators} actuators (its P is '
                f'{transforms.num_dofs} x {transforms.num_actuators}) and the structure {a} '
                'muscles'
            )
        self.statics = statics
        self.transforms = transforms
        self.target: DemandTarget | None = None

    def update(self, position: ArrayLike, force: ArrayLike) -> DemandTarget:
        """The target shape of these demands [m], [N]: the last one if they are unchanged.

        Raises
        ------
        ValueError
            Demands of the wrong size or not finite (the last target is kept).
        """
        pos = np.array(position, dtype=float).ravel()
        f = np.array(force, dtype=float).ravel()
        last = self.target
        if (
            last is not None
            and pos.shape == last.position.shape
            and f.shape == last.force.shape
            and np.array_equal(pos, last.position)
            and np.array_equal(f, last.force)
        ):
            return last
        t = self.transforms
        start = last.result.equilibrium if last is not None else None
        result = self.statics.holding(t.P, t.Q, pos, f, start=start)
        self.target = DemandTarget(pos, f, result)
        return self.target
