"""Run node executables as real processes and talk to them over DDS.

Used by the integration tests (tests/integration/) through the fixtures in conftest.py.
Every process is started in its own session (process group) with the test run's
ROS_DOMAIN_ID (one per test) and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; ``stop`` sends
SIGINT, then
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

from tensegrity_tools.processes import group_members, start_options, stop_groups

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


@dataclass
class NodeProcess:
    """One node executable running as its own process."""

    name: str
    argv: list[str]
    log_path: Path
    env: dict[str, str]
    cwd: str | None = None
    prefix: list[str] = field(default_factory=list)  # e.g. ip netns exec NAME
    popen: subprocess.Popen | None = field(default=None, repr=False)

    def start(self) -> 'NodeProcess':
        exe = shutil.which(self.argv[0], path=self.env.get('PATH'))
        if exe is None:
            raise FileNotFoundError(
                f'executable {self.argv[0]!r} not on PATH: '
                'run scripts/setup.sh and source scripts/env.sh'
            )
        self._log = open(self.log_path, 'w')
        self.popen = subprocess.Popen(
            [*self.prefix, exe, *self.argv[1:]],
            env=self.env,
            cwd=self.cwd,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            **start_options(exe),
        )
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
        """Stop the process group: ``sig``, then SIGKILL after ``timeout`` (warned, naming
        the process). Returns the exit code."""
        if self.popen is None:
            return None
        code = stop_groups([(self.name, self.popen)], sig, timeout)[self.name]
        self._log.close()
        return code


class Graph:
    """The node processes of one test, all stopped by ``shutdown``."""

    def __init__(self, log_dir: Path, env: dict[str, str]):
        self.log_dir = log_dir
        self.env = env
        self.processes: list[NodeProcess] = []

    def launch(
        self,
        argv: Sequence[str],
        name: str | None = None,
        env: dict[str, str] | None = None,
        cwd: str | None = None,
        prefix: Sequence[str] = (),
    ) -> NodeProcess:
        """Start ``argv`` (``prefix`` first: ``ip netns exec NAME`` runs it on another
        "host", tests/two_hosts.py)."""
        name = name or Path(argv[0]).name
        proc = NodeProcess(
            name,
            list(argv),
            self.log_dir / f'{name}-{len(self.processes)}.log',
            {**self.env, **(env or {})},
            cwd,
            list(prefix),
        )
        self.processes.append(proc.start())
        return proc

    def shutdown(self) -> list[int]:
        """Stop every process; returns the pids of group members still alive (should be none)."""
        for proc in reversed(self.processes):
            proc.stop()
        return [
            pid
            for proc in self.processes
            if proc.popen is not None
            for pid in group_members(proc.pid)
        ]


def wait_recording(recorder: NodeProcess, namespace: str, topics, timeout: float = 60.0) -> None:
    """Until ``recorder`` (tensegrity-bag record) records every one of ``topics`` under
    ``namespace``: a lockstep run is over in seconds, and a topic taken late is missing."""
    import time

    deadline = time.monotonic() + timeout
    for topic in topics:
        while f'recording {namespace}/{topic} ' not in recorder.log():
            assert time.monotonic() < deadline, f'the recorder never took {topic}'
            time.sleep(0.1)


def wait_until(
    condition: Callable[[], bool], timeout: float, spin: Callable[[float], None], what: str
) -> None:
    """Spin until ``condition()`` holds; AssertionError naming ``what`` after ``timeout``."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f'timed out after {timeout:g} s waiting for {what}')
        spin(0.01)


#: Fast DDS's choice of built-in transports (2.13 and later).
TRANSPORTS_VARIABLE = 'FASTDDS_BUILTIN_TRANSPORTS'


class RosSession:
    """An rclpy node in the test process, with helpers that spin it while waiting."""

    def __init__(self, domain_id: int):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        # The probe's own participant over UDP only (the nodes keep Fast DDS's defaults):
        # a node SIGKILLed in the middle of a shared-memory send can leave that port's
        # lock held, and a participant that sends to it then blocks for good, the test
        # process with it (eProsima/Fast-DDS#6484); over UDP the probe cannot hang so.
        saved = os.environ.get(TRANSPORTS_VARIABLE)
        os.environ[TRANSPORTS_VARIABLE] = 'UDPv4'
        try:
            rclpy.init(domain_id=domain_id)
            self.rclpy = rclpy
            self.node = rclpy.create_node('pytest_probe')
        finally:
            if saved is None:
                os.environ.pop(TRANSPORTS_VARIABLE, None)
            else:
                os.environ[TRANSPORTS_VARIABLE] = saved
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def spin(self, seconds: float = 0.01) -> None:
        self.executor.spin_once(timeout_sec=seconds)

    def spin_for(self, seconds: float) -> None:
        import time

        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.spin(min(0.01, max(0.0, end - time.monotonic())))

    def wait(self, condition, timeout: float = 15.0, what: str = 'condition') -> None:
        wait_until(condition, timeout, self.spin, what)

    def send_until(self, send, answered, timeout: float, what: str, interval: float = 0.2) -> None:
        """Call ``send()`` every ``interval`` s until ``answered()`` holds: proves a path
        end to end. Each end of a DDS topic matches on its own, so this side seeing a
        node's reader (or writer) does not yet mean messages get through."""
        import time

        deadline = time.monotonic() + timeout
        while True:
            send()
            self.spin_for(interval)
            if answered():
                return
            if time.monotonic() > deadline:
                raise AssertionError(f'timed out after {timeout:g} s waiting for {what}')

    def wait_for_publisher(self, topic: str, timeout: float = 15.0) -> None:
        self.wait(
            lambda: self.node.count_publishers(topic) > 0, timeout, f'a publisher on {topic}'
        )

    def wait_for_service(self, client, timeout: float = 15.0, what: str = 'the service') -> None:
        """Wait until ``client``'s service is ready, then a little longer: ready means the
        request can reach the server, not yet that its reply can come back (DDS matches
        each direction on its own; a reply sent too early is dropped by the server with
        "failed to send response (timeout)")."""
        self.wait(client.service_is_ready, timeout, what)
        self.spin_for(1.0)

    def wait_for_subscriber(self, topic: str, timeout: float = 15.0) -> None:
        self.wait(
            lambda: self.node.count_subscribers(topic) > 0, timeout, f'a subscriber on {topic}'
        )

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def diagnostics_error(arrays, text: str) -> bool:
    """True if any received DiagnosticArray has an ERROR status whose message has ``text``."""
    from diagnostic_msgs.msg import DiagnosticStatus

    return any(
        s.level == DiagnosticStatus.ERROR and text in s.message for d in arrays for s in d.status
    )
