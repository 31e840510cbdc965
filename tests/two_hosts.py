"""Two "hosts" on one machine: network namespaces joined by a veth pair.

The rig PC (the DAQ node or the plant) in one namespace, the workstation (force lookup,
controller, recorder) in the other, each with only a loopback and its end of the link, on
link-local addresses of its own (169.254.x.1 and .2) that never leave the machine. The
processes discover each other as a user would across two machines: simple discovery over
the subnet plus the other host as a static peer, UDP only (no shared memory between
hosts). Needs root (CAP_NET_ADMIN) and iproute2.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass

__all__ = ['TwoHosts', 'two_hosts_unavailable']


def two_hosts_unavailable() -> str:
    """Why network namespaces cannot be made here ('' if they can)."""
    if os.geteuid() != 0:
        return 'network namespaces need root'
    if shutil.which('ip') is None:
        return 'iproute2 (ip) not installed'
    return ''


def _ip(*args: str) -> None:
    subprocess.run(['ip', *args], check=True, capture_output=True, text=True)


@dataclass
class Host:
    """One side: its namespace, interface and address."""

    netns: str
    device: str
    address: str

    def env(self, peer: 'Host') -> dict[str, str]:
        """The discovery settings of a process on this host."""
        return {
            'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
            'ROS_STATIC_PEERS': peer.address,
            'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4',
        }

    def prefix(self) -> list[str]:
        """The command prefix that runs a program on this host."""
        return ['ip', 'netns', 'exec', self.netns]


class TwoHosts:
    """``daq`` and ``control``: two namespaces and the link between them."""

    def __init__(self, tag: str):
        subnet = 1 + os.getpid() % 250
        self.daq = Host(f'tg{tag}d', f'tg{tag}d0', f'169.254.{subnet}.1')
        self.control = Host(f'tg{tag}c', f'tg{tag}c0', f'169.254.{subnet}.2')
        self._made: list[str] = []

    def __enter__(self) -> 'TwoHosts':
        for host in (self.daq, self.control):
            subprocess.run(['ip', 'netns', 'del', host.netns], capture_output=True)  # stale
            _ip('netns', 'add', host.netns)
            self._made.append(host.netns)
        _ip('link', 'add', self.daq.device, 'type', 'veth', 'peer', 'name', self.control.device)
        for host in (self.daq, self.control):
            _ip('link', 'set', host.device, 'netns', host.netns)
            _ip('-n', host.netns, 'addr', 'add', f'{host.address}/24', 'dev', host.device)
            _ip('-n', host.netns, 'link', 'set', 'lo', 'up')
            _ip('-n', host.netns, 'link', 'set', host.device, 'up')
            _ip('-n', host.netns, 'route', 'add', '224.0.0.0/4', 'dev', host.device)
        return self

    def link(self, up: bool) -> None:
        """Bring the link up or down (on the DAQ side: a pulled cable)."""
        _ip('-n', self.daq.netns, 'link', 'set', self.daq.device, 'up' if up else 'down')

    def __exit__(self, *exc) -> None:
        for netns in self._made:
            subprocess.run(['ip', 'netns', 'del', netns], capture_output=True)
        self._made.clear()
