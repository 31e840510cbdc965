"""Demand signals per DOF: the demand generator's core (no ROS).

A :class:`DemandSignal` holds, for each workspace DOF, a waveform (constant, step, square,
sine, ramp; :mod:`tensegrity_control.demand.waveforms`) with amplitude [m], period [s], offset
[m] and start delay [s], and the virtual force demand [N]; ``at(t)`` gives the Demand's
position and force arrays at time t since the start.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tensegrity_control.demand.waveforms import WAVEFORMS, waveform

__all__ = ['DofWave', 'DemandSignal', 'dof_waves']


@dataclass(frozen=True)
class DofWave:
    """One DOF of a demand: a waveform (constant | step | square | sine | ramp) [m, s]."""

    kind: str = 'constant'
    amplitude: float = 0.0  # [m]
    period: float = 1.0  # [s]
    offset: float = 0.0  # [m]
    delay: float = 0.0  # [s]

    def __post_init__(self):
        if self.kind not in WAVEFORMS:
            raise ValueError(f"unknown waveform {self.kind!r}; choose from {', '.join(WAVEFORMS)}")
        for name in ('amplitude', 'period', 'offset', 'delay'):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f'{name} must be finite')
        if self.period <= 0 or self.delay < 0:
            raise ValueError('period must be > 0 and delay >= 0')

    def at(self, t: float) -> float:
        """The demand of this DOF at time ``t`` [s] after the start [m]."""
        params = {'amplitude': self.amplitude, 'offset': self.offset}
        if self.kind in ('square', 'sine', 'ramp'):
            params['period'] = self.period
        if self.kind != 'constant':
            params['delay'] = self.delay
        return float(waveform(self.kind, np.array([t]), **params)[0])


def dof_waves(dofs: int, kinds, amplitudes, periods, offsets, delays) -> tuple[DofWave, ...]:
    """One wave per DOF for a controller of ``dofs`` position coordinates: the given
    waves (the same number of entries in each list) for the first DOFs and a constant 0
    (:class:`DofWave`'s default) for the rest; given waves past ``dofs`` are dropped if
    they are a constant 0 (the rig-sized defaults' last two on a 2-coordinate controller).

    Raises
    ------
    ValueError
        Lists of different lengths, a wave that is not 0 past the controller's DOFs, or a
        bad wave.

    Examples
    --------
    >>> [w.kind for w in dof_waves(3, ['square'], [0.01], [3.0], [0.0], [3.0])]
    ['square', 'constant', 'constant']
    >>> len(dof_waves(2, ['square', 'constant', 'constant'], [0.01, 0, 0], [3.0] * 3,
    ...               [0.0] * 3, [3.0] * 3))
    2
    """
    lists = {
        'kinds': kinds,
        'amplitudes': amplitudes,
        'periods': periods,
        'offsets': offsets,
        'delays': delays,
    }
    n = len(kinds)
    if any(len(v) != n for v in lists.values()):
        sizes = ', '.join(f'{k} {len(v)}' for k, v in lists.items())
        raise ValueError(
            f'kinds, amplitudes, periods, offsets and delays need as many entries each ({sizes})'
        )
    if dofs < 1:
        raise ValueError(f'a controller has at least 1 position coordinate, got {dofs}')
    given = tuple(DofWave(*wave) for wave in zip(kinds, amplitudes, periods, offsets, delays))
    if any(w.at(0.0) != 0.0 or w.kind != 'constant' for w in given[dofs:]):
        raise ValueError(
            f'{n} waves for a controller of {dofs} position coordinates (those past '
            f'the first {dofs} are not a constant 0)'
        )
    return given[:dofs] + tuple(DofWave() for _ in range(dofs - n))


@dataclass(frozen=True)
class DemandSignal:
    """A demand of every DOF over time, with constant virtual force demands [N]."""

    waves: tuple[DofWave, ...]
    force: tuple[float, ...] = (200.0,)

    def __post_init__(self):
        if not self.waves:
            raise ValueError('need at least one DOF')
        if not all(np.isfinite(self.force)):
            raise ValueError('force demand must be finite')

    def at(self, t: float) -> tuple[list[float], list[float]]:
        """Position demands [m] and force demands [N] at time ``t`` [s]."""
        return [w.at(t) for w in self.waves], [float(f) for f in self.force]
