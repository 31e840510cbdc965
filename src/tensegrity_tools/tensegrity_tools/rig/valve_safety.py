"""What the DAQ actually writes to the valves: the command after every interlock.

The DAQ node's core (no ROS). Whatever the controller says, per muscle:

1. no command within the watchdog time -> all valves closed (air held);
2. two publishers on ``valve/command``, manual mode without a switch pressed, or a node
   shutting down -> all closed;
3. a faulty sensor channel of a muscle -> that muscle's valves closed;
4. gauge pressure above the limit -> that muscle's supply valve closed;
5. never both valves of a muscle open: the command per muscle is a single -1/0/+1;
6. optionally (:class:`ValveDwell`), a valve re-opens only after it has been closed for a
   minimum dwell (Table 5.2: the valves switch at most at 20 Hz); closing is never delayed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_tools.rig.limits import VALVE_MAX_FREQUENCY
from tensegrity_tools.rig.valve_command import valve_command_problem

__all__ = ['ValveState', 'ValveDwell', 'valve_outputs', 'HOLD_REASONS', 'VALVE_MAX_FREQUENCY']

HOLD_REASONS = ('watchdog', 'conflict', 'shutdown', 'manual', 'invalid command')


@dataclass(frozen=True)
class ValveState:
    """Digital outputs (True = open) and why any command was overridden."""

    supply: np.ndarray
    discharge: np.ndarray
    reasons: tuple[str, ...]

    @classmethod
    def closed(cls, n: int, reason: str) -> 'ValveState':
        """Every valve closed, for ``reason``."""
        return cls(np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), (reason,))


def valve_outputs(
    command: ArrayLike | None,
    command_age: float,
    watchdog: float,
    pressure: ArrayLike,
    pressure_limit: float,
    channel_ok: ArrayLike,
    hold_all: str = '',
) -> ValveState:
    """Valve outputs for one sample.

    Parameters
    ----------
    command : array_like of int or None
        Last command per muscle (-1, 0, +1), None if none received.
    command_age : float
        Seconds since that command arrived.
    watchdog : float
        Longest allowed command age [s].
    pressure : array_like
        Gauge pressure per muscle [Pa] (NaN allowed: treated as over the limit).
    pressure_limit : float
        [Pa] gauge; above it the supply valve stays closed.
    channel_ok : array_like of bool
        Per muscle: both of its sensor channels are in range.
    hold_all : str
        Non-empty: close everything, for this reason (conflict, shutdown, manual...).
    """
    p = np.asarray(pressure, dtype=float)
    n = p.size
    if hold_all:
        return ValveState.closed(n, hold_all)
    if command is None or command_age > watchdog:
        return ValveState.closed(n, 'watchdog')
    if valve_command_problem(command, n):
        return ValveState.closed(n, 'invalid command')
    u = np.asarray(command)
    reasons = []
    ok = np.asarray(channel_ok, dtype=bool)
    if not ok.all():
        reasons.append('sensor fault')
    over = ~(p <= pressure_limit)
    supply = (u > 0) & ok
    if np.any(supply & over):
        reasons.append('over-pressure')
    supply &= ~over
    discharge = (u < 0) & ok
    return ValveState(supply, discharge & ~supply, tuple(reasons))


class ValveDwell:
    """A minimum closed time before a valve re-opens (protects the valves, Table 5.2).

    A cycle (open, then closed) lasts at least the closed time, so ``dwell`` = 1 / 20 Hz =
    50 ms keeps every valve at or below its rated frequency. Only opening is delayed: a
    valve an interlock or the controller closes closes at once, so the dwell never keeps a
    valve open. ``dwell = 0`` turns it off.
    """

    def __init__(self, num_muscles: int, dwell: float):
        if not (np.isfinite(dwell) and dwell >= 0):
            raise ValueError(f'valve dwell must be >= 0 [s], got {dwell!r}')
        self.dwell = float(dwell)
        self._open = np.zeros((2, num_muscles), dtype=bool)  # supply, discharge as written
        self._closed_at = np.full((2, num_muscles), -np.inf)

    def apply(self, state: ValveState, now: float) -> ValveState:
        """``state`` with every opening that comes too soon after a close held back."""
        if self.dwell <= 0:
            return state
        wanted = np.vstack([state.supply, state.discharge])
        allowed = wanted & (self._open | (now - self._closed_at >= self.dwell - 1e-9))
        self._closed_at[self._open & ~allowed] = now
        self._open = allowed
        reasons = state.reasons + (('dwell',) if np.any(wanted & ~allowed) else ())
        return ValveState(allowed[0].copy(), allowed[1].copy(), reasons)
