"""Describing-function stability analysis of the dead-band controller.

Thesis section 4.4.3-4.4.4, eqs. (4.7)-(4.13), for the simplified system (4.3)
``m y'' = k (x - y) + c (x' - y')`` whose base moves at ``x' = v G(y_d - y)``.

The criterion is sufficient "in spirit" only: the describing function assumes the loop
filters out the relay's harmonics, which heavy damping weakens. Cases with a criterion
value between about 0.8 and 1 can still hold a limit cycle (see tests and README), so
:func:`recommended_tolerance` keeps a margin below 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from tensegrity_control.law.adaptive_dead_band import CRITERION_TARGET

__all__ = [
    'describing_function',
    'describing_function_max',
    'linear_part',
    'limit_cycle_frequency',
    'limit_cycle_amplitude',
    'stability_criterion',
    'minimum_tolerance',
    'recommended_tolerance',
    'StabilityReport',
    'stability_report',
    'coast_distance',
    'DEFAULT_CRITERION_TARGET',
    'COAST_RATIO_LIMIT',
]

#: Criterion value the recommended tolerance aims at. Limit cycles were found in
#: simulation up to a criterion of 0.96 (equations.md), none below 0.8 on our grid. (The
#: adaptive dead band's widening aims at it too: defined with it, in the law layer.)
DEFAULT_CRITERION_TARGET = CRITERION_TARGET
#: Largest coast-to-tolerance ratio (see :func:`coast_distance`) the recommended
#: tolerance allows. In 924 1 ms simulations (600 random, a 324-case grid), every loop
#: that held a limit cycle with a delay-aware criterion below 0.7 had a coast ratio of
#: 3.1 or more; 2 keeps a margin.
COAST_RATIO_LIMIT = 2.0


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f'{name} must be finite and > 0, got {value!r}')
    return value


def _non_negative(name: str, value: float) -> float:
    value = float(value)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f'{name} must be finite and >= 0, got {value!r}')
    return value


def describing_function(amplitude: ArrayLike, tolerance: float) -> np.ndarray:
    """Describing function of the unit dead-band relay. Thesis eq. (4.7).

    ``N(M) = 4 / (pi M) sqrt(1 - (B / M)^2)`` for ``M > B``, else 0.

    Parameters
    ----------
    amplitude : array_like
        Amplitudes M of the sinusoidal input (> 0) [m].
    tolerance : float
        Dead band B (> 0) [m].

    Returns
    -------
    ndarray
        N(M) [1/m].

    Examples
    --------
    >>> float(describing_function(2 ** 0.5 * 1e-3, 1e-3)) * 1e-3 * 3.141592653589793 / 2
    1.0
    """
    B = _positive('tolerance', tolerance)
    M = np.asarray(amplitude, dtype=float)
    if np.any(M <= 0):
        raise ValueError('amplitude must be > 0')
    ratio = np.minimum(B / M, 1.0)
    return np.where(M > B, 4.0 / (np.pi * M) * np.sqrt(1.0 - ratio**2), 0.0)


def describing_function_max(tolerance: float) -> float:
    """Maximum of N(M): ``2 / (pi B)`` at ``M = sqrt(2) B``. Thesis eq. (4.8).

    Examples
    --------
    >>> round(describing_function_max(1e-3), 3)
    636.62
    """
    return 2.0 / (np.pi * _positive('tolerance', tolerance))


def linear_part(omega: ArrayLike, mass: float, stiffness: float, damping: float) -> np.ndarray:
    """Frequency response of the loop's linear part. Thesis eq. (4.9).

    ``D(s) = (c s + k) / (s (m s^2 + c s + k))`` at ``s = j omega``: from base velocity
    x' [m/s] to mass position y [m].
    """
    m, k = _positive('mass', mass), _positive('stiffness', stiffness)
    c = _non_negative('damping', damping)
    s = 1j * np.asarray(omega, dtype=float)
    return (c * s + k) / (s * (m * s**2 + c * s + k))


def _phase(
    omega: np.ndarray, mass: float, stiffness: float, damping: float, delay: float
) -> np.ndarray:
    """Unwrapped phase of ``D(j w) exp(-j w delay)`` [rad], starting at -pi/2 (integrator)."""
    m, k, c = mass, stiffness, damping
    w = np.asarray(omega, dtype=float)
    return np.arctan2(c * w, k) - np.pi / 2 - np.arctan2(c * w, k - m * w**2) - w * delay


def limit_cycle_frequency(
    mass: float, stiffness: float, damping: float, delay: float = 0.0
) -> float:
    """Frequency where the phase of D(j w) reaches -180 deg. Thesis eq. (4.12).

    With ``delay = 0``: ``w_lc = k / sqrt(m k - c^2)``, and ``inf`` when ``m k <= c^2``
    (the phase never reaches -180 deg and no limit cycle is predicted).

    With ``delay > 0`` [s] the loop gains a dead time ``exp(-j w delay)`` (the sampled
    controller and the valve), which always brings the phase to -180 deg; ``w_lc`` is then
    the lowest such frequency, found numerically. This is our extension, not the thesis's:
    without it, heavily damped sampled loops (m k <= c^2) are predicted stable yet
    oscillate in a 1 ms simulation.

    Examples
    --------
    >>> round(limit_cycle_frequency(12, 1e3, 50), 3)
    10.26
    """
    m, k = _positive('mass', mass), _positive('stiffness', stiffness)
    c = _non_negative('damping', damping)
    tau = _non_negative('delay', delay)
    if tau == 0:
        disc = m * k - c**2
        return float(k / np.sqrt(disc)) if disc > 0 else float('inf')
    lo, hi = 1e-3 * np.sqrt(k / m), 1e2 * (np.sqrt(k / m) + c / m + 1.0 / tau)
    grid = np.geomspace(lo, hi, 4001)
    below = np.flatnonzero(_phase(grid, m, k, c, tau) <= -np.pi)
    if below.size == 0:
        return float('inf')
    i = below[0]
    return float(brentq(lambda w: _phase(w, m, k, c, tau) + np.pi, grid[max(i - 1, 0)], grid[i]))


def stability_criterion(
    mass: float,
    stiffness: float,
    damping: float,
    speed: float,
    tolerance: float,
    delay: float = 0.0,
) -> float:
    """Left side of the guaranteed-stability criterion (4.13): stable when < 1.

    ``v N_max |D(j w_lc)| = v (2 / (pi B)) |D(j w_lc)|``; 0 when no w_lc exists. ``delay``
    adds a loop dead time [s] (see :func:`limit_cycle_frequency`); 0 is the thesis's form.

    Examples
    --------
    >>> round(stability_criterion(6, 1e3, 50, 0.014, 1e-3), 2)   # Table 4.2, settles
    0.62
    >>> round(stability_criterion(12, 1e3, 50, 0.014, 1e-3), 2)  # limit cycle
    1.69
    """
    v = _positive('speed', speed)
    w = limit_cycle_frequency(mass, stiffness, damping, delay)
    if not np.isfinite(w):
        return 0.0
    return float(
        v * describing_function_max(tolerance) * abs(linear_part(w, mass, stiffness, damping))
    )


def minimum_tolerance(
    mass: float, stiffness: float, damping: float, speed: float, delay: float = 0.0
) -> float:
    """Smallest B with criterion (4.13) equal to 1 (the boundary itself) [m]."""
    w = limit_cycle_frequency(mass, stiffness, damping, delay)
    if not np.isfinite(w):
        return 0.0
    return float(
        2.0 * _positive('speed', speed) * abs(linear_part(w, mass, stiffness, damping)) / np.pi
    )


def limit_cycle_amplitude(
    mass: float,
    stiffness: float,
    damping: float,
    speed: float,
    tolerance: float,
    delay: float = 0.0,
) -> float:
    """Amplitude M of the limit cycle the describing function predicts [m]; NaN if none.

    Where ``D(j w)`` crosses the negative real axis (at ``w_lc``, eq. 4.12) the harmonic
    balance ``v N(M) |D(j w_lc)| = 1`` (Fig. 4.17: the intersection with ``-1 / (v N(M))``)
    has two roots when criterion (4.13) exceeds 1. With ``g = 1 / (v |D|)`` and (4.7),
    ``(pi g / 4)^2 M^4 - M^2 + B^2 = 0``; the larger root is the stable cycle (a larger
    amplitude lowers N, the loop's gain), the smaller the unstable one.

    Examples
    --------
    >>> round(limit_cycle_amplitude(12, 1e3, 50, 0.014, 1e-3) * 1e3, 2)  # Table 4.2, 12 kg
    3.22
    >>> limit_cycle_amplitude(6, 1e3, 50, 0.014, 1e-3)  # criterion 0.62: no cycle
    nan
    """
    B = _positive('tolerance', tolerance)
    if stability_criterion(mass, stiffness, damping, speed, B, delay) <= 1.0:
        return float('nan')
    w = limit_cycle_frequency(mass, stiffness, damping, delay)
    gain = 1.0 / (_positive('speed', speed) * abs(linear_part(w, mass, stiffness, damping)))
    a = (np.pi * gain / 4.0) ** 2
    return float(np.sqrt((1.0 + np.sqrt(1.0 - 4.0 * a * B**2)) / (2.0 * a)))


def coast_distance(mass: float, stiffness: float, damping: float, speed: float) -> float:
    """How far the mass coasts past the base after the base stops from steady motion [m].

    Moving steadily at ``v`` the mass sits at the base (``x = y``); when the valve closes
    the relative coordinate ``z = y - x`` obeys ``m z'' + c z' + k z = 0`` with ``z(0) = 0``,
    ``z'(0) = v``, and peaks at ``(v / w_n) exp(-zeta phi / sqrt(1 - zeta^2))`` with
    ``phi = atan2(sqrt(1 - zeta^2), zeta)`` (the limit ``v / (e w_n)`` at ``zeta = 1``,
    the hyperbolic form above it). Not in the thesis: it is the mechanism of the limit
    cycles the describing function misses in heavily damped loops (a coast several times
    the dead band throws the mass out of the band on the far side).

    Examples
    --------
    >>> round(coast_distance(12, 1e3, 50, 0.014) * 1e3, 2)   # Table 4.2, 12 kg [mm]
    1.12
    """
    m, k = _positive('mass', mass), _positive('stiffness', stiffness)
    c, v = _non_negative('damping', damping), _positive('speed', speed)
    wn = np.sqrt(k / m)
    zeta = c / (2.0 * np.sqrt(k * m))
    if np.isclose(zeta, 1.0):
        factor = np.exp(-1.0)
    elif zeta < 1.0:
        root = np.sqrt(1.0 - zeta**2)
        factor = np.exp(-zeta * np.arctan2(root, zeta) / root)
    else:
        root = np.sqrt(zeta**2 - 1.0)
        factor = np.exp(-zeta * np.arccosh(zeta) / root)
    return float(v / wn * factor)


def recommended_tolerance(
    mass: float,
    stiffness: float,
    damping: float,
    speed: float,
    target: float = DEFAULT_CRITERION_TARGET,
    delay: float = 0.0,
) -> float:
    """Dead band B recommended for a stable response [m].

    The larger of ``minimum_tolerance / target`` (the criterion (4.13) at ``target`` < 1,
    default 0.7, a margin for the cases where the describing function is optimistic) and
    ``coast_distance / COAST_RATIO_LIMIT`` (the heavily damped cases it misses).
    """
    if not 0 < target <= 1:
        raise ValueError(f'target must be in (0, 1], got {target!r}')
    return max(
        minimum_tolerance(mass, stiffness, damping, speed, delay) / target,
        coast_distance(mass, stiffness, damping, speed) / COAST_RATIO_LIMIT,
    )


@dataclass(frozen=True)
class StabilityReport:
    """Everything :func:`stability_report` computes (SI units)."""

    mass: float
    stiffness: float
    damping: float
    speed: float
    tolerance: float | None
    limit_cycle_frequency: float  # w_lc [rad/s] (inf: none)
    linear_gain_at_wlc: float  # |D(j w_lc)| [m s/m]
    describing_function_max: float | None  # 2 / (pi B) [1/m]
    criterion: float | None  # (4.13) left side; stable when < 1
    stable: bool | None  # thesis criterion (4.13) < 1
    meets_recommendation: bool | None  # tolerance >= recommended_tolerance
    minimum_tolerance: float  # B at criterion 1 [m]
    coast_distance: float  # see coast_distance() [m]
    coast_ratio: float | None  # coast_distance / B
    recommended_tolerance: float  # B at criterion = target [m]
    target: float
    delay: float  # loop dead time used [s]

    def as_dict(self) -> dict:
        """The report as plain JSON-able values (inf as a string)."""
        return {
            k: (
                None
                if v is None
                else (
                    float(v)
                    if isinstance(v, (int, float, np.floating)) and not isinstance(v, bool)
                    else v
                )
            )
            for k, v in self.__dict__.items()
        }


def stability_report(
    mass: float,
    stiffness: float,
    damping: float,
    speed: float,
    tolerance: float | None = None,
    target: float = DEFAULT_CRITERION_TARGET,
    delay: float = 0.0,
) -> StabilityReport:
    """The criterion (4.13) and the tolerances for one system; ``tolerance`` optional."""
    w = limit_cycle_frequency(mass, stiffness, damping, delay)
    gain = float(abs(linear_part(w, mass, stiffness, damping))) if np.isfinite(w) else 0.0
    crit = (
        None
        if tolerance is None
        else stability_criterion(mass, stiffness, damping, speed, tolerance, delay)
    )
    return StabilityReport(
        mass=float(mass),
        stiffness=float(stiffness),
        damping=float(damping),
        speed=float(speed),
        tolerance=None if tolerance is None else float(tolerance),
        limit_cycle_frequency=w,
        linear_gain_at_wlc=gain,
        describing_function_max=None if tolerance is None else describing_function_max(tolerance),
        criterion=crit,
        stable=None if crit is None else crit < 1.0,
        meets_recommendation=None
        if tolerance is None
        else tolerance >= recommended_tolerance(mass, stiffness, damping, speed, target, delay),
        minimum_tolerance=minimum_tolerance(mass, stiffness, damping, speed, delay),
        coast_distance=coast_distance(mass, stiffness, damping, speed),
        coast_ratio=None
        if tolerance is None
        else coast_distance(mass, stiffness, damping, speed) / tolerance,
        recommended_tolerance=recommended_tolerance(
            mass, stiffness, damping, speed, target, delay
        ),
        target=target,
        delay=float(delay),
    )
