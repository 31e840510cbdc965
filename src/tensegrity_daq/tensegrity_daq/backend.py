"""The narrow interface between the DAQ node and a board.

A backend delivers one hardware-timed sample of 2a analogue voltages per call of
:meth:`DaqBackend.read` (pressure channels of muscles 0..a-1, then displacement channels)
and writes the 2a digital outputs (supply valve of each muscle, then discharge valve).
``close`` must leave every output off. This module names no implementation: a board is a
subclass registered by name in :mod:`tensegrity_daq.backends` (or by another package's
``tensegrity_daq.backends`` entry point); the node does not change.
"""

from __future__ import annotations

import abc
from typing import Any, Mapping

import numpy as np

__all__ = ['DaqBackend', 'BackendError']


class BackendError(RuntimeError):
    """A board or driver fault (the node closes the valves and reports it)."""


class DaqBackend(abc.ABC):
    """One analogue-input sample stream and one set of digital outputs."""

    num_muscles: int

    @classmethod
    def from_config(cls, num_muscles: int, config: Mapping[str, Any]) -> 'DaqBackend':
        """The backend for ``num_muscles`` muscles, from the board file's settings."""
        return cls(num_muscles, config)

    @abc.abstractmethod
    def start(self, sample_rate: float) -> None:
        """Configure and start hardware-timed sampling at ``sample_rate`` [Hz]."""

    @abc.abstractmethod
    def read(self, timeout: float) -> tuple[np.ndarray, int, int | None]:
        """Block until the next sample; return (2a voltages [V], samples skipped, index).

        When the caller fell behind, the newest queued sample is returned and the older
        ones are skipped (their count is the overrun). ``index`` is the sample's number
        since the task started (0, 1, ...; None if the board has no sample clock), so that
        the caller stamps it with its own time, not with the time it was read.

        Raises
        ------
        BackendError
            On a timeout or a driver error.
        """

    def restart(self) -> None:
        """Restart sampling after :meth:`read` raised (the caller has closed the valves).

        The next index counts from 0 again. The default does nothing: a backend whose next
        read recovers by itself. Raises BackendError if the board cannot restart.
        """

    @abc.abstractmethod
    def write(self, supply: np.ndarray, discharge: np.ndarray, beat: bool = True) -> None:
        """Set the 2a digital outputs (True = valve open). ``beat``: this is the sample's
        own write, which alone keeps a heartbeat or hardware watchdog alive (False: a
        command written on its arrival). Called from the acquisition thread and the command
        callback, never both at once (the node serialises them).
        """

    @abc.abstractmethod
    def close(self) -> None:
        """Write every output off and release the board."""
