"""The adaptive dead band through the real nodes: a lockstep plant whose joint friction
steps up mid-run, the force lookup, the controller adapting, the demand generator and the
recorder, each its own process; what the controller did is read back from the bag.
"""

from __future__ import annotations

import json
import signal
import subprocess

import numpy as np
import pytest
from ros_harness import wait_recording
from std_srvs.srv import Trigger

from tensegrity_control.analysis.relay_simulation import _reversals, detect_limit_cycle

NS = '/adaptive'
FRICTION_STEP = 7.0  # [s] simulated: the joints' friction steps from 0 to 20 N
STOP_AT = 16.0  # [s] simulated
CYCLE_REVERSALS = 4  # of one relay, within one demand level: two periods of a cycle


def _run(ros, graph, repo, tmp_path, plant_args, controller_args, demand_args):
    """One lockstep run to STOP_AT, recorded; returns the bag's controller states."""
    common = ['--ros-args', '-r', f'__ns:={NS}']
    bag = tmp_path / 'run'
    topics = [f'{NS}/{t}' for t in ('muscle/sensors', 'controller/state', 'valve/command')]
    rec = graph.launch(['tensegrity-bag', 'record', '--use-sim-time', '-o', str(bag), *topics])
    plant = graph.launch(
        ['plant', *common, '--params-file', f'{repo}/config/plant.yaml']
        + ['-p', 'mode:=lockstep', '-p', 'start_subscribers:=3', '-p', f'stop_at:={STOP_AT}']
        + ['-p', 'start_on_trigger:=true', *plant_args],
        name='plant',
    )
    graph.launch(['force_lookup', *common, '-p', 'use_sim_time:=true'], name='force_lookup')
    controller = graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + ['-p', 'use_sim_time:=true', '-p', 'demand_coverage:=true']
        + ['-p', 'adaptive_dead_band:=true', *controller_args],
        name='controller',
    )
    graph.launch(
        ['demand_generator', *common, '-p', 'use_sim_time:=true', '-p', 'lead:=0.1'] + demand_args,
        name='demand',
    )
    wait_recording(rec, NS, ('muscle/sensors', 'controller/state', 'valve/command'))
    start = ros.node.create_client(Trigger, f'{NS}/plant/start')
    try:
        ros.wait(start.service_is_ready, 30, 'plant/start')
        started = start.call_async(Trigger.Request())
        ros.wait(started.done, 10, 'the answer of plant/start')
        ros.wait(lambda: f'stopped at {STOP_AT:.3f} s' in plant.log(), 300, 'the run')
    finally:
        ros.node.destroy_client(start)
    ros.spin_for(1.0)
    rec.send_signal(signal.SIGINT)
    assert rec.popen.wait(timeout=20) == 0
    return bag, plant.log(), controller.log()


def _states(bag):
    """(t [s], B per relay (n, a) [m], uc (n, a), demand (n, d)) of the answered steps."""
    from tensegrity_tools.bag import decode_messages

    topic = f'{NS}/controller/state'
    rows = [m for _, m in decode_messages(bag, [topic])[topic] if not m.holding]
    t = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in rows])
    B = np.array([list(m.position_tolerance) for m in rows])
    uc = np.array([list(m.uc) for m in rows])
    demand = np.array([list(m.position_demand) for m in rows])
    return t, B, uc, demand


def _cycle_onset(t, uc, demand, after: float) -> float | None:
    """The first reversal, after ``after``, of CYCLE_REVERSALS reversals of one relay
    within one demand level and 1.5 s: a limit cycle's start."""
    onsets = []
    for k in range(uc.shape[1]):
        rv = _reversals(uc[:, k : k + 1])
        rv = rv[t[rv] > after]
        for i in range(rv.size - CYCLE_REVERSALS + 1):
            window = rv[i : i + CYCLE_REVERSALS]
            same = (demand[window[0]] == demand[window]).all()
            if same and t[window[-1]] - t[window[0]] < 1.5:
                onsets.append(t[window[0]])
                break
    return min(onsets) if onsets else None


@pytest.mark.slow
def test_a_rig_whose_friction_steps_up_cycles_and_the_controller_stops_it(
    ros, graph, repo, tmp_path
):
    """B = 0.3 mm holds the nominal rig at rest on a 10 mm bend square wave; from 7 s the
    joints' friction is 20 N (the plant's friction_step_*), and it cycles. The adaptive
    controller (not allowed below 0.3 mm here, so that the cycle is the rig's change, not
    its own narrowing) widens within 2 s of the cycle's start and the cycle stops."""
    bag, plant_log, log = _run(
        ros,
        graph,
        repo,
        tmp_path,
        ['-p', f'friction_step_time:={FRICTION_STEP}', '-p', 'friction_step_value:=20.0'],
        ['-p', 'position_tolerance:=0.0003', '-p', 'adaptive_position_low:=0.0003'],
        [],
    )
    t, B, uc, demand = _states(bag)
    assert 'rig changed: joint friction 20 N' in plant_log
    assert t[-1] > STOP_AT - 0.1 and B.shape[1] == 4
    before = t < FRICTION_STEP
    assert np.all(B[before] == pytest.approx(0.3e-3))  # nominal: no cycle, no widening
    assert _cycle_onset(t[before], uc[before], demand[before], 0.0) is None
    onset = _cycle_onset(t, uc, demand, FRICTION_STEP)
    assert onset is not None, 'the stepped-up friction did not make the rig cycle'
    widened = t[np.flatnonzero((B > 0.3e-3 * 1.01).any(axis=1))]
    assert widened.size, 'the cycle was never widened away'
    assert onset <= widened[0] <= onset + 2.0, (onset, widened[0])
    assert 'limit cycle at' in log and 'describing-function rule' in log
    later = t >= widened[0] + 2.0
    assert not any(
        detect_limit_cycle(t[later], uc[later, k], demand[later], 0.6, CYCLE_REVERSALS).limit_cycle
        for k in range(4)
    )
    assert B[-1].max() <= 2e-3  # within the bounds
    # tensegrity-plot draws B(t) against the relays' inputs from the bag
    out = subprocess.run(
        ['tensegrity-plot', str(bag), '--namespace', NS, '--out', str(tmp_path / 'plots')],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    bands = json.loads((tmp_path / 'plots' / 'metrics.json').read_text())['dead_band']
    assert bands['first_mm'] == pytest.approx([0.3] * 4)
    assert min(bands['last_mm']) > 0.3 and bands['changes'] >= 1
    assert (tmp_path / 'plots' / 'dead_band.png').stat().st_size > 10_000


@pytest.mark.slow
def test_noise_alone_never_widens_the_band(ros, graph, repo, tmp_path):
    """2 mV of sensor noise on every channel, a constant demand (the structure at rest
    held at 200 N): the adaptive bands never widen."""
    bag, _, log = _run(
        ros,
        graph,
        repo,
        tmp_path,
        ['-p', 'noise_voltage:=0.002', '-p', 'seed:=3'],
        [],
        ['-p', 'kinds:=[constant, constant, constant]'],
    )
    t, B, uc, demand = _states(bag)
    assert t[-1] > STOP_AT - 0.1
    assert np.all(np.diff(B, axis=0) <= 0)  # narrowed, perhaps; never widened
    assert B[0] == pytest.approx([0.4e-3] * 4)
    assert 'limit cycle at' not in log
