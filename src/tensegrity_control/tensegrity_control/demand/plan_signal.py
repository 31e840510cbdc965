"""A planned move as a demand signal: the demand generator's and ``tensegrity-demand``'s
player of plans (no ROS; the plans themselves: :mod:`tensegrity_control.planning`).

:class:`PlanSignal` holds a plan's rows (position and virtual force demands, one per
sample) and plays them from ``delay`` on: before it, the start demand; row ``k`` over
``[delay + k T, delay + (k + 1) T)``; after the last row, the last row. Its ``at(t)`` is
:class:`~tensegrity_control.demand.demand_signal.DemandSignal`'s, so whoever samples a
wave samples a plan the same way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ['PlanSignal']

#: Rounding allowance of a sample time [in sample periods]: a grid time computed from
#: nanoseconds lands on its row.
_GRID = 1e-6


@dataclass(frozen=True)
class PlanSignal:
    """A plan's demands played from ``delay`` [s] (module docstring; SI)."""

    position: np.ndarray  # (n, d) [m]
    force: np.ndarray  # (n, f) [N]
    sample_period: float  # [s]
    start_position: np.ndarray  # (d,) held before the plan [m]
    start_force: np.ndarray  # (f,) [N]
    delay: float = 0.0  # [s]

    @classmethod
    def of(
        cls,
        position: ArrayLike,
        force: ArrayLike,
        sample_period: float,
        start_position: ArrayLike,
        start_force: ArrayLike,
        delay: float = 0.0,
    ) -> 'PlanSignal':
        """A checked plan signal (ValueError: shapes that disagree, a value not finite, a
        period or delay out of range).
        """
        pos = np.atleast_2d(np.asarray(position, dtype=float))
        frc = np.atleast_2d(np.asarray(force, dtype=float))
        p0 = np.asarray(start_position, dtype=float).ravel()
        f0 = np.asarray(start_force, dtype=float).ravel()
        if pos.shape[0] != frc.shape[0] or pos.shape[1] != p0.size or frc.shape[1] != f0.size:
            raise ValueError(
                f'a plan of {pos.shape[0]} x {pos.shape[1]} positions and {frc.shape[0]} x '
                f'{frc.shape[1]} forces does not match its start ({p0.size}, {f0.size})'
            )
        if not all(np.all(np.isfinite(x)) for x in (pos, frc, p0, f0)):
            raise ValueError('a plan demand is not finite')
        if not (sample_period > 0 and np.isfinite(delay) and delay >= 0):
            raise ValueError('the sample period must be > 0 and the delay >= 0 [s]')
        return cls(pos, frc, float(sample_period), p0, f0, float(delay))

    @property
    def num_dofs(self) -> int:
        """The position coordinates."""
        return self.position.shape[1]

    @property
    def duration(self) -> float:
        """From the start to the last row's end [s]."""
        return self.delay + self.position.shape[0] * self.sample_period

    def row(self, t: float) -> int | None:
        """The row in force at ``t`` [s] (None before the plan)."""
        k = np.floor((t - self.delay) / self.sample_period + _GRID)
        if k < 0:
            return None
        return int(min(k, self.position.shape[0] - 1))

    def at(self, t: float) -> tuple[list[float], list[float]]:
        """Position demands [m] and force demands [N] at time ``t`` [s]."""
        k = self.row(t)
        if k is None:
            return self.start_position.tolist(), self.start_force.tolist()
        return self.position[k].tolist(), self.force[k].tolist()
