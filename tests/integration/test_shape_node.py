"""The shape node as a real process: the simulated rig's shape at rest from its sensors,
decimated by the sample stamps; bad samples reported while it keeps going; it commands
nothing."""

from __future__ import annotations

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_msgs.msg import MuscleSensors, StructureState

NS = '/shape_test'
COMMON = ['--ros-args', '-r', f'__ns:={NS}']

# The plant's sensors are quantised to the ADC's LSB (20 V / 2^16 = 0.3 mV): on the
# draw-wire's 125 mm over 10 V that is 4 um of displacement, and the pressure's LSB moves a
# muscle's solved length by well under that. At rest the solved lengths are the sensed ones
# to within 0.02 mm.
AT_REST = 2e-5  # [m]


@pytest.fixture
def states(ros):
    got: list[StructureState] = []
    sub = ros.node.create_subscription(StructureState, f'{NS}/structure/state', got.append, 100)
    yield got
    ros.node.destroy_subscription(sub)


def test_the_simulated_rigs_shape_at_rest_from_its_sensors(ros, graph, states):
    graph.launch(['plant', *COMMON, '-p', 'structure_file:=rig.yaml'], name='plant')
    graph.launch(['shape', *COMMON], name='shape')
    truth: list[StructureState] = []
    sub = ros.node.create_subscription(
        StructureState, f'{NS}/plant/structure_state', truth.append, 100
    )
    try:
        ros.wait(
            lambda: len(states) > 75 and len(truth) > 20, 60, '75 shapes and 21 of the plant\'s'
        )
    finally:
        ros.node.destroy_subscription(sub)
    structure = Structure.load(resolve_structure('rig.yaml'))
    last = states[-1]
    n, m = structure.num_nodes, structure.num_members
    assert len(last.node_positions) == 3 * n and list(last.node_labels) == structure.node_labels
    assert len(last.member_force) == m and list(last.member_start) == list(
        structure.connectivity[:, 0]
    )
    assert sorted(set(last.member_kind)) == [0, 1, 2] and list(last.member_kind).count(2) == 4
    # One shape per 40 ms of sample stamps (every 4th of the plant's 100 Hz samples).
    stamps = np.array([_t(s) for s in states])
    assert np.median(np.diff(stamps[-40:])) == pytest.approx(0.04, abs=1e-4)
    # The valves held (no controller): the rig at rest, its solved lengths the sensed ones.
    assert np.abs(last.muscle_displacement_error).max() < AT_REST
    assert last.stable
    # The plant's own structure (every 4th sample too) is the solved one, at rest.
    plant = truth[-1]
    assert np.median(np.diff([_t(m) for m in truth[-20:]])) == pytest.approx(0.04, abs=1e-4)
    X, Xp = (np.asarray(m.node_positions).reshape(-1, 3) for m in (last, plant))
    assert np.abs(X - Xp).max() < AT_REST
    # The pressure's LSB (0.3 mV at 1 V/bar: 30 Pa) moves a muscle's force by about
    # 0.06 N (2 mN/Pa): the members' forces agree within 0.5 N.
    assert last.member_force == pytest.approx(plant.member_force, abs=0.5)  # [N]
    assert np.isnan(plant.muscle_displacement_error).all()  # nothing measured
    top = [_position(m.top_pose) for m in (last, plant)]
    assert top[0] == pytest.approx(top[1], abs=AT_REST)  # the top plate where the plant has it
    # A view only: the node publishes nothing that can move a valve.
    topics = {name for name, _ in ros.node.get_publisher_names_and_types_by_node('shape', NS)}
    assert topics <= {f'{NS}/structure/state', '/diagnostics', '/rosout', '/parameter_events'}


def _position(pose) -> list[float]:
    return [pose.position.x, pose.position.y, pose.position.z]


def _t(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def _sample(stamp_ms: int, pressure, status=(0,) * 8) -> MuscleSensors:
    m = MuscleSensors(
        pressure=list(pressure),
        displacement=[0.0] * 4,
        voltage=[0.0] * 8,
        channel_status=list(status),
    )
    m.header.stamp.sec, m.header.stamp.nanosec = 10, stamp_ms * 1_000_000
    return m


def test_bad_samples_are_reported_and_the_node_keeps_going(ros, graph, states):
    graph.launch(['shape', *COMMON], name='shape')
    diags: list[DiagnosticArray] = []
    sub = ros.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 100)
    pub = ros.node.create_publisher(MuscleSensors, f'{NS}/muscle/sensors', 100)
    try:
        _bad_then_good(ros, pub, states, diags)
    finally:
        ros.node.destroy_publisher(pub)
        ros.node.destroy_subscription(sub)


def _bad_then_good(ros, pub, states, diags) -> None:
    good = [2e5] * 4
    ros.send_until(lambda: pub.publish(_sample(0, good)), lambda: bool(states), 30, 'a shape')

    def shape_status():
        return [st for d in diags for st in d.status if st.name.endswith(f'{NS}/shape: shape')]

    # A pressure channel at fault, then a NaN pressure: no shape, an error each time.
    pub.publish(_sample(100, good, status=(0, 2, 0, 0, 0, 0, 0, 0)))
    ros.wait(
        lambda: any(
            st.level == DiagnosticStatus.ERROR
            and 'pressure channel fault on muscle(s) [1]' in st.message
            for st in shape_status()
        ),
        10,
        'the channel fault on /diagnostics',
    )
    pub.publish(_sample(200, [2e5, float('nan'), 2e5, 2e5]))
    ros.wait(
        lambda: any('finite pressures' in st.message for st in shape_status()),
        10,
        'the NaN pressure on /diagnostics',
    )
    count = len(states)
    pub.publish(_sample(300, [2.5e5] * 4))
    ros.wait(lambda: len(states) > count, 10, 'a shape after the bad samples')
    assert states[-1].muscle_pressure == pytest.approx([2.5e5] * 4)
    assert all(s.header.stamp.nanosec in (0, 300_000_000) for s in states)
