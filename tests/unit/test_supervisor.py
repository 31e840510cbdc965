"""The controller's supervision core: every hold, rejection and recovery, without DDS."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.law.multi_axis import ControllerConfig, control_step
from tensegrity_control.law.supervisor import (
    STALE_REASON,
    SUPERSEDED_REASON,
    ForceSample,
    SensorSample,
    Supervisor,
    SupervisorSettings,
    settings_from_parameters,
)
from tensegrity_control.offline.scenario import SCENARIOS, run_scenario
from tensegrity_pneumatics.force_estimation import FLAG_CLAMPED, FLAG_INVALID_INPUT
from tensegrity_tools.status import ERROR, OK, WARN

MS = 1_000_000  # ns
PERIOD = 10 * MS
FORCES = [200.0] * 4


def sample(k: int, displacement=(0.0,) * 4, status=(0,) * 8) -> SensorSample:
    return SensorSample(k * PERIOD, list(displacement), [2e5] * 4, list(status))


def forces(k: int, force=FORCES, flag=(0,) * 4) -> ForceSample:
    return ForceSample(k * PERIOD, list(force), list(flag))


def step(sup: Supervisor, k: int, **kw):
    """Sensor sample k arriving on time, then its force: the command answering it."""
    assert sup.on_sensors(sample(k, **kw), now=k * PERIOD) is None
    return sup.on_forces(forces(k), now=k * PERIOD)


@pytest.fixture
def sup() -> Supervisor:
    s = Supervisor(SupervisorSettings())
    assert s.on_demand([0.01, 0.0, 0.0], [200.0]) == ''
    return s


def test_holds_before_the_first_demand():
    s = Supervisor(SupervisorSettings())
    cmd = step(s, 0)
    assert cmd.holding and cmd.hold_reason == 'no demand yet' and not cmd.u.any()
    assert s.status.level('control') == WARN


def test_a_step_equals_control_step(sup):
    cmd = step(sup, 0, displacement=(0.001, 0.0, -0.002, 0.0))
    ref = control_step(
        ControllerConfig(), [0.01, 0, 0], [200.0], [0.001, 0.0, -0.002, 0.0], FORCES, [2e5] * 4
    )
    assert not cmd.holding and cmd.stamp == 0
    np.testing.assert_array_equal(cmd.u, ref.u)
    np.testing.assert_array_equal(cmd.output.position_error, ref.position_error)
    assert sup.status.level('control') == OK


def test_force_first_then_sensor_pairs_too(sup):
    assert sup.on_forces(forces(0), now=0) is None
    cmd = sup.on_sensors(sample(0), now=0)
    assert cmd is not None and cmd.stamp == 0 and not cmd.holding


@pytest.mark.parametrize(
    'position, force, reason',
    [
        ([0.01, 0.0], [200.0], 'position has 2 entries, expected 3'),
        ([0.01, 0.0, 0.0], [200.0, 1.0], 'force has 2 entries'),
        ([np.nan, 0.0, 0.0], [200.0], 'NaN or infinite'),
        ([0.0, 0.0, 0.0], [np.inf], 'NaN or infinite'),
    ],
)
def test_invalid_demands_are_rejected_and_the_last_valid_one_kept(sup, position, force, reason):
    assert reason in sup.on_demand(position, force)
    assert sup.status.level('demand') == ERROR
    assert sup.status.counter('demand', 'rejected') == 1
    np.testing.assert_array_equal(sup.demand[0], [0.01, 0.0, 0.0])
    assert not step(sup, 0).holding


def test_a_demand_without_forces_takes_the_default():
    s = Supervisor(SupervisorSettings(default_force_demand=150.0))
    assert s.on_demand([0.0, 0.0, 0.0], []) == ''
    assert s.demand[1].tolist() == [150.0]


@pytest.mark.parametrize(
    'kw, reason',
    [
        ({'status': (0, 0, 2, 0, 0, 0, 0, 0)}, 'sensor channel(s) [2] faulty'),
        ({'displacement': (0.0, np.nan, 0.0, 0.0)}, 'NaN in the sensor sample'),
        ({'displacement': (0.0, 0.0, 0.0)}, 'feedback for 3 muscles, expected 4'),
    ],
)
def test_faulty_sensor_samples_hold_then_recover(sup, kw, reason):
    cmd = step(sup, 0, **kw)
    assert cmd.holding and cmd.hold_reason == reason and cmd.stamp == 0
    assert sup.status.level('control') == ERROR
    assert sup.status.counter('control', 'input_faults') == 1
    assert not step(sup, 1).holding
    assert sup.status.level('control') == OK


def test_invalid_forces_hold(sup):
    sup.on_sensors(sample(0), now=0)
    cmd = sup.on_forces(forces(0, flag=(0, FLAG_INVALID_INPUT, 0, 0)), now=0)
    assert cmd.holding and cmd.hold_reason == 'force of muscle(s) [1] invalid'
    sup.on_sensors(sample(1), now=PERIOD)
    cmd = sup.on_forces(forces(1, force=[200.0, np.nan, 200.0, 200.0]), now=PERIOD)
    assert cmd.holding and 'invalid' in cmd.hold_reason


def test_a_clamped_force_steps_and_an_invalid_one_holds_whatever_other_flags_it_has(sup):
    # Flags other than FLAG_INVALID_INPUT do not stop a step; with it set, any others too,
    # the step holds (input_fault looks at each flag only once one is set).
    sup.on_sensors(sample(0), now=0)
    assert not sup.on_forces(forces(0, flag=(0, FLAG_CLAMPED, 0, 0)), now=0).holding
    sup.on_sensors(sample(1), now=PERIOD)
    both = FLAG_CLAMPED | FLAG_INVALID_INPUT
    cmd = sup.on_forces(forces(1, flag=(FLAG_CLAMPED, 0, 0, both)), now=PERIOD)
    assert cmd.holding and cmd.hold_reason == 'force of muscle(s) [3] invalid'


def test_a_force_that_never_comes_holds_for_its_sample(sup):
    stale = SupervisorSettings().stale_samples
    assert sup.on_sensors(sample(0), now=0) is None
    for k in range(1, stale):
        assert sup.on_sensors(sample(k), now=k * PERIOD) is None
    cmd = sup.on_sensors(sample(stale), now=stale * PERIOD)
    assert cmd.holding and cmd.stamp == 0
    assert cmd.hold_reason == 'no force for the sample stamped 0.000 s'
    assert sup.status.counter('control', 'missing_forces') == 1
    assert not sup.on_forces(
        forces(stale), now=stale * PERIOD
    ).holding  # a later sample still gets its step


def test_stale_feedback_holds_once_and_recovers(sup):
    step(sup, 0)
    limit = SupervisorSettings().stale_ns
    assert sup.on_tick(limit) is None  # exactly at the limit: not stale
    cmd = sup.on_tick(limit + 1)
    assert cmd.holding and cmd.hold_reason.startswith(STALE_REASON) and cmd.stamp == 0
    assert sup.on_tick(limit + 10 * MS) is None  # reported once
    assert sup.status.counter('control', 'stale_feedback') == 1
    assert sup.status.level('control') == ERROR
    assert not step(sup, 5).holding  # a fresh sample resumes control


def test_stale_feedback_supersedes_a_missing_force_hold(sup):
    """A controller holding for missing forces must still report the plant going away."""
    for k in range(4):
        sup.on_sensors(sample(k), now=k * PERIOD)
    assert sup.hold_reason.startswith('no force')
    cmd = sup.on_tick(3 * PERIOD + SupervisorSettings().stale_ns + 1)
    assert cmd is not None and cmd.hold_reason.startswith(STALE_REASON)


def test_no_tick_hold_before_any_sample():
    assert Supervisor(SupervisorSettings()).on_tick(10**12) is None


def test_shutdown_answers_the_last_sample(sup):
    step(sup, 7)
    cmd = sup.shutdown()
    assert cmd.holding and cmd.stamp == 7 * PERIOD and cmd.hold_reason == 'shutdown'


def test_changing_a_or_d_drops_the_demand(sup):
    values = {
        'num_actuators': 3,
        'num_dofs': 2,
        'P': [1, 0, -1, 0, 1, -1],
        'C': [],
        'Q': [1 / 3] * 3,
        'D': [],
        'position_tolerance': 4e-4,
        'force_tolerance': 3.0,
        'max_displacement': 0.036,
        'force_limit': 450.0,
        'pressure_limit': 6e5,
        'sample_period': 0.01,
        'stale_samples': 3,
        'default_force_demand': 200.0,
    }
    sup.configure(settings_from_parameters(values))
    assert sup.demand is None and 'a or d changed' in sup.hold_reason


@pytest.mark.parametrize(
    'key, value, match',
    [
        ('C', [1.0, 2.0], 'C must have 4 x 3 entries'),
        ('position_tolerance', float('nan'), 'must be finite'),
        ('sample_period', 0.0, 'sample_period'),
        ('stale_samples', 0, 'stale_samples'),
    ],
)
def test_settings_from_parameters_rejects(key, value, match):
    from tensegrity_control.nodes.controller_node import PARAMETERS

    values = {name: spec.default for name, spec in PARAMETERS.items()}
    values[key] = value
    with pytest.raises(ValueError, match=match):
        settings_from_parameters(values)


def test_a_scenario_whose_sensors_go_stale_holds():
    """The offline runner applies the rig's supervision: a stalled sensor stream holds."""
    r = run_scenario(SCENARIOS['square10-b04'], duration=5.0, sensor_dropout=(4.0, 4.5))
    t = r.t
    during = (t >= 4.05) & (t < 4.5)
    assert all(h.startswith(STALE_REASON) for h, d in zip(r.hold_reason, during) if d and h)
    assert any(h.startswith(STALE_REASON) for h in r.hold_reason)
    assert not r.u[during & (t >= 4.06)].any()  # held after the stale limit + watchdog
    assert r.hold_reason[-1] == ''  # and control resumed


def test_a_backlog_after_a_stall_is_answered_with_holds_only(sup):
    """A stalled, then released stream: no command from a sample older than the limit."""
    for k in range(5):
        assert not step(sup, k).holding
    stall = 500 * MS  # the stream stalls for half a second, then 50 queued samples arrive at once
    release = 5 * PERIOD + stall
    answers = []
    for k in range(5, 55):
        sup.on_sensors(sample(k), now=release)
        answers.append(sup.on_forces(forces(k), now=release))
    limit = SupervisorSettings().stale_ns
    for k, cmd in zip(range(5, 55), answers):
        if release - k * PERIOD > limit + PERIOD:  # older than the limit (and the latency)
            assert cmd.holding and 'ms old' in cmd.hold_reason, k
    assert sup.status.counter('control', 'old_feedback') > 0
    assert not step(sup, 56 + stall // PERIOD).holding  # fresh samples: control again


def test_age_is_independent_of_the_clock_offset_between_hosts():
    for offset in (-2_000 * MS, 0, 2_000 * MS):
        s = Supervisor(SupervisorSettings())
        s.on_demand([0.01, 0.0, 0.0], [200.0])
        for k in range(10):
            s.on_sensors(sample(k), now=k * PERIOD + offset + MS)
            assert not s.on_forces(forces(k), now=k * PERIOD + offset + MS).holding
        # The same sample 50 ms late on any clock: old.
        s.on_sensors(sample(10), now=10 * PERIOD + offset + 51 * MS)
        assert s.on_forces(forces(10), now=10 * PERIOD + offset + 51 * MS).holding


def test_only_the_newest_sample_is_answered(sup):
    sup.on_sensors(sample(1), now=PERIOD)
    sup.on_sensors(sample(2), now=2 * PERIOD)
    assert not sup.on_forces(forces(2), now=2 * PERIOD).holding
    assert sup.on_forces(forces(1), now=2 * PERIOD) is None  # older than one answered
    assert sup.status.counter('control', 'unanswered_old_samples') == 1


def test_a_sample_far_behind_the_newest_never_gets_a_command(sup):
    sup.on_sensors(sample(1), now=PERIOD)
    held = sup.on_sensors(sample(6), now=PERIOD)  # newer stamps arrive (a burst)
    assert held.holding and held.stamp == PERIOD  # sample 1 is given up: no force in time
    assert sup.on_forces(forces(1), now=PERIOD) is None  # its force, late: no command
    assert not sup.on_forces(forces(6), now=PERIOD).holding


def test_stamps_jumping_backwards_restart_the_stream(sup):
    for k in range(100, 110):
        step(sup, k)
    cmd = sup.on_sensors(sample(0), now=110 * PERIOD)  # the plant restarted from t = 0
    assert cmd.holding and 'jumped backwards' in cmd.hold_reason
    assert sup.status.counter('control', 'stamp_restarts') == 1
    sup.on_sensors(sample(1), now=111 * PERIOD)
    assert not sup.on_forces(forces(1), now=111 * PERIOD).holding  # control resumes


def test_feedback_age_tracks_a_slow_clock_drift_and_still_flags_a_stall():
    from tensegrity_tools.feedback_age import MAX_CLOCK_DRIFT, FeedbackAge

    age, stale = FeedbackAge(), 30 * MS
    drift = 0.5 * MAX_CLOCK_DRIFT  # the sampling clock runs slow by 50 ppm
    # an hour of samples: the latency grows by 180 ms in all, yet no sample looks old
    for k in range(0, 360_000, 100):
        stamp = k * PERIOD
        assert age.observe(stamp, int(stamp * (1 + drift)) + MS, stale) <= stale
    stamp = 360_000 * PERIOD  # then a 0.5 s stall: still old
    assert age.observe(stamp, int(stamp * (1 + drift)) + MS + 500 * MS, stale) > 400 * MS


def test_a_demand_stamped_ahead_applies_from_its_sample():
    s = Supervisor(SupervisorSettings())
    step(s, 0)
    # sent at sample 0, for sample 3: samples 1 and 2 still have no demand
    assert s.on_demand([0.01, 0.0, 0.0], [200.0], stamp=3 * PERIOD) == ''
    assert step(s, 1).hold_reason == 'no demand yet'
    assert step(s, 2).hold_reason == 'no demand yet'
    assert s.on_demand([-0.01, 0.0, 0.0], [200.0], stamp=5 * PERIOD) == ''
    assert not step(s, 3).holding and s.demand[0][0] == 0.01
    assert not step(s, 4).holding and s.demand[0][0] == 0.01
    step(s, 5)
    assert s.demand[0][0] == -0.01  # the second one from its own sample
    # unstamped, or stamped at or before the newest sample: at the next sample
    s.on_demand([0.002, 0.0, 0.0], [200.0])
    assert s.demand[0][0] == 0.002
    s.on_demand([0.003, 0.0, 0.0], [200.0], stamp=2 * PERIOD)
    assert s.demand[0][0] == 0.003


def test_a_demand_stamped_too_far_ahead_applies_at_once():
    """Clocks apart (two hosts): a stamp more than DEMAND_LEAD_MAX ahead is not waited for."""
    from tensegrity_control.law.supervisor import DEMAND_LEAD_MAX

    s = Supervisor(SupervisorSettings())
    step(s, 1)
    s.on_demand([0.01, 0.0, 0.0], [200.0], stamp=PERIOD + DEMAND_LEAD_MAX + 1)
    assert s.demand is not None and not step(s, 2).holding


def test_with_demand_coverage_a_sample_waits_for_its_demand():
    s = Supervisor(SupervisorSettings(demand_coverage=True))
    assert s.on_demand([0.0, 0.0, 0.0], [200.0], stamp=2 * PERIOD) == ''
    assert step(s, 0).hold_reason == 'no demand yet'  # covered (2 >= 0), not yet due
    assert step(s, 1).hold_reason == 'no demand yet'
    assert not step(s, 2).holding
    assert step(s, 3) is None  # no demand reaches sample 3 yet: no answer
    assert s.resume(now=3 * PERIOD) is None
    s.on_demand([0.01, 0.0, 0.0], [200.0], stamp=3 * PERIOD)
    cmd = s.resume(now=3 * PERIOD)
    assert cmd.stamp == 3 * PERIOD and not cmd.holding and s.demand[0][0] == 0.01
    assert s.resume(now=3 * PERIOD) is None  # answered once


def test_a_hold_is_logged_once_per_cause_with_its_count_not_per_sample():
    """Forces that never come: 'no force for the sample stamped X s' differs every sample
    (a loaded machine logged 7,216 such lines in 16 minutes); one WARN line for the cause,
    and the count when control resumes."""
    lines = []
    s = Supervisor(SupervisorSettings(), log=lambda level, text: lines.append((level, text)))
    assert s.on_demand([0.01, 0.0, 0.0], [200.0]) == ''
    holds = 0
    for k in range(40):
        command = s.on_sensors(sample(k), now=k * PERIOD)  # no force for any of them
        holds += command is not None and command.holding
    assert holds > 30
    warns = [t for level, t in lines if level == WARN]
    assert len(warns) == 1, warns  # 'no force for the sample ...' (then the same cause)
    assert warns[-1].startswith('holding all valves: no force for the sample stamped')
    late = s.on_sensors(sample(40), now=40 * PERIOD)  # the hold for sample 37's force
    holds += late is not None and late.holding
    assert s.on_forces(forces(40), now=40 * PERIOD) is not None and not s.hold_reason
    resumed = lines[-1][1]
    assert lines[-1][0] == OK and f'{holds} sample(s) held' in resumed, resumed


def test_a_superseded_sample_is_held_once_and_its_late_partner_ignored(sup):
    """A node that fell behind: samples 1 and 2 queued behind 0's handling. 0 and 1 are
    answered with holds (no step, the hold state untouched), 2 is stepped; 1's force,
    arriving later, moves nothing; superseding a sample already answered gives nothing."""
    assert not step(sup, 0).holding  # controlling
    assert sup.on_sensors(sample(1), now=PERIOD) is None  # 1's sensors in, its force not yet
    held = [sup.supersede(1 * PERIOD), sup.supersede(1 * PERIOD)]
    assert held[0].holding and held[0].hold_reason == SUPERSEDED_REASON and not held[0].u.any()
    assert held[0].stamp == PERIOD and held[1] is None  # once per sample
    assert sup.hold_reason == '' and sup.status.level('control') == OK  # still controlling
    assert sup.on_forces(forces(1), now=2 * PERIOD) is None  # the partner: ignored
    assert sup.supersede(0) is None  # answered by its step already
    cmd = step(sup, 2)
    assert not cmd.holding and cmd.stamp == 2 * PERIOD
    assert sup.status.counter('control', 'superseded_samples') == 1


def test_several_force_coordinates_take_one_mean_force_and_check_the_muscles_it_asks_for():
    """a = 5, d = 2 (three force coordinates: the mean and P's null space beyond it): one
    force entry is the mean force, the others 0; a full vector is checked by the muscle
    forces it asks for (Q^+ f), each within the pre-load and the force limit."""
    from tensegrity_control.analysis.kinematic_transforms import force_coordinates
    from tensegrity_control.law.transforms import Transforms

    P = np.array([[0.5, 0.5, -0.5, -0.5, 0.0], [0.5, -0.5, 0.0, 0.0, 0.0]])
    Q = force_coordinates(P)
    t = Transforms(P, np.linalg.pinv(P), Q, np.linalg.pinv(Q))
    s = Supervisor(SupervisorSettings(ControllerConfig(transforms=t)))
    assert s.on_demand([0.0, 0.0], [200.0]) == ''
    assert s.demand[1] == pytest.approx([200.0, 0.0, 0.0])
    assert np.linalg.pinv(Q) @ s.demand[1] == pytest.approx(np.full(5, 200.0))
    # 100 N of one null-space coordinate: some muscle asked for less than the pre-load.
    problem = s.on_demand([0.0, 0.0], [30.0, 100.0, 0.0])
    assert 'muscle forces' in problem and 'outside [20, 450] N' in problem
    assert s.demand[1] == pytest.approx([200.0, 0.0, 0.0])  # the last valid one kept
    assert 'expected 3 (or one, or none)' in s.demand_problem([0.0, 0.0], [200.0, 0.0])
