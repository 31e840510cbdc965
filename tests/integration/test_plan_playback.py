"""A planned move through the real nodes (issue 27): ``tensegrity-plan`` writes the plan, the
demand generator plays it to the controller of the lockstep plant, and the move's air (the
plant's ``plant/air``) and arrival (the controller's feedback) are the offline ones within
2 %."""

from __future__ import annotations

import numpy as np
import pytest
from std_srvs.srv import Trigger

from tensegrity_msgs.msg import AirUse, ControllerState

NS = '/plan_test'
SETTLE, AFTER = 3.0, 3.0


def _ns(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


@pytest.mark.slow
@pytest.mark.parametrize('objective, to', [('air', '8,-6,5'), ('time', '10,0,0')])
def test_a_plan_played_by_the_demand_generator_is_its_offline_move(
    ros, graph, repo, tmp_path, objective, to
):
    from tensegrity_control.planning.plan_file import read_plan
    from tensegrity_control.planning.plan_playback import move_measures, play_offline

    path = tmp_path / 'plan.csv'
    cli = graph.launch(
        ['tensegrity-plan', '--to', to, '--objective', objective, '--out', str(path)],
        name='plan_cli',
    )
    assert cli.popen.wait(timeout=120) == 0, cli.log()
    plan = read_plan(path)
    offline, expected = play_offline(plan, SETTLE, AFTER)
    end = SETTLE + plan.t.size * plan.sample_period + AFTER - 0.01

    common = ['--ros-args', '-r', f'__ns:={NS}', '-p', 'use_sim_time:=true']
    graph.launch(
        ['controller', *common, '--params-file', f'{repo}/config/controller.yaml']
        + ['-p', 'force_lookup:=true', '-p', 'demand_coverage:=true'],
        name='controller',
    )
    graph.launch(
        ['demand_generator', *common, '-p', f'plan_file:={path}', '-p', f'plan_delay:={SETTLE}']
        + ['-p', 'lead:=0.1'],
        name='demand_generator',
    )
    states: list[ControllerState] = []
    air: list[AirUse] = []
    subs = [
        ros.node.create_subscription(
            ControllerState, f'{NS}/controller/state', states.append, 2000
        ),
        ros.node.create_subscription(AirUse, f'{NS}/plant/air', air.append, 2000),
    ]
    start = ros.node.create_client(Trigger, f'{NS}/plant/start')
    try:
        ros.wait_for_subscriber(f'{NS}/demand', 30)
        ros.wait_for_publisher(f'{NS}/demand', 30)
        graph.launch(
            ['plant', '--ros-args', '-r', f'__ns:={NS}', '-p', 'mode:=lockstep']
            + ['-p', 'start_subscribers:=1', '-p', 'start_on_trigger:=true']
            + ['-p', f'stop_at:={end:.2f}'],
            name='plant',
        )
        ros.wait_for_subscriber(f'{NS}/plant/air', 30)  # (ours: the plant's writer matched)
        ros.wait(lambda: ros.node.count_publishers(f'{NS}/plant/air') > 0, 30, 'plant/air')
        ros.wait_for_service(start, 30, 'plant/start')
        future = start.call_async(Trigger.Request())
        ros.wait(future.done, 30, 'plant/start answered')
        end_ns = int(round(end * 1e9))
        ros.wait(
            lambda: states and _ns(states[-1]) >= end_ns and air and _ns(air[-1]) >= end_ns,
            240,
            f'the run to {end:g} s',
        )
    finally:
        for s in subs:
            ros.node.destroy_subscription(s)
        ros.node.destroy_client(start)
    period = int(round(plan.sample_period * 1e9))
    by_sample = {_ns(s) // period: s for s in states if not s.holding}
    air_at = {_ns(m) // period: m.supplied_total for m in air}
    n = int(round(end / plan.sample_period)) + 1
    first = int(round(SETTLE / plan.sample_period))
    assert all(k in by_sample for k in range(first, n)), 'a controller state missing'
    d, f = plan.position.shape[1], plan.force.shape[1]
    feedback = np.array(
        [by_sample[k].position_feedback if k in by_sample else [np.nan] * d for k in range(n)]
    )
    force = np.array(
        [by_sample[k].force_feedback if k in by_sample else [np.nan] * f for k in range(n)]
    )
    # plant/air at sample k is the air before sample k advances: the offline air at the end
    # of sample k - 1.
    supplied = np.array([air_at[k + 1] for k in range(n - 1)] + [air_at[n - 1]])
    h = plan.header
    graph_move = move_measures(
        supplied, feedback, force, first, np.asarray(h['target_m']), plan.start_force,
        h['tolerance_m'], h['force_tolerance_N'],
    )  # fmt: skip
    print(f'{objective}: graph air {graph_move.supply_air * 1e6:.3f} mg, arrival '
          f'{graph_move.arrival:.2f} s; offline {expected.supply_air * 1e6:.3f} mg, '
          f'{expected.arrival:.2f} s')  # fmt: skip
    assert np.isfinite(expected.arrival) and np.isfinite(graph_move.arrival)
    assert graph_move.supply_air == pytest.approx(expected.supply_air, rel=0.02)
    assert graph_move.arrival == pytest.approx(expected.arrival, rel=0.02)
    assert np.all(np.abs(graph_move.final_error) <= h['tolerance_m'])
    # The offline playback is the planner's own prediction (the plan file round-trips).
    predicted = h['predicted']
    assert expected.supply_air == pytest.approx(predicted['supply_air_kg'], rel=1e-9)
    assert expected.arrival == pytest.approx(predicted['arrival_s'], abs=1e-9)
    assert offline.metrics['supply_air_g'] > 0
