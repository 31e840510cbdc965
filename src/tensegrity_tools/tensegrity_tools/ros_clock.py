"""ROS adapter: a node's clock read on the sample path, in integer nanoseconds.

``node.get_clock().now().nanoseconds`` builds an rclpy ``Time`` and an rcl time point at
every read; after the idle wait between two samples that cost 46 us in the force lookup
inside the running graph, and 21 us this way (docs/results.md, "The loop's timing").
Without simulated time a node's ROS clock *is* the system clock (rcl reads
``CLOCK_REALTIME``, as :func:`time.time_ns` does), so that is read directly; with
``use_sim_time`` active, the node's clock as before.
"""

from __future__ import annotations

import time

__all__ = ['NodeClock']


class NodeClock:
    """``NodeClock(node)()``: the node's ROS time [ns], cheaply (see the module docstring).

    Parameters
    ----------
    node : rclpy.node.Node
        Whose clock (``node.get_clock()``, a ROS clock that follows ``use_sim_time``).
    """

    def __init__(self, node) -> None:
        self._clock = node.get_clock()

    def __call__(self) -> int:
        """The node's ROS time now [ns]."""
        clock = self._clock
        if clock.ros_time_is_active:  # simulated time (/clock)
            return clock.now().nanoseconds
        return time.time_ns()
