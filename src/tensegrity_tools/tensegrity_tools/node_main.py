"""The ``main()`` of every node: init, spin, a clean stop on Ctrl-C or SIGTERM.

rclpy 7 (Jazzy) has no context-manager ``rclpy.init``; this is the equivalent of::

    with rclpy.init(args=args):
        rclpy.spin(Node())

with ``destroy_node()`` always called *while the context is still up*, so that nodes that
own valves can publish or write their final all-closed state there. rclpy's own signal
handlers would shut the context down first, so SIGINT and SIGTERM are handled here, from
the first line of :func:`run_node` (and, before it, from the console script's first line:
:mod:`tensegrity_tools.node_signals`):

1. a signal only sets a flag (:class:`~tensegrity_tools.node_signals.StopFlag`): no
   exception is raised inside a callback, so a clean stop logs no FATAL line (while the
   node is still being built, nothing of it runs yet, and the process ends at once);
2. the spin loop reads the flag after every executor wake-up (a 50 ms steady timer
   bounds the wait) and returns;
3. the node is removed from the executor and the executor shut down, then
   ``destroy_node`` runs (the final all-hold), within :data:`CLEANUP_DEADLINE_S`: a
   cleanup that hangs past it is logged and the process exits with code 1.

The executor is rclpy's experimental ``EventsExecutor``, driven by a loop of
``spin_until_future_complete(never, timeout_sec=0.05)`` (every event of 50 ms handled in
one C++ call: 0.86x the controller's CPU per sample of a ``spin_once`` per event,
``bench/graph_latency.py``): its ``spin()`` ignores signals in the Jazzy wheels.
``TENSEGRITY_EXECUTOR=single`` selects rclpy's ``SingleThreadedExecutor`` instead.
``bench/graph_latency.py --executor events`` measures the two in the same run. At 1 kHz
the EventsExecutor has p50 1.5 ms against 5.2 ms and leaves 25 samples of 10,000
unanswered against 1,461; at 100 Hz 0.84x.

Exit codes: 0 after a signal; 2 when the node refuses its configuration (an invalid
parameter, a missing file, unknown ROS arguments), one line; 1 when a callback raised
(logged with its traceback) or the cleanup hung. ``NODE --help`` (or ``NODE --ros-args
--help``) prints the node's parameters and exits 0.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import threading
import traceback
from typing import Callable, Mapping, Sequence

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from tensegrity_tools.node_signals import StopFlag

#: Longest time between executor wake-ups, so that a signal is acted on promptly [s].
_WAKE_PERIOD_S = 0.05
#: Longest time the node's cleanup (destroy_node, rclpy's shutdown) may take [s]: it ends
#: within the 2 s a stop may take with the wake-up period and the spin's exit to spare
#: (measured under the clean-stop test: up to 1.6 s once in 400 with 8 nodes starting a
#: batch on 2 cores; 1.89 s once with 10, so the test now starts half of them a batch).
CLEANUP_DEADLINE_S = 1.8

#: Set by SIGINT / SIGTERM or :func:`request_exit`.
STOP = StopFlag()
#: Exit code asked for by :func:`request_exit` (0: none).
_requested_exit = 0


def request_exit(code: int) -> None:
    """End the running node from any thread with exit ``code`` (its cleanup runs first).

    For faults found outside the executor (a node's own thread): the spin loop sees the
    request at its next wake-up (within 50 ms), ``destroy_node`` runs, and
    :func:`run_node` returns ``code``.
    """
    global _requested_exit
    _requested_exit = max(_requested_exit, int(code))
    STOP.set()


def run_node(
    factory: Callable[[], object],
    args: Sequence[str] | None = None,
    parameters: Mapping[str, object] | None = None,
    description: str = '',
) -> int:
    """Build the node with ``factory`` and spin it until a signal; returns an exit code.

    ``parameters`` (the node's table of
    :class:`~tensegrity_tools.ros_parameters.ParameterSpec`) and ``description`` are what
    ``--help`` prints. See the module docstring for the exit codes.
    """
    previous = STOP.install()  # first: a signal from here on only sets the flag
    argv = list(sys.argv if args is None else args)
    name = os.path.basename(argv[0]) if argv else 'node'
    if any(a in ('-h', '--help') for a in argv[1:]):
        print(usage(name, parameters or {}, description))
        return 0
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as exc:  # rcl's errors: unknown or malformed ROS arguments
        what = 'unknown ROS arguments ' if type(exc).__name__ == 'UnknownROSArgsError' else ''
        print(f'{name}: {what}{str(exc).splitlines()[0]} (see {name} --help)', file=sys.stderr)
        return 2
    node = None
    code = 0
    try:
        if not STOP:
            node = _build(factory)
            code = 0 if STOP else 2 if node is None else _spin(node)
    finally:
        code = max(code, _requested_exit)
        code = _clean_up(node, code)
        for s, handler in previous.items():
            signal.signal(s, handler)
    return code


def usage(name: str, parameters: Mapping[str, object], description: str = '') -> str:
    """``NODE --help``: how to start it, what it does, and every parameter."""
    lines = [
        f'usage: {name} [--ros-args [-r __ns:=NAMESPACE] [-p NAME:=VALUE ...] '
        '[--params-file FILE ...]]',
        '',
    ]
    if description:
        lines += [description.strip().split('\n\n')[0], '']
    lines.append('parameters (SI units):')
    for pname, spec in parameters.items():
        unit = f' [{spec.unit}]' if getattr(spec, 'unit', '') else ''
        ro = ', read-only' if getattr(spec, 'read_only', False) else ''
        lines.append(f'  {pname} (default {spec.default!r}{unit}{ro}): {spec.description}')
    return '\n'.join(lines)


def _build(factory: Callable[[], object]):
    """The node, or None (logged in one line) if its configuration is invalid. A signal
    while it is built ends the process at once (nothing of it runs yet).
    """
    STOP.before_running = True
    try:
        return factory()
    except (ValueError, ParameterException, OSError) as exc:  # its configuration
        rclpy.logging.get_logger('main').error(f'refusing to start: {exc}')
        return None
    finally:
        STOP.before_running = False


def _spin(node) -> int:
    """Spin ``node`` until the stop flag (0) or an exception from a callback (1)."""
    # Everything built so far (modules, numba, the node) lives for the whole run: keep
    # it out of the garbage collector's full passes, which otherwise stall the loop for
    # tens of milliseconds now and then.
    gc.freeze()
    # On the steady clock: a node with use_sim_time and no /clock must still wake.
    node.create_timer(_WAKE_PERIOD_S, _no_op, clock=Clock(clock_type=ClockType.STEADY_TIME))
    events = os.environ.get('TENSEGRITY_EXECUTOR', 'events') != 'single'
    executor = _events_executor() if events else SingleThreadedExecutor()
    executor.add_node(node)
    # The EventsExecutor runs every event of a wake period in C++ (one call, not one per
    # event): the future is never done, the timeout returns to this loop to read the flag.
    never = Future()
    spin = (
        (lambda: executor.spin_until_future_complete(never, timeout_sec=_WAKE_PERIOD_S))
        if events
        else (lambda: executor.spin_once(timeout_sec=_WAKE_PERIOD_S))
    )
    try:
        while not STOP and rclpy.ok():
            spin()
    except ExternalShutdownException:
        return 0
    except Exception:  # noqa: BLE001 (any fault in a callback ends the node, reported)
        node.get_logger().fatal('a callback raised; stopping:\n' + traceback.format_exc())
        return 1
    finally:
        executor.remove_node(node)
        executor.shutdown(timeout_sec=_WAKE_PERIOD_S)
    return 0


def _clean_up(node, code: int) -> int:
    """``destroy_node`` (the final all-hold) and rclpy's shutdown, within the deadline."""
    stage = ['destroy_node']

    def too_late():
        sys.stderr.write(
            f'[ERROR] cleanup took longer than {CLEANUP_DEADLINE_S} s (in {stage[0]}): '
            'exiting without it\n'
        )
        sys.stderr.flush()
        os._exit(1)

    deadline = threading.Timer(CLEANUP_DEADLINE_S, too_late)
    deadline.daemon = True
    deadline.start()
    try:
        if node is not None:
            node.destroy_node()
        stage[0] = "rclpy's shutdown"
        rclpy.try_shutdown()
    finally:
        deadline.cancel()
    return code


def _events_executor():
    """The experimental EventsExecutor of rclpy (Jazzy)."""
    from rclpy.experimental import EventsExecutor

    return EventsExecutor()


def _no_op() -> None:
    """Timer callback that only wakes the executor."""
