"""ROS adapter: a node's clock read on the sample path, in integer nanoseconds.

``node.get_clock().now().nanoseconds`` builds an rclpy ``Time`` and an rcl time point at
every read; after the idle wait between two samples that cost 46 us in the force lookup
inside the running graph. Asking the clock whether simulated time is active costs 21 us
(its handle is locked for each question; timed after a 10 ms idle wait, as
``bench/idle_cost.py`` times a sample's path), where :func:`time.time_ns` itself costs
about 1 us. Without simulated time a node's ROS clock *is* the system clock (rcl reads
``CLOCK_REALTIME``, as :func:`time.time_ns` does), so that is read directly; with
``use_sim_time`` active, the node's clock as before. Which of the two is decided when the
clock is made and again whenever ``use_sim_time`` is set (a post-set parameter callback),
not at every read.
"""

from __future__ import annotations

import time
from typing import Callable

__all__ = ['NodeClock']


class NodeClock:
    """``NodeClock(node)()``: the node's ROS time [ns], cheaply (see the module docstring).

    Parameters
    ----------
    node : rclpy.node.Node
        Whose clock (``node.get_clock()``, a ROS clock that follows ``use_sim_time``).
    """

    read: Callable[[], int]  # the clock in force: time.time_ns or the simulated one

    def __init__(self, node) -> None:
        self._clock = node.get_clock()
        self._follow_sim_time()
        node.add_post_set_parameters_callback(self._on_parameters)

    def __call__(self) -> int:
        """The node's ROS time now [ns]."""
        return self.read()

    def _sim_now(self) -> int:
        return self._clock.now().nanoseconds

    def _follow_sim_time(self) -> None:
        """Read the simulated clock while ROS time is active, else the system clock."""
        self.read = self._sim_now if self._clock.ros_time_is_active else time.time_ns

    def _on_parameters(self, params) -> None:
        if any(p.name == 'use_sim_time' for p in params):
            self._follow_sim_time()
