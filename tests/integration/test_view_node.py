"""The view node as a real process, beside the simulated rig and the shape node: RViz
markers coloured by force, a Foxglove WebSocket serving the scene (checked with a
WebSocket client speaking Foxglove's protocol), and nothing that can command a valve."""

from __future__ import annotations

import json
import re
import struct
import time

import numpy as np
import pytest
import websocket
from visualization_msgs.msg import MarkerArray

from tensegrity_formfind.scene import force_colours
from tensegrity_msgs.msg import StructureState
from tensegrity_tools.rig.limits import FORCE_LIMIT

NS = '/view_test'
COMMON = ['--ros-args', '-r', f'__ns:={NS}']
KINDS = {0: 'strut', 1: 'cable', 2: 'actuated'}


@pytest.fixture
def view(ros, graph):
    graph.launch(['plant', *COMMON, '-p', 'structure_file:=rig.yaml'], name='plant')
    graph.launch(['shape', *COMMON], name='shape')
    proc = graph.launch(['view', *COMMON, '-p', 'foxglove_port:=0'], name='view')
    markers: list[MarkerArray] = []
    states: list[StructureState] = []
    subs = [
        ros.node.create_subscription(MarkerArray, f'{NS}/structure/markers', markers.append, 50),
        ros.node.create_subscription(StructureState, f'{NS}/structure/state', states.append, 50),
    ]
    yield proc, markers, states
    for s in subs:
        ros.node.destroy_subscription(s)


def _stamp(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def test_markers_draw_every_member_in_the_colour_of_its_force(ros, view):
    _, markers, states = view
    ros.wait(lambda: len(markers) > 10 and len(states) > 10, 60, 'markers and shapes')
    by_stamp = {_stamp(s.header): s for s in states}
    shown = next(m for m in reversed(markers) if _stamp(m.markers[0].header) in by_stamp)
    state = by_stamp[_stamp(shown.markers[0].header)]
    colours = force_colours(state.member_force, FORCE_LIMIT)  # the default force_scale
    kinds = np.array([KINDS[k] for k in state.member_kind])
    X = np.asarray(state.node_positions).reshape(-1, 3)
    by_ns = {m.ns: m for m in shown.markers}
    assert set(by_ns) == {'strut', 'cable', 'actuated', 'nodes', 'top_plate'}
    arrows = [m for m in shown.markers if m.ns == 'top_plate']
    c = state.top_pose.position
    assert len(arrows) == 3 and all(
        [a.points[0].x, a.points[0].y, a.points[0].z] == pytest.approx([c.x, c.y, c.z])
        for a in arrows
    )
    tips = np.array([[a.points[1].x, a.points[1].y, a.points[1].z] for a in arrows])
    tips -= [c.x, c.y, c.z]
    assert tips @ tips.T == pytest.approx(0.01 * np.eye(3), abs=1e-9)  # 0.1 m, orthogonal
    for kind, marker in by_ns.items():
        if kind in ('nodes', 'top_plate'):
            if kind == 'nodes':
                assert len(marker.points) == X.shape[0]
            continue
        members = np.flatnonzero(kinds == kind)
        assert len(marker.points) == len(marker.colors) == 2 * members.size
        got = np.array([[c.r, c.g, c.b, c.a] for c in marker.colors])
        assert got == pytest.approx(np.repeat(colours[members], 2, axis=0), abs=1e-6)
        p = marker.points[0]
        assert [p.x, p.y, p.z] == pytest.approx(X[state.member_start[members[0]]].tolist())
    # A view only: the node publishes nothing that can move a valve.
    topics = {name for name, _ in ros.node.get_publisher_names_and_types_by_node('view', NS)}
    assert topics <= {f'{NS}/structure/markers', '/diagnostics', '/rosout', '/parameter_events'}


def _foxglove_port(proc, timeout: float = 30.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = re.search(r'Foxglove on ws://127\.0\.0\.1:(\d+)', proc.log())
        if found:
            return int(found.group(1))
        time.sleep(0.1)
    raise AssertionError(f'no Foxglove port in the log: {proc.log()[-2000:]}')


def test_the_foxglove_server_streams_the_scene_and_offers_nothing_to_command(ros, view):
    proc, markers, _ = view
    port = _foxglove_port(proc)
    ros.wait(lambda: len(markers) > 2, 60, 'the first shapes')
    ws = websocket.create_connection(
        f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'], timeout=10
    )
    try:
        info, channels = None, {}
        deadline = time.monotonic() + 10
        while (info is None or '/structure/scene' not in channels) and time.monotonic() < deadline:
            msg = json.loads(ws.recv())
            if msg['op'] == 'serverInfo':
                info = msg
            elif msg['op'] == 'advertise':
                channels.update({c['topic']: c for c in msg['channels']})
        assert info is not None and info.get('capabilities', []) == []
        assert {'/structure/scene', '/structure/muscles', '/controller/state'} <= set(channels)
        assert channels['/structure/scene']['schemaName'] == 'foxglove.SceneUpdate'
        subscriptions = [
            {'id': 7, 'channelId': channels['/structure/scene']['id']},
            {'id': 8, 'channelId': channels['/structure/muscles']['id']},
        ]
        ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subscriptions}))
        frames, muscles = 0, None
        deadline = time.monotonic() + 10
        while (frames < 3 or muscles is None) and time.monotonic() < deadline:
            data = ws.recv()
            if isinstance(data, bytes) and data[0] == 1:  # a message for a subscription
                sub_id, _log_time = struct.unpack_from('<IQ', data, 1)
                if sub_id == 7:
                    assert len(data) > 13 + 100  # a scene with the members in it
                    frames += 1
                else:
                    muscles = json.loads(data[13:])
        assert frames == 3
        assert len(muscles['pressure_pa']) == 4 and muscles['stable'] is True
    finally:
        ws.close()


def test_a_foxglove_client_finds_every_node_and_colour_of_the_plants_own_structure(ros, graph):
    """The view fed the plant's own structure (remapped): the scene decoded with Foxglove's
    protobuf schemas has every node where the plant's message has it (1e-9 m: doubles end
    to end) and every member in its colour on the documented scale."""
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    graph.launch(['plant', *COMMON, '-p', 'structure_file:=rig.yaml'], name='plant')
    remap = ['-r', f'{NS}/structure/state:={NS}/plant/structure_state']
    proc = graph.launch(['view', *COMMON, *remap, '-p', 'foxglove_port:=0'], name='view')
    truth: dict[int, StructureState] = {}
    sub = ros.node.create_subscription(
        StructureState,
        f'{NS}/plant/structure_state',
        lambda m: truth.__setitem__(_stamp(m.header), m),
        100,
    )
    try:
        ros.wait(lambda: len(truth) > 5, 60, "the plant's structure")
        ws = _connect(_foxglove_port(proc))
        try:
            channels = _advertised(ws, '/structure/scene')
            ws.send(
                json.dumps(
                    {
                        'op': 'subscribe',
                        'subscriptions': [
                            {'id': 1, 'channelId': channels['/structure/scene']['id']}
                        ],
                    }
                )
            )
            scenes = [SceneUpdate.FromString(_payload(ws, 1)) for _ in range(5)]
        finally:
            ws.close()
        ros.spin_for(0.3)  # the plant's messages of those stamps
    finally:
        ros.node.destroy_subscription(sub)
    checked = 0
    for scene in scenes:
        entity = scene.entities[0]
        stamp = entity.timestamp.seconds * 1_000_000_000 + entity.timestamp.nanos
        plant = truth[stamp]
        X = np.asarray(plant.node_positions).reshape(-1, 3)
        shown = np.array(
            [[s.pose.position.x, s.pose.position.y, s.pose.position.z] for s in entity.spheres]
        )
        assert np.abs(shown - X).max() < 1e-9
        c = plant.top_pose.position
        assert len(entity.arrows) == 3
        for arrow in entity.arrows:
            p = arrow.pose.position
            assert [p.x, p.y, p.z] == pytest.approx([c.x, c.y, c.z], abs=1e-9)
        colours = force_colours(plant.member_force, FORCE_LIMIT)
        kinds = np.array([KINDS[k] for k in plant.member_kind])
        for line, kind in zip(entity.lines, ('strut', 'cable', 'actuated')):
            members = np.flatnonzero(kinds == kind)
            got = np.array([[c.r, c.g, c.b, c.a] for c in line.colors])
            assert got == pytest.approx(np.repeat(colours[members], 2, axis=0), abs=1e-9)
            ends = np.array([[p.x, p.y, p.z] for p in line.points])
            assert np.abs(ends[0::2] - X[np.asarray(plant.member_start)[members]]).max() < 1e-9
        checked += 1
    assert checked == 5


def test_a_client_that_drops_its_connection_leaves_the_view_and_the_graph_running(ros, view):
    """A client subscribes, then vanishes without a close frame (its socket shut): the
    view keeps drawing, the plant keeps sampling, and a new client is served."""
    import socket

    proc, markers, states = view
    port = _foxglove_port(proc)
    ros.wait(lambda: len(markers) > 2 and len(states) > 2, 60, 'the first shapes')
    ws = _connect(port)
    channels = _advertised(ws, '/structure/scene')
    scene = {'id': 3, 'channelId': channels['/structure/scene']['id']}
    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [scene]}))
    _payload(ws, 3)
    ws.sock.shutdown(socket.SHUT_RDWR)  # gone mid-stream, no goodbye
    ws.sock.close()
    before = (len(markers), len(states))
    ros.spin_for(2.0)
    assert len(markers) >= before[0] + 40 and len(states) >= before[1] + 40  # 25 Hz on
    again = _connect(port)
    try:
        channels = _advertised(again, '/structure/scene')
        scene['channelId'] = channels['/structure/scene']['id']
        again.send(json.dumps({'op': 'subscribe', 'subscriptions': [scene]}))
        assert len(_payload(again, 3)) > 100
    finally:
        again.close()
    assert proc.popen.poll() is None and 'Traceback' not in proc.log()


def _connect(port: int):
    return websocket.create_connection(
        f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'], timeout=10
    )


def _advertised(ws, topic: str) -> dict:
    """Channels advertised until ``topic`` is among them (JSON ops of the protocol)."""
    channels: dict = {}
    deadline = time.monotonic() + 10
    while topic not in channels:
        assert time.monotonic() < deadline, f'{topic} never advertised: {list(channels)}'
        msg = ws.recv()
        if isinstance(msg, str):
            op = json.loads(msg)
            if op['op'] == 'advertise':
                channels.update({c['topic']: c for c in op['channels']})
    return channels


def _payload(ws, subscription: int) -> bytes:
    """The next message of ``subscription``: opcode 1, u32 id, u64 time, payload."""
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        data = ws.recv()
        if isinstance(data, bytes) and data[0] == 1:
            sub_id, _ = struct.unpack_from('<IQ', data, 1)
            if sub_id == subscription:
                return data[13:]
    raise AssertionError(f'no message of subscription {subscription} within 10 s')


def test_foxglove_s_own_client_library_reads_the_scene(ros, view, repo):
    """@foxglove/ws-protocol (Foxglove's TypeScript client, as the app connects; Node.js,
    tests/foxglove_client, installed by scripts/setup.sh): it gets the server's info (no
    capability: nothing to command), the channels with their schemas, five messages of the
    scene and of the muscles, and a scene that Foxglove's protobuf schema decodes into the
    structure's members."""
    import base64
    import shutil
    import subprocess

    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    client = repo / 'tests' / 'foxglove_client'
    node = shutil.which('node')
    assert node and (client / 'node_modules' / '@foxglove' / 'ws-protocol').is_dir(), (
        "Foxglove's client is not installed: scripts/setup.sh installs it (needs Node.js, npm)"
    )
    proc, markers, states = view
    port = _foxglove_port(proc)
    # (the shapes themselves too: this test's subscriptions match the nodes one by one)
    ros.wait(lambda: len(markers) > 2 and len(states) > 0, 60, 'the first shapes')
    out = subprocess.run(
        [node, str(client / 'check_server.mjs'), str(port), '5', '20']
        + ['/structure/scene', '/structure/muscles'],
        capture_output=True,
        text=True,
        timeout=40,
        cwd=client,
    )
    assert out.returncode == 0, (out.stdout[-2000:], out.stderr[-2000:])
    report = json.loads(out.stdout)
    assert report['serverInfo']['capabilities'] == []
    channels = report['channels']
    assert channels['/structure/scene'] == {
        'encoding': 'protobuf',
        'schemaName': 'foxglove.SceneUpdate',
        'schemaEncoding': 'protobuf',
    }
    assert channels['/structure/muscles']['encoding'] == 'json'
    assert report['counts']['/structure/scene'] >= 5
    scene = SceneUpdate.FromString(base64.b64decode(report['first']['/structure/scene']))
    lines = [line for entity in scene.entities for line in entity.lines]
    members = len(states[-1].member_kind)
    assert sum(len(line.points) for line in lines) == 2 * members  # every member drawn
    muscles = json.loads(base64.b64decode(report['first']['/structure/muscles']))
    assert len(muscles['pressure_pa']) == 4


def test_the_ghost_is_the_shape_the_demands_hold_and_the_rig_comes_to_it(ros, graph, repo):
    """A bend demand to the real controller on the plant: the view draws the demands'
    target (markers ns ``target``) as the equilibrium that meets them, computed again here
    (to 1e-7 m: two solves from different starts). The plant settles onto it within the
    dead band's reach; and the same solve at the controller's *feedback* is the plant's
    shape (the statics are the plant's model at rest)."""
    from tensegrity_control.law.transforms import rig_transforms
    from tensegrity_msgs.msg import ControllerState, Demand
    from tensegrity_pneumatics.kinematics import ActuatedStatics

    ns = f'{NS}_ghost'
    common = ['--ros-args', '-r', f'__ns:={ns}']
    graph.launch(['plant', *common, '-p', 'structure_file:=rig.yaml'], name='plant')
    graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + ['-p', 'force_lookup:=true'],
        name='controller',
    )
    graph.launch(['view', *common, '-p', 'foxglove:=false'], name='view')
    markers: list[MarkerArray] = []
    truth: list[StructureState] = []
    controller: list[ControllerState] = []
    subs = [
        ros.node.create_subscription(MarkerArray, f'{ns}/structure/markers', markers.append, 10),
        ros.node.create_subscription(
            StructureState, f'{ns}/plant/structure_state', truth.append, 10
        ),
        ros.node.create_subscription(
            ControllerState, f'{ns}/controller/state', controller.append, 10
        ),
    ]
    pub = ros.node.create_publisher(StructureState, f'{ns}/structure/state', 10)
    demand = ros.node.create_publisher(Demand, f'{ns}/demand', 10)
    position, force = [0.008, 0.0, 0.0], [200.0]
    try:
        ros.wait(lambda: demand.get_subscription_count() > 0, 30, 'the controller')
        demand.publish(Demand(position=position, force=force))
        ros.spin_for(6.0)  # the bend and its settle (about 2 s)
        # The plant's own shape, fed to the view as the shape node would.
        ros.wait(lambda: truth, 10, "the plant's structure")
        settled, held = truth[-1], controller[-1]
        markers.clear()
        ros.send_until(
            lambda: pub.publish(settled),
            lambda: any(_ns_markers(m, 'target') for m in markers),
            20,
            'markers with the ghost',
        )
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)
        ros.node.destroy_publisher(pub)
        ros.node.destroy_publisher(demand)
    shown = next(m for m in markers if _ns_markers(m, 'target'))
    ghost = np.array([[p.x, p.y, p.z] for p in _ns_markers(shown, 'target')[0].points])
    statics = ActuatedStatics.from_files('rig.yaml')
    t = rig_transforms()
    expected = statics.holding(t.P, t.Q, position, force)
    assert expected.reachable
    X = expected.equilibrium.positions
    assert ghost == pytest.approx(X[statics.model.conn].reshape(-1, 3), abs=1e-7)
    plant = np.asarray(settled.node_positions).reshape(-1, 3)
    moved = np.abs(X - statics.neutral).max()
    assert moved > 0.01  # the ghost moved: the demand is a bend
    # Within the dead band: each muscle within B = 0.4 mm of its demand, and a node moves
    # about 3.7 mm a muscle's mm on the rig (14.7 mm for this bend's 4 mm a muscle).
    assert np.abs(plant - X).max() < 0.4e-3 * 3.7  # 0.3-1.3 mm measured
    at_feedback = statics.holding(t.P, t.Q, held.position_feedback, held.force_feedback)
    assert not held.holding and at_feedback.reachable
    # The feedback is the sensors' (one ADC step 7.6 um a muscle: half of it x 3.7 is
    # 14 um at a node): 0.07-2.8 um measured.
    assert np.abs(plant - at_feedback.equilibrium.positions).max() < 3e-5
    arrows = _ns_markers(shown, 'target_plate')
    assert len(arrows) == 3 and all(a.color.a == pytest.approx(0.4) for a in arrows)


def _ns_markers(array: MarkerArray, ns: str) -> list:
    return [m for m in array.markers if m.ns == ns]
