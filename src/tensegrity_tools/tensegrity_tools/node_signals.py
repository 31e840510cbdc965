"""SIGINT and SIGTERM in a node process, from its first line to its exit.

A node's process takes a second or two to import its modules (numba, scipy, rclpy) before
``main`` runs; Python's default handler would end it there with a KeyboardInterrupt
traceback and exit code -2 (a launch script that stops a graph just after starting it
sends exactly that). So a node's console script is :func:`lazy_main` of its module: it
installs :func:`exit_on_signal` first, a handler that ends the process at once
(``os._exit(0)``) while there is nothing to clean up (no node, no valve touched), and only then
imports the node module. :func:`tensegrity_tools.node_main.run_node` replaces it, before
it does anything else, with :class:`StopFlag`: from then on a signal only sets a flag,
which the spin loop reads after each executor wake-up, so no exception is ever raised
inside a callback.

A signal in the very first milliseconds, while the Python interpreter itself starts and
before any line of ours runs, cannot be handled by the node. A launcher that starts a node
with SIGINT and SIGTERM *blocked* (:func:`block_stop_signals` as ``preexec_fn``: the test
harness and the benches do) holds such a signal pending until :func:`lazy_main` has its
handler in place and unblocks them; then it is acted on at once. The launch scripts stop
nodes with SIGTERM, which in that window ends the interpreter quietly (Python has no
SIGTERM handler of its own: exit code 143, nothing started, nothing to clean up).

A Python signal handler runs in the main thread between two bytecodes: a main thread
blocked in a library's C code (a DDS call waiting on a lock that a killed peer held, say)
would never run it. So :func:`exit_on_signal` also starts a guard thread, woken by the
signal itself (:func:`signal.set_wakeup_fd`), that does the same from outside: while
nothing runs it ends the process at once (exit code 0), and once the node runs it gives
the node's own stop :data:`STOP_DEADLINE_S` and then ends the process with exit code 1 and
an ``[ERROR]`` line. Either way a node is gone within that bound of its signal, whatever
it is blocked in (a node killed that way sends no final hold: the DAQ's valves are then
held by its board's watchdog, see docs/explanation/safety.md).

No ROS import here: this runs before any.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys
import threading
import time
from typing import Callable

__all__ = [
    'STOP_SIGNALS',
    'exit_on_signal',
    'StopFlag',
    'lazy_main',
    'block_stop_signals',
    'STOP_DEADLINE_S',
]

#: The signals that stop a node cleanly.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _exit_now(signum, frame):  # noqa: ARG001 (signal handler signature)
    # Not SystemExit: raised inside an import, a library's bare ``except`` (optional
    # dependencies) would swallow it, and the signal would be lost.
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(0)


#: A node's process is gone this long after its stop signal, whatever it is blocked in [s]
#: (its own stop takes at most the executor's wake-up and the cleanup deadline, 1.85 s).
STOP_DEADLINE_S = 1.9


class _StopGuard:
    """The guard thread of the module docstring: acts on a stop signal even while the main
    thread is blocked in C code. ``at_once``: nothing runs yet, a signal ends the process
    now; otherwise after :data:`STOP_DEADLINE_S`, if the process is still there.
    """

    def __init__(self):
        self.at_once = True
        self._started = False

    def start(self) -> None:
        """Start watching (once, from the main thread; elsewhere a no-op)."""
        if self._started or threading.current_thread() is not threading.main_thread():
            return
        read_end, write_end = os.pipe()
        os.set_blocking(write_end, False)
        signal.set_wakeup_fd(write_end, warn_on_full_buffer=False)
        threading.Thread(
            target=self._watch, args=(read_end,), name='stop-guard', daemon=True
        ).start()
        self._started = True

    def _watch(self, read_end: int) -> None:
        stops = {int(s) for s in STOP_SIGNALS}
        while not stops.intersection(os.read(read_end, 64)):
            pass
        if self.at_once:
            _exit_now(None, None)
        time.sleep(STOP_DEADLINE_S)
        sys.stderr.write(
            f'[ERROR] still running {STOP_DEADLINE_S} s after the stop signal '
            '(blocked in a library call): exiting without cleanup\n'
        )
        sys.stderr.flush()
        os._exit(1)


_GUARD = _StopGuard()


def exit_on_signal() -> None:
    """While a node's modules load: a signal ends the process with exit code 0, and the
    guard thread watches from then on (see the module docstring). Unblocks SIGINT and
    SIGTERM (a launcher may have blocked them: :func:`block_stop_signals`), so that one
    that came while they were blocked is acted on now.
    """
    for s in STOP_SIGNALS:
        signal.signal(s, _exit_now)
    _GUARD.at_once = True
    _GUARD.start()
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)


def block_stop_signals() -> None:
    """For a launcher's ``preexec_fn``: start a node with SIGINT and SIGTERM blocked (held
    pending until the node's handler is installed).
    """
    signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)


class StopFlag:
    """Set by SIGINT or SIGTERM (or :meth:`set`, from any thread); installed by
    :meth:`install`, which returns the handlers it replaced. While ``before_running`` is
    true (the node is still being built: nothing of it runs, no command is applied yet) a
    signal ends the process at once, as :func:`exit_on_signal` does: an exception raised
    there could be swallowed by the library it lands in (a ctypes callback of numba's
    cache loader prints and drops it), and a build takes seconds on a loaded machine.
    """

    def __init__(self):
        self._event = threading.Event()
        self.signal: int | None = None
        self._before_running = False

    @property
    def before_running(self) -> bool:
        """The node is still being built: a signal ends the process at once."""
        return self._before_running

    @before_running.setter
    def before_running(self, value: bool) -> None:
        self._before_running = _GUARD.at_once = bool(value)

    def install(self) -> dict:
        """Handle SIGINT and SIGTERM by setting the flag; returns the previous handlers."""
        self.before_running = False
        _GUARD.start()  # already running if the console script started in lazy_main
        return {s: signal.signal(s, self._handler) for s in STOP_SIGNALS}

    def _handler(self, signum, frame):  # noqa: ARG002 (signal handler signature)
        self.signal = signum
        self._event.set()
        if self.before_running:
            _exit_now(signum, frame)

    def set(self) -> None:
        """Ask the node to stop (e.g. from its own thread on a fault)."""
        self._event.set()

    def __bool__(self) -> bool:
        return self._event.is_set()

    def clear(self) -> None:
        """Forget an earlier request (a new run in the same process: tests)."""
        self._event.clear()
        self.signal = None


def lazy_main(module: str, attribute: str = 'main') -> Callable:
    """A console script's entry point for the node module ``module``: installs
    :func:`exit_on_signal`, then imports the module and calls its ``main``.
    """

    def main(args=None):
        exit_on_signal()
        return getattr(importlib.import_module(module), attribute)(args)

    main.__doc__ = f'Run {module}.{attribute} (signals handled from the first line).'
    main.node_module = module  # what it runs (for tools that inspect a node's parameters)
    return main
