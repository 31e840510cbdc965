"""The rig's safety cores on their own (no ROS, milliseconds): the command window, the
plausibility checks, the interlock chain that the DAQ node and the plant node share, and
the controller's sample pairing. The processes' behaviour is tested in tests/integration."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tensegrity_control.law.sample_pairing import SamplePairer
from tensegrity_tools.rig.command_window import CommandWindow
from tensegrity_tools.rig.interlocks import Interlocks, InterlockSettings, channel_ok
from tensegrity_tools.rig.limits import (
    COMMAND_WATCHDOG,
    PRESSURE_LIMIT,
    STATUS_INVALID,
    STATUS_OK,
    STATUS_OVER_RANGE,
    STATUS_UNDER_RANGE,
)
from tensegrity_tools.rig.plausibility import SupplyPlausibility, displacement_status

OK4 = np.zeros(8, dtype=np.uint8)


# --- the command window -------------------------------------------------------------------
def test_a_command_must_answer_one_of_the_newest_samples():
    w = CommandWindow(3)
    for stamp in (10, 20, 30, 40):
        w.sampled(stamp)
    assert w.accepts(40, [1, 0]) and w.accepts(20, [0, -1])
    assert not w.accepts(10, [1, 0])  # fell out of the window
    assert not w.accepts(50, [1, 0])  # answers a sample not yet taken (a wrong clock)
    assert w.dropped == 2


def test_a_command_that_opens_nothing_is_always_accepted():
    w = CommandWindow(1)
    assert w.accepts(123, [0, 0, 0, 0]) and w.dropped == 0


def test_after_a_restart_no_old_answer_is_accepted():
    w = CommandWindow(3)
    w.sampled(10)
    w.clear()
    assert not w.accepts(10, [1])


def test_a_window_holds_at_least_one_sample():
    with pytest.raises(ValueError, match='>= 1'):
        CommandWindow(0)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.integers(0, 10_000), min_size=1, max_size=30, unique=True),
    st.integers(1, 5),
    st.integers(0, 10_000),
)
def test_a_replayed_stamp_moves_a_valve_only_if_it_is_among_the_newest(samples, size, stamp):
    w = CommandWindow(size)
    for s in samples:
        w.sampled(s)
    assert w.accepts(stamp, [1]) == (stamp in samples[-size:])


# --- plausibility -------------------------------------------------------------------------
def test_displacement_outside_the_plausible_range_is_flagged_by_side():
    status = displacement_status([-0.05, -0.01, 0.0, 0.05, np.nan], (-0.045, 0.045))
    expected = [STATUS_UNDER_RANGE, STATUS_OK, STATUS_OK, STATUS_OVER_RANGE, STATUS_OVER_RANGE]
    assert status.tolist() == expected


def test_a_pressure_that_does_not_rise_with_the_supply_open_is_latched():
    check = SupplyPlausibility(2, samples=3, min_rise=5e3, supply_pressure=6e5, margin=0.5e5)
    for p in ([2e5, 2e5], [2e5, 2.1e5], [2.01e5, 2.2e5]):
        flagged = check.update([True, True], p)
    assert flagged.tolist() == [True, False]  # muscle 0 rose 1 kPa in 3 samples
    check.update([False, False], [3e5, 3e5])
    assert check.flagged.tolist() == [True, False]  # latched until the node restarts


def test_a_muscle_at_the_supply_is_not_implausible():
    check = SupplyPlausibility(1, samples=2, supply_pressure=6e5, margin=0.5e5)
    for _ in range(5):
        check.update([True], [5.8e5])  # within the margin of the supply: cannot rise
    assert not check.flagged.any()


def test_closing_the_supply_restarts_the_count():
    check = SupplyPlausibility(1, samples=3)
    for is_open in (True, True, False, True, True):
        check.update([is_open], [2e5])
    assert not check.flagged.any()
    check.update([True], [2e5])
    assert check.flagged.all()


# --- the interlock chain ------------------------------------------------------------------
def test_the_defaults_are_the_rigs_limits():
    s = InterlockSettings()
    assert (s.watchdog, s.pressure_limit) == (COMMAND_WATCHDOG, PRESSURE_LIMIT)


@pytest.mark.parametrize(
    'change, match',
    [
        ({'displacement_limits': (0.01, 0.04)}, 'displacement_limits'),
        ({'displacement_limits': (-0.04,)}, 'displacement_limits'),
        ({'watchdog': 0.0}, 'watchdog'),
        ({'pressure_limit': 7e5}, 'rating'),
        ({'plausibility_samples': -1}, 'plausibility_samples'),
        ({'min_valve_dwell': np.nan}, 'min_valve_dwell'),
    ],
)
def test_wrong_settings_are_refused_by_name(change, match):
    with pytest.raises(ValueError, match=match):
        InterlockSettings(**change)


def test_a_healthy_sample_passes_the_command():
    chain = Interlocks(4)
    status = chain.sensor_status(np.zeros(4), OK4)
    state = chain.outputs([1, -1, 0, 1], 0.0, np.full(4, 2e5), status, now=0.0)
    assert state.supply.tolist() == [True, False, False, True]
    assert state.discharge.tolist() == [False, True, False, False]
    assert state.reasons == ()


def test_each_rule_holds_what_it_must():
    chain = Interlocks(4, InterlockSettings(plausibility_samples=0))
    p = np.array([2e5, 6.5e5, 2e5, 2e5])  # muscle 1 over the limit
    status = chain.sensor_status([0.0, 0.0, 0.05, 0.0], OK4)  # muscle 2's wire implausible
    assert status[6] == STATUS_OVER_RANGE and channel_ok(status).tolist() == [1, 1, 0, 1]
    state = chain.outputs([1, 1, 1, -1], 0.0, p, status, now=0.0)
    assert state.supply.tolist() == [True, False, False, False]
    assert state.discharge.tolist() == [False, False, False, True]
    assert set(state.reasons) == {'over-pressure', 'sensor fault'}
    stale = chain.outputs([1, 1, 1, -1], COMMAND_WATCHDOG + 1e-3, p, status, now=0.01)
    assert stale.reasons == ('watchdog',) and not (stale.supply | stale.discharge).any()
    held = chain.outputs([1, 0, 0, 0], 0.0, p, status, now=0.02, hold_all='conflict')
    assert held.reasons == ('conflict',) and not held.supply.any()


def test_an_implausible_pressure_is_latched_into_the_channel_status():
    chain = Interlocks(1, InterlockSettings(plausibility_samples=2))
    status = np.zeros(2, dtype=np.uint8)
    for _ in range(2):
        state = chain.outputs([1], 0.0, [2e5], chain.sensor_status([0.0], status), now=0.0)
        chain.written(state, [2e5])
    assert chain.implausible == [0]
    later = chain.sensor_status([0.0], status)
    assert later[0] == STATUS_INVALID
    assert not chain.outputs([1], 0.0, [2e5], later, now=0.03).supply.any()


def test_the_dwell_delays_a_re_opening_in_the_chain():
    chain = Interlocks(1, InterlockSettings(min_valve_dwell=0.05, plausibility_samples=0))
    status = np.zeros(2, dtype=np.uint8)
    opened = [
        chain.outputs([u], 0.0, [2e5], status, now=t).supply[0]
        for t, u in ((0.0, 1), (0.01, 0), (0.02, 1), (0.07, 1))
    ]
    assert opened == [True, False, False, True]


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.sampled_from([-1, 0, 1]), min_size=4, max_size=4),
    st.lists(st.floats(-1e5, 8e5) | st.just(np.nan), min_size=4, max_size=4),
    st.lists(st.sampled_from([0, 0, 0, 1, 2, 3]), min_size=8, max_size=8),
    st.floats(0.0, 0.2),
)
def test_no_sample_opens_a_valve_that_a_rule_forbids(command, pressure, status, age):
    chain = Interlocks(4, InterlockSettings(plausibility_samples=0))
    status = np.array(status, dtype=np.uint8)
    state = chain.outputs(command, age, pressure, status, now=0.0)
    ok = channel_ok(status)
    p = np.array(pressure)
    assert not (state.supply & state.discharge).any()
    assert not (state.supply & ~(p <= PRESSURE_LIMIT)).any()  # NaN counts as over
    assert not ((state.supply | state.discharge) & ~ok).any()
    if age > COMMAND_WATCHDOG:
        assert not (state.supply | state.discharge).any()


# --- the controller's sample pairing ---------------------------------------------------------
def test_a_sample_and_its_force_pair_in_either_order():
    pairer = SamplePairer(4)
    assert pairer.add_sensor(10, 's10') is None
    assert pairer.add_force(10, 'f10') == ('s10', 'f10')
    assert pairer.add_force(20, 'f20') is None
    assert pairer.add_sensor(20, 's20') == ('s20', 'f20')


def test_a_force_never_pairs_with_another_samples_sensors():
    pairer = SamplePairer(4)
    pairer.add_sensor(10, 's10')
    assert pairer.add_force(11, 'f11') is None  # one nanosecond off is another sample


def test_a_missing_force_is_reported_once():
    pairer = SamplePairer(8)
    for stamp in (10, 20, 30, 40):
        pairer.add_sensor(stamp, f's{stamp}')
    assert pairer.missing_force(age=25) == 10  # 10 is older than 40 - 25 = 15
    assert pairer.missing_force(age=25) is None  # forgotten once reported


def test_the_oldest_unmatched_are_dropped_and_counted():
    pairer = SamplePairer(2)
    for stamp in (10, 20, 30):
        pairer.add_force(stamp, stamp)
    assert pairer.dropped == 1
    assert pairer.add_sensor(10, 's') is None  # its force was dropped
    assert pairer.add_sensor(30, 's') == ('s', 30)


def test_a_restart_forgets_every_unmatched_message():
    pairer = SamplePairer(4)
    pairer.add_sensor(100, 's')
    pairer.restart(5)
    assert pairer.newest_sensor_stamp == 5 and pairer.add_force(100, 'f') is None


def test_pairing_needs_room():
    with pytest.raises(ValueError, match='capacity'):
        SamplePairer(0)
