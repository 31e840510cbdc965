"""The thesis's 10 mm bend square wave at 200 N, B = 0.4 mm, in lockstep, recorded to a bag;
the metrics are read back from the bag. And the faults of a running graph."""

from __future__ import annotations

import json
import signal
import subprocess
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from ros_harness import wait_recording
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger

from tensegrity_msgs.msg import ControllerState, MuscleSensors, ValveCommand

NS = '/tensegrity'


def _launch_lockstep(graph, repo, demand_args, recorder=None):
    """The lockstep graph; with ``recorder``, the plant last, once the recorder takes the
    loop's other topics (the run takes under a second: a topic it subscribes to later is
    missing from the bag; the plant itself waits for its sensors' subscribers)."""
    common = ['--ros-args', '-r', f'__ns:={NS}']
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
    graph.launch(
        ['demand_generator', *common, '-p', 'use_sim_time:=true', *demand_args],
        name='demand_generator',
    )
    if recorder is not None:
        wait_recording(recorder, NS, ('muscle/forces', 'valve/command', 'demand'))
    # The first sample once the force lookup, the controller and the recorder subscribe.
    graph.launch(
        [
            'plant',
            *common,
            '--params-file',
            f'{repo}/config/plant.yaml',
            '-p',
            'mode:=lockstep',
            '-p',
            'start_subscribers:=3',
            '-p',
            'structure_file:=rig.yaml',
        ],
        name='plant',
    )


def _demo(repo, runs, *options: str):
    out = subprocess.run(
        ['bash', f'{repo}/scripts/demo.sh', '--runs', str(runs), *options],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    (run,) = runs.iterdir()
    return run


@pytest.mark.slow
def test_the_demo_on_a_structure_of_its_own_is_its_offline_scenario(repo, tmp_path):
    """scripts/demo.sh --structure prism3_muscles.yaml: the whole lockstep graph (plant,
    force lookup, controller with the prism's derived rx, ry) runs the same sample-by-sample
    loop as the offline scenario, so their metrics agree (to the metrics' 4 decimals)."""
    from dataclasses import replace

    from tensegrity_control.offline.scenario import SCENARIOS, run_scenario

    run = _demo(repo, tmp_path / 'runs', '--structure', 'prism3_muscles.yaml')
    graph = json.loads((run / 'plots' / 'metrics.json').read_text())
    sc = replace(SCENARIOS['square10-b04'], structure='prism3_muscles.yaml')
    offline = run_scenario(sc, duration=9.0).metrics
    assert sorted(graph['steady_state_error_mm']) == ['rx', 'ry']
    assert graph['steady_state_error_mm'] == pytest.approx(
        offline['steady_state_error_mm'], abs=2e-4
    )
    assert graph['force_error_N'] == pytest.approx(offline['force_error_N'], abs=0.01)
    assert graph['limit_cycle'] is False and graph['samples'] == 901


def _sensor_log_and_stamps(bag):
    from rclpy.serialization import deserialize_message

    from tensegrity_msgs.msg import MuscleSensors
    from tensegrity_tools.bag import read_bag

    pairs = []
    for m in read_bag(bag, [f'{NS}/muscle/sensors']):
        s = deserialize_message(m.data, MuscleSensors).header.stamp
        pairs.append((m.log_time, s.sec * 10**9 + s.nanosec))
    return pairs


@pytest.mark.slow
def test_the_demo_twice_holds_exactly_the_run_with_identical_metrics(ros, repo, tmp_path):
    """scripts/demo.sh (lockstep, stop_at, demands sent ahead): the same run, twice."""
    runs = [_demo(repo, tmp_path / f'runs{k}') for k in range(2)]
    metrics = [json.loads((r / 'plots' / 'metrics.json').read_text()) for r in runs]
    assert metrics[0] == metrics[1]
    # README "Results": the demo's 10 mm bend square wave at 200 N, B = 0.4 mm
    # (each command 2 ms after its sample: offline, run_scenario(..., duration=9.0) gives the
    # same 0.2097 mm)
    assert metrics[0]['steady_state_error_mm']['bend'] == pytest.approx(0.21, abs=0.02)
    assert metrics[0]['force_error_N'] == pytest.approx(1.28, abs=0.2)
    assert metrics[0]['limit_cycle'] is False
    # every sample 0 ... 9.00 s answered with its demand: none held for 'no demand yet'
    # (the demand generator's first batch starts at the clock's time, not at its lead)
    assert metrics[0]['samples'] == 901
    for run in runs:
        info = (run / 'bag_info.txt').read_text()
        counts = {line.split()[0]: int(line.split()[-1]) for line in info.splitlines()[3:]}
        # 3 s at zero and two 3 s periods: samples 0 ... 9.00 s, the latched markers too
        assert counts[f'{NS}/muscle/sensors'] == 901 and counts['/clock'] >= 901
        assert counts[f'{NS}/form_find/markers'] == 1
        pairs = _sensor_log_and_stamps(run / 'bag')
        assert all(log == stamp for log, stamp in pairs)  # one clock: log time = stamp
        assert pairs[-1][1] == 9 * 10**9
        assert (run / 'plots' / 'muscles.png').stat().st_size > 10000
    # Played with --clock (at 3x), the replay is paced by the run's simulated time.
    got, clock = [], []
    subs = [
        ros.node.create_subscription(Clock, '/clock', lambda m: clock.append(m), 1000),
        ros.node.create_subscription(
            MuscleSensors, f'{NS}/muscle/sensors', lambda m: got.append(time.monotonic()), 1000
        ),
    ]
    try:
        player = subprocess.Popen(
            ['tensegrity-bag', 'play', str(runs[0] / 'bag'), '--clock', '--rate', '3']
            + ['--topics', f'{NS}/muscle/sensors', '--wait-subscribers', '20'],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
        )
        ros.wait(lambda: len(got) >= 901, 60, 'the replayed samples')
        assert player.wait(timeout=30) == 0
    finally:
        for sub in subs:
            ros.node.destroy_subscription(sub)
    # paced by the run's 9 s of simulated time at 3x: never faster, a little slower if loaded
    assert 2.9 < got[-1] - got[0] < 3.6
    seconds = [c.clock.sec + 1e-9 * c.clock.nanosec for c in clock]
    assert seconds[0] == pytest.approx(0.0, abs=0.011) and seconds[-1] == pytest.approx(9.0)
    assert all(b >= a for a, b in zip(seconds, seconds[1:]))


def test_killed_plant_means_hold_then_resume(ros, graph, repo):
    common = ['--ros-args', '-r', f'__ns:={NS}']
    plant = graph.launch(['plant', *common, '-p', 'structure_file:=rig.yaml'], name='plant')
    graph.launch(['force_lookup', *common], name='force_lookup')
    graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml'],
        name='controller',
    )
    graph.launch(
        [
            'demand_generator',
            *common,
            '-p',
            "kinds:=['constant', 'constant', 'constant']",
            '-p',
            'offsets:=[0.005, 0.0, 0.0]',
            '-p',
            'delays:=[0.0, 0.0, 0.0]',
        ],
        name='demand',
    )
    commands, arrivals, diags, states = [], [], [], []

    def on_command(m):
        commands.append(m)
        arrivals.append(time.monotonic())

    subs = [
        ros.node.create_subscription(ValveCommand, f'{NS}/valve/command', on_command, 100),
        ros.node.create_subscription(DiagnosticArray, '/diagnostics', diags.append, 100),
        ros.node.create_subscription(
            ControllerState, f'{NS}/controller/state', states.append, 100
        ),
    ]
    try:
        # Running means controlling (a command answers each sample, a hold too).
        ros.wait(lambda: any(not s.holding for s in states), 60, 'the graph controlling')
        ros.wait(lambda: len(commands) > 100, 60, 'the graph running')
        plant.send_signal(signal.SIGKILL)
        killed = time.monotonic()
        ros.wait(
            lambda: any(t > killed and not any(c.command) for c, t in zip(commands, arrivals)),
            5,
            'an all-hold command after the plant died',
        )
        first = next(t for c, t in zip(commands, arrivals) if t > killed and not any(c.command))
        assert first - killed < 0.030 + 0.020  # 3 samples, plus a watchdog tick and transport
        ros.wait(
            lambda: any(
                s.level == DiagnosticStatus.ERROR and 'older than' in s.message
                for d in diags
                for s in d.status
            ),
            5,
            'the hold on /diagnostics',
        )
        n = len(commands)
        graph.launch(['plant', *common, '-p', 'structure_file:=rig.yaml'], name='plant_again')
        ros.wait(lambda: len(commands) > n + 50, 60, 'commands again after the restart')
        m = len(states)
        ros.wait(lambda: any(not s.holding for s in states[m:]), 20, 'control resumed')
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)


@pytest.mark.slow
def test_replayed_bag_reproduces_the_valve_commands(ros, graph, repo, tmp_path):
    """Record a lockstep run, play its sensors, forces and demands into a fresh controller
    (another namespace) and compare its commands with the recorded ones, sample by sample."""
    bag = tmp_path / 'run'
    rec = graph.launch(['tensegrity-bag', 'record', '-o', str(bag)], name='recorder')
    _launch_lockstep(
        graph,
        repo,
        [
            '-p',
            "kinds:=['constant', 'constant', 'constant']",
            '-p',
            'offsets:=[0.006, 0.0, 0.0]',
            '-p',
            'delays:=[0.0, 0.0, 0.0]',
        ],
        recorder=rec,
    )
    clock = []
    sub = ros.node.create_subscription(Clock, '/clock', clock.append, 10)
    ros.wait(lambda: clock and clock[-1].clock.sec >= 4, 300, '4 s of simulated time')
    ros.node.destroy_subscription(sub)
    rec.send_signal(signal.SIGINT)
    rec.popen.wait(timeout=20)
    for p in graph.processes:
        if p.name != 'recorder':
            p.stop()
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(next(bag.glob('*.mcap')), 'rb') as f:
        recorded = {
            (m.header.stamp.sec, m.header.stamp.nanosec): list(m.command)
            for _, _, _, m in make_reader(
                f, decoder_factories=[DecoderFactory()]
            ).iter_decoded_messages(topics=[f'{NS}/valve/command'])
        }
    replayed = {}
    sub = ros.node.create_subscription(
        ValveCommand,
        '/replay/valve/command',
        lambda m: replayed.__setitem__(
            (m.header.stamp.sec, m.header.stamp.nanosec), list(m.command)
        ),
        1000,
    )
    try:
        graph.launch(
            [
                'controller',
                '--ros-args',
                '-r',
                '__ns:=/replay',
                '--params-file',
                f'{repo}/config/controller.yaml',
                '-p',
                'stale_samples:=1000',
            ],
            name='fresh_controller',
        )
        ros.wait(
            lambda: ros.node.count_subscribers('/replay/muscle/sensors') > 0,
            20,
            'the fresh controller',
        )
        graph.launch(
            [
                'tensegrity-bag',
                'play',
                str(bag),
                '--wait-subscribers',
                '20',
                '--topics',
                f'{NS}/demand',
                f'{NS}/muscle/sensors',
                f'{NS}/muscle/forces',
                '--remap',
                f'{NS}/demand:=/replay/demand',
                '--remap',
                f'{NS}/muscle/sensors:=/replay/muscle/sensors',
                '--remap',
                f'{NS}/muscle/forces:=/replay/muscle/forces',
            ],
            name='player',
        )
        ros.wait(lambda: len(replayed) > 300, 120, 'the fresh controller answering the replay')
        ros.spin_for(1.0)
    finally:
        ros.node.destroy_subscription(sub)
    # Compare the samples after the first demand reached both controllers (the recorder
    # logs a message when it arrives there, so the first demand may fall one sample
    # earlier or later in the replay; the controller has no other memory).
    common = sorted(set(recorded) & set(replayed))
    active = [k for k in common if any(recorded[k]) and any(replayed[k])]
    start = active[0] if active else common[0]
    compared = [k for k in common if k >= start][:300]
    assert len(compared) > 200
    same = sum(recorded[k] == replayed[k] for k in compared)
    assert same == len(compared), f'{len(compared) - same} of {len(compared)} commands differ'


@pytest.mark.slow
def test_a_twin_fitted_to_a_recorded_run_finds_the_perturbed_plant(ros, graph, repo, tmp_path):
    """A lockstep run of a plant with supply area x 0.8, damping x 1.5 and muscle 0 2 mm long,
    recorded; tensegrity-twin --fit on the bag recovers each parameter."""
    import yaml

    plant_file = tmp_path / 'perturbed.yaml'
    plant_file.write_text(
        yaml.safe_dump(
            {
                'pneumatics': {'valve': {'supply_area': 0.8 * 0.37e-6}},
                'plant': {'muscle_damping': 225.0, 'muscle_length_offsets': [0.002, 0, 0, 0]},
            }
        )
    )
    common = ['--ros-args', '-r', f'__ns:={NS}']
    bag = tmp_path / 'run'
    rec = graph.launch(['tensegrity-bag', 'record', '--use-sim-time', '-o', str(bag)])
    plant = graph.launch(
        ['plant', *common, '--params-file', f'{repo}/config/plant.yaml']
        + ['-p', 'mode:=lockstep', '-p', 'start_subscribers:=3', '-p', 'stop_at:=6.0']
        + ['-p', f'plant_file:={plant_file}', '-p', 'start_on_trigger:=true'],
        name='plant',
    )
    graph.launch(['force_lookup', *common, '-p', 'use_sim_time:=true'], name='force_lookup')
    graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + ['-p', 'use_sim_time:=true', '-p', 'demand_coverage:=true'],
        name='controller',
    )
    graph.launch(
        ['demand_generator', *common, '-p', 'use_sim_time:=true', '-p', 'lead:=0.1'],
        name='demand',
    )
    # The run takes about a second: it starts once the recorder takes what the twin reads,
    # and is over when the plant says so (a /clock subscriber could match after its end).
    wait_recording(rec, NS, ('muscle/sensors', 'valve/state', 'valve/command', 'muscle/forces'))
    start = ros.node.create_client(Trigger, f'{NS}/plant/start')
    ros.wait(start.service_is_ready, 30, 'plant/start')
    started = start.call_async(Trigger.Request())
    ros.wait(started.done, 10, 'the answer of plant/start')
    ros.wait(lambda: 'stopped at 6.000 s' in plant.log(), 300, '6 s of simulated time')
    ros.node.destroy_client(start)
    ros.spin_for(1.0)
    rec.send_signal(signal.SIGINT)
    assert rec.popen.wait(timeout=20) == 0
    out = subprocess.run(
        ['tensegrity-twin', str(bag), '--out', str(tmp_path / 'twin')]
        + ['--fit', 'supply_area', 'muscle_damping', 'zero_offsets'],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert len(report['errors']['dof_mm']['max']) == 3  # the rig file's own P: 3 coordinates
    values = report['fit']['values']
    assert values['supply_area'] == pytest.approx(0.8 * 0.37e-6, rel=0.05)
    assert values['muscle_damping'] == pytest.approx(225.0, rel=0.05)
    assert values['zero_offsets'][0] == pytest.approx(0.002, abs=0.2e-3)
    assert all(abs(v) < 0.2e-3 for v in values['zero_offsets'][1:])
    fit = report['fit']
    assert fit['rms_after']['displacement_mm'] < fit['rms_before']['displacement_mm'] / 5
    assert (tmp_path / 'twin' / 'twin.png').stat().st_size > 10000
    assert (tmp_path / 'twin' / 'fitted.yaml').is_file()
