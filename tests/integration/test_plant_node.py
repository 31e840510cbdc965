"""The plant node with the real force_lookup and controller nodes, real-time and lockstep."""

from __future__ import annotations

import time

import numpy as np
import pytest

from tensegrity_msgs.msg import ControllerState, Demand, MuscleForces, MuscleSensors

NS = '/plant_test'


def _graph(graph, repo, mode, sim_time):
    common = ['--ros-args', '-r', f'__ns:={NS}']
    graph.launch(
        ['plant', *common, '-p', f'mode:={mode}', '-p', 'structure_file:=rig.yaml'], name='plant'
    )
    graph.launch(['force_lookup', *common, '-p', f'use_sim_time:={sim_time}'], name='force_lookup')
    graph.launch(
        [
            'controller',
            *common,
            '--params-file',
            f'{repo}/config/controller.yaml',
            '-p',
            f'use_sim_time:={sim_time}',
        ],
        name='controller',
    )


def _run(ros, mode, sim_time, graph, repo, samples):
    _graph(graph, repo, mode, sim_time)
    sensors, states = [], []
    subs = [
        ros.node.create_subscription(MuscleSensors, f'{NS}/muscle/sensors', sensors.append, 1000),
        ros.node.create_subscription(
            ControllerState, f'{NS}/controller/state', states.append, 1000
        ),
    ]
    demand = ros.node.create_publisher(Demand, f'{NS}/demand', 10)
    try:
        ros.wait(lambda: demand.get_subscription_count() > 0, 30, 'the controller')
        ros.wait(lambda: len(states) > 5, 30, 'controller states')
        demand.publish(Demand(position=[0.005, 0.0, 0.0], force=[200.0]))
        start = len(states)
        # Answered steps, not states: under load some samples are held as stale, and the
        # force ramp (about 1 N a step here) advances only on answered ones.
        ros.wait(
            lambda: sum(not s.holding for s in states[start:]) > samples,
            120,
            f'{samples} answered control steps',
        )
        return sensors, states
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)
        ros.node.destroy_publisher(demand)


def test_realtime_closed_loop(ros, graph, repo):
    sensors, states = _run(ros, 'realtime', 'false', graph, repo, 400)
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in sensors[-200:]])
    assert np.median(np.diff(stamps)) == pytest.approx(0.01, abs=0.001)  # 100 Hz
    last = [s for s in states if not s.holding][-1]
    assert last.position_feedback[0] == pytest.approx(0.005, abs=1.0e-3)  # moved to +5 mm bend
    holds = sum(s.holding for s in states)
    assert last.force_feedback[0] == pytest.approx(200.0, abs=15.0), f'{holds} held states'


def _run_demand_first(ros, graph, repo, samples, ns):
    """Controller and force lookup first, the demand delivered, then the lockstep plant:
    every input of the loop is then fixed before the first sample. (A namespace per run:
    the last run's stopped nodes stay matched until their DDS leases expire.)"""
    common = ['--ros-args', '-r', f'__ns:={ns}']
    graph.launch(['force_lookup', *common, '-p', 'use_sim_time:=true'], name='force_lookup')
    graph.launch(
        [
            'controller',
            *common,
            '--params-file',
            f'{repo}/config/controller.yaml',
            '-p',
            'use_sim_time:=true',
        ],
        name='controller',
    )
    demand = ros.node.create_publisher(Demand, f'{ns}/demand', 10)
    sensors = []
    sub = ros.node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', sensors.append, 1000)
    try:
        ros.wait(lambda: demand.get_subscription_count() > 0, 30, 'the controller')
        demand.publish(Demand(position=[0.005, 0.0, 0.0], force=[200.0]))
        ros.spin_for(1.0)
        # First sample once the force lookup, the controller and this test subscribe.
        graph.launch(
            [
                'plant',
                *common,
                '-p',
                'mode:=lockstep',
                '-p',
                'start_subscribers:=3',
                '-p',
                'structure_file:=rig.yaml',
            ],
            name='plant',
        )
        ros.wait(
            lambda: (
                len({m.header.stamp.nanosec + 10**9 * m.header.stamp.sec for m in sensors})
                > samples
            ),
            120,
            f'{samples} lockstep samples',
        )
        return sensors
    finally:
        ros.node.destroy_subscription(sub)
        ros.node.destroy_publisher(demand)


@pytest.mark.slow
def test_lockstep_is_deterministic(ros, graph, repo):
    runs = []
    for run in range(2):
        sensors = _run_demand_first(ros, graph, repo, 200, f'{NS}_det{run}')
        stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in sensors]
        # One sample per 10 ms of sim time (a pending sample is re-sent while nobody answers).
        assert np.all(np.diff(sorted(set(stamps))) == 10_000_000)
        runs.append({s: list(m.pressure) for s, m in zip(stamps, sensors)})
        graph.shutdown()
        graph.processes.clear()
    # Both runs from their first sample (the plant waited for this test's subscription).
    common = sorted(set(runs[0]) & set(runs[1]))
    assert common[0] == 0 and len(common) > 200
    # The same closed-loop run, sample for sample (and it moved: the demand is 5 mm).
    assert [runs[0][s] for s in common] == [runs[1][s] for s in common]
    assert runs[0][common[-1]] != runs[0][common[0]]


def test_plant_and_daq_publish_the_same_fields(ros, graph, repo, tmp_path):
    got = {'plant': [], 'daq': []}
    graph.launch(
        ['plant', '--ros-args', '-r', '__ns:=/cmp_plant', '-p', 'structure_file:=rig.yaml'],
        name='plant_cmp',
    )
    graph.launch(
        [
            'daq',
            '--ros-args',
            '-r',
            '__ns:=/cmp_daq',
            '-p',
            'backend:=fake',
            '-p',
            f'calibration_file:={repo}/config/daq_calibration.yaml',
        ],
        name='daq_cmp',
    )
    subs = [
        ros.node.create_subscription(MuscleSensors, f'/cmp_{k}/muscle/sensors', got[k].append, 100)
        for k in ('plant', 'daq')
    ]
    try:
        ros.wait(
            lambda: len(got['plant']) > 120 and len(got['daq']) > 120, 30, 'samples from both'
        )
        for k in got:
            m = got[k][-1]
            assert (
                len(m.pressure),
                len(m.displacement),
                len(m.voltage),
                len(m.channel_status),
            ) == (4, 4, 8, 8)
            assert list(m.channel_status) == [0] * 8
            stamps = [x.header.stamp.sec + 1e-9 * x.header.stamp.nanosec for x in got[k][-100:]]
            assert np.median(np.diff(stamps)) == pytest.approx(0.01, abs=0.001)
        p, d = got['plant'][-1], got['daq'][-1]
        # Same units and the same calibration: pressure [Pa] = 1e5 x volts, displacement
        # [m] = 0.125 - 0.025 x volts; both rigs rest near 2 bar gauge and mid-stroke.
        for m in (p, d):
            np.testing.assert_allclose(m.pressure, np.array(m.voltage[:4]) * 1e5, rtol=1e-9)
            np.testing.assert_allclose(
                m.displacement, 0.125 - 0.025 * np.array(m.voltage[4:]), atol=1e-12
            )
        np.testing.assert_allclose(p.pressure, d.pressure, rtol=0.02)
        np.testing.assert_allclose(p.displacement, d.displacement, atol=0.002)
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)


def test_plant_and_force_lookup_started_from_root_find_their_default_files(ros, graph):
    """Packaged data is found the installed way, from any working directory."""
    ns = '/from_root'
    common = ['--ros-args', '-r', f'__ns:={ns}']
    graph.launch(['plant', *common], name='plant_root', cwd='/')
    graph.launch(['force_lookup', *common], name='lookup_root', cwd='/')
    forces = []
    ros.node.create_subscription(MuscleForces, f'{ns}/muscle/forces', forces.append, 100)

    def looked_up():  # a start-up under load may supersede a backlog: those hold no forces
        return [f for f in forces if not any(g & MuscleForces.FLAG_SUPERSEDED for g in f.flag)]

    ros.wait(lambda: len(looked_up()) >= 5, 30.0, 'forces computed from the plant started in /')
    assert all(len(f.force) == 4 and all(x > 0 for x in f.force) for f in looked_up())


def test_plant_applies_only_commands_that_answer_its_recent_samples(ros, graph):
    """As the DAQ does: a stale or replayed command moves no simulated valve."""
    from tensegrity_msgs.msg import ValveCommand, ValveState

    ns = '/plant_window'
    graph.launch(['plant', '--ros-args', '-r', f'__ns:={ns}'], name='plant_window')
    samples, states = [], []
    ros.node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', samples.append, 100)
    ros.node.create_subscription(ValveState, f'{ns}/valve/state', states.append, 1000)
    pub = ros.node.create_publisher(ValveCommand, f'{ns}/valve/command', 10)
    ros.wait(lambda: len(samples) > 5 and pub.get_subscription_count() > 0, 30, 'the plant')

    def send(stamp, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            msg = ValveCommand(command=[1, 1, 1, 1])
            msg.header.stamp = stamp() if callable(stamp) else stamp
            pub.publish(msg)
            ros.spin_for(0.01)

    old = samples[0].header.stamp
    ros.spin_for(0.2)
    n = len(states)
    send(old, 0.5)
    assert states[n:] and all(not any(s.applied) for s in states[n:])
    assert states[-1].dropped_commands >= 20
    send(lambda: samples[-1].header.stamp, 0.5)  # answering the newest sample: applied
    assert any(list(s.applied) == [1, 1, 1, 1] for s in states[n:])


def test_a_lockstep_plant_started_on_trigger_sends_nothing_before_plant_start(ros, graph):
    """start_on_trigger: subscribers and a commander are not enough; plant/start is."""
    from std_srvs.srv import Trigger

    from tensegrity_msgs.msg import ValveCommand

    ns = '/plant_trigger'
    graph.launch(
        ['plant', '--ros-args', '-r', f'__ns:={ns}', '-p', 'mode:=lockstep']
        + ['-p', 'start_subscribers:=1', '-p', 'start_on_trigger:=true', '-p', 'stop_at:=0.05'],
        name='plant_trigger',
    )
    samples: list[MuscleSensors] = []
    pub = ros.node.create_publisher(ValveCommand, f'{ns}/valve/command', 10)

    def answer(msg):  # an all-hold for every sample: the lockstep run goes on to stop_at
        samples.append(msg)
        pub.publish(ValveCommand(header=msg.header, command=[0, 0, 0, 0]))

    ros.node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', answer, 100)
    client = ros.node.create_client(Trigger, f'{ns}/plant/start')
    ros.wait(lambda: client.service_is_ready() and pub.get_subscription_count() > 0, 30, 'plant')
    ros.spin_for(1.0)  # matched, and well past the start's settling time
    assert samples == []
    future = client.call_async(Trigger.Request())
    ros.wait(future.done, 10, 'plant/start')
    assert future.result().success
    ros.wait(lambda: samples, 10, 'the first sample')
    assert (samples[0].header.stamp.sec, samples[0].header.stamp.nanosec) == (0, 0)
    ros.wait(lambda: len(samples) == 6, 10, 'the run to stop_at (6 samples)')
    ros.spin_for(0.5)
    assert len(samples) == 6
    # After stop_at a call starts nothing, and says so (it answered "running").
    again = client.call_async(Trigger.Request())
    ros.wait(again.done, 10, 'plant/start again')
    assert not again.result().success and 'the run is over' in again.result().message


@pytest.mark.slow
def test_a_lockstep_plant_restarted_from_zero_and_control_resumes(ros, graph, repo):
    """The plant crashes and is started again: its clock and stamps jump back to 0; the
    controller restarts its pairing (one held sample) and controls from the next sample."""
    ns = f'{NS}_restart'
    common = ['--ros-args', '-r', f'__ns:={ns}']
    plant = [
        'plant',
        *common,
        '-p',
        'mode:=lockstep',
        '-p',
        'start_subscribers:=2',  # the force lookup and the controller
        '-p',
        'structure_file:=rig.yaml',
    ]
    graph.launch(['force_lookup', *common, '-p', 'use_sim_time:=true'], name='force_lookup')
    graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + ['-p', 'use_sim_time:=true'],
        name='controller',
    )
    states: list[ControllerState] = []
    arrivals: list[float] = []

    def on_state(msg):
        states.append(msg)
        arrivals.append(time.monotonic())

    sub = ros.node.create_subscription(ControllerState, f'{ns}/controller/state', on_state, 1000)
    demand = ros.node.create_publisher(Demand, f'{ns}/demand', 10)

    def stamp(m):
        return m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec

    try:
        ros.wait(lambda: demand.get_subscription_count() > 0, 30, 'the controller')
        demand.publish(Demand(position=[0.005, 0.0, 0.0], force=[200.0]))
        ros.spin_for(1.0)
        first = graph.launch(plant, name='plant')
        ros.wait(lambda: states and stamp(states[-1]) > 2.0, 60, '2 s of the first run')
        first.popen.kill()  # a crash: no clean shutdown
        first.popen.wait(timeout=5)
        n = len(states)
        graph.launch(plant, name='plant_again')
        ros.wait(
            lambda: any(stamp(m) < 1.0 for m in states[n:]), 60, 'the restarted run (t from 0)'
        )
        k = next(i for i in range(n, len(states)) if stamp(states[i]) < 1.0)
        ros.wait(lambda: len(states) > k + 150, 60, '1.5 s of the restarted run')
        active = [i for i in range(k, len(states)) if not states[i].holding]
        assert active, [s.hold_reason for s in states[k : k + 5]]
        # One held sample, then control: the first state of the new run past t = 0 controls.
        assert all(stamp(states[i]) == 0.0 for i in range(k, active[0]))
        assert 'restarting' in states[k].hold_reason
        # In wall time, as soon as DDS delivers again: Fast DDS re-matching a process
        # restarted after kill -9 took up to 2.0 s here on a loaded 2-core machine.
        assert arrivals[active[0]] - arrivals[k] < 3.0
        assert all(not states[i].holding for i in range(active[0], len(states)))
        assert any(any(states[i].uc) for i in active)  # and it acts on the new run
    finally:
        ros.node.destroy_subscription(sub)
        ros.node.destroy_publisher(demand)


def test_two_commanders_on_the_simulated_rig_hold_every_valve_and_are_named(ros, graph):
    """The DAQ's rule in simulation: a second controller means all valves held."""
    from diagnostic_msgs.msg import DiagnosticArray
    from ros_harness import diagnostics_error

    from tensegrity_msgs.msg import ValveCommand, ValveState

    ns = f'{NS}_two'
    graph.launch(['plant', '--ros-args', '-r', f'__ns:={ns}'], name='plant')
    states, diags, sensors = [], [], []
    subs = [
        ros.node.create_subscription(ValveState, f'{ns}/valve/state', states.append, 100),
        ros.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 100),
        ros.node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', sensors.append, 10),
    ]
    pub = ros.node.create_publisher(ValveCommand, f'{ns}/valve/command', 10)

    def command(u, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if sensors:
                msg = ValveCommand(command=u)
                msg.header.stamp = sensors[-1].header.stamp
                pub.publish(msg)
            ros.spin_for(0.01)

    try:
        ros.wait(lambda: len(sensors) > 5, 30, 'plant samples')
        command([1, 0, 0, 0], 0.5)
        assert list(states[-1].applied) == [1, 0, 0, 0]
        other = graph.launch(
            ['tensegrity-topic', 'pub', f'{ns}/valve/command', 'tensegrity_msgs/msg/ValveCommand']
            + ['{command: [1, 1, 1, 1]}', '--rate', '100', '--times', '100000'],
            name='second_controller',
        )
        ros.wait(
            lambda: (
                diagnostics_error(diags, 'tensegrity_topic_cli')
                and diagnostics_error(diags, 'pytest_probe')
            ),
            20,
            'the conflict error naming both publishers',
        )
        n = len(states)
        command([1, 0, 0, 0], 0.3)
        held = states[n:]
        assert held and all(list(s.applied) == [0, 0, 0, 0] for s in held)
        assert any('conflict' in s.overrides for s in held)
        other.stop()
        ros.spin_for(0.5)
        command([1, 0, 0, 0], 0.3)
        assert list(states[-1].applied) == [1, 0, 0, 0]
        # and the watchdog: no command -> held, logged, counted
        ros.wait(
            lambda: (
                list(states[-1].applied) == [0, 0, 0, 0] and 'watchdog' in states[-1].overrides
            ),
            2,
            'the watchdog to hold',
        )
        ros.wait(
            lambda: any(
                kv.key == 'watchdog_trips' and int(kv.value) >= 1
                for d in diags
                for st in d.status
                if st.name.endswith(f'{ns}/plant: plant')
                for kv in st.values
            ),
            5,
            'the watchdog trip counted on /diagnostics',
        )
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)
        ros.node.destroy_publisher(pub)


def _leak_opened(diags):
    """The stamp of the plant's first report of the injected leak [s], or None."""
    for d in diags:
        if any('leak opened' in st.message for st in d.status):
            return d.header.stamp.sec + 1e-9 * d.header.stamp.nanosec
    return None


@pytest.mark.slow
@pytest.mark.parametrize('leak', [0.0, 1e-8])
def test_the_live_twin_flags_a_leaking_muscle_and_stays_quiet_on_a_healthy_rig(
    ros, graph, repo, tmp_path, leak
):
    """The twin node beside a real-time plant holding 200 N, whose muscle 1 starts leaking
    4 s in, through a 1e-8 m^2 orifice (about 45 Pa per sample at 3.4 bar gauge): flagged
    within 2 s of the onset; without the leak: silence."""
    import yaml
    from diagnostic_msgs.msg import DiagnosticArray
    from ros_harness import diagnostics_error

    from tensegrity_msgs.msg import PredictionError

    ns = f'{NS}_twin{int(leak > 0)}'
    common = ['--ros-args', '-r', f'__ns:={ns}']
    plant_file = tmp_path / 'plant.yaml'
    plant_file.write_text(yaml.safe_dump({'plant': {'leak_areas': [0.0, leak, 0.0, 0.0]}}))
    errors, diags = [], []
    subs = [
        ros.node.create_subscription(PredictionError, f'{ns}/twin/error', errors.append, 1000),
        ros.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 100),
    ]
    try:
        graph.launch(['twin', *common], name='twin')
        ros.wait(lambda: ros.node.count_publishers(f'{ns}/twin/error') > 0, 30, 'the twin')
        ros.spin_for(1.0)
        graph.launch(
            ['plant', *common, '-p', f'plant_file:={plant_file}', '-p', 'leak_after:=4.0'],
            name='plant',
        )
        graph.launch(['force_lookup', *common], name='force_lookup')
        graph.launch(
            ['controller', *common, '--params-file', f'{repo}/config/controller.yaml'],
            name='controller',
        )
        demand = ros.node.create_publisher(Demand, f'{ns}/demand', 10)
        ros.wait(lambda: demand.get_subscription_count() > 0, 30, 'the controller')
        demand.publish(Demand(position=[0.0, 0.0, 0.0], force=[200.0]))
        ros.wait(lambda: len(errors) > 10, 30, 'predictions')
        first = errors[0].header.stamp.sec + 1e-9 * errors[0].header.stamp.nanosec
        ros.wait(lambda: len(errors) > 700, 60, '7 s of predictions')
        flagged = [
            e.header.stamp.sec + 1e-9 * e.header.stamp.nanosec - first
            for e in errors
            if e.flagged[1]
        ]
        if leak:
            # the plant says when the fault went in (its diagnostics carry its clock)
            ros.wait(lambda: _leak_opened(diags) is not None, 5, 'the injected leak')
            onset = _leak_opened(diags) - first
            assert flagged and 0.0 < flagged[0] - onset < 2.0, (onset, flagged[:3])
            assert not any(e.flagged[0] or e.flagged[2] or e.flagged[3] for e in errors)
            ros.wait(lambda: diagnostics_error(diags, 'leak suspected on muscle(s) [1]'), 5)
        else:
            assert not any(any(e.flagged) for e in errors)
            residuals = [x for e in errors for x in e.pressure_error if x == x]  # not NaN
            assert residuals and max(abs(x) for x in residuals) < 200.0
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)


def test_the_top_pose_of_each_sample_is_the_forward_kinematics_at_rest(ros, graph):
    """Valves held (no commander): the plant comes to rest; the pose it publishes with a
    sample equals the FK equilibrium at that sample's measured pressures (to the 16-bit
    pressure reading: ~3e-6 m here)."""
    from geometry_msgs.msg import PoseStamped
    from scipy.spatial.transform import Rotation

    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure
    from tensegrity_pneumatics.kinematics import ActuatedStatics
    from tensegrity_pneumatics.plant import Plant

    ns = f'{NS}_pose'
    graph.launch(['plant', '--ros-args', '-r', f'__ns:={ns}', '-p', 'structure_file:=rig.yaml'])
    sensors, poses = {}, {}

    def key(m):
        return (m.header.stamp.sec, m.header.stamp.nanosec)

    subs = [
        ros.node.create_subscription(
            MuscleSensors, f'{ns}/muscle/sensors', lambda m: sensors.update({key(m): m}), 1000
        ),
        ros.node.create_subscription(
            PoseStamped, f'{ns}/plant/top_pose', lambda m: poses.update({key(m): m}), 1000
        ),
    ]
    try:
        ros.wait(lambda: len(poses) > 300, 60, '3 s of poses')  # settled (damped in ~2 s)
        stamp = max(set(poses) & set(sensors))
        pose, sample = poses[stamp], sensors[stamp]
        assert pose.header.frame_id == 'world'
        statics = ActuatedStatics(Plant(Structure.load(resolve_structure('rig.yaml'))))
        eq = statics.forward(np.asarray(sample.pressure))
        centroid = statics.neutral[statics.top].mean(axis=0) + eq.pose[:3]
        p = pose.pose.position
        np.testing.assert_allclose([p.x, p.y, p.z], centroid, atol=2e-5)
        o = pose.pose.orientation
        rotvec = Rotation.from_quat([o.x, o.y, o.z, o.w]).as_rotvec()
        np.testing.assert_allclose(rotvec, eq.pose[3:], atol=1e-4)
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)


@pytest.mark.slow
def test_a_pose_demand_with_kinematic_transforms_brings_the_plant_there(ros, graph, repo):
    """``tensegrity-demand --pose`` (inverse kinematics, in the coordinates it asks the
    running controller for: config/controller_kinematic.yaml over config/controller.yaml)
    -> the real controller on the lockstep plant: its published top pose ends within 1 mm
    and 0.5 degrees of the request. (With the thesis's P, which the tool used whatever
    the controller ran, the plate went 30 mm astray.)"""
    from geometry_msgs.msg import PoseStamped
    from scipy.spatial.transform import Rotation
    from std_srvs.srv import Trigger

    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure
    from tensegrity_pneumatics.kinematics import ActuatedStatics
    from tensegrity_pneumatics.plant import Plant

    statics = ActuatedStatics(Plant(Structure.load(resolve_structure('rig.yaml'))))
    nan = float('nan')
    requested = np.array([0.015, nan, -0.010, nan, np.radians(0.5), nan])

    ns = f'{NS}_pose_demand'
    common = ['--ros-args', '-r', f'__ns:={ns}']
    graph.launch(['force_lookup', *common, '-p', 'use_sim_time:=true'], name='force_lookup')
    graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + [
            '--params-file',
            f'{repo}/config/controller_kinematic.yaml',
            '-p',
            'use_sim_time:=true',
        ],
        name='controller',
    )
    poses: list[PoseStamped] = []
    sub = ros.node.create_subscription(PoseStamped, f'{ns}/plant/top_pose', poses.append, 1000)
    start_client = ros.node.create_client(Trigger, f'{ns}/plant/start')
    try:
        ros.wait_for_subscriber(f'{ns}/demand', 30)  # the controller's (the CLI's only reader)
        cli = graph.launch(
            ['tensegrity-demand', 'constant', '--pose', '15', 'nan', '-10', 'nan', '0.5']
            + ['nan', '--force', '200', '--once', '--controller', f'{ns}/controller']
            + ['--topic', f'{ns}/demand'],
            name='demand_cli',
        )
        assert cli.popen.wait(timeout=60) == 0, cli.log()
        assert f'transforms of the running {ns}/controller' in cli.log()
        graph.launch(
            ['plant', *common, '-p', 'mode:=lockstep', '-p', 'start_subscribers:=2']
            + ['-p', 'structure_file:=rig.yaml', '-p', 'stop_at:=8.0']
            + ['-p', 'start_on_trigger:=true'],
            name='plant',
        )
        # The run takes about a second: started only once the plant's pose writer is
        # matched to this reader (else a slow discovery misses the run's every pose).
        ros.wait(lambda: sub.get_publisher_count() > 0, 30, 'the plant/top_pose writer')
        ros.wait_for_service(start_client, 30, 'plant/start')
        started = start_client.call_async(Trigger.Request())
        ros.wait(started.done, 30, 'plant/start answered')

        # The lockstep run is fast (about 800 samples a second): a reader can miss poses
        # in the burst (depth 10), never the last one (reliable). Wait for the run's end.
        def at_end():
            return poses and poses[-1].header.stamp.sec >= 8

        ros.wait(at_end, 120, 'the pose at the end of the 8 s run')
        last = poses[-1]
        start = statics.neutral[statics.top].mean(axis=0)
        p = last.pose.position
        moved = np.array([p.x, p.y, p.z]) - start
        o = last.pose.orientation
        twist = Rotation.from_quat([o.x, o.y, o.z, o.w]).as_rotvec()[1]
        assert abs(moved[0] - requested[0]) < 1e-3 and abs(moved[2] - requested[2]) < 1e-3, moved
        assert abs(np.degrees(twist - requested[4])) < 0.5, np.degrees(twist)
    finally:
        ros.node.destroy_subscription(sub)
        ros.node.destroy_client(start_client)


@pytest.mark.slow
def test_the_controller_with_its_own_force_lookup_closes_the_loop_alone(ros, graph, repo):
    """force_lookup:=true: no force_lookup node, no muscle/forces; the loop runs (a bend
    demand tracked within the dead band) and controller/state comes every 5th step."""
    from tensegrity_msgs.msg import ValveCommand

    ns = f'{NS}_fused'
    common = ['--ros-args', '-r', f'__ns:={ns}']
    graph.launch(['plant', *common, '-p', 'structure_file:=rig.yaml'], name='plant')
    graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + ['-p', 'force_lookup:=true', '-p', 'state_every:=5'],
        name='controller',
    )
    states, commands = [], []
    subs = [
        ros.node.create_subscription(
            ControllerState, f'{ns}/controller/state', states.append, 1000
        ),
        ros.node.create_subscription(ValveCommand, f'{ns}/valve/command', commands.append, 1000),
    ]
    pub = ros.node.create_publisher(Demand, f'{ns}/demand', 10)
    try:
        ros.wait(lambda: pub.get_subscription_count() > 0, 30, 'the controller')
        assert ros.node.count_publishers(f'{ns}/muscle/forces') == 0
        pub.publish(Demand(position=[0.005, 0.0, 0.0], force=[200.0]))
        ros.spin_for(6.0)
        active = [s for s in states if not s.holding]
        assert len(active) > 50, [s.hold_reason for s in states[-3:]]
        n_cmd = sum(1 for c in commands if c.header.stamp.sec >= active[0].header.stamp.sec)
        n_state = sum(1 for s in active)
        assert 4 < n_cmd / n_state < 6  # one state for every 5 steps while controlling
        last = active[-1]
        # within the dead band, which is in actuator space (B = 0.4 mm per muscle, plus one
        # ADC step of 7.6 um): the bend itself rests 0.4-0.65 mm short, where the run puts it
        band = np.abs(last.actuator_position_error).max()
        assert band <= 0.4e-3 + 7.6e-6, last.actuator_position_error
        assert abs(last.position_feedback[0] - 0.005) < 0.0008, last.position_feedback
        assert abs(last.force_feedback[0] - 200.0) < 5.0
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)
        ros.node.destroy_publisher(pub)


def test_a_plant_with_a_step_beyond_its_structures_stability_refuses_to_start(graph):
    """dt:=0.0003 (the rig's leapfrog limit is 0.279 ms): the plant refuses to start with
    the reason and publishes nothing, so no valve command is ever answered."""
    proc = graph.launch(
        ['plant', '--ros-args', '-r', '__ns:=/plant_long_step', '-p', 'dt:=0.0003'],
        name='plant_long_step',
    )
    assert proc.popen.wait(timeout=60) != 0
    log = proc.log()
    assert 'refusing to start' in log and 'too long for this structure' in log, log[-2000:]
    assert 'highest mode, 1142 Hz' in log, log[-2000:]


def test_a_lockstep_plant_with_max_speed_keeps_to_it(ros, graph):
    """max_speed:=4: 1.5 s of simulated time, answered at once, takes at least 0.375 s of
    wall time (and about that: the pacing is against the run's start)."""
    from tensegrity_msgs.msg import ValveCommand

    ns = '/plant_max_speed'
    graph.launch(
        ['plant', '--ros-args', '-r', f'__ns:={ns}', '-p', 'mode:=lockstep']
        + ['-p', 'start_subscribers:=1', '-p', 'max_speed:=4.0', '-p', 'stop_at:=1.5'],
        name='plant_max_speed',
    )
    arrivals: list[tuple[float, int]] = []
    pub = ros.node.create_publisher(ValveCommand, f'{ns}/valve/command', 100)

    def answer(msg: MuscleSensors) -> None:
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        arrivals.append((time.monotonic(), stamp))
        pub.publish(ValveCommand(header=msg.header, command=[0, 0, 0, 0]))

    ros.node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', answer, 100)
    ros.wait(lambda: arrivals and arrivals[-1][1] >= 1_500_000_000, 60, 'the run to 1.5 s')
    (w0, s0), (w1, s1) = arrivals[0], arrivals[-1]
    assert (s1 - s0) * 1e-9 == pytest.approx(1.5)
    assert 0.375 * 0.95 <= w1 - w0 < 0.375 + 0.5, arrivals[:3]


@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_the_plant_writes_each_answer_when_it_reaches_the_valves(ros, graph, mode):
    """Per sample two writes on valve/state, as the DAQ's: the sample's own (the command in
    force, at the sample's time) and its answer, in lockstep ``command_latency`` (here 3 ms)
    after the sample, in real time at the answer's own arrival (this process answers at
    once: within a few ms); the answer's write carries that answer."""
    from tensegrity_msgs.msg import ValveCommand, ValveState

    ns = f'/plant_writes_{mode}'
    params = ['-p', f'mode:={mode}', '-p', 'command_latency:=0.003']
    if mode == 'lockstep':
        params += ['-p', 'start_subscribers:=1', '-p', 'stop_at:=0.5']
    graph.launch(['plant', '--ros-args', '-r', f'__ns:={ns}', *params], name=f'plant_{mode}')
    patterns = [[1, 0, -1, 0], [0, 1, 0, -1]]
    answers: dict[int, list[int]] = {}
    states: list[ValveState] = []
    pub = ros.node.create_publisher(ValveCommand, f'{ns}/valve/command', 10)

    def answer(msg):
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        answers[stamp] = patterns[(len(answers) // 10) % 2]  # a new pattern every 10
        pub.publish(ValveCommand(header=msg.header, command=answers[stamp]))

    subs = [
        ros.node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', answer, 100),
        ros.node.create_subscription(ValveState, f'{ns}/valve/state', states.append, 1000),
    ]
    try:
        ros.wait(lambda: len(answers) >= 50, 30, '50 samples answered')
        ros.spin_for(0.2)
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)

    def ns_(t) -> int:
        return t.sec * 10**9 + t.nanosec

    late = [s for s in states if ns_(s.write_time) != ns_(s.header.stamp)]
    own = [s for s in states if ns_(s.write_time) == ns_(s.header.stamp)]
    assert len(own) >= 45 and len(late) >= 0.9 * len(own)
    offsets = np.array([ns_(s.write_time) - ns_(s.header.stamp) for s in late]) * 1e-9
    if mode == 'lockstep':
        np.testing.assert_allclose(offsets, 0.003, atol=1e-9)
    else:
        assert offsets.min() > 0 and np.median(offsets) < 0.005
    for s in late:
        assert list(s.applied) == answers[ns_(s.header.stamp)] == list(s.requested)
    # the sample's own write holds the answer before it (the first: none yet, closed)
    by_stamp = {ns_(s.header.stamp): s for s in late}
    stamps = sorted(answers)
    for before, now in zip(stamps, stamps[1:]):
        mine = [s for s in own if ns_(s.header.stamp) == now]
        if before in by_stamp and mine:
            assert list(mine[0].applied) == answers[before]
