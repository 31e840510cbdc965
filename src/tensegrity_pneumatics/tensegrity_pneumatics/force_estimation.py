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
        return self.zero_lengths.size

    def estimate(self, pressure: ArrayLike, displacement: ArrayLike,
                 channel_ok: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray, list[str]]:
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
            raise ValueError(f'sample has {p.size} pressures and {d.size} displacements, '
                             f'expected {a} each')
        ok = np.ones(a, dtype=bool) if channel_ok is None else np.asarray(channel_ok, dtype=bool)
        problems = []
        invalid = ~ok
        if np.any(~ok):
            problems.append(f'faulty channel(s) of muscle(s) {np.flatnonzero(~ok).tolist()}')
        for name, values, (lo, hi) in (('pressure', p, self.pressure_range),
                                       ('displacement', d, self.displacement_range)):
            bad = ~np.isfinite(values) | (values < lo) | (values > hi)
            if np.any(bad):
                problems.append(f'{name} of muscle(s) {np.flatnonzero(bad).tolist()} invalid or '
                                f'outside [{lo:g}, {hi:g}]')
            invalid |= bad
        kappa = contraction_from_displacement(np.where(invalid, 0.0, d), self.zero_lengths,
                                              self.nominal_length)
        result = self.table.lookup(np.where(invalid, 0.0, p), kappa)
        force = np.where(invalid, np.nan, result.force)
        flags = np.where(invalid, FLAG_INVALID_INPUT, np.where(result.clamped, FLAG_CLAMPED, FLAG_OK))
        return force, flags.astype(np.uint8), problems
