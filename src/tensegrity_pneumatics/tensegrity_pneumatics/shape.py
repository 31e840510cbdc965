"""The structure's whole shape from the muscles' measured pressures, sample by sample.

The sensors give each muscle's pressure and length, not the shape. The statics of the
actuated structure (:class:`~tensegrity_pneumatics.kinematics.ActuatedStatics`: each
muscle's force lookup table, thesis 5.5.2 and 6.2.1, the members' elasticity and gravity,
solved by Newton on the tangent stiffness, thesis 3.3) give every node's position and
every member's force at the measured pressures. Each solve starts from the last one (a few
Newton iterations from sample to sample). The muscle lengths it solves are then compared
with the draw-wire sensors' measured ones: the mismatch is a live check of the model
against the rig (friction, a payload the model lacks, a sensor off its calibration).

Static: at rest the solved shape is the structure's; in motion it lags the inertia and
damping the statics leave out (the mismatch shows by how much).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_pneumatics.kinematics import ActuatedStatics, StaticEquilibrium

__all__ = ['ShapeSample', 'ShapeTracker']


@dataclass(frozen=True)
class ShapeSample:
    """The shape at one sample (SI; forces tension positive)."""

    stamp: float  # the sample's time [s]
    positions: np.ndarray  # (n, 3) node centres [m]
    member_forces: np.ndarray  # per member [N]
    pressures: np.ndarray  # per muscle, gauge [Pa], as solved (negative readings at 0)
    muscle_forces: np.ndarray  # [N]
    displacement: np.ndarray  # solved, from mid-stroke, contraction positive [m]
    measured_displacement: np.ndarray  # the sensors' [m] (NaN: not given)
    iterations: int  # Newton iterations of this solve
    stable: bool  # positive definite tangent stiffness

    @property
    def mismatch(self) -> np.ndarray:
        """Solved less measured displacement per muscle [m] (NaN where not measured)."""
        return self.displacement - self.measured_displacement

    @property
    def largest_mismatch(self) -> float:
        """Largest ``|mismatch|`` [m] over the measured muscles (NaN if none was)."""
        m = np.abs(self.mismatch)
        return float(np.nanmax(m)) if np.any(np.isfinite(m)) else float('nan')


class ShapeTracker:
    """Forward kinematics warm-started from sample to sample.

    Parameters
    ----------
    statics : ActuatedStatics
        The actuated structure's statics (its loads and limits).

    Examples
    --------
    >>> from tensegrity_formfind.structure import Structure
    >>> from tensegrity_formfind.structure_library import resolve_structure
    >>> statics = ActuatedStatics.from_structure(Structure.load(resolve_structure('rig.yaml')))
    >>> tracker = ShapeTracker(statics)
    >>> s = tracker.solve([2e5, 2e5, 2e5, 2e5], stamp=0.01)
    >>> s.positions.shape == (statics.structure.num_nodes, 3), bool(s.stable)
    (True, True)
    """

    def __init__(self, statics: ActuatedStatics):
        self.statics = statics
        self.num_muscles = statics.muscle_members.size
        self._last: StaticEquilibrium | None = None

    def reset(self) -> None:
        """Forget the last shape: the next solve starts from the neutral one."""
        self._last = None

    def solve(
        self, pressures: ArrayLike, displacement: ArrayLike | None = None, stamp: float = 0.0
    ) -> ShapeSample:
        """The shape at gauge ``pressures`` [Pa], compared with the measured
        ``displacement`` [m] (from mid-stroke, contraction positive) where given (NaN: a
        muscle not measured).

        Gauge readings below zero (a transducer's noise about atmospheric) are solved at 0.

        Raises
        ------
        ValueError
            Pressures or displacements of the wrong size or not finite; no equilibrium at
            these pressures (from the last shape or from the neutral one).
        """
        p = self._pressures(pressures)
        measured = self._displacement(displacement)
        try:
            eq = self.statics.forward(p, self._last)
        except ValueError:
            if self._last is None:
                raise
            eq = self.statics.forward(p)  # a jump too far from the last: from neutral
        self._last = eq
        return ShapeSample(
            stamp=float(stamp),
            positions=eq.positions,
            member_forces=eq.member_forces,
            pressures=p,
            muscle_forces=eq.muscle_forces,
            displacement=eq.displacement,
            measured_displacement=measured,
            iterations=eq.iterations,
            stable=eq.stable,
        )

    def _pressures(self, pressures: ArrayLike) -> np.ndarray:
        p = np.asarray(pressures, dtype=float)
        if p.shape != (self.num_muscles,) or not np.all(np.isfinite(p)):
            raise ValueError(
                f'expected {self.num_muscles} finite pressures [Pa], got {p.tolist()}'
            )
        return np.maximum(p, 0.0)

    def _displacement(self, displacement: ArrayLike | None) -> np.ndarray:
        if displacement is None:
            return np.full(self.num_muscles, np.nan)
        d = np.asarray(displacement, dtype=float)
        if d.shape != (self.num_muscles,) or np.any(np.isinf(d)):
            raise ValueError(
                f'expected {self.num_muscles} finite displacements [m] (NaN: not measured), '
                f'got {d.tolist()}'
            )
        return d
