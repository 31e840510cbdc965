"""Helpers for publishing faults on ``/diagnostics`` (diagnostic_msgs/DiagnosticArray).

Every node reports through one :class:`DiagnosticsReporter`: the current level and
message of each named status plus counters, sent when a status changes and at a steady
rate otherwise, as ``diagnostic_aggregator`` expects.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node

from tensegrity_tools.ros_loop_entities import loop_publisher

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
STALE = DiagnosticStatus.STALE

__all__ = ['DiagnosticsReporter', 'OK', 'WARN', 'ERROR', 'STALE']


@dataclass
class _Status:
    level: bytes = OK
    message: str = 'ok'
    counters: dict[str, int] = field(default_factory=dict)
    values: dict[str, str] = field(default_factory=dict)


class DiagnosticsReporter:
    """Collects status of a node and publishes it on ``/diagnostics``.

    Parameters
    ----------
    node : rclpy.node.Node
    period : float
        Steady publishing period [s] (default 1 s).
    """

    def __init__(self, node: Node, period: float = 1.0):
        self._node = node
        self._pub = loop_publisher(node, DiagnosticArray, '/diagnostics', 10)
        self._statuses: dict[str, _Status] = {}
        self._timer = node.create_timer(period, self.publish)

    def _status(self, name: str) -> _Status:
        return self._statuses.setdefault(name, _Status())

    def set(self, name: str, level: bytes, message: str, **values: object) -> None:
        """Set a status; publishes at once when its level or message changed."""
        status = self._status(name)
        changed = (status.level, status.message) != (level, message)
        status.level, status.message = level, message
        status.values.update({k: str(v) for k, v in values.items()})
        if changed:
            self.publish()

    def count(self, name: str, counter: str, increment: int = 1) -> int:
        """Add to a named counter of a status; returns the new count."""
        status = self._status(name)
        status.counters[counter] = status.counters.get(counter, 0) + increment
        return status.counters[counter]

    def level(self, name: str) -> bytes:
        return self._status(name).level

    def publish(self) -> None:
        msg = DiagnosticArray()
        msg.header.stamp = self._node.get_clock().now().to_msg()
        hardware_id = self._node.get_fully_qualified_name()
        for name, st in self._statuses.items():
            kv = [KeyValue(key=k, value=str(v)) for k, v in st.counters.items()]
            kv += [KeyValue(key=k, value=v) for k, v in st.values.items()]
            msg.status.append(DiagnosticStatus(level=st.level, name=f'{hardware_id}: {name}',
                                               message=st.message, hardware_id=hardware_id,
                                               values=kv))
        self._pub.publish(msg)
