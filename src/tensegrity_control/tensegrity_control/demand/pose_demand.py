"""Demands for a pose of the top plate: inverse kinematics, then the controller's coordinates.

A controller works in its own workspace coordinates: the thesis's pair-mean differences
of muscle displacements (``P`` of eq. 4.16) and a mean force (``Q``, eq. 4.17), or the
kinematic ones of :mod:`tensegrity_control.analysis.kinematic_transforms`, or a user's. A pose of
the top plate (mm and degrees for a user) becomes demands by inverse kinematics
(:meth:`tensegrity_pneumatics.kinematics.ActuatedStatics.inverse`): the muscle
displacements ``d`` and forces ``f`` of the equilibrium with that pose give the demands
``P d`` and ``Q f`` *in the coordinates of the controller that is to hold them* (its P and
Q: a demand computed with another controller's transforms sends the plate elsewhere);
once the controller holds them (within its dead band), the structure is at rest in that
equilibrium.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_control.law.transforms import Transforms
from tensegrity_pneumatics.kinematics import ActuatedStatics, InverseResult

__all__ = ['PoseDemand', 'pose_demand', 'pose_from_user_units']


@dataclass
class PoseDemand:
    """The controller's demands for a pose, and the inverse kinematics behind them."""

    position: np.ndarray  # (d,) workspace position demand [m] (P d)
    force: np.ndarray  # (a - d,) force demand [N] (Q f)
    inverse: InverseResult

    @property
    def reachable(self) -> bool:
        """Whether the inverse kinematics reached the requested pose."""
        return self.inverse.reachable


def pose_demand(
    statics: ActuatedStatics,
    requested: ArrayLike,
    mean_force: float,
    transforms: Transforms,
) -> PoseDemand:
    """Demands that bring the top plate to ``requested`` ([m, rad], NaN: free) at
    ``mean_force`` [N] for a controller running ``transforms``; for an unreachable pose,
    those of the nearest reachable one (``reachable`` False, the message says why).

    Raises
    ------
    ValueError
        If ``transforms`` are for another number of muscles than the structure has.
    """
    t = transforms
    a = statics.muscle_members.size
    if t.num_actuators != a:
        raise ValueError(
            f'the controller has {t.num_actuators} actuators (its P is {t.num_dofs} x '
            f'{t.num_actuators}) and the structure {a} muscles'
        )
    r = statics.inverse(requested, mean_force=mean_force)
    eq = r.equilibrium
    return PoseDemand(t.P @ eq.displacement, t.Q @ eq.muscle_forces, r)


def pose_from_user_units(values: ArrayLike) -> np.ndarray:
    """``[x, y, z, roll, pitch, yaw]`` in mm and degrees (NaN: free) -> metres and radians.

    The angles are the rotation vector's components about x, y, z (for small rotations
    the roll, pitch and yaw angles).
    """
    v = np.asarray(values, dtype=float)
    if v.shape != (6,):
        raise ValueError(f'a pose is 6 numbers (x y z mm, roll pitch yaw deg), got {v.size}')
    return np.concatenate([v[:3] * 1e-3, np.radians(v[3:])])
