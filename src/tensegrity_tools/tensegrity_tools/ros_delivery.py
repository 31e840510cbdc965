"""ROS adapter: let reliable messages arrive before a short-lived publisher goes away.

A reliable subscriber that matched a writer late gets the writer's first messages only
when they are re-sent after the next heartbeat (up to 3 s with Fast DDS's defaults). A
command-line tool that publishes and exits at once would take them with it: it waits
for every subscriber's acknowledgement first, with :func:`wait_acknowledged`.
"""

from __future__ import annotations

from typing import Iterable

from rclpy.duration import Duration
from rclpy.publisher import Publisher

__all__ = ['wait_acknowledged']


def wait_acknowledged(publishers: Iterable[Publisher], timeout: float) -> list[str]:
    """Wait up to ``timeout`` [s] per publisher until reliable subscribers have
    acknowledged everything published; returns the topics still unacknowledged.
    ``timeout <= 0`` does not wait (and reports nothing).
    """
    if timeout <= 0:
        return []
    limit = Duration(nanoseconds=int(timeout * 1e9))
    return [pub.topic_name for pub in publishers if not pub.wait_for_all_acked(limit)]
