"""Run node executables as real processes and talk to them over DDS.

Used by the integration tests (tests/integration/) through the fixtures in conftest.py.
Every process is started in its own session (process group) with the test run's
ROS_DOMAIN_ID (one per test) and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; ``stop`` sends SIGINT, then
SIGKILL to the whole group, so that nothing is left running when a test fails.
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

STOP_TIMEOUT_S = 5.0


def unique_domain_id() -> int:
    """The first ROS_DOMAIN_ID of this test run: from $TENSEGRITY_TEST_DOMAIN or the pid."""
    fixed = os.environ.get('TENSEGRITY_TEST_DOMAIN')
    return int(fixed) if fixed else 20 + os.getpid() % 80


def process_alive(pid: int) -> bool:
    """True while a process (not a zombie) with this pid exists."""
    try:
        with open(f'/proc/{pid}/stat') as f:
            return f.read().split(') ')[-1][0] != 'Z'
    except FileNotFoundError:
        return False


def group_members(pgid: int) -> list[int]:
    """Pids of live processes whose process group is ``pgid``."""
    members = []
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / 'stat').read_text().split(') ')[-1].split()
            except (FileNotFoundError, ProcessLookupError):
                continue
            if fields[0] != 'Z' and int(fields[2]) == pgid:
                members.append(int(entry.name))
    return members


@dataclass
class NodeProcess:
    """One node executable running as its own process."""

    name: str
    argv: list[str]
    log_path: Path
    env: dict[str, str]
    popen: subprocess.Popen | None = field(default=None, repr=False)

    def start(self) -> 'NodeProcess':
        exe = shutil.which(self.argv[0], path=self.env.get('PATH'))
        if exe is None:
            raise FileNotFoundError(f'executable {self.argv[0]!r} not on PATH: '
                                    'run scripts/setup.sh and source scripts/env.sh')
        self._log = open(self.log_path, 'w')
        self.popen = subprocess.Popen([exe, *self.argv[1:]], env=self.env, stdout=self._log,
                                      stderr=subprocess.STDOUT, start_new_session=True)
        return self

    @property
    def pid(self) -> int:
        assert self.popen is not None
        return self.popen.pid

    def running(self) -> bool:
        return self.popen is not None and self.popen.poll() is None

    def log(self) -> str:
        return self.log_path.read_text() if self.log_path.exists() else ''

    def send_signal(self, sig: int) -> None:
        if self.running():
            os.killpg(self.pid, sig)

    def stop(self, sig: int = signal.SIGINT, timeout: float = STOP_TIMEOUT_S) -> int | None:
        """Stop the process group: ``sig``, then SIGKILL after ``timeout``. Returns the code."""
        if self.popen is None:
            return None
        if self.popen.poll() is None:
            try:
                os.killpg(self.pid, sig)
                self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.pid, signal.SIGKILL)
                self.popen.wait(timeout=timeout)
            except ProcessLookupError:
                pass
        # Children that outlived their parent in the same group.
        for pid in group_members(self.pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self._log.close()
        return self.popen.returncode


class Graph:
    """The node processes of one test, all stopped by ``shutdown``."""

    def __init__(self, log_dir: Path, env: dict[str, str]):
        self.log_dir = log_dir
        self.env = env
        self.processes: list[NodeProcess] = []

    def launch(self, argv: Sequence[str], name: str | None = None,
               env: dict[str, str] | None = None) -> NodeProcess:
        name = name or Path(argv[0]).name
        proc = NodeProcess(name, list(argv), self.log_dir / f'{name}-{len(self.processes)}.log',
                           {**self.env, **(env or {})})
        self.processes.append(proc.start())
        return proc

    def shutdown(self) -> list[int]:
        """Stop every process; returns the pids of group members still alive (should be none)."""
        for proc in reversed(self.processes):
            proc.stop()
        return [pid for proc in self.processes if proc.popen is not None
                for pid in group_members(proc.pid)]


def wait_until(condition: Callable[[], bool], timeout: float, spin: Callable[[float], None],
               what: str) -> None:
    """Spin until ``condition()`` holds; AssertionError naming ``what`` after ``timeout``."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout:g} s waiting for {what}')
        spin(0.01)
