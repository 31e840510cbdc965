"""What the DAQ actually writes to the valves: the command after every interlock.

The DAQ node's core (no ROS). Whatever the controller says, per muscle:

1. no command within the watchdog time -> all valves closed (air held);
2. two publishers on ``valve/command``, manual mode without a switch pressed, or a node
   shutting down -> all closed;
3. a faulty sensor channel of a muscle -> that muscle's valves closed;
4. gauge pressure above the limit -> that muscle's supply valve closed;
5. never both valves of a muscle open: the command per muscle is a single -1/0/+1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_tools.valve_command import valve_command_problem

__all__ = ['ValveState', 'valve_outputs', 'HOLD_REASONS']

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
