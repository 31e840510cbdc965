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


def test_the_kinematics_service_forward_and_inverse(ros, graph):
    """The kinematics node as a real process: FK at pressures, then IK back to them; a bad
    request is answered, and the node keeps serving."""
    from tensegrity_msgs.srv import Kinematics

    graph.launch(['kinematics', '--ros-args', '-r', f'__ns:={NS}'])
    client = ros.node.create_client(Kinematics, f'{NS}/kinematics')
    ros.wait_for_service(client, 20, 'kinematics')

    def ask(**fields):
        future = client.call_async(Kinematics.Request(**fields))
        ros.wait(future.done, 60, 'the kinematics response')
        return future.result()

    try:
        fwd = ask(structure_path='rig.yaml', pressures=[3.2e5, 3.55e5, 4.1e5, 4.7e5])
        assert fwd.success and fwd.stable and fwd.reachable, fwd.message
        assert list(fwd.node_labels[6:]) == ['A2', 'B2', 'C2'] and len(fwd.node_positions) == 9
        top = np.mean([[p.x, p.y, p.z] for p in fwd.node_positions[6:]], axis=0)
        p = fwd.top_pose.position
        np.testing.assert_allclose([p.x, p.y, p.z], top, atol=1e-12)
        nan = float('nan')
        want = [fwd.pose[0], nan, fwd.pose[2], nan, fwd.pose[4], nan]
        inv = ask(inverse=True, pose=want, mean_force=float(np.mean(fwd.muscle_forces)))
        assert inv.success and inv.reachable, inv.message
        np.testing.assert_allclose(inv.pressures, fwd.pressures, rtol=1e-4)
        bad = ask(pressures=[1e5, 1e5])
        assert not bad.success and 'expected 4 pressures' in bad.message
        assert ask(pressures=[4e5] * 4).success
    finally:
        ros.node.destroy_client(client)
