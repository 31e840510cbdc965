"""What the graph benchmarks share: a host-only private domain, and node processes
started in their own sessions and stopped with SIGINT (then SIGKILL)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
from pathlib import Path
from typing import Sequence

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
