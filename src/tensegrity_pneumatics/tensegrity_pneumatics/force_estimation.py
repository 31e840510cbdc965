"""Muscle forces from a sensor sample: the force lookup node's core (no ROS).

Per muscle: the contraction from its displacement and zero length, the table's force at
(pressure, contraction), and a flag (the MuscleForces bits): ``CLAMPED`` when the point was
outside the table, ``INVALID`` when the input cannot be trusted (NaN, outside the sensor's
range, a faulty channel); an invalid input gives a NaN force, never a plausible number.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_pneumatics.force_table import ForceTable, contraction_from_displacement

__all__ = ['FLAG_OK', 'FLAG_CLAMPED', 'FLAG_INVALID_INPUT', 'ForceEstimator']

FLAG_OK = 0
FLAG_CLAMPED = 1
FLAG_INVALID_INPUT = 2


@dataclass(frozen=True)
class ForceEstimator:
    """Forces of ``len(zero_lengths)`` muscles from one table.

    Parameters
    ----------
    table : ForceTable
    zero_lengths : array_like
        Length of each muscle at zero displacement (mid-stroke) [m].
    nominal_length : float
        Unpressurised length that contraction is measured from [m].
    pressure_range, displacement_range : (float, float)
        Valid sensor readings: gauge pressure [Pa], displacement [m]; outside -> invalid.
    """

    table: ForceTable
    zero_lengths: np.ndarray
    nominal_length: float = 0.290
    pressure_range: tuple[float, float] = (-0.1e5, 10.1e5)
    displacement_range: tuple[float, float] = (-0.0625, 0.0625)

    def __post_init__(self):
        z = np.asarray(self.zero_lengths, dtype=float).ravel()
        if z.size < 1 or not np.all(np.isfinite(z)) or np.any(z <= 0):
            raise ValueError('zero_lengths must be positive lengths [m], one per muscle')
        if not (np.isfinite(self.nominal_length) and self.nominal_length > 0):
            raise ValueError('nominal_length must be > 0')
        for name in ('pressure_range', 'displacement_range'):
            lo, hi = getattr(self, name)
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise ValueError(f'{name} must be (low, high) with low < high')
        object.__setattr__(self, 'zero_lengths', z)

    @property
    def num_muscles(self) -> int:
        """Number of muscles."""
        return self.zero_lengths.size

    def estimate(
        self, pressure: ArrayLike, displacement: ArrayLike, channel_ok: ArrayLike | None = None
    ) -> tuple[np.ndarray, np.ndarray, list[str]]:
        """Forces [N], flags (uint8) and a list of problems in words, for one sample.

        Raises
        ------
        ValueError
            If the arrays do not have one entry per muscle (the whole sample is unusable).
        """
        p = np.asarray(pressure, dtype=float).ravel()
        d = np.asarray(displacement, dtype=float).ravel()
        a = self.num_muscles
        if p.size != a or d.size != a:
            raise ValueError(
                f'sample has {p.size} pressures and {d.size} displacements, expected {a} each'
            )
        invalid = (
            np.zeros(a, dtype=bool) if channel_ok is None else ~np.asarray(channel_ok, dtype=bool)
        )
        # (NaN fails both comparisons, so it is out of range too.)
        bad_p = ~((p >= self.pressure_range[0]) & (p <= self.pressure_range[1]))
        bad_d = ~((d >= self.displacement_range[0]) & (d <= self.displacement_range[1]))
        problems = []
        if invalid.any() or bad_p.any() or bad_d.any():
            problems = self._problems(invalid, bad_p, bad_d)
            invalid = invalid | bad_p | bad_d
            p, d = np.where(invalid, 0.0, p), np.where(invalid, 0.0, d)
        kappa = contraction_from_displacement(d, self.zero_lengths, self.nominal_length)
        result = self.table.lookup(p, kappa)
        force = np.where(invalid, np.nan, result.force)
        flags = np.where(
            invalid, FLAG_INVALID_INPUT, np.where(result.clamped, FLAG_CLAMPED, FLAG_OK)
        )
        return force, flags.astype(np.uint8), problems

    def _problems(self, faulty: np.ndarray, bad_p: np.ndarray, bad_d: np.ndarray) -> list[str]:
        problems = []
        if faulty.any():
            problems.append(f'faulty channel(s) of muscle(s) {np.flatnonzero(faulty).tolist()}')
        for name, bad, (lo, hi) in (
            ('pressure', bad_p, self.pressure_range),
            ('displacement', bad_d, self.displacement_range),
        ):
            if bad.any():
                problems.append(
                    f'{name} of muscle(s) {np.flatnonzero(bad).tolist()} invalid or '
                    f'outside [{lo:g}, {hi:g}]'
                )
        return problems
