"""Fixed-step simulations of the dead-band loops of thesis sections 4.3 and 4.4.

- :func:`simulate_simplified`: the simplified system (4.3), ``m y'' = k (x - y) + c (x' - y')``
  with the base moving at ``x' = v G(y_d - y)`` (Table 4.2, Figs. 4.13-4.15);
- :func:`simulate_antagonistic`: two antagonistic actuators (4.1) with a position and a
  force loop (Table 4.1, Figs. 4.8-4.10).

The controller samples once per step (1 ms, as the thesis) and holds its output over the
step; the mechanics are advanced by classical RK4 over the step. A limit-cycle detector
(:func:`detect_limit_cycle`) looks for sustained switching once each demand level has had
time to settle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from tensegrity_control.law.dead_band import dead_band, sign_detect

__all__ = [
    'RelayResponse',
    'LimitCycleVerdict',
    'simulate_simplified',
    'simulate_simplified_batch',
    'simulate_antagonistic',
    'detect_limit_cycle',
]

Demand = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class LimitCycleVerdict:
    """Outcome of :func:`detect_limit_cycle`."""

    limit_cycle: bool
    switches_per_segment: list[int]  # valve switch-ons in the settled part of each segment
    frequency: float  # of the switching in the last segment [rad/s] (nan: none)


def detect_limit_cycle(
    t: np.ndarray,
    command: np.ndarray,
    demand: np.ndarray,
    settle_fraction: float = 0.5,
    min_switches: int = 3,
) -> LimitCycleVerdict:
    """Sustained switching after the response has settled: the limit-cycle detector.

    The demand is split into segments of constant value. In each segment the part after
    ``settle_fraction`` of its length counts as settled; a switch is a reversal: a valve
    opening whose direction differs from the previous opening of that channel (repeated
    pulses the same way are a slow creep into the dead band, not an oscillation). A limit cycle
    is declared when any
    segment has at least ``min_switches`` switches in its settled part.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Sample times [s].
    command : ndarray, shape (n,) or (n, a)
        Controller output(s) in {-1, 0, 1}; several columns count together.
    demand : ndarray, shape (n,) or (n, d)
        The demand signal(s), piecewise constant.
    """
    cmd = np.asarray(command).reshape(len(t), -1)
    dem = np.asarray(demand).reshape(len(t), -1)
    changes = np.flatnonzero(np.any(np.diff(dem, axis=0) != 0, axis=1)) + 1
    bounds = np.concatenate([[0], changes, [len(t)]])
    onset_idx = _reversals(cmd)
    counts = []
    for start, stop in zip(bounds[:-1], bounds[1:]):
        settled = start + int(settle_fraction * (stop - start))
        counts.append(int(np.count_nonzero((onset_idx >= settled) & (onset_idx < stop))))
    # A relay loop with a dead zone can have both a resting state and a stable limit
    # cycle; which one a segment ends in depends on how it was entered (the thesis sees
    # the oscillation "intermittently"), so any segment with sustained switching counts.
    judged = max(counts)
    last = onset_idx[onset_idx >= bounds[-2] + int(settle_fraction * (bounds[-1] - bounds[-2]))]
    freq = float('nan')
    if len(last) >= 3:
        # Onsets alternate sides in a relay limit cycle: two onsets per cycle.
        freq = float(2 * np.pi / (2 * np.median(np.diff(t[last]))))
    return LimitCycleVerdict(judged >= min_switches, counts, freq)


def _reversals(cmd: np.ndarray) -> np.ndarray:
    """Sample indices where some channel opens in the opposite direction to its last opening."""
    hits = []
    for col in cmd.T:
        onsets = np.flatnonzero((col[1:] != 0) & (col[1:] != col[:-1])) + 1
        signs = col[onsets]
        hits.append(onsets[1:][signs[1:] != signs[:-1]])
    return np.unique(np.concatenate(hits)) if hits else np.zeros(0, dtype=int)


@dataclass(frozen=True)
class RelayResponse:
    """Time histories of a relay-loop simulation (SI units)."""

    t: np.ndarray  # [s]
    demand: np.ndarray  # position demand [m]
    y: np.ndarray  # mass position [m]
    velocity: np.ndarray  # mass velocity [m/s]
    command: np.ndarray  # controller output(s) in {-1, 0, 1}
    base: np.ndarray  # base position(s) x [m]
    force: np.ndarray | None = None  # force feedback [N] (antagonistic only)
    force_demand: np.ndarray | None = None  # [N]

    def limit_cycle(self, **kwargs) -> LimitCycleVerdict:
        """:func:`detect_limit_cycle` on this response."""
        return detect_limit_cycle(self.t, self.command, self.demand, **kwargs)


def _rk4(deriv, state, dt):
    k1 = deriv(state)
    k2 = deriv(state + 0.5 * dt * k1)
    k3 = deriv(state + 0.5 * dt * k2)
    k4 = deriv(state + dt * k3)
    return state + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def _check_step(duration: float, dt: float) -> int:
    if not (np.isfinite(duration) and duration > 0 and np.isfinite(dt) and 0 < dt < duration):
        raise ValueError(f'need 0 < dt < duration, got dt={dt!r}, duration={duration!r}')
    return int(round(duration / dt))


def simulate_simplified(
    mass: float,
    stiffness: float,
    damping: float,
    speed: float,
    tolerance: float,
    demand: Demand,
    duration: float,
    dt: float = 1e-3,
) -> RelayResponse:
    """Simulate the simplified system (4.3) under the dead band G (4.2). Thesis 4.4.2.

    Starts at rest at y = x = 0. The state is (x, y, y'); over each step the base speed
    ``v G(y_d - y)`` sampled at the step's start is held.

    Parameters
    ----------
    mass, stiffness, damping : float
        m [kg], k [N/m], c [N s/m].
    speed : float
        Base speed v when a valve is open [m/s].
    tolerance : float
        Dead band B [m].
    demand : callable
        ``demand(t) -> y_d`` [m], vectorised over t.
    duration, dt : float
        Simulated time and fixed step [s].
    """
    batch = simulate_simplified_batch(
        [mass], [stiffness], [damping], [speed], [tolerance], demand, duration, dt
    )
    return RelayResponse(
        batch.t,
        batch.demand,
        batch.y[:, 0],
        batch.velocity[:, 0],
        batch.command[:, 0],
        batch.base[:, 0],
    )


def simulate_simplified_batch(
    mass, stiffness, damping, speed, tolerance, demand: Demand, duration: float, dt: float = 1e-3
) -> RelayResponse:
    """:func:`simulate_simplified` for many parameter sets at once (arrays broadcast).

    Returns a RelayResponse whose ``y``, ``velocity``, ``command`` and ``base`` have shape
    (n_steps, n_cases); ``demand`` is shared.
    """
    n = _check_step(duration, dt)
    m, k, c, v, B = np.broadcast_arrays(
        *(
            np.asarray(p, dtype=float).reshape(-1)
            for p in (mass, stiffness, damping, speed, tolerance)
        )
    )
    if np.any(m <= 0) or np.any(k <= 0) or np.any(c < 0) or np.any(v <= 0) or np.any(B < 0):
        raise ValueError('need mass, stiffness, speed > 0 and damping, tolerance >= 0')
    t = np.arange(n) * dt
    yd = np.asarray(demand(t), dtype=float)
    cases = m.size
    out = np.zeros((n, 3, cases))
    cmd = np.zeros((n, cases), dtype=np.int8)
    state = np.zeros((3, cases))
    for i in range(n):
        out[i] = state
        g = dead_band(yd[i] - state[1], B)
        cmd[i] = g
        xdot = v * g

        def deriv(s, xdot=xdot):
            return np.stack([xdot, s[2], (k * (s[0] - s[1]) + c * (xdot - s[2])) / m])

        state = _rk4(deriv, state, dt)
    return RelayResponse(t, yd, out[:, 1], out[:, 2], cmd, out[:, 0])


def simulate_antagonistic(
    mass: float,
    stiffness: float,
    damping: float,
    speed: float,
    tolerance: float,
    force_tolerance: float,
    demand: Demand,
    force_demand: float,
    duration: float,
    dt: float = 1e-3,
    initial_bases: tuple[float, float] = (0.01, -0.01),
) -> RelayResponse:
    """Simulate two antagonistic actuators (4.1) with position and force loops. Thesis 4.3.

    ``m y'' = k (x_l - y) + c (x_l' - y') + k (x_r - y) + c (x_r' - y')``; the force
    feedback is the mean actuator tension; the bases move at ``v sign(uc + ud)`` (left)
    and ``v sign(uc - ud)`` (right), ``uc = G(y_r - y)``, ``ud = Gf(F_r - F_p)``. The
    default start (bases at +-10 mm, k = 1e4 N/m) is the thesis's 100 N pre-stress.
    """
    n = _check_step(duration, dt)
    t = np.arange(n) * dt
    yd = np.asarray(demand(t), dtype=float)
    m, k, c, v = float(mass), float(stiffness), float(damping), float(speed)
    state = np.array([initial_bases[0], initial_bases[1], 0.0, 0.0])  # xl, xr, y, y'
    hist = np.zeros((n, 4))
    cmd = np.zeros((n, 2), dtype=np.int8)
    force = np.zeros(n)
    vel = np.zeros(2)
    for i in range(n):
        xl, xr, y, yv = state
        hist[i] = state
        # Tensions (the rate terms with the base speeds of the previous step).
        t_left = k * (xl - y) + c * (vel[0] - yv)
        t_right = k * (y - xr) + c * (yv - vel[1])
        force[i] = 0.5 * (t_left + t_right)
        uc = int(dead_band(yd[i] - y, tolerance))
        ud = int(dead_band(force_demand - force[i], force_tolerance))
        cmd[i] = sign_detect([uc + ud, uc - ud])
        vel = v * cmd[i].astype(float)

        def deriv(s, vel=vel):
            acc = (
                k * (s[0] - s[2]) + c * (vel[0] - s[3]) + k * (s[1] - s[2]) + c * (vel[1] - s[3])
            ) / m
            return np.array([vel[0], vel[1], s[3], acc])

        state = _rk4(deriv, state, dt)
    return RelayResponse(
        t, yd, hist[:, 2], hist[:, 3], cmd, hist[:, :2], force, np.full(n, float(force_demand))
    )
