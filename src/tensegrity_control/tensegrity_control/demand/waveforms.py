"""Demand waveforms: constant, step, square, sine, ramp (SI units, time in s).

Used by the simulations, the scenario runner and the demand generator. Every function
takes the time array first and returns an array of the same shape.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ['constant', 'step', 'square', 'sine', 'ramp', 'WAVEFORMS', 'waveform']


def _t(t: ArrayLike) -> np.ndarray:
    return np.asarray(t, dtype=float)


def _period(period: float) -> float:
    if not np.isfinite(period) or period <= 0:
        raise ValueError(f'period must be > 0, got {period!r}')
    return float(period)


def constant(t: ArrayLike, amplitude: float = 0.0, offset: float = 0.0, **_: float) -> np.ndarray:
    """``amplitude + offset`` at every time."""
    return np.full_like(_t(t), amplitude + offset)


def step(
    t: ArrayLike, amplitude: float, delay: float = 0.0, offset: float = 0.0, **_: float
) -> np.ndarray:
    """``offset`` before ``delay``, ``offset + amplitude`` from then on."""
    return offset + np.where(_t(t) >= delay, amplitude, 0.0)


def square(
    t: ArrayLike, amplitude: float, period: float, delay: float = 0.0, offset: float = 0.0
) -> np.ndarray:
    """Square wave: ``offset`` before ``delay``, then ``+amplitude`` for half a period and
    ``-amplitude`` for the other half (thesis 6.6.2: 10 mm, 3 s, after 3 s at zero).

    Examples
    --------
    >>> square([0.0, 3.0, 4.4, 4.6], 0.01, 3.0, delay=3.0).tolist()
    [0.0, 0.01, 0.01, -0.01]
    """
    t = _t(t)
    phase = np.mod(t - delay, _period(period)) / period
    wave = np.where(phase < 0.5, amplitude, -amplitude)
    return offset + np.where(t >= delay, wave, 0.0)


def sine(
    t: ArrayLike, amplitude: float, period: float, delay: float = 0.0, offset: float = 0.0
) -> np.ndarray:
    """``offset + amplitude sin(2 pi (t - delay) / period)`` after ``delay``, ``offset`` before."""
    t = _t(t)
    wave = amplitude * np.sin(2 * np.pi * (t - delay) / _period(period))
    return offset + np.where(t >= delay, wave, 0.0)


def ramp(
    t: ArrayLike, amplitude: float, period: float, delay: float = 0.0, offset: float = 0.0
) -> np.ndarray:
    """Rise from ``offset`` to ``offset + amplitude`` over ``period`` after ``delay``; hold."""
    t = _t(t)
    return offset + amplitude * np.clip((t - delay) / _period(period), 0.0, 1.0)


WAVEFORMS = {'constant': constant, 'step': step, 'square': square, 'sine': sine, 'ramp': ramp}


def waveform(kind: str, t: ArrayLike, **params: float) -> np.ndarray:
    """Evaluate the waveform named ``kind`` ('constant', 'step', 'square', 'sine', 'ramp')."""
    try:
        fn = WAVEFORMS[kind]
    except KeyError:
        raise ValueError(
            f"unknown waveform {kind!r}; choose from {', '.join(WAVEFORMS)}"
        ) from None
    return fn(t, **params)
