"""The graph split across two hosts, as the rig runs: the DAQ (fake board) or the plant on
the rig PC, force lookup, controller and recorder on a workstation, over DDS (UDP) on a
veth link between two network namespaces (tests/two_hosts.py). What the control side saw
is read back from the bag it recorded (log times: receipt on that host)."""

from __future__ import annotations

import json
import os
import signal
import time
from itertools import count

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from two_hosts import TwoHosts, two_hosts_unavailable

from tensegrity_control.analysis.response_metrics import response_metrics, steady_state_windows
from tensegrity_msgs.msg import ControllerState, MuscleSensors, ValveCommand
from tensegrity_tools.bag import read_bag

pytestmark = pytest.mark.skipif(bool(two_hosts_unavailable()), reason=two_hosts_unavailable())

NS = '/tensegrity'
COMMON = ['--ros-args', '-r', f'__ns:={NS}']
_TAGS = count()


@pytest.fixture
def hosts():
    with TwoHosts(f'{os.getpid() % 100000}n{next(_TAGS)}') as h:
        yield h


def _on(graph, host, peer, argv, name):
    return graph.launch(argv, name=name, env=host.env(peer), prefix=host.prefix())


def _control_side(graph, hosts, repo, bag, demand=None):
    c, d = hosts.control, hosts.daq
    rec = _on(graph, c, d, ['tensegrity-bag', 'record', '-o', str(bag)], 'recorder')
    _on(graph, c, d, ['force_lookup', *COMMON], 'force_lookup')
    _on(
        graph,
        c,
        d,
        ['controller', *COMMON, '--params-file', f'{repo}/config/controller.yaml'],
        'controller',
    )
    if demand is not None:
        _on(graph, c, d, ['demand_generator', *COMMON, *demand], 'demand')
    return rec


def _wait_log(proc, text, timeout):
    deadline = time.monotonic() + timeout
    while text not in proc.log():
        assert time.monotonic() < deadline, f'{proc.name}: no {text!r} in {proc.log()[-2000:]}'
        time.sleep(0.1)


def _messages(bag, topic, cls):
    return [(m.log_time * 1e-9, deserialize_message(m.data, cls)) for m in read_bag(bag, [topic])]


def _settled_plateaus(states: list) -> list:
    """The controller states of the square wave's complete plateaus from the first one that
    starts pressurised: the force within 2 Bf of its demand at the plateau's first sample (Bf
    the band the controller ran under, from its state).

    The plateaus before it are the start-up's pressurisation (16 N at 3 bar abs to the
    200 N demand), which lasts past the wave's first edges when the controller matches the
    demand generator late (DDS discovery under load: seconds); the plateau the stall cuts
    short is no steady state either.
    """
    demand = np.array([m.position_demand[0] for m in states])
    edges = np.flatnonzero(np.diff(demand) != 0.0) + 1
    pressurised = [k for k in edges if _pressurised(states[k])]
    assert pressurised, 'the structure never came up to its force demand'
    return states[pressurised[0] : edges[-1]]


def _pressurised(state) -> bool:
    error = abs(state.force_feedback[0] - state.force_demand[0])
    return error <= 2 * max(state.force_tolerance)


SQUARE = [
    '-p',
    "kinds:=['square', 'constant', 'constant']",
    '-p',
    'amplitudes:=[0.01, 0.0, 0.0]',
    '-p',
    'periods:=[3.0, 3.0, 3.0]',
    '-p',
    'delays:=[3.0, 3.0, 3.0]',
]


@pytest.mark.slow
@pytest.mark.parametrize('offset', [0.0, 2.0, -2.0])
def test_a_square_wave_across_the_link_with_the_hosts_clocks_apart(
    graph, hosts, repo, tmp_path, offset
):
    """The rig PC's clock `offset` seconds off: control runs, stale feedback holds in time."""
    bag = tmp_path / 'bag'
    rec = _control_side(graph, hosts, repo, bag)
    plant = _on(
        graph,
        hosts.daq,
        hosts.control,
        ['plant', *COMMON, '-p', 'structure_file:=rig.yaml', '-p', f'clock_offset:={offset}'],
        'plant',
    )
    # The wave starts once the plant runs (under load it can come up seconds after the
    # control side): its 3 s at zero then hold the start-up's pressurisation, not the wave.
    _wait_log(rec, f'recording {NS}/muscle/sensors', 60)
    _on(graph, hosts.control, hosts.daq, ['demand_generator', *COMMON, *SQUARE], 'demand')
    _wait_log(rec, f'recording {NS}/demand', 30)
    time.sleep(15.0)  # the demand generator's 3 s at zero, eight edges, and a half plateau
    plant.send_signal(signal.SIGSTOP)  # the rig PC hangs
    time.sleep(0.5)
    plant.send_signal(signal.SIGCONT)
    time.sleep(2.0)
    rec.send_signal(signal.SIGINT)
    assert rec.popen.wait(timeout=20) == 0
    sensors = _messages(bag, f'{NS}/muscle/sensors', MuscleSensors)
    commands = _messages(bag, f'{NS}/valve/command', ValveCommand)
    states = _messages(bag, f'{NS}/controller/state', ControllerState)
    assert len(sensors) > 500 and len(commands) > 500  # the bag decodes
    # Stale feedback across the link: the first hold after the stall within 3 samples, a
    # watchdog tick and the transport, judged on this host's receipt times only.
    gaps = [b[0] - a[0] for a, b in zip(sensors, sensors[1:])]
    stall = max(range(len(gaps)), key=gaps.__getitem__)
    last = sensors[stall][0]
    assert gaps[stall] > 0.4
    hold = next(t for t, s in states if t > last and 'older than' in s.hold_reason)
    print(f'clock offset {offset:+g} s: hold {(hold - last) * 1e3:.0f} ms after the last sample')
    assert hold - last < 0.030 + 0.030
    assert any(t >= hold - 0.002 and not any(c.command) for t, c in commands)  # all held
    # Control resumed after the stall, and the square wave was tracked before it.
    assert any(not s.holding for t, s in states if t > sensors[stall + 1][0] + 0.2)
    # The square wave, tracked across the link before the stall: the bag's controller
    # states, the metrics tensegrity-plot computes, over the plateaus that were steady
    # states of the loop (_settled_plateaus).
    before = [m for t, m in states if t < last and not m.holding and len(m.position_demand)]
    before = _settled_plateaus(before)
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in before])
    demand = np.array([m.position_demand for m in before])
    feedback = np.array([m.position_feedback for m in before])
    metrics = response_metrics(
        stamps - stamps[0],
        demand,
        feedback,
        np.array([m.force_feedback[0] for m in before]),
        np.array([m.force_demand[0] for m in before]),
        np.array([m.u for m in before]),
    )
    # Each plateau comes to rest where its relays stop, inside the dead band: B = 0.4 mm
    # per muscle, so the bend (C = P^T) may rest up to 0.8 mm off. The thesis's 0.4 mm is
    # the error over the plateaus (the mean of the last fifth of each).
    rests = [
        np.abs(feedback[w, 0] - demand[w, 0]).mean() * 1e3 for w in steady_state_windows(demand)
    ]
    bend = metrics['steady_state_error_mm']['bend']
    print(
        f'clock offset {offset:+g} s: bend error {bend} mm over {len(rests)} plateaus '
        f'({", ".join(f"{r:.2f}" for r in rests)})'
    )
    assert len(rests) >= 4, rests
    assert bend < 0.4, metrics
    assert np.ptp(np.array([m.position_demand[0] for m in before])) > 0.015  # it moved


def test_a_pulled_link_holds_every_valve_and_control_resumes_when_it_is_back(
    graph, hosts, repo, tmp_path
):
    state, log = tmp_path / 'state.json', tmp_path / 'outputs.jsonl'
    state.write_text(json.dumps({'voltages': [2.0] * 4 + [5.0] * 4}))
    bag = tmp_path / 'bag'
    rec = _control_side(
        graph,
        hosts,
        repo,
        bag,
        ['-p', "kinds:=['constant', 'constant', 'constant']", '-p', 'offsets:=[0.005, 0.0, 0.0]'],
    )
    _on(
        graph,
        hosts.daq,
        hosts.control,
        ['daq', *COMMON, '-p', 'backend:=fake', '-p', 'plausibility_samples:=0']
        + ['-p', f'calibration_file:={repo}/config/daq_calibration.yaml']
        + ['-p', f'fake_state_file:={state}', '-p', f'fake_output_log:={log}'],
        'daq',
    )

    def outputs():
        return [json.loads(x) for x in log.read_text().splitlines()] if log.exists() else []

    def open_since(t):
        return any(o['t'] > t and any(o['supply']) for o in outputs())

    deadline = time.monotonic() + 60
    while not open_since(0.0):  # the static board never reaches 5 mm: supply stays open
        assert time.monotonic() < deadline, 'the DAQ never opened a valve'
        time.sleep(0.1)
    time.sleep(1.0)
    cut = time.monotonic()
    hosts.link(up=False)
    time.sleep(1.0)
    closed = [o['t'] for o in outputs() if o['t'] > cut - 0.1 and not any(o['supply'])]
    assert closed and closed[0] - cut < 0.050 + 0.010 + 0.010  # watchdog + a sample + jitter
    assert not any(o['supply'] for o in outputs() if o['t'] > closed[0])
    restored = time.monotonic()
    hosts.link(up=True)
    while not open_since(restored):
        assert time.monotonic() - restored < 5.0, 'control did not resume within 5 s'
        time.sleep(0.05)
    print(
        f'link down -> all closed after {(closed[0] - cut) * 1e3:.0f} ms; '
        f'link up -> a valve open again after {time.monotonic() - restored:.2f} s'
    )
    rec.send_signal(signal.SIGINT)
    assert rec.popen.wait(timeout=20) == 0
