"""The thesis's 10 mm bend square wave at 200 N, B = 0.4 mm, in lockstep, recorded to a bag;
the metrics are read back from the bag. And the faults of a running graph."""

from __future__ import annotations

import json
import signal
import subprocess
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosgraph_msgs.msg import Clock

from tensegrity_msgs.msg import ControllerState, ValveCommand

NS = '/tensegrity'


def _launch_lockstep(graph, repo, demand_args):
    common = ['--ros-args', '-r', f'__ns:={NS}']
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


def test_square_wave_in_lockstep_metrics_from_the_bag(ros, graph, repo, tmp_path):
    bag = tmp_path / 'run'
    rec = graph.launch(['tensegrity-bag', 'record', '-o', str(bag)], name='recorder')
    _launch_lockstep(
        graph,
        repo,
        [
            '-p',
            "kinds:=['square', 'constant', 'constant']",
            '-p',
            'amplitudes:=[0.01, 0.0, 0.0]',
            '-p',
            'periods:=[3.0, 3.0, 3.0]',
            '-p',
            'delays:=[3.0, 3.0, 3.0]',
            '-p',
            'force:=[200.0]',
        ],
    )
    clock = []
    sub = ros.node.create_subscription(Clock, '/clock', clock.append, 10)
    try:
        ros.wait(lambda: clock and clock[-1].clock.sec >= 9, 300, '9 s of simulated time')
    finally:
        ros.node.destroy_subscription(sub)
    rec.send_signal(signal.SIGINT)
    assert rec.popen.wait(timeout=20) == 0
    out = subprocess.run(
        ['tensegrity-plot', str(bag), '--out', str(tmp_path / 'plots')],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    metrics = json.loads((tmp_path / 'plots' / 'metrics.json').read_text())
    assert all(e < 0.4 for e in metrics['steady_state_error_mm'].values()), metrics
    assert metrics['force_error_N'] < 10.0
    assert (tmp_path / 'plots' / 'response.png').stat().st_size > 10000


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
