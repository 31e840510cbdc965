"""Shared fixtures. The ROS ones (``ros``, ``graph``) start real processes over real DDS."""
from __future__ import annotations

import itertools
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from ros_harness import Graph, unique_domain_id, wait_until  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / 'shared'

# Every process of a test, and this process, on one domain, on this host only. Each test
# takes the next domain: Fast DDS's shared-memory port numbers are per domain, so the
# ports a SIGKILLed process left behind can never be taken by a later test's processes
# (a process that takes such a port never receives from its peers: eProsima/Fast-DDS#4728).
_DOMAINS = (1 + (unique_domain_id() + k) % 200 for k in itertools.count())
os.environ['ROS_DOMAIN_ID'] = str(next(_DOMAINS))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')


@pytest.fixture(scope='session')
def repo() -> Path:
    return REPO


@pytest.fixture(scope='session')
def shared_reference() -> Path:
    path = SHARED / 'reference'
    if not path.is_dir():
        raise RuntimeError(f'{path} not found: the tests need ../shared/reference')
    return path


class RosSession:
    """An rclpy node in the test process, with helpers that spin it while waiting."""

    def __init__(self, domain_id: int):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        rclpy.init(domain_id=domain_id)
        self.rclpy = rclpy
        self.node = rclpy.create_node('pytest_probe')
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
        self.wait(lambda: self.node.count_publishers(topic) > 0, timeout, f'a publisher on {topic}')

    def wait_for_service(self, client, timeout: float = 15.0, what: str = 'the service') -> None:
        """Wait until ``client``'s service is ready, then a little longer: ready means the
        request can reach the server, not yet that its reply can come back (DDS matches
        each direction on its own; a reply sent too early is dropped by the server with
        "failed to send response (timeout)")."""
        self.wait(client.service_is_ready, timeout, what)
        self.spin_for(1.0)

    def wait_for_subscriber(self, topic: str, timeout: float = 15.0) -> None:
        self.wait(lambda: self.node.count_subscribers(topic) > 0, timeout,
                  f'a subscriber on {topic}')

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown()


@pytest.fixture
def ros_domain() -> int:
    """This test's ROS_DOMAIN_ID (set in the environment the nodes inherit)."""
    domain = next(_DOMAINS)
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    return domain


@pytest.fixture
def ros(ros_domain):
    # A participant per test, on the test's own domain. Fast DDS 2.14's shared-memory
    # transport keeps, in a long-lived participant, the port of a peer that was
    # SIGKILLed (eProsima/Fast-DDS#4728).
    session = RosSession(ros_domain)
    yield session
    session.close()


@pytest.fixture
def graph(tmp_path, ros_domain):
    """Launch node processes for one test; all are stopped (and checked gone) afterwards."""
    g = Graph(tmp_path, dict(os.environ))
    yield g
    leftovers = g.shutdown()
    assert not leftovers, f'processes left running: {leftovers}'
