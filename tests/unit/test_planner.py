"""The planner (tensegrity_control.planning.planner) on the issue's five moves, on the full
plant: the least-air plans within 1.10x of the least-air bound, the quickest within 1.3x of
the quickest-move bound and never slower than the step; every plan arrives within B with
no limit cycle and within every limit; its file round-trips and plays to its prediction."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.cli import plan_cli, scenario_cli
from tensegrity_control.demand.plan_signal import PlanSignal
from tensegrity_control.planning.move_bounds import held_states
from tensegrity_control.planning.move_loop import MoveLoop
from tensegrity_control.planning.move_study import MOVES, run_move
from tensegrity_control.planning.plan_file import read_plan, write_plan
from tensegrity_control.planning.plan_playback import SETTLE, play_offline
from tensegrity_control.planning.planner import PlanShape, plan_move, plan_rows, valve_pace
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.valve_flow import mass_flow

STATICS = ActuatedStatics.from_structure(Structure.load(resolve_structure('rig.yaml')))


@pytest.fixture(scope='module')
def plans():
    out = {}
    for name, move in MOVES.items():
        loop = MoveLoop(move.structure, None, move.force, move.tolerance, move.force_tolerance)
        out[name] = {obj: plan_move(move.end, move.force, objective=obj, loop=loop)
                     for obj in ('air', 'time')}  # fmt: skip
    return out


@pytest.mark.parametrize('name', list(MOVES))
def test_the_least_air_plan_is_within_1_10x_of_the_bound(plans, name):
    plan = plans[name]['air']
    assert plan.predicted['supply_air_kg'] <= 1.10 * plan.bounds.least_air
    assert plan.predicted['supply_air_kg'] >= plan.bounds.least_air  # no plan beats physics


@pytest.mark.parametrize('name', list(MOVES))
def test_the_quickest_plan_is_within_1_3x_of_the_bound_and_never_slower_than_the_step(plans, name):
    plan = plans[name]['time']
    arrival = plan.predicted['arrival_s']
    assert plan.bounds.quickest <= arrival <= 1.3 * plan.bounds.quickest
    step = run_move(MOVES[name], 'step')  # the same loop, the scenario's path
    assert arrival <= step.arrival  # (inf: the step never settles, at 300 N)


@pytest.mark.parametrize('name', list(MOVES))
def test_every_plan_ends_within_its_band_with_the_valves_at_rest_and_within_the_limits(
    plans, name
):
    """Played offline from its file (the scenario's loop, checked at every sample): it
    arrives, ends within B (and the planner's margin), the valves rest over the last
    second, and no sample passes a pressure, stroke or force limit."""
    from tensegrity_control.planning.move_loop import limit_problem
    from tensegrity_control.planning.planner import END_MARGIN

    for obj, plan in plans[name].items():
        r, m = play_offline(_round_trip(plan, obj))
        assert np.isfinite(m.arrival), obj
        assert np.all(np.abs(m.final_error) <= END_MARGIN * plan.tolerance), obj
        assert not np.any(r.u[-100:]), obj  # no limit cycle: the last second at rest
        first = int(round(SETTLE / plan.sample_period))  # from the move's start
        assert limit_problem(r, STATICS, first) == '', obj  # (the result: the log's records)


def _round_trip(plan, tag):
    import tempfile
    from pathlib import Path

    path = Path(tempfile.mkdtemp()) / f'{tag}.csv'
    return read_plan(write_plan(plan, path))


def test_the_plan_file_round_trips_to_the_bit_and_plays_to_its_prediction(plans, tmp_path):
    plan = plans['mixed']['air']
    read = read_plan(write_plan(plan, tmp_path / 'plan.csv'))
    assert np.array_equal(read.position, plan.position)
    assert np.array_equal(read.force, plan.force) and np.array_equal(read.t, plan.t)
    assert read.names == plan.names and np.array_equal(read.start_force, plan.start_force)
    _, m = play_offline(read)
    # The same loop from the same state: the same air and arrival (to rounding).
    assert m.supply_air == pytest.approx(plan.predicted['supply_air_kg'], rel=1e-9)
    assert m.arrival == pytest.approx(plan.predicted['arrival_s'], abs=1e-9)


def test_the_valve_pace_is_the_choked_fill_in_closed_form():
    """One muscle at a fixed volume, choked: ds/dt = m'_choked / (V dP / (k Rs T))."""
    from tensegrity_control.planning.move_bounds import MuscleStates
    from tensegrity_pneumatics.parameters import load_parameters

    p = load_parameters()
    V = np.array([80e-6])
    start = MuscleStates(np.array([2.0e5]), np.array([0.25]), V)
    end = MuscleStates(np.array([3.0e5]), np.array([0.25]), V)
    s, t = valve_pace(start, end, p, points=201)
    k, rst = p.heat_capacity_ratio, p.gas_constant * p.temperature
    flow = float(mass_flow(p.supply_pressure, 3.0e5, p.valve.supply_area, p))  # choked
    assert t[-1] == pytest.approx(1e5 * V[0] / (k * rst) / flow, rel=1e-9)
    assert np.all(np.diff(t) > 0) and s[0] == 0 and s[-1] == 1


def test_plan_rows_jump_follow_and_end_short_of_the_target_on_the_moving_coordinates():
    pace = (np.linspace(0, 1, 11), np.linspace(0, 0.2, 11))
    start, target, force = np.zeros(3), np.array([0.01, 0.0, -0.005]), np.array([200.0])
    pos, frc = plan_rows(
        start, target, force, PlanShape(0.5, 2.0, 0.5, 0.5), pace, 4e-4, 3.0, 0.01
    )
    np.testing.assert_allclose(pos[0], 0.5 * (target - [2e-4, 0, -2e-4]))
    np.testing.assert_allclose(pos[-1], [0.01 - 2e-4, 0.0, -0.005 + 2e-4])
    np.testing.assert_allclose(frc[-1], [198.5])
    assert np.all(np.diff(pos[:, 0]) >= 0) and np.all(pos[:, 1] == 0)
    assert pos.shape[0] == 1 + int(np.ceil(0.1 * 2.0 / 0.01))  # the rest of the path, stretched
    step, _ = plan_rows(start, target, force, PlanShape(1.0), pace, 4e-4, 3.0, 0.01)
    np.testing.assert_allclose(step, [target])


def test_a_plan_signal_plays_its_rows_on_the_sample_grid():
    pos = np.array([[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    sig = PlanSignal.of(pos, np.full((3, 1), 5.0), 0.01, [0.0, 0.0], [7.0], delay=3.0)
    assert sig.at(2.99) == ([0.0, 0.0], [7.0])
    assert [sig.at(3.0 + k * 0.01)[0][0] for k in range(5)] == [1.0, 2.0, 3.0, 3.0, 3.0]
    assert sig.at(3.0 + 1e-9 * 3)[0][0] == 1.0  # a grid time in ns lands on its row
    with pytest.raises(ValueError, match='does not match'):
        PlanSignal.of(pos, np.full((2, 1), 5.0), 0.01, [0.0, 0.0], [7.0])
    with pytest.raises(ValueError, match='not finite'):
        PlanSignal.of(pos * np.nan, np.full((3, 1), 5.0), 0.01, [0.0, 0.0], [7.0])


@pytest.mark.parametrize(
    'text, message',
    [
        ('hello\n', 'not a tensegrity plan'),
        ('# tensegrity plan: 1\n# dofs: [a]\n', "no 'start_m'"),
        (
            '# tensegrity plan: 1\n# dofs: [a]\n# start_m: [0]\n# start_force_N: [1]\n'
            '# sample_period_s: 0.01\n# mean_force_N: 200\nt_s,a_m,force_0_N\n0,0\n',
            'rows of 3 numbers',
        ),
        (
            '# tensegrity plan: 1\n# dofs: [a]\n# start_m: [0]\n# start_force_N: [1]\n'
            '# sample_period_s: 0.01\n# mean_force_N: 200\nt_s,a_m,force_0_N\n0,0,1\n0.5,0,1\n',
            'one sample period apart',
        ),
    ],
)
def test_a_bad_plan_file_is_one_clear_error(tmp_path, text, message):
    path = tmp_path / 'bad.csv'
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        read_plan(path)


def test_bad_requests_are_refused_in_one_line(capsys, tmp_path):
    with pytest.raises(ValueError, match='objective must be'):
        plan_move([0.01, 0, 0], objective='fastest')
    with pytest.raises(ValueError, match='needs 3 coordinates'):
        plan_move([0.01, 0])
    assert plan_cli.main(['--to', '10,0', '--out', str(tmp_path / 'p.csv')]) == 2
    assert 'needs 3 coordinates' in capsys.readouterr().err
    assert plan_cli.main(['--to', '200,0,0', '--out', str(tmp_path / 'p.csv')]) == 2
    assert 'unreachable' in capsys.readouterr().err and not (tmp_path / 'p.csv').exists()


def test_the_plan_cli_writes_a_plan_the_scenario_cli_plays(capsys, tmp_path):
    path = tmp_path / 'plan.csv'
    assert plan_cli.main(['--to', '10,0,0', '--objective', 'time', '--out', str(path)]) == 0
    said = capsys.readouterr().out
    assert 'bounds: least air' in said and f'wrote {path}' in said
    assert scenario_cli.main(['--plan', str(path), '--json']) == 0
    import json

    move = json.loads(capsys.readouterr().out)['move']
    assert move['arrival_s'] == pytest.approx(read_plan(path).header['predicted']['arrival_s'])


def test_the_held_states_refuse_a_shape_out_of_reach():
    loop = MoveLoop()
    with pytest.raises(ValueError, match='unreachable'):
        held_states(loop.statics, loop.transforms, [0.2, 0.0, 0.0], loop.force)


def test_the_shipped_example_plan_plays_and_arrives(repo):
    """config/plans/mixed_least_air.csv (written by tensegrity-plan, as the README says)."""
    plan = read_plan(repo / 'config' / 'plans' / 'mixed_least_air.csv')
    assert plan.header['objective'] == 'air' and plan.names == ('bend', 'shear', 'twist')
    _, m = play_offline(plan)
    assert np.isfinite(m.arrival) and np.all(np.abs(m.final_error) <= plan.header['tolerance_m'])
    assert m.supply_air <= 1.10 * plan.header['bounds']['least_air_kg']
