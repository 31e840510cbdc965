"""Shared fixtures. The ROS ones (``ros``, ``graph``) start real processes over real DDS."""

from __future__ import annotations

import itertools
import os
from pathlib import Path

import pytest
from ros_harness import Graph, RosSession, unique_domain_id

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / 'shared'

# Every process of a test, and this process, on one domain, on this host only. Each test
# takes the next domain: Fast DDS's shared-memory port numbers are per domain, so the
# ports a SIGKILLed process left behind can never be taken by a later test's processes
# (a process that takes such a port never receives from its peers: eProsima/Fast-DDS#4728).
_DOMAINS = (1 + (unique_domain_id() + k) % 200 for k in itertools.count())
INTEGRATION = Path(__file__).parent / 'integration'


def pytest_collection_modifyitems(config, items):
    """Mark every test under tests/integration ``integration`` (-m 'not integration')."""
    for item in items:
        if INTEGRATION in Path(str(item.fspath)).parents:
            item.add_marker(pytest.mark.integration)


@pytest.fixture(scope='session', autouse=True)
def ros_environment():
    """Every process of the run on this host only, Fast DDS unless chosen otherwise; the
    environment is restored after the run."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv('ROS_DOMAIN_ID', str(next(_DOMAINS)))
        mp.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        mp.setenv('RMW_IMPLEMENTATION', os.environ.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp'))
        yield


@pytest.fixture(scope='session')
def repo() -> Path:
    return REPO


@pytest.fixture(scope='session')
def shared_reference() -> Path:
    path = SHARED / 'reference'
    if not path.is_dir():
        raise RuntimeError(f'{path} not found: the tests need ../shared/reference')
    return path


@pytest.fixture
def ros_domain(monkeypatch) -> int:
    """This test's ROS_DOMAIN_ID (set in the environment the nodes inherit)."""
    domain = next(_DOMAINS)
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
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
