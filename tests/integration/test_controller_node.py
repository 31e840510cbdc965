"""The controller node as a real process: stepping, safety and parameters over DDS."""

from __future__ import annotations

import signal
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from ros_harness import diagnostics_error

from tensegrity_msgs.msg import ControllerState, Demand, MuscleForces, MuscleSensors, ValveCommand

NS = '/ctl_test'


def _ns(stamp) -> int:
    return stamp.sec * 10**9 + stamp.nanosec


class Rig:
    """The controller's peers, played by the test process."""

    def __init__(self, ros, ns: str = NS):
        self.ros = ros
        self.ns = ns
        node = ros.node
        # depth 100, as the DAQ, plant and force lookup publish: a stalled reader is resent
        # up to 1 s of samples
        self.sensors = node.create_publisher(MuscleSensors, f'{ns}/muscle/sensors', 100)
        self.forces = node.create_publisher(MuscleForces, f'{ns}/muscle/forces', 100)
        self.demand = node.create_publisher(Demand, f'{ns}/demand', 10)
        self.commands: list[ValveCommand] = []
        self.states: list[ControllerState] = []
        self.arrivals: list[float] = []
        self.subs = [
            node.create_subscription(
                ValveCommand, f'{ns}/valve/command', self.command_callback, 100
            ),
            node.create_subscription(
                ControllerState, f'{ns}/controller/state', self.states.append, 100
            ),
        ]
        self.stamp = 1000

    def command_callback(self, msg: ValveCommand):
        self.commands.append(msg)
        self.arrivals.append(time.monotonic())

    def wait_connected(self):
        for pub in (self.sensors, self.forces, self.demand):
            self.ros.wait(
                lambda pub=pub: pub.get_subscription_count() > 0, 20, 'controller subscriptions'
            )
        self.ros.wait_for_publisher(f'{self.ns}/valve/command')
        # A sample answered proves the sensor, force and command paths; the demand's is
        # matched by the same time.
        self.ros.send_until(
            self.sample,
            lambda: any(_ns(c.header.stamp) == self.stamp for c in self.commands),
            20,
            'the controller to answer a sample',
        )
        self.ros.spin_for(0.5)
        self.commands.clear()
        self.arrivals.clear()
        self.states.clear()

    def sample(
        self,
        displacement=(0, 0, 0, 0),
        force=(200.0,) * 4,
        send_force=True,
        status=(0,) * 8,
        flag=(0,) * 4,
    ):
        # Stamped like a DAQ: the sending time (the controller judges age by it).
        self.stamp = max(self.ros.node.get_clock().now().nanoseconds, self.stamp + 1)
        s = MuscleSensors(
            pressure=[2e5] * 4,
            displacement=[float(x) for x in displacement],
            voltage=[2.0] * 4 + [5.0] * 4,
            channel_status=list(status),
        )
        s.header.stamp.sec, s.header.stamp.nanosec = divmod(self.stamp, 10**9)
        self.sensors.publish(s)
        if send_force:
            f = MuscleForces(force=[float(x) for x in force], flag=list(flag))
            f.header = s.header
            self.forces.publish(f)
        return self.stamp

    def set_demand(self, position, force=(200.0,), timeout=10.0):
        """Publish a demand and wait until the controller steps with it: samples are sent
        until a state shows it (a condition, not a fixed sleep); those answers are
        forgotten."""
        msg = Demand(position=[float(x) for x in position], force=[float(x) for x in force])

        def taken():
            def same(a, b):
                return len(a) == len(b) and np.allclose(a, b)

            return any(
                same(st.position_demand, msg.position) and same(st.force_demand, msg.force)
                for st in self.states
            )

        self.ros.send_until(
            lambda: (self.demand.publish(msg), self.sample()), taken, timeout, 'the demand'
        )
        self.commands.clear()
        self.arrivals.clear()
        self.states.clear()

    def answer(self, stamp, timeout=5.0) -> ValveCommand:
        def found():
            return any(_ns(c.header.stamp) == stamp for c in self.commands)

        self.ros.wait(found, timeout, f'the command for sample {stamp}')
        return [c for c in self.commands if _ns(c.header.stamp) == stamp][-1]

    def state_for(self, stamp) -> ControllerState:
        self.ros.wait(lambda: any(_ns(s.header.stamp) == stamp for s in self.states), 5, 'state')
        return [s for s in self.states if _ns(s.header.stamp) == stamp][-1]

    def close(self):
        for e in (self.sensors, self.forces, self.demand):
            self.ros.node.destroy_publisher(e)
        for s in self.subs:
            self.ros.node.destroy_subscription(s)


@pytest.fixture
def rig(ros, graph):
    proc = graph.launch(
        [
            'controller',
            '--ros-args',
            '-r',
            f'__ns:={NS}',
            '-p',
            'stale_samples:=3',
            '-p',
            'sample_period:=0.01',
        ]
    )
    r = Rig(ros)
    r.wait_connected()
    r.proc = proc
    yield r
    r.close()


def test_holds_before_demand_then_controls(rig):
    stamp = rig.sample()
    assert list(rig.answer(stamp).command) == [0, 0, 0, 0]
    assert rig.state_for(stamp).holding and 'no demand' in rig.state_for(stamp).hold_reason
    rig.set_demand([0.01, 0.0, 0.0])
    stamp = rig.sample()
    assert list(rig.answer(stamp).command) == [1, 1, -1, -1]
    state = rig.state_for(stamp)
    assert not state.holding
    np.testing.assert_allclose(state.position_error, [0.01, 0.0, 0.0])
    np.testing.assert_allclose(state.actuator_position_error, [0.005, 0.005, -0.005, -0.005])
    # At the demand, inside the dead bands: hold.
    stamp = rig.sample(displacement=[0.005, 0.005, -0.005, -0.005])
    assert list(rig.answer(stamp).command) == [0, 0, 0, 0]


def test_bad_demand_rejected_and_last_kept(rig):
    rig.demand.publish(Demand(position=[-0.01, 0.0, 0.0], force=[200.0]))
    rig.ros.spin_for(0.2)
    for bad in (
        Demand(position=[float('nan'), 0.0, 0.0], force=[200.0]),
        Demand(position=[0.01, 0.0], force=[200.0]),
    ):
        rig.demand.publish(bad)
    rig.ros.spin_for(0.2)
    stamp = rig.sample()
    assert list(rig.answer(stamp).command) == [-1, -1, 1, 1]


def test_faults_hold_all_valves(rig):
    rig.set_demand([0.01, 0.0, 0.0])
    # A faulty sensor channel (e.g. a broken wire seen by the DAQ node).
    stamp = rig.sample(status=(0, 0, 0, 0, 0, 1, 0, 0))
    assert list(rig.answer(stamp).command) == [0, 0, 0, 0]
    assert 'channel' in rig.state_for(stamp).hold_reason
    # An invalid force.
    stamp = rig.sample(flag=(0, 2, 0, 0), force=(200.0, float('nan'), 200.0, 200.0))
    assert list(rig.answer(stamp).command) == [0, 0, 0, 0]
    # A sample whose force never comes: hold once 3 samples have passed.
    missing = rig.sample(send_force=False)
    for _ in range(3):
        rig.ros.spin_for(0.012)  # a sample period apart, as a DAQ sends them
        rig.sample(send_force=False)
    rig.ros.wait(
        lambda: any(s.holding and 'no force' in s.hold_reason for s in rig.states),
        5,
        'a hold for the missing force',
    )
    # The hold answers the sample that went without its force (stamped with it).
    assert list(rig.answer(missing).command) == [0, 0, 0, 0]
    # Recovery.
    stamp = rig.sample()
    assert list(rig.answer(stamp).command) == [1, 1, -1, -1]
    assert missing < stamp


def test_stale_feedback_holds_within_three_samples(rig):
    rig.set_demand([0.01, 0.0, 0.0])
    stamp = rig.sample()
    assert list(rig.answer(stamp).command) == [1, 1, -1, -1]
    n = len(rig.commands)
    rig.ros.wait(
        lambda: any(list(c.command) == [0, 0, 0, 0] for c in rig.commands[n:]),
        1.0,
        'an all-hold command after the feedback stopped',
    )
    first_hold = next(i for i in range(n, len(rig.commands)) if not any(rig.commands[i].command))
    # 3 samples of 10 ms, plus at most one watchdog period and the transport.
    assert rig.arrivals[first_hold] - rig.arrivals[n - 1] < 0.060
    rig.ros.wait(
        lambda: any('older than 3 samples' in s.hold_reason for s in rig.states),
        1.0,
        'the stale-feedback reason in controller/state',
    )
    # and it keeps saying so while nothing arrives (about every 0.5 s), for topic echo
    m = len(rig.states)
    rig.ros.spin_for(1.6)
    repeated = rig.states[m:]
    assert 2 <= len(repeated) <= 4
    assert all(s.holding and 'older than 3 samples' in s.hold_reason for s in repeated)


def test_stale_feedback_reported_when_no_force_ever_came(ros, graph):
    # A controller whose forces never arrive only ever holds (no control step at all);
    # when the sensors then stop too, the stale-feedback hold must still come.
    ns = NS + '_noforce'
    graph.launch(
        [
            'controller',
            '--ros-args',
            '-r',
            f'__ns:={ns}',
            '-p',
            'stale_samples:=3',
            '-p',
            'sample_period:=0.01',
        ],
        name='controller_noforce',
    )
    rig = Rig(ros, ns)
    try:
        ros.wait(lambda: rig.sensors.get_subscription_count() > 0, 20, 'controller subscriptions')
        ros.send_until(
            lambda: rig.sample(send_force=False),
            lambda: any('no force' in s.hold_reason for s in rig.states),
            20,
            'a hold for the missing forces',
            interval=0.01,
        )
        ros.wait(
            lambda: any('older than 3 samples' in s.hold_reason for s in rig.states),
            2.0,
            'the stale-feedback reason after the sensors stopped',
        )
        stale = next(s for s in rig.states if 'older than' in s.hold_reason)
        assert stale.holding and list(stale.u) == [0, 0, 0, 0]
    finally:
        rig.close()


def _set(ros, name, value: ParameterValue):
    client = ros.node.create_client(SetParameters, f'{NS}/controller/set_parameters')
    try:
        ros.wait_for_service(client, 10, 'set_parameters')
        future = client.call_async(
            SetParameters.Request(parameters=[ParameterMsg(name=name, value=value)])
        )
        ros.wait(future.done, 10, 'set_parameters reply')
        return future.result().results[0]
    finally:
        ros.node.destroy_client(client)


def test_parameters_validated_at_run_time(rig):
    ros = rig.ros
    bad = _set(
        ros,
        'position_tolerance',
        ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=-1e-3),
    )
    assert not bad.successful
    bad = _set(
        ros,
        'P',
        ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY, double_array_value=[1.0, 2.0]),
    )
    assert not bad.successful and 'P' in bad.reason
    good = _set(
        ros,
        'position_tolerance',
        ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=0.02),
    )
    assert good.successful
    rig.set_demand([0.01, 0.0, 0.0])
    stamp = rig.sample()  # 5 mm per muscle is inside B = 20 mm now
    assert list(rig.answer(stamp).command) == [0, 0, 0, 0]


def test_final_all_hold_on_shutdown(rig):
    rig.set_demand([0.01, 0.0, 0.0])
    stamp = rig.sample()
    assert list(rig.answer(stamp).command) == [1, 1, -1, -1]
    n = len(rig.commands)
    rig.proc.send_signal(signal.SIGTERM)
    rig.proc.popen.wait(timeout=5)
    rig.ros.spin_for(0.5)
    assert rig.commands[n:] and list(rig.commands[-1].command) == [0, 0, 0, 0]


def test_sim_time_node_without_clock_still_stops_cleanly(ros, graph):
    # use_sim_time with no /clock publisher: ROS time stands still, yet SIGINT must be
    # acted on (the executor wakes on the steady clock) and the final all-hold go out.
    ns = NS + '_simtime'
    proc = graph.launch(
        ['controller', '--ros-args', '-r', f'__ns:={ns}', '-p', 'use_sim_time:=true'],
        name='controller_simtime',
    )
    rig = Rig(ros, ns)
    try:
        # An answered sample proves the command path: a final all-hold sent before the
        # controller's writer matched this reader would be lost, not wrong.
        rig.wait_connected()
        start = time.monotonic()
        proc.send_signal(signal.SIGINT)
        assert proc.popen.wait(timeout=5) == 0
        assert time.monotonic() - start < 2.0
        ros.wait(lambda: rig.commands, 5, 'the final all-hold command')
        assert list(rig.commands[-1].command) == [0, 0, 0, 0]
    finally:
        rig.close()


def _double(x):
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(x))


def test_out_of_range_demands_and_limits_are_rejected_and_the_last_valid_kept(rig):
    ros = rig.ros
    rig.diags = []
    sub = ros.node.create_subscription(DiagnosticArray, '/diagnostics', rig.diags.append, 100)
    try:
        rig.demand.publish(Demand(position=[0.01, 0.0, 0.0], force=[200.0]))
        ros.spin_for(0.2)
        for force in (-100.0, 0.0, 5000.0):
            rig.demand.publish(Demand(position=[-0.01, 0.0, 0.0], force=[force]))
            ros.wait(
                lambda: diagnostics_error(rig.diags, 'outside [20, 450] N'),
                5,
                f'{force} N rejected',
            )
            rig.diags.clear()
        stamp = rig.sample()
        assert list(rig.answer(stamp).command) == [1, 1, -1, -1]  # still the valid demand
        for name, value, reason in (
            ('force_limit', _double(1000.0), ''),  # above 700 N: rclpy's range
            ('pressure_limit', _double(7.0e5), ''),  # above the muscle's 6 bar
            ('position_tolerance', _double(0.0), ''),  # B = 0 would chatter
            (
                'C',
                ParameterValue(
                    type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                    double_array_value=(-rig_c()).tolist(),
                ),
                'positive feedback',
            ),
            (
                'use_sim_time',
                ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=True),
                'start-up only',
            ),
        ):
            result = _set(ros, name, value)
            assert not result.successful and reason in result.reason, (name, result.reason)
        stamp = rig.sample()
        assert list(rig.answer(stamp).command) == [1, 1, -1, -1]  # the last valid settings
    finally:
        ros.node.destroy_subscription(sub)


def rig_c():
    from tensegrity_control.law.transforms import rig_transforms

    return rig_transforms().C.ravel()


@pytest.mark.parametrize('force_lookup', [False, True])
def test_a_stalled_then_released_stream_gets_no_command_from_old_feedback(
    ros, graph, force_lookup
):
    """SIGSTOP the controller while the samples keep coming, then SIGCONT: the backlog
    is answered with holds; no command is computed from a sample older than the limit
    (also with the controller making the forces itself)."""
    ns = NS + f'_stall{int(force_lookup)}'
    proc = graph.launch(
        ['controller', '--ros-args', '-r', f'__ns:={ns}', '-p', 'stale_samples:=3']
        + ['-p', f'force_lookup:={str(force_lookup).lower()}'],
        name=f'controller_stall{int(force_lookup)}',
    )
    rig = Rig(ros, ns)
    diags: list[DiagnosticArray] = []
    diag_sub = ros.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 100)
    # Judged by which sample each command answers (not by when it arrives here: under load
    # this process takes in commands late and in bursts, which would age fresh ones).
    sent: list[int] = []
    sent_at: list[float] = []
    commands: list[ValveCommand] = []
    sub = ros.node.create_subscription(ValveCommand, f'{ns}/valve/command', commands.append, 1000)
    clock = ros.node.get_clock()

    def live_sample():
        s = MuscleSensors(
            pressure=[2e5] * 4,
            displacement=[0.0] * 4,
            voltage=[2.0] * 4 + [5.0] * 4,
            channel_status=[0] * 8,
        )
        s.header.stamp = clock.now().to_msg()
        sent.append(s.header.stamp.sec * 10**9 + s.header.stamp.nanosec)
        sent_at.append(time.monotonic())
        rig.sensors.publish(s)
        rig.forces.publish(MuscleForces(header=s.header, force=[200.0] * 4, flag=[0] * 4))

    try:
        ros.wait(lambda: rig.sensors.get_subscription_count() > 0, 20, 'controller subscriptions')
        rig.demand.publish(Demand(position=[0.01, 0.0, 0.0], force=[200.0]))
        ros.send_until(
            live_sample,
            lambda: any(any(m.command) for m in commands),
            20,
            'commands for live samples',
            interval=0.01,
        )

        def stream_for(seconds: float, at_least: int = 0) -> None:
            """Live samples every 10 ms for ``seconds``, and until ``at_least`` were sent."""
            start, first = time.monotonic(), len(sent)
            while time.monotonic() < start + seconds or len(sent) - first < at_least:
                live_sample()
                ros.spin_for(0.01)

        stream_for(0.5)
        proc.send_signal(signal.SIGSTOP)
        stop_index, stopped_at = len(sent), time.monotonic()
        stream_for(0.5, at_least=20)  # however slowly this process runs, a backlog forms
        proc.send_signal(signal.SIGCONT)
        cont_index, resumed_at = len(sent), time.monotonic()
        stream_for(1.0)
        ros.spin_for(0.5)
        index = {stamp: i for i, stamp in enumerate(sent)}
        answers = [
            (index[m.header.stamp.sec * 10**9 + m.header.stamp.nanosec], any(m.command))
            for m in commands
            if m.header.stamp.sec
        ]
        # The stall's backlog: samples sent while the controller was stopped, 0.1 s or more
        # before SIGCONT (the stale limit is 3 samples, 30 ms): the controller sees each of
        # them only after SIGCONT, too old to act on.
        backlog = [
            i for i in range(stop_index, cont_index) if stopped_at <= sent_at[i] < resumed_at - 0.1
        ]
        assert len(backlog) >= 10
        moving = [i for i, moves in answers if moves]
        assert moving and max(moving) > cont_index  # control resumed after the stall
        assert not [i for i in moving if i in backlog], 'a command from old feedback'
        old_holds = [i for i, moves in answers if not moves and i in backlog]
        near = [(i, moves) for i, moves in answers if stop_index - 2 <= i < cont_index + 2]
        assert old_holds, (
            f'the backlog {backlog} after the stall was answered with holds; '
            f'answers near the stall: {near}'
        )

        # ... found queued behind the first one taken, and answered at once as superseded
        # (no step for any of them: the controller's latency does not grow with a backlog)
        def superseded() -> int:
            values = [
                int(kv.value)
                for d in diags
                for st in d.status
                if ns.strip('/') in st.name
                for kv in st.values
                if kv.key == 'superseded_samples'
            ]
            return max(values, default=0)

        ros.wait(lambda: superseded() >= 10, 10, 'superseded samples on /diagnostics')
    finally:
        proc.send_signal(signal.SIGCONT)
        ros.node.destroy_subscription(sub)
        ros.node.destroy_subscription(diag_sub)
        rig.close()


def test_with_its_own_force_lookup_bad_samples_hold_every_valve(ros, graph):
    """force_lookup:=true: the controller makes the forces itself; a sample of the wrong
    size, a NaN reading or a faulty channel gets an all-hold answer with the reason; a good
    one is controlled again."""
    ns = f'{NS}_fused'
    graph.launch(['controller', '--ros-args', '-r', f'__ns:={ns}', '-p', 'force_lookup:=true'])
    node = ros.node
    sensors = node.create_publisher(MuscleSensors, f'{ns}/muscle/sensors', 100)
    demand = node.create_publisher(Demand, f'{ns}/demand', 10)
    commands: dict[int, ValveCommand] = {}
    states: dict[int, ControllerState] = {}
    subs = [
        node.create_subscription(
            ValveCommand,
            f'{ns}/valve/command',
            lambda m: commands.update({_ns(m.header.stamp): m}),
            100,
        ),
        node.create_subscription(
            ControllerState,
            f'{ns}/controller/state',
            lambda m: states.update({_ns(m.header.stamp): m}),
            100,
        ),
    ]

    def sample(pressure=(2e5,) * 4, displacement=(0.0,) * 4, status=(0,) * 8) -> int:
        s = MuscleSensors(
            pressure=list(pressure),
            displacement=list(displacement),
            voltage=[2.0] * (2 * len(pressure)),
            channel_status=list(status),
        )
        s.header.stamp = node.get_clock().now().to_msg()
        sensors.publish(s)
        return _ns(s.header.stamp)

    def answered(stamp):
        ros.wait(lambda: stamp in commands and stamp in states, 5, f'the answer to {stamp}')
        return list(commands[stamp].command), states[stamp]

    try:
        ros.wait(lambda: sensors.get_subscription_count() > 0, 20, 'the controller')
        assert node.count_subscribers(f'{ns}/muscle/forces') == 0
        ros.send_until(sample, lambda: commands, 20, 'a first answer')
        ros.wait(lambda: demand.get_subscription_count() > 0, 20, 'the demand subscription')
        demand.publish(Demand(position=[0.01, 0.0, 0.0], force=[200.0]))
        ros.spin_for(0.3)
        u, state = answered(sample())
        assert not state.holding and any(u), state.hold_reason
        for bad, words in [
            (dict(pressure=(2e5,) * 3, displacement=(0.0,) * 3, status=(0,) * 6), 'muscles'),
            (dict(pressure=(2e5, float('nan'), 2e5, 2e5)), 'invalid'),
            (dict(status=(0, 0, 1, 0, 0, 0, 0, 0)), 'channel'),
        ]:
            u, state = answered(sample(**bad))
            assert u == [0, 0, 0, 0] and state.holding and words in state.hold_reason, (
                bad,
                state.hold_reason,
            )
        u, state = answered(sample())
        assert not state.holding and any(u)
    finally:
        for s in subs:
            node.destroy_subscription(s)
        node.destroy_publisher(sensors)
        node.destroy_publisher(demand)


def test_with_its_own_force_lookup_a_bad_table_file_refuses_to_start(graph, tmp_path):
    """force_lookup:=true with a table that cannot be read: no controller (so no command;
    the DAQ's watchdog holds every valve), the reason in its log."""
    bad = tmp_path / 'table.csv'
    bad.write_text('not,a\nforce,table\n')
    proc = graph.launch(
        ['controller', '--ros-args', '-r', f'__ns:={NS}_badtable']
        + ['-p', 'force_lookup:=true', '-p', f'table_file:={bad}'],
        name='controller_badtable',
    )
    assert proc.popen.wait(timeout=30) != 0
    log = proc.log()
    assert 'refusing to start' in log and f'{bad}:1: not a number' in log, log[-2000:]
