"""The NI backend against a fake NI-DAQmx driver (the one seam; see fake_nidaqmx.py)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from fake_nidaqmx import PCI_6251, FakeDriver
from nidaqmx.constants import (
    AcquisitionType,
    Level,
    LineGrouping,
    PowerUpStates,
    TerminalConfiguration,
)

from tensegrity_daq.backend import BackendError
from tensegrity_daq.backends import open_backend
from tensegrity_daq.ni_board import board_config
from tensegrity_daq.setup_cli import main as setup_main

RIG = {
    'device': 'Dev1',
    'ai_channels': [f'ai{i}' for i in range(8)],
    'do_lines': [f'port0/line{i}' for i in range(8)],
    'ai_terminal': 'RSE',
    'ai_range': 10.0,
}
X_SERIES = SimpleNamespace(**{**vars(PCI_6251), 'product_type': 'PCIe-6321', 'watchdog': True})


@pytest.fixture
def ni(monkeypatch):
    return FakeDriver().install(monkeypatch)


def _started(ni, **board):
    b = open_backend('nidaqmx', 4, {**RIG, **board})
    b.start(100.0)
    return b


def _steps(ni):
    return [c[0] for c in ni.calls]


def test_channels_terminal_range_and_clock_as_configured(ni):
    _started(ni, ai_terminal='diff', ai_range=5.0)
    ai = [c for c in ni.calls if c[0] == 'add_ai_chan']
    assert [c[1] for c in ai] == [f'Dev1/ai{i}' for i in range(8)]
    assert {c[2:] for c in ai} == {(TerminalConfiguration.DIFF, -5.0, 5.0)}
    do = [c for c in ni.calls if c[0] == 'add_do_chan']
    assert [c[1] for c in do] == [f'Dev1/port0/line{i}' for i in range(8)]
    assert {c[2] for c in do} == {LineGrouping.CHAN_PER_LINE}
    assert ('timing', 100.0, AcquisitionType.CONTINUOUS, 1000) in ni.calls  # a 10 s buffer
    # the valves are written low before the sample clock starts
    steps = _steps(ni)
    assert steps.index('write') < steps.index('tensegrity_sensors.start')
    assert ni.lines == {f'Dev1/port0/line{i}': False for i in range(8)}


def test_read_returns_the_newest_queued_sample_its_index_and_the_overrun(ni):
    b = _started(ni)
    ni.queue = [np.full(8, 1.0)]
    v, skipped, index = b.read(0.1)
    assert v.tolist() == [1.0] * 8 and skipped == 0 and index == 0
    ni.queue = [np.full(8, k) for k in (2.0, 3.0, 4.0)]  # fell behind by two samples
    v, skipped, index = b.read(0.1)
    assert v.tolist() == [4.0] * 8 and skipped == 2 and index == 3
    assert ni.queue == []
    assert [c for c in ni.calls if c[0] == 'read'][-1] == ('read', 3)  # one read for all


def test_read_errors_become_backend_errors_and_restart_counts_from_zero(ni):
    b = _started(ni)
    ni.queue = [np.zeros(8)]
    b.read(0.1)
    ni.fail['read'] = -200279  # the application could not keep up: buffer overwritten
    ni.queue = [np.zeros(8)]
    with pytest.raises(BackendError, match='-200279'):
        b.read(0.1)
    del ni.fail['read']
    b.restart()
    assert _steps(ni)[-2:] == ['tensegrity_sensors.stop', 'tensegrity_sensors.start']
    ni.queue = [np.ones(8)]
    assert b.read(0.1)[2] == 0
    with pytest.raises(BackendError, match='-200284'):  # nothing queued: a timeout
        b.read(0.1)


def test_write_order_refuses_both_valves_and_toggles_the_heartbeat(ni):
    b = _started(ni, heartbeat_line='port1/line0')
    b.write(np.array([1, 0, 0, 0], bool), np.array([0, 0, 1, 0], bool))
    assert ni.calls[-1] == ('write', [True, False, False, False, False, False, True, False, True])
    b.write(np.zeros(4, bool), np.zeros(4, bool))
    assert ni.calls[-1][1][-1] is False  # the heartbeat toggles with every write
    with pytest.raises(BackendError, match='both valves'):
        b.write(np.array([1, 0, 0, 0], bool), np.array([1, 0, 0, 0], bool))
    assert ni.calls[-1][1][:8] == [False] * 8  # nothing written


def test_close_writes_low_and_closes_every_task_even_when_one_step_fails(ni):
    b = _started(ni)
    b.write(np.ones(4, bool), np.zeros(4, bool))
    ni.fail['tensegrity_sensors.close'] = -200088
    with pytest.raises(BackendError, match='closing ai_task'):
        b.close()
    assert not any(ni.lines.values())
    assert all(t.closed for t in ni.tasks if t.name != 'tensegrity_sensors')
    assert 'tensegrity_valves.close' in _steps(ni)


def test_close_resets_the_device_when_the_lines_cannot_be_written(ni):
    b = _started(ni)
    b.write(np.ones(4, bool), np.zeros(4, bool))
    ni.fail['write'] = -201003  # the device cannot be accessed
    with pytest.raises(BackendError, match='power-up states'):
        b.close()
    assert ('reset', 'Dev1') in ni.calls and not any(ni.lines.values())
    assert all(t.closed for t in ni.tasks)


def test_a_failed_set_up_reports_its_own_error_and_closes_what_was_opened(ni):
    ni.fail['tensegrity_sensors.start'] = -50103  # the device is reserved by another task
    b = open_backend('nidaqmx', 4, RIG)
    with pytest.raises(BackendError, match=r'(?s)AI start.*-50103'):
        b.start(100.0)
    assert all(t.closed for t in ni.tasks) and not any(ni.lines.values())


@pytest.mark.parametrize(
    'board, match',
    [
        ({'device': 'Dev2'}, "no device 'Dev2': found"),
        ({'ai_channels': [f'ai{i}' for i in range(7)] + ['ai31']}, 'Dev1/ai31: no such AI'),
        ({'heartbeat_line': 'port2/line0'}, 'Dev1/port2/line0: no such DO line'),
    ],
)
def test_the_board_file_is_checked_against_the_device_before_any_task(ni, board, match):
    b = open_backend('nidaqmx', 4, {**RIG, **board})
    with pytest.raises(BackendError, match=match):
        b.start(100.0)
    assert 'task' not in _steps(ni)


@pytest.mark.parametrize(
    'board, match',
    [
        ({'ai_terminal': 'PSEUDODIFF'}, 'ai_terminal must be one of'),
        ({'ai_range': 20.0}, r'ai_range must be in \(0, 10\]'),
        ({'do_lines': ['port0/line0'] * 8}, 'used twice'),
        ({'heartbeat_line': 'port0/line3'}, 'used twice'),
        ({'do_lines': ['port0/line0']}, 'need 8 channels'),
        ({'ai_channel': ['ai0']}, "unknown board file key\\(s\\) \\['ai_channel'\\]"),
        ({'hardware_watchdog': 5.0}, 'hardware_watchdog'),
    ],
)
def test_bad_board_files_are_refused_with_the_reason(board, match):
    with pytest.raises(ValueError, match=match):
        board_config(4, {**RIG, **board})
    with pytest.raises(BackendError, match=match):
        open_backend('nidaqmx', 4, {**RIG, **board})


def test_the_hardware_watchdog_where_the_board_has_one(monkeypatch):
    ni = FakeDriver(devices=[X_SERIES]).install(monkeypatch)
    b = _started(ni, hardware_watchdog=0.1)
    assert ('watchdog', 'Dev1', 0.1) in ni.calls
    states = next(c[1] for c in ni.calls if c[0] == 'watchdog_states')
    assert [s.physical_channel for s in states] == [f'Dev1/port0/line{i}' for i in range(8)]
    assert {s.expiration_state for s in states} == {Level.LOW}
    b.write(np.zeros(4, bool), np.zeros(4, bool))
    assert ni.calls[-1] == ('watchdog.reset',)
    b.write(np.array([1, 0, 0, 0], bool), np.zeros(4, bool), beat=False)  # on arrival
    assert ni.calls[-1][0] == 'write'  # the valves moved; the watchdog was not reset
    b.close()
    assert 'watchdog.close' in _steps(ni)


def test_a_write_on_arrival_moves_the_valves_but_not_the_heartbeat(ni):
    """Only the sample's own write (the acquisition loop) toggles the dead-man's line: a
    command written on arrival from the callback thread moves the valves and holds it."""
    b = _started(ni, heartbeat_line='port1/line0')
    b.write(np.zeros(4, bool), np.zeros(4, bool))
    beat = ni.calls[-1][1][-1]
    b.write(np.array([1, 0, 0, 0], bool), np.zeros(4, bool), beat=False)
    assert ni.calls[-1] == ('write', [True] + [False] * 7 + [beat])
    b.write(np.array([1, 0, 0, 0], bool), np.zeros(4, bool))  # the next sample's write
    assert ni.calls[-1][1][-1] is (not beat)


def test_a_watchdog_asked_of_an_m_series_board_refuses_to_start(ni):
    b = open_backend('nidaqmx', 4, {**RIG, 'hardware_watchdog': 0.1})
    with pytest.raises(BackendError, match='not on M-series'):
        b.start(100.0)
    assert all(t.closed for t in ni.tasks) and not any(ni.lines.values())


def test_without_the_driver_the_error_says_so():
    b = open_backend('nidaqmx', 4, RIG)  # the real package, no NI-DAQmx on this machine
    assert b.cfg.ai[0] == 'Dev1/ai0' and b.cfg.do[7] == 'Dev1/port0/line7'
    with pytest.raises(BackendError, match='NI-DAQmx driver not available'):
        b.start(100.0)


def test_setup_lists_devices_checks_a_board_file_and_stores_low_power_up_states(
    ni, tmp_path, capsys
):
    assert setup_main(['--list-devices']) == 0
    assert 'Dev1: PCI-6251, 16 AI, 16 DO lines' in capsys.readouterr().out
    board = tmp_path / 'board.yaml'
    board.write_text(yaml.safe_dump({**RIG, 'heartbeat_line': 'port1/line0'}))
    assert setup_main(['--check', str(board)]) == 0
    assert setup_main(['--power-up-low', str(board)]) == 0
    device, states = next(c[1:] for c in ni.calls if c[0] == 'power_up')
    assert device == 'Dev1' and {s.power_up_state for s in states} == {PowerUpStates.LOW}
    assert [s.physical_channel for s in states] == [
        *(f'Dev1/port0/line{i}' for i in range(8)),
        'Dev1/port1/line0',
    ]
    assert 'task' not in _steps(ni)  # no task was opened for any of it


@pytest.mark.parametrize(
    'board, code, message',
    [({**RIG, 'device': 'Dev9'}, 2, "no device 'Dev9'"), ({**RIG, 'ai_range': -1}, 2, 'ai_range')],
)
def test_setup_refuses_a_board_file_with_the_reason(ni, tmp_path, capsys, board, code, message):
    path = tmp_path / 'board.yaml'
    path.write_text(yaml.safe_dump(board))
    assert setup_main(['--check', str(path)]) == code
    assert message in capsys.readouterr().err
