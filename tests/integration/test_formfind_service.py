"""The form_find service node as a real process, on the shipped structures."""

from __future__ import annotations

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile
from visualization_msgs.msg import MarkerArray

from tensegrity_formfind.structure_library import STRUCTURES_DIR
from tensegrity_msgs.srv import FormFind

NS = '/ff_test'


@pytest.fixture
def service(ros, graph):
    graph.launch(['formfind_service', '--ros-args', '-r', f'__ns:={NS}'])
    client = ros.node.create_client(FormFind, f'{NS}/form_find')
    ros.wait_for_service(client, 20, 'form_find')
    yield client
    ros.node.destroy_client(client)


def call(ros, client, **fields):
    future = client.call_async(FormFind.Request(**fields))
    ros.wait(future.done, 60, 'the form_find response')
    return future.result()


def test_rig_neutral_and_markers(ros, service, repo):
    got = []
    qos = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    sub = ros.node.create_subscription(MarkerArray, f'{NS}/form_find/markers', got.append, qos)
    try:
        reply = call(ros, service, structure_path='rig.yaml')
        assert reply.success and reply.stable, reply.message
        assert len(reply.node_positions) == 9 and len(reply.member_forces) == 23
        forces = dict(zip(reply.member_labels, reply.member_forces))
        assert forces['A0C1'] > 0 and forces['A1B1'] < 0
        assert list(reply.stiffness_eigenvalues) == sorted(reply.stiffness_eigenvalues)
        ros.wait(lambda: got, 10, 'the marker array')
        assert len(got[-1].markers[0].points) == 2 * 23
    finally:
        ros.node.destroy_subscription(sub)


def test_actuation_and_bad_requests(ros, service, repo):
    path = str(STRUCTURES_DIR / 'thesis_example.yaml')
    neutral = call(ros, service, structure_path=path)
    bend = call(
        ros,
        service,
        structure_path=path,
        actuate_members=['A1C2', 'B1C2', 'C1A2', 'C1B2'],
        actuate_fractions=[-0.148, -0.148, 0.202, 0.202],
        max_iterations=500,
    )
    assert neutral.success and bend.success
    assert max(abs(f) for f in bend.member_forces) > max(abs(f) for f in neutral.member_forces)
    bad = call(
        ros, service, structure_path=path, actuate_members=['nope'], actuate_fractions=[0.1]
    )
    assert not bad.success and 'nope' in bad.message
    missing = call(ros, service, structure_path='/no/such/file.yaml')
    assert not missing.success and 'not found' in missing.message
    unknown = call(ros, service, structure_path='no_such_structure.yaml')
    assert not unknown.success and 'tried:' in unknown.message
    assert str(STRUCTURES_DIR / 'no_such_structure.yaml') in unknown.message
    few = call(ros, service, structure_path=path, max_iterations=1)
    assert not few.success and 'not converged' in few.message and np.isfinite(few.residual)
    again = call(ros, service, structure_path=path)
    assert again.success
