"""Metrics of a closed-loop run, as the thesis reports them (sections 6.6.2-6.6.6, 7.2).

One function, :func:`response_metrics`, for the offline scenarios
(``tensegrity-scenario``) and for recorded bags (``tensegrity-plot``):

- piecewise-constant demands (steps, square waves): per DOF the steady-state error, the
  mean ``|feedback - demand|`` over the last ``window_fraction`` (20 %) of every segment of
  constant demand (not a last segment cut short by the end of the run); the force error,
  the mean ``|f_d - f_r|`` over the same windows; and a limit-cycle verdict,
  :func:`~tensegrity_control.analysis.relay_simulation.detect_limit_cycle`
  (valve reversals sustained once each segment has settled);
- sine demands: per demanded DOF the amplitude ratio and phase lag of the response, from
  a least-squares fit of the fundamental (the period given, or found from the demand's
  spectrum) after ``fit_after`` seconds; the force error over the same span; no limit-cycle
  verdict (tracking a sine reverses the valves by design).

Units: SI in, the dictionary in mm (errors), N and s (its keys say so).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_control.analysis.relay_simulation import detect_limit_cycle

__all__ = ['response_metrics', 'steady_state_windows', 'fit_sine', 'dof_names', 'DOF_NAMES']

#: Names of the rig's three workspace DOFs (thesis 5.3), in the order of P's rows.
DOF_NAMES = ('bend', 'shear', 'twist')


def dof_names(d: int) -> tuple[str, ...]:
    """Default names of d workspace DOFs: the rig's three, else ``dof0``, ``dof1``..."""
    return DOF_NAMES if d == len(DOF_NAMES) else tuple(f'dof{k}' for k in range(d))


def _demand_changes(demand: np.ndarray) -> np.ndarray:
    """Indices of the samples where the demand differs from the one before."""
    return np.flatnonzero(np.any(np.abs(np.diff(demand, axis=0)) > 1e-12, axis=1)) + 1


def steady_state_windows(
    demand: np.ndarray, fraction: float = 0.2, min_length: int = 10
) -> list[slice]:
    """The last ``fraction`` of every constant-demand segment longer than ``min_length``.

    A final segment shorter than half the median of the earlier ones was cut off by the end
    of the recording (a bag stopped just after a step), not settled: it is left out.
    """
    changes = _demand_changes(demand)
    bounds = np.concatenate([[0], changes, [len(demand)]])
    lengths = np.diff(bounds)
    if lengths.size > 1 and lengths[-1] < 0.5 * np.median(lengths[:-1]):
        bounds, lengths = bounds[:-1], lengths[:-1]
    return [
        slice(int(b - fraction * n), int(b)) for b, n in zip(bounds[1:], lengths) if n > min_length
    ]


def fit_sine(t: np.ndarray, y: np.ndarray, omega: float) -> tuple[float, float]:
    """Amplitude and phase of ``y ~ A sin(omega t + phase) + c`` by least squares."""
    basis = np.c_[np.sin(omega * t), np.cos(omega * t), np.ones_like(t)]
    (s, c, _), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(np.hypot(s, c)), float(np.arctan2(c, s))


def _is_piecewise_constant(demand: np.ndarray) -> bool:
    return _demand_changes(demand).size < 0.05 * len(demand)


def response_metrics(
    t: ArrayLike,
    demand: ArrayLike,
    feedback: ArrayLike,
    force: ArrayLike,
    force_demand: ArrayLike,
    u: ArrayLike,
    period: float | None = None,
    fit_after: float = 0.0,
    window_fraction: float = 0.2,
    settle_fraction: float = 0.6,
    names: Sequence[str] | None = None,
) -> dict:
    """Metrics of one run (see the module docstring).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    demand, feedback : array_like, shape (n, d)
        Workspace position demand and feedback per DOF [m].
    force, force_demand : array_like, shape (n,)
        Virtual force feedback and demand [N].
    u : array_like, shape (n, a)
        Valve commands.
    period : float, optional
        Period of a sine demand [s]; by default, from the demand's spectrum.
    fit_after : float
        Sines: fit only after this time [s] (skip the start-up transient).
    names : sequence of str, optional
        The DOFs' names (the structure's coordinates); default :func:`dof_names`: the
        rig's bend, shear, twist for three, ``dof0``... otherwise.

    Returns
    -------
    dict
        ``steady_state_error_mm`` (per DOF), ``force_error_N``, ``limit_cycle``; or for
        sines ``sine`` (per DOF ``amplitude_ratio``, ``phase_lag_s``), ``force_error_N``,
        ``limit_cycle`` None.
    """
    t = np.asarray(t, dtype=float)
    demand = np.asarray(demand, dtype=float).reshape(len(t), -1)
    feedback = np.asarray(feedback, dtype=float).reshape(len(t), -1)
    force = np.asarray(force, dtype=float)
    force_demand = np.broadcast_to(np.asarray(force_demand, dtype=float), force.shape)
    names = tuple(names) if names is not None else dof_names(demand.shape[1])
    if len(names) != demand.shape[1]:
        raise ValueError(f'{len(names)} names for {demand.shape[1]} DOFs')
    if _is_piecewise_constant(demand):
        windows = steady_state_windows(demand, window_fraction) or [slice(0, len(t))]
        err = np.concatenate([np.abs(feedback[w] - demand[w]) for w in windows])
        ferr = np.concatenate([np.abs(force[w] - force_demand[w]) for w in windows])
        verdict = detect_limit_cycle(t, u, demand, settle_fraction=settle_fraction)
        return {
            'steady_state_error_mm': dict(zip(names, (err.mean(axis=0) * 1e3).round(4).tolist())),
            'force_error_N': float(ferr.mean().round(3)),
            'limit_cycle': bool(verdict.limit_cycle),
        }
    sel = t >= fit_after
    sines = {}
    for k, name in enumerate(names):
        d = demand[:, k]
        if np.ptp(d) < 1e-6:
            continue
        omega = 2 * np.pi / period if period else _dominant_omega(t, d)
        amp_d, phase_d = fit_sine(t[sel], d[sel], omega)
        amp_f, phase_f = fit_sine(t[sel], feedback[sel, k], omega)
        lag = (phase_d - phase_f + np.pi) % (2 * np.pi) - np.pi
        sines[name] = {
            'amplitude_ratio': round(amp_f / amp_d, 4),
            'phase_lag_s': round(lag / omega, 4),
        }
    return {
        'sine': sines,
        'force_error_N': float(np.abs(force[sel] - force_demand[sel]).mean().round(3)),
        'limit_cycle': None,
    }


def _dominant_omega(t: np.ndarray, y: np.ndarray) -> float:
    spectrum = np.abs(np.fft.rfft(y - y.mean()))
    freqs = np.fft.rfftfreq(len(y), np.median(np.diff(t)))
    return float(2 * np.pi * freqs[np.argmax(spectrum[1:]) + 1])
