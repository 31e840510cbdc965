"""Stopping processes that a program started, so that none outlives it.

The Python side of ``scripts/lib/processes.sh`` (the benches and the test harness use it):
each process runs in its own session (``start_new_session=True``), so its process group
holds it and any child it started. :func:`stop_groups` signals every group, waits up to a
bound for all of them, then SIGKILLs the group of any process still running, with a
warning that names it, and reaps every one.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Sequence

__all__ = ['STOP_BOUND_S', 'stop_groups', 'group_members', 'node_executables', 'start_options']

#: How long a process may take to stop after its signal before it is killed [s]. A node
#: stops within 2 s (:mod:`tensegrity_tools.node_main`).
STOP_BOUND_S = 3.0


def node_executables() -> frozenset[str]:
    """The console scripts that are nodes (``<pkg>.nodes:<name>_main``, each a
    :func:`~tensegrity_tools.node_signals.lazy_main`): they unblock the stop signals
    themselves once their handler is in place.
    """
    from importlib.metadata import entry_points

    return frozenset(
        ep.name
        for ep in entry_points(group='console_scripts')
        if ep.value.startswith('tensegrity_') and '.nodes:' in ep.value
    )


def start_options(executable: str) -> dict:
    """``subprocess.Popen`` keywords that start ``executable`` in its own session and, for
    a node, with SIGINT and SIGTERM blocked until its handler is installed (a signal of
    its first milliseconds is then held, not lost to the interpreter's start-up).
    """
    from tensegrity_tools.node_signals import block_stop_signals

    options: dict = {'start_new_session': True}
    if os.path.basename(executable) in node_executables():
        options['preexec_fn'] = block_stop_signals
    return options


def group_members(pgid: int) -> list[int]:
    """Pids of live (not zombie) processes whose process group is ``pgid``."""
    members = []
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / 'stat').read_text().split(') ')[-1].split()
            except (FileNotFoundError, ProcessLookupError):
                continue
            if fields[0] not in ('Z', 'X') and int(fields[2]) == pgid:
                members.append(int(entry.name))
    return members


def _signal_group(pid: int, sig: int) -> None:
    try:
        os.killpg(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def stop_groups(
    processes: Sequence[tuple[str, subprocess.Popen]],
    sig: int = signal.SIGINT,
    bound: float = STOP_BOUND_S,
) -> dict[str, int | None]:
    """Stop each ``(name, process)`` (started in its own session) and its group.

    ``sig`` to every group at once; after ``bound`` seconds, SIGKILL to the group of any
    process still running or any group member left behind, each named in a warning on
    stderr. Returns every process's exit code (negative: the signal that ended it).
    """
    for _, p in processes:
        if p.poll() is None:
            _signal_group(p.pid, sig)
    deadline = time.monotonic() + bound
    codes: dict[str, int | None] = {}
    for name, p in processes:
        try:
            p.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            print(
                f'[processes] WARNING: {name} (pid {p.pid}) did not stop within {bound:g} s '
                f'of {signal.Signals(sig).name}: SIGKILL',
                file=sys.stderr,
            )
            _signal_group(p.pid, signal.SIGKILL)
            p.wait()
        left = group_members(p.pid)
        if left:
            print(
                f'[processes] WARNING: {name} left {len(left)} process(es) in its group: SIGKILL',
                file=sys.stderr,
            )
            _signal_group(p.pid, signal.SIGKILL)
        codes[name] = p.returncode
    return codes
