"""The DAQ node with the fake backend, as a real process: every fail-safe exercised.

The fake board takes its voltages from a JSON file the test writes and logs every change
of the digital outputs (with CLOCK_MONOTONIC times, shared by all processes) to another.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from ros_harness import diagnostics_error

from tensegrity_msgs.msg import Demand, MuscleSensors, ValveCommand, ValveState
from tensegrity_msgs.srv import SetValves

NS = '/daq_test'
REST = [2.0, 2.0, 2.0, 2.0, 5.0, 5.0, 5.0, 5.0]
#: After a command, when its valves are judged [s]: past its arrival and write (one
#: sample), before the default 50 ms watchdog could close them.
SETTLE = 0.030


class Rig:
    def __init__(self, ros, graph, tmp_path, repo, **params):
        self.ros = ros
        self.state = tmp_path / 'state.json'
        self.log = tmp_path / 'outputs.jsonl'
        self.set_voltages(REST)
        args = [
            'daq',
            '--ros-args',
            '-r',
            f'__ns:={NS}',
            '-p',
            'backend:=fake',
            '-p',
            f'calibration_file:={repo}/config/daq_calibration.yaml',
            '-p',
            f'fake_state_file:={self.state}',
            '-p',
            f'fake_output_log:={self.log}',
        ]
        for k, v in params.items():
            args += ['-p', f'{k}:={v}']
        self.proc = graph.launch(args, name='daq')
        self.samples: list[MuscleSensors] = []
        self.diags: list[DiagnosticArray] = []
        self.subs = [
            ros.node.create_subscription(
                MuscleSensors, f'{NS}/muscle/sensors', self.samples.append, 100
            ),
            ros.node.create_subscription(DiagnosticArray, '/diagnostics', self.diags.append, 100),
        ]
        self.commands = ros.node.create_publisher(ValveCommand, f'{NS}/valve/command', 10)
        self.last_command = time.monotonic()
        ros.wait(lambda: len(self.samples) > 5, 20, 'sensor samples from the daq node')
        ros.wait(lambda: self.commands.get_subscription_count() > 0, 10, 'the daq subscription')

    def set_voltages(self, voltages, **extra):
        tmp = self.state.with_suffix('.tmp')
        tmp.write_text(json.dumps({'voltages': list(voltages), **extra}))
        tmp.replace(self.state)

    def outputs(self):
        return (
            [json.loads(x) for x in self.log.read_text().splitlines()] if self.log.exists() else []
        )

    def valves(self):
        out = self.outputs()[-1]
        return out['supply'], out['discharge']

    def commanded(self):
        """The valves in force ``SETTLE`` after the last command of :meth:`command`, from
        the output log: what the commands did, whatever this process did after publishing
        (a stall of the test past the 50 ms watchdog would otherwise show it closing them).
        """
        at = self.last_command + SETTLE
        self.ros.spin_for(max(0.0, at - time.monotonic()))
        out = [o for o in self.outputs() if o['t'] <= at][-1]
        return out['supply'], out['discharge']

    def command(self, u, seconds=0.3, rate=100.0, stamp=None):
        """Publish u at ``rate`` for ``seconds``, each answering the newest sample (as a
        controller does) or stamped ``stamp``; returns the time of the last one."""
        end = time.monotonic() + seconds
        last = time.monotonic()
        while time.monotonic() < end:
            msg = ValveCommand(command=list(u))
            msg.header.stamp = stamp if stamp is not None else self.samples[-1].header.stamp
            self.commands.publish(msg)
            last = time.monotonic()
            self.ros.spin_for(1.0 / rate)
        self.last_command = last
        return last

    def error_seen(self, text):
        return diagnostics_error(self.diags, text)

    def close(self):
        for s in self.subs:
            self.ros.node.destroy_subscription(s)
        if self.commands is not None:
            self.ros.node.destroy_publisher(self.commands)


@pytest.fixture
def rig(ros, graph, tmp_path, repo):
    r = Rig(ros, graph, tmp_path, repo)
    yield r
    r.close()


def _closed_at(outputs, after):
    for o in outputs:
        if o['t'] >= after and not any(o['supply']) and not any(o['discharge']):
            return o['t']
    return None


def test_samples_rate_units_and_status(ros, rig):
    rig.set_voltages([3.0, 2.0, 2.0, 2.0, 5.4, 5.0, 5.0, 5.0])
    ros.spin_for(0.3)
    n0 = len(rig.samples)
    ros.spin_for(1.0)
    window = rig.samples[n0:]
    span = (window[-1].header.stamp.sec - window[0].header.stamp.sec) + 1e-9 * (
        window[-1].header.stamp.nanosec - window[0].header.stamp.nanosec
    )
    assert (len(window) - 1) / span == pytest.approx(100.0, rel=0.05)  # 100 Hz, none lost
    s = rig.samples[-1]
    np.testing.assert_allclose(s.pressure, [3e5, 2e5, 2e5, 2e5])  # Pa gauge
    np.testing.assert_allclose(s.displacement, [-0.01, 0, 0, 0], atol=1e-12)  # m, contraction +
    assert list(s.channel_status) == [0] * 8
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in rig.samples[-50:]]
    assert np.all(np.diff(stamps) > 0) and np.median(np.diff(stamps)) == pytest.approx(
        0.01, abs=0.002
    )


def test_commands_drive_valves_and_watchdog_closes_them(ros, rig):
    last = rig.command([1, 0, -1, 0])
    supply, discharge = rig.commanded()
    assert supply == [True, False, False, False] and discharge == [False, False, True, False]
    ros.wait(lambda: _closed_at(rig.outputs(), last) is not None, 2, 'the valves to close')
    closed = _closed_at(rig.outputs(), last)
    assert closed - last < 0.050 + 0.015  # watchdog + one sample


def test_killed_controller_means_all_closed(ros, graph, rig, repo):
    """The real force lookup and controller drive the DAQ; SIGKILL the controller."""
    ros.node.destroy_publisher(rig.commands)  # the controller process is the only commander
    rig.commands = None
    common = ['--ros-args', '-r', f'__ns:={NS}']
    graph.launch(['force_lookup', *common], name='force_lookup')
    ctl = graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml'],
        name='controller',
    )
    demand = ros.node.create_publisher(Demand, f'{NS}/demand', 10)
    ros.send_until(
        lambda: demand.publish(Demand(position=[0.01, 0.0, 0.0], force=[200.0])),
        lambda: rig.valves()[0] == [True, True, False, False],
        30,
        'the controller to open the valves',
    )
    killed = time.monotonic()
    ctl.send_signal(signal.SIGKILL)
    ros.wait(lambda: _closed_at(rig.outputs(), killed) is not None, 2, 'the valves to close')
    closed = _closed_at(rig.outputs(), killed)
    assert closed - killed < 0.050 + 0.015


def test_over_pressure_closes_supply_at_the_daq(ros, rig):
    rig.set_voltages([6.5, 2.0, 2.0, 2.0, 5.0, 5.0, 5.0, 5.0])  # 6.5 bar gauge on muscle 0
    ros.wait(lambda: rig.samples[-1].pressure[0] > 6.4e5, 2, 'a sample at 6.5 bar')
    rig.command([1, 1, 0, 0])
    supply, _ = rig.commanded()
    assert supply == [False, True, False, False]
    ros.wait(lambda: rig.error_seen('over-pressure'), 5, 'over-pressure on /diagnostics')


def test_broken_wire_sets_status_and_diagnostics(ros, rig):
    rig.set_voltages([2.0, 2.0, 2.0, 2.0, 5.0, -0.5, 5.0, 5.0])  # muscle 1's wire sensor dead
    ros.wait(
        lambda: rig.samples[-1].channel_status[5] == MuscleSensors.STATUS_UNDER_RANGE,
        5,
        'the channel status',
    )
    ros.wait(lambda: rig.error_seen('out of range'), 5, 'the sensor error on /diagnostics')
    rig.command([1, 1, 1, 1])
    assert rig.commanded()[0] == [True, False, True, True]  # that muscle holds


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT])
def test_signal_closes_all_valves_before_exit(ros, graph, tmp_path, repo, sig):
    r = Rig(ros, graph, tmp_path, repo, watchdog_timeout=1.0)
    try:
        r.command([1, -1, 1, -1])
        assert r.commanded()[0] == [True, False, True, False]
        r.proc.send_signal(sig)
        r.proc.popen.wait(timeout=5)
        supply, discharge = r.valves()
        assert not any(supply) and not any(discharge)
    finally:
        r.close()


def test_manual_mode_only_moves_through_the_service(ros, graph, tmp_path, repo):
    r = Rig(ros, graph, tmp_path, repo, manual_mode=True)
    client = ros.node.create_client(SetValves, f'{NS}/set_valves')
    try:
        r.command([1, 1, 1, 1])
        assert not any(r.commanded()[0])  # topic ignored
        ros.wait_for_service(client, 10, 'set_valves')
        future = client.call_async(SetValves.Request(command=[0, 1, 0, -1], duration=0.3))
        ros.wait(future.done, 5, 'set_valves reply')
        assert future.result().success
        ros.spin_for(0.1)
        assert r.valves() == ([False, True, False, False], [False, False, False, True])
        ros.spin_for(0.5)  # momentary: released after 0.3 s
        assert not any(r.valves()[0]) and not any(r.valves()[1])
        bad = client.call_async(SetValves.Request(command=[2, 0, 0, 0]))
        ros.wait(bad.done, 5, 'the reply to a bad request')
        assert not bad.result().success
    finally:
        ros.node.destroy_client(client)
        r.close()


def test_two_commanders_close_everything(ros, graph, rig):
    other = graph.launch(
        [
            'tensegrity-topic',
            'pub',
            f'{NS}/valve/command',
            'tensegrity_msgs/msg/ValveCommand',
            '{command: [1, 1, 1, 1]}',
            '--rate',
            '100',
            '--times',
            '100000',
        ],
        name='second_controller',
    )
    # Node names are discovered a little after the endpoints: the error names both then.
    ros.wait(
        lambda: rig.error_seen('tensegrity_topic_cli') and rig.error_seen('pytest_probe'),
        20,
        'the conflict error naming both publishers',
    )
    rig.command([1, 1, 1, 1], seconds=0.3)
    assert not any(rig.commanded()[0])
    other.stop()
    ros.spin_for(0.5)
    rig.command([1, 0, 0, 0], seconds=0.3)
    assert rig.commanded()[0] == [True, False, False, False]


def test_refuses_missing_or_malformed_calibration(graph, tmp_path):
    proc = graph.launch(
        [
            'daq',
            '--ros-args',
            '-p',
            'backend:=fake',
            '-p',
            f'calibration_file:={tmp_path}/none.yaml',
        ],
        name='daq_nocal',
    )
    assert proc.popen.wait(timeout=20) == 2
    assert 'tensegrity-daq-calibrate' in proc.log()
    bad = tmp_path / 'bad.yaml'
    bad.write_text('num_muscles: 4\npressure_gain: [1]\n')
    proc = graph.launch(
        ['daq', '--ros-args', '-p', 'backend:=fake', '-p', f'calibration_file:={bad}'],
        name='daq_badcal',
    )
    assert proc.popen.wait(timeout=20) == 2
    assert 'pressure_gain' in proc.log()


@pytest.mark.parametrize(
    'fault, reason',
    [({'crash': 'injected'}, 'RuntimeError'), ({'voltages': [2.0, 2.0, 5.0]}, 'ValueError')],
)
def test_an_exception_in_acquisition_closes_every_valve_and_ends_the_node(
    ros, graph, tmp_path, repo, fault, reason
):
    r = Rig(ros, graph, tmp_path, repo, watchdog_timeout=1.0)
    try:
        r.command([1, 1, -1, 0])
        assert r.commanded()[0] == [True, True, False, False]
        injected = time.monotonic()
        r.set_voltages(fault.pop('voltages', REST), **fault)
        r.proc.popen.wait(timeout=10)
        assert r.proc.popen.returncode == 3  # the acquisition fault's exit code
        closed = _closed_at(r.outputs(), injected)
        assert closed is not None and closed - injected < 0.010 + 0.015  # within one sample
        ros.wait(lambda: r.error_seen(f'acquisition stopped by {reason}'), 5, 'the error')
    finally:
        r.close()


def test_a_board_read_error_closes_the_valves_and_sampling_restarts(ros, rig):
    """A read error (NI -200279, a timeout): valves closed, task restarted, control resumes."""
    rig.command([1, 0, 0, 0])
    assert rig.commanded()[0] == [True, False, False, False]
    failed = time.monotonic()
    rig.set_voltages(REST, fail=True)
    ros.wait(lambda: rig.error_seen('board: fake board failure'), 5, 'the board fault reported')
    closed = _closed_at(rig.outputs(), failed)
    assert closed is not None and closed - failed < 0.010 + 0.015, (failed, rig.outputs())
    rig.set_voltages(REST)
    n = len(rig.samples)
    ros.wait(lambda: len(rig.samples) > n + 5, 5, 'samples after the restart')
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in rig.samples]
    assert np.all(np.diff(stamps) > 0)  # the restarted task is stamped after the old one
    rig.command([0, 1, 0, 0])
    assert rig.commanded()[0] == [False, True, False, False]


def test_a_hung_board_read_closes_the_valves_within_the_read_timeout(ros, rig):
    """The board stops delivering samples (a hung driver): the read times out after
    max(10 samples, 0.1 s), the valves close, the node keeps trying."""
    rig.command([0, 0, 1, 0])
    assert rig.commanded()[0] == [False, False, True, False]
    hung = time.monotonic()
    rig.set_voltages(REST, stall=True)
    ros.wait(lambda: rig.error_seen('no sample within'), 5, 'the stalled board reported')
    closed = _closed_at(rig.outputs(), hung)
    assert closed is not None and closed - hung < 0.100 + 0.010 + 0.015  # timeout + sample
    rig.set_voltages(REST)
    n = len(rig.samples)
    ros.wait(lambda: len(rig.samples) > n + 5, 5, 'samples again')


def test_commands_that_answer_no_recent_sample_move_nothing(ros, rig):
    """A replayed (or backlogged) command: its stamp is not one of the last samples."""
    states = []
    sub = ros.node.create_subscription(ValveState, f'{NS}/valve/state', states.append, 100)
    try:
        ros.wait(lambda: len(states) > 3, 10, 'valve/state')
        old = rig.samples[0].header.stamp  # answered long ago
        rig.command([1, 1, 1, 1], stamp=old)
        ros.spin_for(0.1)
        assert not any(rig.valves()[0]) and not any(rig.valves()[1])
        assert all(not any(s.applied) for s in states)
        assert states[-1].dropped_commands >= 20  # 0.3 s at 100 Hz, each dropped
        rig.command([1, 0, 0, 0])  # answering the newest sample: applied
        ros.wait(lambda: any(list(s.applied) == [1, 0, 0, 0] for s in states), 2, 'applied')
    finally:
        ros.node.destroy_subscription(sub)


def test_a_manual_pulse_without_an_end_closes_within_its_cap(ros, graph, tmp_path, repo):
    r = Rig(ros, graph, tmp_path, repo, manual_mode=True, max_manual_pulse=0.3)
    client = ros.node.create_client(SetValves, f'{NS}/set_valves')
    try:
        ros.wait_for_service(client, 10, 'set_valves')
        future = client.call_async(SetValves.Request(command=[1, 0, 0, 0], duration=0.0))
        ros.wait(future.done, 5, 'set_valves reply')
        assert future.result().success and 'capped at 0.3 s' in future.result().message
        opened = time.monotonic()
        ros.wait(lambda: r.valves()[0][0], 2, 'the valve to open')
        ros.wait(lambda: _closed_at(r.outputs(), opened) is not None, 2, 'the pulse to end')
        closed = _closed_at(r.outputs(), opened)
        assert closed - opened < 0.3 + 0.05
    finally:
        ros.node.destroy_client(client)
        r.close()


def test_bag_play_leaves_valve_commands_out_unless_allowed_and_then_they_move_nothing(
    ros, rig, tmp_path
):
    from rclpy.serialization import serialize_message

    from tensegrity_tools.bag import BagWriter

    bag = tmp_path / 'old_run'
    writer = BagWriter(bag)
    topic = f'{NS}/valve/command'
    writer.add_topic(topic, 'tensegrity_msgs/msg/ValveCommand')
    t0 = time.time_ns() - 10**9
    for k in range(100):  # a recorded run: opening commands answering its own samples
        msg = ValveCommand(command=[1, 1, 1, 1])
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t0 + k * 10**7, 10**9)
        writer.write(topic, serialize_message(msg), t0 + k * 10**7)
    writer.close()
    ros.node.destroy_publisher(rig.commands)  # the player is the only commander
    rig.commands = None
    states = []
    sub = ros.node.create_subscription(ValveState, f'{NS}/valve/state', states.append, 1000)
    try:
        refused = subprocess.run(
            ['tensegrity-bag', 'play', str(bag)], capture_output=True, text=True, timeout=60
        )
        assert 'not playing' in refused.stderr and '--allow-actuation' in refused.stderr
        played = subprocess.Popen(
            ['tensegrity-bag', 'play', str(bag), '--allow-actuation', '--wait-subscribers', '10'],
            stderr=subprocess.PIPE,
            text=True,
        )
        ros.wait(lambda: played.poll() is not None, 60, 'the player to finish')
        ros.spin_for(0.2)
        err = played.stderr.read()
        assert 'WARNING' in err, err
        assert states and all(not any(s.applied) for s in states)
        assert states[-1].dropped_commands >= 90
        assert not any(o['supply'][0] for o in rig.outputs())
    finally:
        ros.node.destroy_subscription(sub)


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def test_commands_are_written_on_arrival_while_the_acquisition_writes_every_sample(
    ros, graph, tmp_path, repo
):
    """The two writers hammered together: at 250 Hz every sample is answered the moment it
    arrives with a new pattern (each muscle's supply and discharge valves alternate), so
    the command callback writes while the acquisition thread writes each sample. Every
    answer that finds its sample still the newest is written on arrival (its valve/state
    answers that sample and carries that command); at most one sample-time write and one
    on-arrival write per sample; the board never sees both valves of a muscle open; the
    node stays up with no error.
    """
    rig = Rig(ros, graph, tmp_path, repo, sample_rate=250.0)
    patterns = [[1, -1, 0, 1], [-1, 1, 1, 0], [0, 0, -1, -1], [1, 1, -1, -1]]
    states: list[ValveState] = []
    sub = ros.node.create_subscription(ValveState, f'{NS}/valve/state', states.append, 1000)
    answered: dict[int, list[int]] = {}
    sent_at: dict[int, int] = {}  # sample stamp -> when its answer went out (system clock)

    def answer(msg: MuscleSensors) -> None:
        u = patterns[len(answered) % len(patterns)]
        answered[_ns(msg.header.stamp)] = u
        cmd = ValveCommand(command=u)
        cmd.header.stamp = msg.header.stamp
        rig.commands.publish(cmd)
        sent_at[_ns(msg.header.stamp)] = time.time_ns()

    hammer = ros.node.create_subscription(MuscleSensors, f'{NS}/muscle/sensors', answer, 100)
    try:
        # 1,000 answers: 4 s at 250 Hz when this process keeps up; under a loaded suite it
        # answers fewer a second (750 in 5 s once in CI), so it runs until it has them
        ros.wait(lambda: len(answered) >= 1000, timeout=30.0, what='1,000 samples answered')
        ros.node.destroy_subscription(hammer)
        ros.spin_for(0.3)
    finally:
        ros.node.destroy_subscription(sub)
        rig.close()
    assert rig.proc.running(), 'the daq node died under the hammer'
    per_sample: dict[int, list[ValveState]] = {}
    for s in states:
        per_sample.setdefault(_ns(s.header.stamp), []).append(s)
    on_arrival = {
        k: s
        for k, ss in per_sample.items()
        for s in ss
        if _ns(s.command_stamp) == k and k in answered
    }
    # An answer sent 1 ms or more before the next sample's stamp reached the node before
    # that sample was read: it must have been written on arrival. Later ones (this process
    # answers within the 4 ms most of the time, not always, less so in a long suite) are
    # written at the next sample, as before.
    # From the first answer written on arrival: before it DDS may still be matching this
    # process's command writer to the node's reader (those answers never reach it).
    grid = [k for k in sorted(answered) if k >= min(on_arrival)]
    in_time = [k for k, nxt in zip(grid, grid[1:]) if sent_at[k] < nxt - 1_000_000]
    assert len(in_time) >= 50  # enough of them to judge (all but 2 % when unloaded)
    written = [k for k in in_time if k in on_arrival]
    assert len(written) >= 0.99 * len(in_time), (len(written), len(in_time))
    for k, s in on_arrival.items():
        assert list(s.applied) == answered[k] and list(s.requested) == answered[k]
        # written after its sample was read: not before that sample's own write, if it came
        # first (the stamps are the sample grid's, which a late first read shifts ahead)
        own = [o for o in per_sample[k] if o is not s and _ns(o.command_stamp) != k]
        assert all(_ns(s.write_time) >= _ns(o.write_time) for o in own)
    # never written against an older sample's sensors once a newer one was read: the
    # writes' samples never go back (one writer, delivered in order)
    headers = [_ns(s.header.stamp) for s in states]
    assert all(b >= a for a, b in zip(headers, headers[1:]))
    assert max(len(ss) for ss in per_sample.values()) <= 2
    outputs = rig.outputs()
    assert len(outputs) > len(on_arrival) // 2  # the patterns change the outputs each time
    for o in outputs:
        assert not any(sup and dis for sup, dis in zip(o['supply'], o['discharge']))
    errors = [
        st.message for d in rig.diags for st in d.status if st.level == 2 and NS in st.name
    ]  # (this node's: other tests' nodes share /diagnostics)
    assert not errors
    assert 'ERROR' not in rig.proc.log() and 'FATAL' not in rig.proc.log()
