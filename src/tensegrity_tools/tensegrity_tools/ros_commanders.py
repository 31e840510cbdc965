"""ROS adapter: more than one publisher on ``valve/command`` (two controllers) means hold.

The rule of the DAQ node, shared with the simulated plant so that a simulation shows what
the rig would do: every ``PUBLISHER_CHECK_PERIOD`` the node counts the publishers of its
``valve/command``; with more than one, :attr:`CommanderWatch.conflict` names them all
(fully qualified node names), the node holds every valve and reports an error on
``/diagnostics``, until one is gone.
"""

from __future__ import annotations

import threading

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from tensegrity_tools.status import ERROR, OK, StatusBoard

__all__ = ['CommanderWatch', 'PUBLISHER_CHECK_PERIOD']

#: How often the publishers of valve/command are counted [s] (steady clock).
PUBLISHER_CHECK_PERIOD = 0.1


class CommanderWatch:
    """Counts the publishers of ``topic``; :attr:`conflict` is '' or their names."""

    def __init__(self, node: Node, status: StatusBoard, topic: str = 'valve/command'):
        self._node, self._status = node, status
        self._topic = node.resolve_topic_name(topic)
        self._lock = threading.Lock()
        self._conflict = ''
        node.create_timer(
            PUBLISHER_CHECK_PERIOD, self.check, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    @property
    def conflict(self) -> str:
        """The publishers' names when there is more than one, else ''."""
        with self._lock:
            return self._conflict

    def check(self) -> None:
        """Count the publishers now; log and report a change."""
        infos = self._node.get_publishers_info_by_topic(self._topic)
        names = sorted({f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos})
        conflict = ', '.join(names) if len(infos) > 1 else ''
        with self._lock:
            changed, self._conflict = conflict != self._conflict, conflict
        if not changed:
            return
        log = self._node.get_logger()
        if conflict:
            log.error(
                f'{len(infos)} publishers on {self._topic} ({conflict}): '
                'all valves held until one is gone'
            )
            self._status.set('commanders', ERROR, f'two commanders: {conflict}')
        else:
            log.info(f'one publisher on {self._topic} again')
            self._status.set('commanders', OK, 'one commander')
