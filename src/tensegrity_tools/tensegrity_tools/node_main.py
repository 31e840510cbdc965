"""The ``main()`` of every node: init, spin, clean shutdown on Ctrl-C or SIGTERM.

rclpy 7 (Jazzy) has no context-manager ``rclpy.init``; this is the equivalent of::

    with rclpy.init(args=args):
        rclpy.spin(Node())

with ``destroy_node()`` always called *while the context is still up*, so that nodes that
own valves can publish or write their final all-closed state there. rclpy's own signal
handlers would shut the context down first, so SIGINT and SIGTERM are handled here: they
raise KeyboardInterrupt in the main thread, which the executor sees within one wake-up
(a 50 ms timer bounds it).

The executor is rclpy's experimental ``EventsExecutor``, driven by a loop of
``spin_once(timeout_sec=0.05)``: its ``spin()`` ignores signals in the Jazzy wheels, and
the loop answers them between calls. ``TENSEGRITY_EXECUTOR=single`` selects rclpy's
``SingleThreadedExecutor`` instead. ``bench/graph_latency.py --executor events`` measures
the two in the same run. At 1 kHz the EventsExecutor has p50 1.5 ms against 5.2 ms and
leaves 25 samples of 10,000 unanswered against 1,461; at 100 Hz 0.84x.
"""

from __future__ import annotations

import _thread
import gc
import os
import signal
import traceback
from typing import Callable, Sequence

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

#: Longest time between executor wake-ups, so that a signal is acted on promptly [s].
_WAKE_PERIOD_S = 0.05


def _interrupt(signum, frame):  # noqa: ARG001 (signal handler signature)
    raise KeyboardInterrupt


#: Exit code asked for by :func:`request_exit` (0: none).
_requested_exit = 0


def request_exit(code: int) -> None:
    """End the running node from any thread with exit ``code`` (its cleanup runs first).

    For faults found outside the executor (a node's own thread): the main thread gets a
    KeyboardInterrupt at its next wake-up (within 50 ms), ``destroy_node`` runs, and
    :func:`run_node` returns ``code``.
    """
    global _requested_exit
    _requested_exit = max(_requested_exit, int(code))
    _thread.interrupt_main(signal.SIGINT)


def run_node(factory: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Build the node with ``factory`` and spin it until a signal; returns an exit code.

    0 after a signal; 2 when the node refuses to start (a ``ValueError`` or an invalid
    parameter while it is built: its configuration); 1 when a callback raised while
    spinning (logged with its traceback). In every case the node's ``destroy_node`` runs
    while the context is still up.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    previous = {s: signal.signal(s, _interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    node = None
    code = 0
    try:
        node = _build(factory)
        if node is None:
            code = 2
        else:
            code = _spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        code = max(code, _requested_exit)
        for s in previous:
            signal.signal(s, signal.SIG_IGN)  # a second Ctrl-C must not cut the cleanup
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for s, handler in previous.items():
            signal.signal(s, handler)
    return code


def _build(factory: Callable[[], Node]) -> Node | None:
    """The node, or None (logged) if its configuration is invalid."""
    try:
        return factory()
    except (ValueError, ParameterException) as exc:  # invalid parameters or configuration
        rclpy.logging.get_logger('main').fatal(f'refusing to start: {exc}')
        return None


def _spin(node: Node) -> int:
    """Spin ``node`` until a signal (0) or an exception from a callback (1)."""
    # Everything built so far (modules, numba, the node) lives for the whole run: keep
    # it out of the garbage collector's full passes, which otherwise stall the loop for
    # tens of milliseconds now and then.
    gc.freeze()
    # On the steady clock: a node with use_sim_time and no /clock must still wake.
    node.create_timer(_WAKE_PERIOD_S, _no_op, clock=Clock(clock_type=ClockType.STEADY_TIME))
    events = os.environ.get('TENSEGRITY_EXECUTOR', 'events') != 'single'
    executor = _events_executor() if events else SingleThreadedExecutor()
    executor.add_node(node)
    try:
        if events:
            while rclpy.ok():
                executor.spin_once(timeout_sec=_WAKE_PERIOD_S)
        else:
            executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    except Exception:  # noqa: BLE001 (any fault in a callback ends the node, reported)
        node.get_logger().fatal('a callback raised; stopping:\n' + traceback.format_exc())
        return 1
    return 0


def _events_executor():
    """The experimental EventsExecutor of rclpy (Jazzy)."""
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def _no_op() -> None:
    """Timer callback that only wakes the executor."""
