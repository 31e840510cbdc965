import json

import numpy as np
import pytest

from tensegrity_daq.backend import BackendError
from tensegrity_daq.backends import open_backend
from tensegrity_tools.rig.sensor_calibration import Calibration
from tensegrity_tools.rig.valve_safety import valve_outputs


def test_nominal_calibration_is_table_5_5():
    cal = Calibration.nominal(4, zero_voltage=5.0)
    v = np.array([2.0, 3.0, 0.0, 6.0, 5.0, 5.4, 4.6, 5.0])
    p, d, status = cal.convert(v)
    np.testing.assert_allclose(p, [2e5, 3e5, 0.0, 6e5])  # 1 V/bar
    np.testing.assert_allclose(d, [0.0, -0.01, 0.01, 0.0])  # 0.04 V/mm, contraction +
    assert status.tolist() == [0] * 8


def test_out_of_range_channels_flagged():
    cal = Calibration.nominal()
    _, _, status = cal.convert([-0.5, 2, 2, 10.5, 5, np.nan, 5, 5])
    assert status.tolist() == [1, 0, 0, 2, 0, 3, 0, 0]


def test_zeroing_and_file_round_trip(tmp_path):
    cal = Calibration.nominal().with_zero(np.array([4.0, 5.0, 6.0, 5.5]))
    _, d, _ = cal.convert([0, 0, 0, 0, 4.0, 5.0, 6.0, 5.5])
    np.testing.assert_allclose(d, 0.0, atol=1e-15)
    f = tmp_path / 'c.yaml'
    import yaml

    f.write_text(yaml.safe_dump(cal.to_dict()))
    back = Calibration.load(f)
    np.testing.assert_allclose(back.displacement_offset, cal.displacement_offset)


@pytest.mark.parametrize(
    'text, match',
    [
        ('num_muscles: 4\n', 'pressure_gain: missing'),
        (
            'num_muscles: 4\npressure_gain: [1, 2]\npressure_offset: [0,0,0,0]\n'
            'displacement_gain: [1,1,1,1]\ndisplacement_offset: [0,0,0,0]\n',
            'expected 4 finite',
        ),
        (
            'num_muscles: 2\npressure_gain: [0, 1]\npressure_offset: [0,0]\n'
            'displacement_gain: [1,1]\ndisplacement_offset: [0,0]\n',
            'gain of zero',
        ),
        ('[1, 2', 'not valid YAML'),
    ],
)
def test_bad_calibration_refused(tmp_path, text, match):
    f = tmp_path / 'c.yaml'
    f.write_text(text)
    with pytest.raises(ValueError, match=match):
        Calibration.load(f)
    with pytest.raises(ValueError, match='not found'):
        Calibration.load(tmp_path / 'missing.yaml')


P_OK = np.full(4, 2e5)
ALL_OK = np.ones(4, bool)


def test_command_passes_when_healthy():
    s = valve_outputs([1, 0, -1, 0], 0.01, 0.05, P_OK, 6e5, ALL_OK)
    assert s.supply.tolist() == [True, False, False, False]
    assert s.discharge.tolist() == [False, False, True, False]
    assert s.reasons == ()


def test_watchdog_and_no_command_close_everything():
    for command, age in ((None, 0.0), ([1, 1, 1, 1], 0.051)):
        s = valve_outputs(command, age, 0.05, P_OK, 6e5, ALL_OK)
        assert not s.supply.any() and not s.discharge.any() and s.reasons == ('watchdog',)


def test_over_pressure_closes_supply_only():
    s = valve_outputs([1, 1, -1, 1], 0.0, 0.05, [6.1e5, 2e5, 6.5e5, np.nan], 6e5, ALL_OK)
    assert s.supply.tolist() == [False, True, False, False]
    assert s.discharge.tolist() == [False, False, True, False]
    assert 'over-pressure' in s.reasons


def test_sensor_fault_and_hold_all_and_invalid():
    s = valve_outputs([1, 1, 1, 1], 0.0, 0.05, P_OK, 6e5, [True, False, True, True])
    assert s.supply.tolist() == [True, False, True, True]
    for hold in ('conflict', 'shutdown'):
        s = valve_outputs([1, -1, 1, -1], 0.0, 0.05, P_OK, 6e5, ALL_OK, hold)
        assert not s.supply.any() and not s.discharge.any() and s.reasons == (hold,)
    s = valve_outputs([2, 0, 0, 0], 0.0, 0.05, P_OK, 6e5, ALL_OK)
    assert s.reasons == ('invalid command',) and not s.supply.any()


def test_never_both_open_property():
    rng = np.random.default_rng(0)
    for _ in range(2000):
        s = valve_outputs(
            rng.integers(-1, 2, 4),
            rng.uniform(0, 0.1),
            0.05,
            rng.uniform(0, 8e5, 4),
            6e5,
            rng.random(4) > 0.2,
        )
        assert not np.any(s.supply & s.discharge)


def test_fake_backend_timing_state_and_log(tmp_path):
    state, log = tmp_path / 's.json', tmp_path / 'o.jsonl'
    b = open_backend('fake', 4, {'fake_state_file': str(state), 'fake_output_log': str(log)})
    b.start(200.0)
    state.write_text(json.dumps({'voltages': [1.0] * 8}))
    import time

    t0 = time.monotonic()
    for _ in range(20):
        v, _, _ = b.read(1.0)
    assert 0.08 < time.monotonic() - t0 < 0.2  # 20 samples at 200 Hz
    assert v.tolist() == [1.0] * 8
    b.write(np.array([1, 0, 0, 0], bool), np.zeros(4, bool))
    with pytest.raises(BackendError, match='both'):
        b.write(np.ones(4, bool), np.ones(4, bool))
    b.close()
    last = json.loads(log.read_text().splitlines()[-1])
    assert last['supply'] == [False] * 4 and last['discharge'] == [False] * 4
    state.write_text(json.dumps({'fail': True}))
    with pytest.raises(BackendError):
        b.read(0.1)


def test_unknown_backends_are_refused_with_the_choices():
    with pytest.raises(ValueError, match='unknown DAQ backend'):
        open_backend('labjack', 4, {})


def test_backends_are_found_by_name_through_the_registry():
    from tensegrity_daq.backend import DaqBackend
    from tensegrity_daq.backends import BUILTIN, available_backends
    from tensegrity_daq.fake_backend import FakeBackend

    assert set(BUILTIN) <= set(available_backends())
    b = open_backend('fake', 3, {})
    assert isinstance(b, FakeBackend) and isinstance(b, DaqBackend) and b.num_muscles == 3


@pytest.mark.parametrize(
    'values, problem',
    [([1, 0, -1], 'need 4 values'), ([1, 0, 2, 0], 'got [1, 0, 2, 0]'), ([0, 0, 0, 0], '')],
)
def test_one_valve_command_check(values, problem):
    from tensegrity_tools.rig.valve_command import parse_valve_command, valve_command_problem

    assert (problem in valve_command_problem(values, 4)) and (
        bool(valve_command_problem(values, 4)) == bool(problem)
    )
    if problem:
        with pytest.raises(ValueError, match='need 4 values'):
            parse_valve_command(values, 4)
    else:
        assert parse_valve_command(values, 4).tolist() == values


def test_the_valve_dwell_delays_re_opening_never_closing():
    from tensegrity_tools.rig.valve_safety import VALVE_MAX_FREQUENCY, ValveDwell, ValveState

    dwell = ValveDwell(2, 1 / VALVE_MAX_FREQUENCY)  # 50 ms
    supply_0 = ValveState(np.array([True, False]), np.zeros(2, bool), ())
    closed = ValveState(np.zeros(2, bool), np.zeros(2, bool), ())
    assert dwell.apply(supply_0, 0.00).supply.tolist() == [True, False]  # opens at once
    assert dwell.apply(closed, 0.01).supply.tolist() == [False, False]  # closes at once
    held = dwell.apply(supply_0, 0.05)  # 40 ms after closing: too soon
    assert held.supply.tolist() == [False, False] and held.reasons == ('dwell',)
    assert dwell.apply(supply_0, 0.06).supply.tolist() == [True, False]  # 50 ms: opens
    # Switching every 10 ms sample, the valve cycles at most at 20 Hz.
    opens, was = 0, True
    for k in range(4, 104):
        s = dwell.apply(supply_0 if k % 2 else closed, 0.01 * k)
        opens += bool(s.supply[0] and not was)
        was = bool(s.supply[0])
    assert 15 <= opens <= VALVE_MAX_FREQUENCY  # 100 samples = 1 s: at most 20 Hz
    off = ValveDwell(2, 0.0)
    assert off.apply(supply_0, 0.0) is supply_0
    with pytest.raises(ValueError):
        ValveDwell(2, -1.0)
