"""The force lookup node as a real process: one output per input, stamps, flags."""

from __future__ import annotations

import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.qos import HistoryPolicy, QoSProfile

from tensegrity_msgs.msg import MuscleForces, MuscleSensors
from tensegrity_pneumatics.force_table import default_table

NS = '/lookup_test'


@pytest.fixture
def lookup(ros, graph):
    yield from _lookup(ros, graph)


def _lookup(ros, graph, *params: str):
    """The node started (with ``-p`` ``params``), a publisher, what it outputs, /diagnostics."""
    args = [x for p in params for x in ('-p', p)]
    graph.launch(['force_lookup', '--ros-args', '-r', f'__ns:={NS}', *args])
    qos = QoSProfile(depth=2000, history=HistoryPolicy.KEEP_ALL)
    pub = ros.node.create_publisher(MuscleSensors, f'{NS}/muscle/sensors', qos)
    got: list[MuscleForces] = []
    diags: list[DiagnosticArray] = []
    subs = [
        ros.node.create_subscription(MuscleForces, f'{NS}/muscle/forces', got.append, qos),
        ros.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 100),
    ]
    ros.wait(lambda: pub.get_subscription_count() > 0, 20, 'force_lookup subscribed')
    ros.wait_for_publisher(f'{NS}/muscle/forces')
    _prove_path(ros, pub, got)
    yield pub, got, diags
    ros.node.destroy_publisher(pub)
    for s in subs:
        ros.node.destroy_subscription(s)


def _prove_path(ros, pub, got: list) -> None:
    """Publish probe samples until one is answered, then forget them."""
    probe = _sample(0)
    probe.header.stamp.sec = 1
    ros.send_until(
        lambda: pub.publish(probe), lambda: bool(got), 20, 'force_lookup to answer a probe sample'
    )
    ros.spin_for(0.3)
    got.clear()


def _sample(i, pressure=(3e5,) * 4, displacement=(0.0,) * 4, period_ms=1):
    """Sample ``i``, stamped 100 s + ``i * period_ms`` ms."""
    msg = MuscleSensors(
        pressure=list(pressure),
        displacement=list(displacement),
        voltage=[3.0] * 4 + [5.0] * 4,
        channel_status=[0] * 8,
    )
    ms = i * period_ms
    msg.header.stamp.sec = 100 + ms // 1000
    msg.header.stamp.nanosec = (ms % 1000) * 1_000_000
    return msg


def _lookup_counts(diags, counter: str) -> list[int]:
    """The force lookup's ``counter`` on /diagnostics, in the order received."""
    return [
        int(kv.value)
        for d in diags
        for st in d.status
        if st.name.endswith(f'{NS}/force_lookup: lookup')
        for kv in st.values
        if kv.key == counter
    ]


@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_one_output_per_input_with_stamps(ros, lookup, rate):
    pub, got, diags = lookup
    n = 300 if rate == 100.0 else 1000
    start = time.monotonic()
    for i in range(n):
        pub.publish(_sample(i, pressure=(3e5 + i, 3e5, 3e5, 3e5)))
        while time.monotonic() < start + (i + 1) / rate:
            ros.spin(0.0005)
    ros.wait(lambda: len(got) >= n, 20, f'{n} force messages (got {len(got)} so far)')
    ros.spin_for(0.2)
    assert len(got) == n
    stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in got]
    assert stamps == [(100 + i // 1000, (i % 1000) * 1_000_000) for i in range(n)]
    table = default_table()
    expected = table.lookup(3e5 + n - 1, 0.125).force
    assert got[-1].force[0] == pytest.approx(float(expected))
    assert list(got[-1].flag) == [0, 0, 0, 0]
    # and /diagnostics counts them (the probes of the fixture too)
    ros.spin_for(1.2)
    counts = _lookup_counts(diags, 'samples')
    assert counts and counts[-1] >= n


def test_invalid_input_flagged_never_a_force(ros, lookup):
    pub, got, diags = lookup
    ros.wait(lambda: diags, 5, 'the first /diagnostics message')
    bad_channel = _sample(5)
    bad_channel.channel_status = [0, 0, 0, 0, 0, 0, 1, 0]
    bad_channel_again, short_status = _sample(7), _sample(8)
    bad_channel_again.channel_status = [0, 0, 0, 0, 0, 0, 1, 0]
    short_status.channel_status = [0] * 4
    samples = [
        _sample(1, pressure=(float('nan'), 3e5, 3e5, 3e5)),
        _sample(2, pressure=(3e5, 3e5, 3e5)),  # wrong length
        _sample(3, displacement=(0.0, 0.5, 0.0, 0.0)),  # far outside the sensor
        _sample(4, displacement=(-0.04, 0.0, 0.0, 0.0)),  # stretched: clamped
        bad_channel,
        _sample(6),  # and it keeps working
        bad_channel_again,
        short_status,  # no channel named faulty: muscle 3's fault of sample 7 is gone
    ]
    for k, msg in enumerate(samples, 1):  # one at a time, as a DAQ sends them (a burst
        pub.publish(msg)  # would be superseded but for its newest)
        ros.wait(lambda k=k: len(got) >= k, 10, f'output {k}')
    by_stamp = {m.header.stamp.nanosec // 1_000_000: m for m in got}
    assert by_stamp[1].flag[0] == MuscleForces.FLAG_INVALID_INPUT and np.isnan(
        by_stamp[1].force[0]
    )
    assert all(f == MuscleForces.FLAG_INVALID_INPUT for f in by_stamp[2].flag)
    assert by_stamp[3].flag[1] == MuscleForces.FLAG_INVALID_INPUT and np.isnan(
        by_stamp[3].force[1]
    )
    assert by_stamp[4].flag[0] == MuscleForces.FLAG_CLAMPED and by_stamp[4].force[0] >= 0
    assert by_stamp[5].flag[2] == MuscleForces.FLAG_INVALID_INPUT
    assert list(by_stamp[6].flag) == [0, 0, 0, 0]
    assert by_stamp[7].flag[2] == MuscleForces.FLAG_INVALID_INPUT
    assert list(by_stamp[8].flag) == [0, 0, 0, 0]
    ros.wait(
        lambda: any(
            s.level == DiagnosticStatus.ERROR and 'invalid input' in s.message
            for d in diags
            for s in d.status
        ),
        5,
        'an error on /diagnostics',
    )


def _paced(ros, pub, indices, rate=1000.0) -> None:
    """Publish the samples ``indices`` at ``rate`` [Hz], as a DAQ does (stamps 1 / rate
    apart)."""
    start = time.monotonic()
    period_ms = round(1000 / rate)
    for k, i in enumerate(indices):
        pub.publish(_sample(i, pressure=(3e5 + i, 3e5, 3e5, 3e5), period_ms=period_ms))
        while time.monotonic() < start + (k + 1) / rate:
            ros.spin(0.0005)


def test_a_backlog_after_a_stall_is_looked_up_for_its_newest_sample_the_rest_superseded(
    ros, lookup
):
    """Samples released together after a stall of 200 ms (far past the stale limit, 3
    periods): the ones queued behind the one being handled, but the newest, come out at
    once as NaN forces flagged superseded (one output per input still); the newest gets
    its forces, and /diagnostics counts the superseded ones."""
    pub, got, diags = lookup
    _paced(ros, pub, range(10))  # a live stream: the lookup learns its delivery
    time.sleep(0.2)  # a stall: the samples of the next 200 ms arrive at once
    for i in range(10, 210):
        pub.publish(_sample(i, pressure=(3e5 + i, 3e5, 3e5, 3e5)))
    ros.wait(lambda: len(got) >= 210, 20, '210 outputs')
    assert [m.header.stamp.nanosec // 1_000_000 for m in got] == list(range(210))
    superseded = [m for m in got if all(f == MuscleForces.FLAG_SUPERSEDED for f in m.flag)]
    assert superseded and all(np.isnan(m.force).all() for m in superseded)
    assert all(int(m.header.stamp.nanosec // 1_000_000) >= 10 for m in superseded)
    assert list(got[-1].flag) == [0, 0, 0, 0]  # the newest: looked up
    expected = default_table().lookup(3e5 + 209, 0.125).force
    assert got[-1].force[0] == pytest.approx(float(expected))
    ros.spin_for(1.2)
    counts = _lookup_counts(diags, 'superseded_samples')
    assert counts and counts[-1] == len(superseded)


def test_the_stale_limit_is_the_nodes_parameters_a_longer_one_looks_up_the_whole_backlog(
    ros, graph
):
    """The same 200 ms stall with ``stale_samples`` 50 of 10 ms (a 500 ms limit): no sample
    of the backlog is late enough to be superseded, every one is looked up."""
    gen = _lookup(ros, graph, 'stale_samples:=50', 'sample_period:=0.01')
    pub, got, _ = next(gen)
    try:
        _paced(ros, pub, range(10))
        time.sleep(0.2)
        for i in range(10, 210):
            pub.publish(_sample(i, pressure=(3e5 + i, 3e5, 3e5, 3e5)))
        ros.wait(lambda: len(got) >= 210, 20, '210 outputs')
        assert [list(m.flag) for m in got] == [[0, 0, 0, 0]] * 210
    finally:
        gen.close()


def test_a_stream_faster_than_real_time_is_looked_up_sample_by_sample(ros, lookup):
    """A 100 Hz bag replayed faster than it was recorded (10 ms stamps sent back to back)
    queues samples, but none is late against the stream's own clock (the node looks one up
    in well under 10 ms): every one is looked up. (With 1 ms stamps a node slower than
    1 ms a sample, as under a loaded suite, does fall behind them, and supersedes.)"""
    pub, got, _ = lookup
    _paced(ros, pub, range(10), rate=100.0)
    for i in range(10, 210):
        pub.publish(_sample(i, pressure=(3e5 + i, 3e5, 3e5, 3e5), period_ms=10))
    ros.wait(lambda: len(got) >= 210, 20, '210 outputs')
    assert [list(m.flag) for m in got] == [[0, 0, 0, 0]] * 210
    table = default_table()
    expected = [float(table.lookup(3e5 + i, 0.125).force) for i in range(210)]
    assert [m.force[0] for m in got] == pytest.approx(expected)


def test_a_structure_file_sets_the_muscle_count_over_the_config_file(ros, graph, repo):
    """structure_file:=prism3_muscles.yaml over config/force_lookup.yaml (num_muscles 4,
    zero_lengths []): three muscles, mid-stroke; a sample of three is looked up."""
    ns = f'{NS}_structure'
    proc = graph.launch(
        ['force_lookup', '--ros-args', '-r', f'__ns:={ns}', '--params-file']
        + [f'{repo}/config/force_lookup.yaml', '-p', 'structure_file:=prism3_muscles.yaml'],
        name='force_lookup_structure',
    )
    qos = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL)
    pub = ros.node.create_publisher(MuscleSensors, f'{ns}/muscle/sensors', qos)
    got: list[MuscleForces] = []
    sub = ros.node.create_subscription(MuscleForces, f'{ns}/muscle/forces', got.append, qos)
    try:
        sample = _sample(1, pressure=(3e5,) * 3, displacement=(0.0,) * 3)
        sample.voltage, sample.channel_status = [3.0] * 3 + [5.0] * 3, [0] * 6
        ros.send_until(lambda: pub.publish(sample), lambda: bool(got), 20, 'an answer')
    finally:
        ros.node.destroy_publisher(pub)
        ros.node.destroy_subscription(sub)
    assert '3 muscles' in proc.log()
    force = got[0].force
    assert len(force) == 3 and np.isfinite(force).all()
    expected = float(default_table().lookup(3e5, 0.125).force)  # mid-stroke: 12.5 %
    assert force == pytest.approx([expected] * 3, rel=1e-9)
