"""Muscle forces from a sensor sample: the force lookup node's core (no ROS).

Per muscle: the contraction from its displacement and zero length, the table's force at
(pressure, contraction), and a flag (the MuscleForces bits): ``CLAMPED`` when the point was
outside the table, ``INVALID`` when the input cannot be trusted (NaN, outside the sensor's
range, a faulty channel); an invalid input gives a NaN force, never a plausible number.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike

from tensegrity_pneumatics.force_table import ForceTable, bilinear_force
from tensegrity_tools.rig.limits import MUSCLE_NOMINAL_LENGTH

__all__ = ['FLAG_OK', 'FLAG_CLAMPED', 'FLAG_INVALID_INPUT', 'FLAG_SUPERSEDED', 'ForceEstimator']

FLAG_OK = 0
FLAG_CLAMPED = 1
FLAG_INVALID_INPUT = 2
#: Not computed: a newer sample was queued behind this one (the force lookup fell behind);
#: the controller answers it with a hold (MuscleForces.FLAG_SUPERSEDED).
FLAG_SUPERSEDED = 4


@numba.njit(cache=True)
def _estimate(P, C, F, p, d, zero, nominal, p_lo, p_hi, d_lo, d_hi, faulty, force, flags):
    """The sample's forces and flags in place; True if any input was invalid.

    Compiled (one call a sample, about 1 us for the rig's four muscles, where the same in
    numpy took ~50 us): contraction ``1 - (zero - d) / nominal``
    (:func:`~tensegrity_pneumatics.force_table.contraction_from_displacement`), then
    :func:`~tensegrity_pneumatics.force_table.bilinear_force`. An input that is NaN, out
    of range or on a faulty channel gives a NaN force and the INVALID flag.
    """
    bad = False
    for k in range(p.size):
        if faulty[k] or not (p_lo <= p[k] <= p_hi) or not (d_lo <= d[k] <= d_hi):
            force[k] = np.nan
            flags[k] = FLAG_INVALID_INPUT
            bad = True
            continue
        f, clamped = bilinear_force(P, C, F, p[k], 1.0 - (zero[k] - d[k]) / nominal)
        force[k] = f
        flags[k] = FLAG_CLAMPED if clamped else FLAG_OK
    return bad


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
    nominal_length: float = MUSCLE_NOMINAL_LENGTH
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
        a = self.num_muscles
        faulty = np.zeros(a, dtype=np.bool_)
        if channel_ok is not None:
            ok = np.asarray(channel_ok, dtype=bool).ravel()
            if ok.size != a:
                raise ValueError(f'channel_ok has {ok.size} entries, expected {a}')
            faulty = ~ok
        force, flags = np.empty(a), np.empty(a, dtype=np.uint8)
        if not self.estimate_into(pressure, displacement, faulty, force, flags):
            return force, flags, []
        return force, flags, self.problems(pressure, displacement, faulty)

    def estimate_into(
        self,
        pressure: ArrayLike,
        displacement: ArrayLike,
        faulty: np.ndarray,
        force: np.ndarray,
        flags: np.ndarray,
    ) -> bool:
        """:meth:`estimate` into the caller's arrays, for a node's sample path: ``faulty``
        (bool, per muscle: a channel of it reported a fault) in, ``force`` (float) and
        ``flags`` (uint8) out. Returns True if any input was invalid (then
        :meth:`problems` says what, off the sample's path).

        Raises
        ------
        ValueError
            If the arrays do not have one entry per muscle.
        """
        p = np.asarray(pressure, dtype=float).ravel()
        d = np.asarray(displacement, dtype=float).ravel()
        a = self.num_muscles
        if p.size != a or d.size != a:
            raise ValueError(
                f'sample has {p.size} pressures and {d.size} displacements, expected {a} each'
            )
        t = self.table
        (p_lo, p_hi), (d_lo, d_hi) = self.pressure_range, self.displacement_range
        return _estimate(
            t.pressures, t.contractions, t.forces, p, d, self.zero_lengths,
            self.nominal_length, p_lo, p_hi, d_lo, d_hi, faulty, force, flags,
        )  # fmt: skip

    def problems(
        self, pressure: ArrayLike, displacement: ArrayLike, faulty: ArrayLike
    ) -> list[str]:
        """What was invalid in a sample, in words (empty if nothing)."""
        p = np.asarray(pressure, dtype=float).ravel()
        d = np.asarray(displacement, dtype=float).ravel()
        (p_lo, p_hi), (d_lo, d_hi) = self.pressure_range, self.displacement_range
        # (NaN fails both comparisons, so it is out of range too.)
        bad_p = ~((p >= p_lo) & (p <= p_hi))
        bad_d = ~((d >= d_lo) & (d <= d_hi))
        return self._problems(np.asarray(faulty, dtype=bool), bad_p, bad_d)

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
