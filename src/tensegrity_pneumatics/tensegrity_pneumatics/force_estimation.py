"""Muscle forces from a sensor sample: the force lookup node's core (no ROS).

Per muscle: the contraction from its displacement and zero length, the table's force at
(pressure, contraction), and a flag (the MuscleForces bits): ``CLAMPED`` when the point was
outside the table, ``INVALID`` when the input cannot be trusted (NaN, outside the sensor's
range, a faulty channel); an invalid input gives a NaN force, never a plausible number.
"""

from __future__ import annotations

import array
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
    for k in range(len(p)):
        if faulty[k] or not (p_lo <= p[k] <= p_hi) or not (d_lo <= d[k] <= d_hi):
            force[k] = np.nan
            flags[k] = FLAG_INVALID_INPUT
            bad = True
            continue
        f, clamped = bilinear_force(P, C, F, p[k], 1.0 - (zero[k] - d[k]) / nominal)
        force[k] = f
        flags[k] = FLAG_CLAMPED if clamped else FLAG_OK
    return bad


@numba.njit(cache=True)
def _estimate_packed(params, n_p, n_c, p, d, faulty, force, flags):
    """:func:`_estimate` with the table, zero lengths, nominal length and ranges as one
    array (``ForceEstimator._kernel_table``): a call of eight arguments, not fourteen (numba
    checks the type of each, at the cold rate after the idle wait for a sample). Returns
    the OR of the flags set, or -1 (nothing computed) if ``p`` or ``d`` does not have one
    entry per muscle (``faulty.size``). ``p`` and ``d`` may be any float64 buffers (a
    message's ``array.array`` fields).
    """
    a = faulty.size
    if len(p) != a or len(d) != a:
        return -1
    o = n_p + n_c
    F = params[o : o + n_p * n_c].reshape((n_p, n_c))
    o += n_p * n_c
    zero = params[o : o + a]
    o += a
    _estimate(
        params[:n_p], params[n_p:n_p + n_c], F, p, d, zero, params[o], params[o + 1],
        params[o + 2], params[o + 3], params[o + 4], faulty, force, flags,
    )  # fmt: skip
    out = 0
    for f in flags:
        out |= f
    return out


def _float64_buffer(values: ArrayLike):
    """``values`` as :func:`_estimate_packed` takes them: a message's ``array.array('d')``
    as it is (no conversion on the sample's path), anything else as a float ndarray.
    """
    if type(values) is array.array and values.typecode == 'd':
        return values
    return np.asarray(values, dtype=float).ravel()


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
        t = self.table
        params = np.concatenate(
            [t.pressures, t.contractions, np.ravel(t.forces), z, [self.nominal_length],
             self.pressure_range, self.displacement_range]
        )  # fmt: skip
        params.flags.writeable = False
        # (not a field: derived) _estimate_packed's first three arguments, built once
        object.__setattr__(self, '_kernel_table', (params, t.pressures.size, t.contractions.size))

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
        set_flags = self.estimate_into(pressure, displacement, faulty, force, flags)
        if not set_flags & FLAG_INVALID_INPUT:
            return force, flags, []
        return force, flags, self.problems(pressure, displacement, faulty)

    def estimate_into(
        self,
        pressure: ArrayLike,
        displacement: ArrayLike,
        faulty: np.ndarray,
        force: np.ndarray,
        flags: np.ndarray,
    ) -> int:
        """:meth:`estimate` into the caller's arrays, for a node's sample path: ``faulty``
        (bool, per muscle: a channel of it reported a fault) in, ``force`` (float) and
        ``flags`` (uint8) out. Returns the OR of the flags set: ``FLAG_INVALID_INPUT`` if
        any input was invalid (then :meth:`problems` says what, off the sample's path),
        ``FLAG_CLAMPED`` if any point was outside the table. A message's ``array.array``
        fields go to the compiled kernel as they are.

        Raises
        ------
        ValueError
            If the arrays do not have one entry per muscle.
        """
        p, d = _float64_buffer(pressure), _float64_buffer(displacement)
        out = _estimate_packed(*self._kernel_table, p, d, faulty, force, flags)
        if out < 0:
            raise ValueError(
                f'sample has {len(p)} pressures and {len(d)} displacements, '
                f'expected {self.num_muscles} each'
            )
        return out

    def load(self) -> None:
        """Load (or compile) the kernel now for both kinds of input (a message's
        ``array.array`` fields, numpy arrays): 0.5 s from numba's cache, seconds when it
        compiles, which a node must not spend on its first sample.
        """
        a = self.num_muscles
        faulty, force, flags = np.zeros(a, np.bool_), np.empty(a), np.empty(a, np.uint8)
        for zeros in (array.array('d', bytes(8 * a)), np.zeros(a)):
            self.estimate_into(zeros, zeros, faulty, force, flags)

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
