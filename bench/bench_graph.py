"""What the graph benchmarks share: a host-only private domain, node processes started in
their own sessions and stopped with SIGINT (then SIGKILL), their CPU time, and a CPU quota
that confines a process to a fraction of a core (a cgroup, as a container runtime sets)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Sequence

from tensegrity_tools.processes import start_options, stop_groups

REPO = Path(__file__).resolve().parents[1]


def host_only_domain(domain: int) -> None:
    """Run this process and the ones it starts on ``domain``, discovering this host only."""
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


def launch(
    commands: Sequence[Sequence[str]],
    prefix: Sequence[str] = (),
    env: dict[str, str] | None = None,
) -> list[subprocess.Popen]:
    """Start each command (from the repository root, output discarded); ``prefix`` and
    ``env`` put it on another "host" (tests/two_hosts.py)."""
    return [
        subprocess.Popen(
            [*prefix, *(shutil.which(c[0]) or c[0], *c[1:])],
            cwd=REPO,
            env={**os.environ, **(env or {})},
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            **start_options(c[0]),
        )
        for c in commands
    ]


def stop(procs: Sequence[subprocess.Popen], timeout: float = 10.0) -> None:
    """SIGINT every process (the nodes' clean shutdown), SIGKILL what is left after
    ``timeout``, named in a warning (``tensegrity_tools.processes.stop_groups``)."""
    stop_groups([(' '.join(map(str, p.args[:2])), p) for p in procs], signal.SIGINT, timeout)


def square_wave_graph(ns: str, plant_args: Sequence[str] = ()) -> list[list[str]]:
    """The live simulated graph's command lines under namespace ``ns``: the plant (real
    time, ``config/plant.yaml``, then ``plant_args``), the force lookup, the controller
    (``config/controller.yaml``) and a demand generator's 10 mm bend square wave, 3 s."""
    ros = ['--ros-args', '-r', f'__ns:={ns}']
    return [
        ['plant', *ros, '--params-file', 'config/plant.yaml', *plant_args],
        ['force_lookup', *ros],
        ['controller', *ros, '--params-file', 'config/controller.yaml'],
        [
            'demand_generator',
            *ros,
            '-p',
            "kinds:=['square', 'constant', 'constant']",
            '-p',
            'amplitudes:=[0.01, 0.0, 0.0]',
            '-p',
            'periods:=[3.0, 3.0, 3.0]',
        ],
    ]


def cpu_seconds(pid: int) -> float:
    """CPU time (user + system) a process has used so far [s] (its own /proc counters)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


CGROUP_ROOT = Path('/sys/fs/cgroup')


@contextmanager
def cpu_quota(pid: int, name: str, fraction: float, period_s: float = 0.1) -> Iterator[Path]:
    """Confine process ``pid`` (all its threads, and children it starts) to ``fraction`` of
    one core: a cgroup of its own whose CFS quota is ``fraction * period_s`` of CPU time
    in every ``period_s`` (cgroup v2 ``cpu.max``, or v1 ``cpu.cfs_quota_us``; root only).
    Yields the cgroup's directory; on exit the process goes back to the root group and the
    group is removed. The throttling it caused is in the group's ``cpu.stat``.
    """
    period_us = int(round(period_s * 1e6))
    quota_us = int(round(fraction * period_us))
    v2 = (CGROUP_ROOT / 'cgroup.controllers').exists()
    root = CGROUP_ROOT if v2 else CGROUP_ROOT / 'cpu'
    group = root / f'tensegrity_bench_{name}_{pid}'
    group.mkdir()
    try:
        if v2:
            (group / 'cpu.max').write_text(f'{quota_us} {period_us}')
        else:
            (group / 'cpu.cfs_period_us').write_text(str(period_us))
            (group / 'cpu.cfs_quota_us').write_text(str(quota_us))
        (group / 'cgroup.procs').write_text(str(pid))
        yield group
    finally:
        _empty_and_remove(group, root)


def _empty_and_remove(group: Path, root: Path) -> None:
    """Move what is left in ``group`` back to ``root`` and remove the group (bounded: 2 s)."""
    deadline = time.monotonic() + 2.0
    while True:
        left = (group / 'cgroup.procs').read_text().split()
        for task in left:
            try:
                (root / 'cgroup.procs').write_text(task)
            except (OSError, ProcessLookupError):
                pass  # it exited meanwhile
        try:
            group.rmdir()
            return
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)


def throttled_periods(group: Path) -> tuple[int, int]:
    """(periods with the group runnable, periods in which its quota ran out): cpu.stat."""
    stat = dict(line.split() for line in (group / 'cpu.stat').read_text().splitlines())
    return int(stat['nr_periods']), int(stat['nr_throttled'])
