"""ROS adapter: statuses published on ``/diagnostics`` (diagnostic_msgs/DiagnosticArray).

Every node reports through one :class:`DiagnosticsReporter`, a
:class:`tensegrity_tools.status.StatusBoard` that publishes: the current level and message
of each named status plus its counters, at once when a status changes and at a steady rate
otherwise, as ``diagnostic_aggregator`` expects. Each status is named
``<fully qualified node name>: <status>``, with the node's name as its hardware id.
"""

from __future__ import annotations

from typing import Callable

from builtin_interfaces.msg import Time as TimeMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from tensegrity_tools.ros_loop_entities import loop_publisher
from tensegrity_tools.status import ERROR, OK, STALE, WARN, StatusBoard

__all__ = ['DiagnosticsReporter', 'OK', 'WARN', 'ERROR', 'STALE']


class DiagnosticsReporter(StatusBoard):
    """Collects the statuses of a node and publishes them on ``/diagnostics``.

    Parameters
    ----------
    node : rclpy.node.Node
    period : float
        Steady publishing period [s] (default 1 s, on the steady clock: a sim-time node
        whose clock stands still still reports).
    now : callable, optional
        The stamp of each report (``builtin_interfaces/Time``); by default the node's
        clock. The lockstep plant, which *is* the clock, passes its simulated time.
    """

    def __init__(self, node: Node, period: float = 1.0, now: Callable[[], TimeMsg] | None = None):
        super().__init__()
        self._node = node
        self._now = now or (lambda: node.get_clock().now().to_msg())
        self._pub = loop_publisher(node, DiagnosticArray, '/diagnostics', 10)
        self._timer = node.create_timer(
            period, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    def changed(self, name: str) -> None:
        """Publish at once when a status changed."""
        self.publish()

    def publish(self) -> None:
        """Publish every status on ``/diagnostics``."""
        msg = DiagnosticArray()
        msg.header.stamp = self._now()
        hardware_id = self._node.get_fully_qualified_name()
        for name, st in self.snapshot().items():
            kv = [KeyValue(key=k, value=str(v)) for k, v in st.counters.items()]
            kv += [KeyValue(key=k, value=v) for k, v in st.values.items()]
            msg.status.append(
                DiagnosticStatus(
                    level=bytes([st.level]),
                    name=f'{hardware_id}: {name}',
                    message=st.message,
                    hardware_id=hardware_id,
                    values=kv,
                )
            )
        self._pub.publish(msg)
