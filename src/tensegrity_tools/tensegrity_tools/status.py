"""Named statuses with levels and counters, the content of ``/diagnostics`` (no ROS).

The supervision cores (the controller's :class:`tensegrity_control.law.supervisor.Supervisor`,
the DAQ's interlocks) report through a :class:`StatusBoard`; the ROS adapter
:class:`tensegrity_tools.ros_diagnostics.DiagnosticsReporter` is one that also publishes.
Levels are those of ``diagnostic_msgs/DiagnosticStatus``.

A board may be written from several threads (the DAQ's acquisition thread and its
executor): every method holds one lock, and :meth:`StatusBoard.snapshot` returns copies.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

__all__ = ['OK', 'WARN', 'ERROR', 'STALE', 'Status', 'StatusBoard']

OK = 0
WARN = 1
ERROR = 2
STALE = 3


@dataclass
class Status:
    """One named status: its level, message, counters and other key-value pairs."""

    level: int = OK
    message: str = 'ok'
    counters: dict[str, int] = field(default_factory=dict)
    values: dict[str, str] = field(default_factory=dict)


class StatusBoard:
    """Statuses by name; :meth:`set` says whether the level or message changed."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._statuses: dict[str, Status] = {}

    def _status(self, name: str) -> Status:
        status = self._statuses.get(name)  # (not setdefault: that builds a Status each call)
        if status is None:
            status = self._statuses[name] = Status()
        return status

    def set(self, name: str, level: int, message: str, **values: object) -> bool:
        """Set a status; True when its level or message changed."""
        with self._lock:
            status = self._status(name)
            changed = (status.level, status.message) != (level, message)
            status.level, status.message = int(level), message
            status.values.update({k: str(v) for k, v in values.items()})
        if changed:
            self.changed(name)
        return changed

    def count(self, name: str, counter: str, increment: int = 1) -> int:
        """Add to a named counter of a status; returns the new count."""
        with self._lock:
            status = self._status(name)
            status.counters[counter] = status.counters.get(counter, 0) + increment
            return status.counters[counter]

    def level(self, name: str) -> int:
        """Level of a status."""
        with self._lock:
            return self._status(name).level

    def message(self, name: str) -> str:
        """Message of a status."""
        with self._lock:
            return self._status(name).message

    def counter(self, name: str, counter: str) -> int:
        """Value of a counter of a status (0 if never counted)."""
        with self._lock:
            return self._status(name).counters.get(counter, 0)

    def snapshot(self) -> dict[str, Status]:
        """A copy of every status, safe to read while others write."""
        with self._lock:
            return {
                name: Status(s.level, s.message, dict(s.counters), dict(s.values))
                for name, s in self._statuses.items()
            }

    def changed(self, name: str) -> None:
        """Called after a status's level or message changed (a publisher overrides it)."""
