"""Every custom message and the form_find service cross a real process boundary.

The test process publishes each message type; ``tensegrity-topic echo`` (another process)
receives it and prints JSON, which must carry every field value. The other way round,
``tensegrity-topic pub`` publishes a Demand that this process receives.
"""

from __future__ import annotations

import json
import subprocess
import time

import pytest
from geometry_msgs.msg import Vector3

from tensegrity_formfind.structure_library import STRUCTURES_DIR
from tensegrity_msgs.msg import ControllerState, Demand, MuscleForces, MuscleSensors, ValveCommand
from tensegrity_msgs.srv import FormFind
from tensegrity_tools.messages import message_to_data

NAN_FREE_SAMPLES = {
    MuscleSensors: dict(
        pressure=[2.0e5, 2.1e5, 1.9e5, 2.05e5],
        displacement=[0.001, -0.002, 0.0005, 0.0],
        voltage=[2.0, 2.1, 1.9, 2.05, 5.0, 4.9, 5.1, 5.0],
        channel_status=[0, 0, 1, 0, 0, 2, 0, 3],
    ),
    MuscleForces: dict(force=[250.0, 260.5, 0.0, 199.25], flag=[0, 1, 2, 0]),
    Demand: dict(position=[0.01, -0.005, 0.002], force=[200.0]),
    ValveCommand: dict(command=[1, 0, -1, 0]),
    ControllerState: dict(
        position_demand=[0.01, 0.0, 0.0],
        force_demand=[200.0],
        position_feedback=[0.009, 0.0001, -0.0002],
        force_feedback=[198.0],
        position_error=[0.001, -0.0001, 0.0002],
        force_error=[2.0],
        actuator_position_error=[0.0005, 0.0004, -0.0005, -0.0004],
        actuator_force_error=[2.0, 2.0, 2.0, 2.0],
        uc=[1, 0, -1, 0],
        ud=[0, 0, 0, 0],
        u=[1, 0, -1, 0],
        holding=True,
        hold_reason='test',
    ),
}


def _build(cls, fields, stamp_sec):
    msg = cls()
    for key, value in fields.items():
        setattr(msg, key, value)
    msg.header.stamp.sec = stamp_sec
    msg.header.stamp.nanosec = 123456789
    msg.header.frame_id = 'rig'
    return msg


@pytest.mark.parametrize('cls', list(NAN_FREE_SAMPLES), ids=lambda c: c.__name__)
def test_message_reaches_another_process(ros, graph, cls):
    topic = f'/tensegrity_test/{cls.__name__.lower()}'
    echo = graph.launch(
        [
            'tensegrity-topic',
            'echo',
            topic,
            '--type',
            f'tensegrity_msgs/msg/{cls.__name__}',
            '--count',
            '1',
            '--json',
            '--timeout',
            '30',
        ],
        name=f'echo_{cls.__name__}',
    )
    pub = ros.node.create_publisher(cls, topic, 10)
    try:
        ros.wait(lambda: pub.get_subscription_count() > 0, 20, f'echo subscribed to {topic}')
        sent = _build(cls, NAN_FREE_SAMPLES[cls], stamp_sec=1700)
        pub.publish(sent)
        echo.popen.wait(timeout=20)
        lines = [ln for ln in echo.log().splitlines() if ln.startswith('{')]
        assert lines, f'no message printed; log:\n{echo.log()}'
        got = json.loads(lines[0])
        expected = message_to_data(sent)
        assert got == expected
        assert got['header']['stamp'] == {'sec': 1700, 'nanosec': 123456789}
    finally:
        ros.node.destroy_publisher(pub)


def test_cli_publishes_demand_to_this_process(ros, graph):
    topic = '/tensegrity_test/demand_in'
    received = []
    sub = ros.node.create_subscription(Demand, topic, received.append, 10)
    try:
        graph.launch(
            [
                'tensegrity-topic',
                'pub',
                topic,
                'tensegrity_msgs/msg/Demand',
                '{position: [0.01, 0.0, -0.002], force: [200.0]}',
            ],
            name='pub_demand',
        )
        ros.wait(lambda: received, 30, 'a Demand from tensegrity-topic pub')
        assert list(received[0].position) == [0.01, 0.0, -0.002]
        assert list(received[0].force) == [200.0]
    finally:
        ros.node.destroy_subscription(sub)


STRUCTURE = (STRUCTURES_DIR / 'snelson_x.yaml').read_text()


def test_form_find_service_across_processes(ros, graph):
    graph.launch(['formfind_service', '--ros-args', '-r', '__ns:=/tensegrity_test'])
    client = ros.node.create_client(FormFind, '/tensegrity_test/form_find')
    try:
        ros.wait_for_service(client, 20, 'the form_find service')
        good = FormFind.Request(structure_yaml=STRUCTURE)
        future = client.call_async(good)
        ros.wait(future.done, 20, 'the form_find response')
        reply = future.result()
        assert reply.success and reply.stable, reply.message
        assert list(reply.node_labels) == ['a', 'b', 'c', 'd']
        assert reply.member_forces[0] < 0 < reply.member_forces[2]

        bad = FormFind.Request(structure_yaml=STRUCTURE, load_nodes=['a'], loads=[])
        future = client.call_async(bad)
        ros.wait(future.done, 20, 'the form_find response to a bad request')
        assert not future.result().success
        assert 'load_nodes' in future.result().message

        # A resultant load on a structure without supports: the automatic support would
        # carry it, so it is refused with the reason.
        future = client.call_async(
            FormFind.Request(structure_yaml=STRUCTURE, load_nodes=['b'], loads=[Vector3(x=0.01)])
        )
        ros.wait(future.done, 20, 'the response to an unbalanced load')
        assert not future.result().success and 'resultant' in future.result().message

        # The node keeps serving after bad requests: a balanced pair of loads.
        future = client.call_async(
            FormFind.Request(
                structure_yaml=STRUCTURE,
                load_nodes=['a', 'b'],
                loads=[Vector3(x=0.01), Vector3(x=-0.01)],
            )
        )
        ros.wait(future.done, 20, 'a response after the bad request')
        assert future.result().success, future.result().message
    finally:
        ros.node.destroy_client(client)


def test_processes_are_torn_down(graph):
    proc = graph.launch(['formfind_service'], name='teardown_probe')
    time.sleep(0.5)
    assert proc.running()
    code = proc.stop()
    assert code is not None and not proc.running()
    out = subprocess.run(['pgrep', '-g', str(proc.pid)], capture_output=True, text=True)
    assert out.stdout.strip() == ''
