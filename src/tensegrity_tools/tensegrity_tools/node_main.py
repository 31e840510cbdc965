"""The ``main()`` of every node: init, spin, clean shutdown on Ctrl-C or SIGTERM.

rclpy 7 (Jazzy) has no context-manager ``rclpy.init``; this is the equivalent of::

    with rclpy.init(args=args):
        rclpy.spin(Node())

with ``destroy_node()`` always called (nodes that own hardware close their valves there).
SIGTERM is turned into the same clean shutdown as SIGINT.
"""
from __future__ import annotations

import signal
from typing import Callable, Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node


def _sigterm_as_interrupt(signum, frame):  # noqa: ARG001 (signal handler signature)
    raise KeyboardInterrupt


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None,
             threads: int = 1) -> int:
    """Build the node with ``factory`` and spin it until shutdown; returns an exit code."""
    rclpy.init(args=args)
    signal.signal(signal.SIGTERM, _sigterm_as_interrupt)
    node = None
    code = 0
    try:
        node = factory()
        executor = SingleThreadedExecutor() if threads == 1 else MultiThreadedExecutor(threads)
        executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ValueError as exc:  # invalid parameters or configuration at start-up
        (node.get_logger() if node else rclpy.logging.get_logger('main')).fatal(str(exc))
        code = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
