"""Run metrics on synthetic responses with known answers."""

import numpy as np
import pytest

from tensegrity_control.analysis.response_metrics import response_metrics, steady_state_windows


def test_square_wave_offset_and_force_error():
    t = np.arange(0, 9, 0.01)
    demand = np.zeros((t.size, 3))
    demand[:, 0] = np.where((t >= 3) & ((t - 3) % 3 < 1.5), 0.01, -0.01) * (t >= 3)
    feedback = demand.copy()
    feedback[:, 0] += 0.0003  # a constant 0.3 mm offset on bend
    feedback[:, 1] -= 0.0001
    force = np.full(t.size, 195.0)
    u = np.zeros((t.size, 4), dtype=int)
    m = response_metrics(t, demand, feedback, force, 200.0, u)
    assert m['steady_state_error_mm'] == pytest.approx({'bend': 0.3, 'shear': 0.1, 'twist': 0.0})
    assert m['force_error_N'] == pytest.approx(5.0)
    assert m['limit_cycle'] is False


def test_sustained_switching_is_a_limit_cycle():
    t = np.arange(0, 6, 0.01)
    demand = np.zeros((t.size, 3))
    demand[t >= 1, 0] = 0.005
    u = np.zeros((t.size, 4), dtype=int)
    u[t > 3, 0] = np.where(np.sin(2 * np.pi * 3 * t[t > 3]) > 0, 1, -1)  # 3 Hz chatter
    m = response_metrics(t, demand, demand, np.full(t.size, 200.0), 200.0, u)
    assert m['limit_cycle'] is True


@pytest.mark.parametrize('period', [None, 3.0])
def test_sine_lag_and_amplitude_ratio(period):
    t = np.arange(0, 12, 0.01)
    w = 2 * np.pi / 3.0
    demand = np.zeros((t.size, 3))
    demand[:, 0] = 0.01 * np.sin(w * t)
    feedback = np.zeros_like(demand)
    feedback[:, 0] = 0.0095 * np.sin(w * (t - 0.05))  # 0.95, 50 ms late
    m = response_metrics(
        t,
        demand,
        feedback,
        np.full(t.size, 200.0),
        200.0,
        np.zeros((t.size, 4)),
        period=period,
        fit_after=3.0,
    )
    assert m['limit_cycle'] is None and list(m['sine']) == ['bend']
    assert m['sine']['bend']['amplitude_ratio'] == pytest.approx(0.95, abs=1e-3)
    assert m['sine']['bend']['phase_lag_s'] == pytest.approx(0.05, abs=1e-3)


def test_windows_are_the_last_fifth_of_each_segment():
    demand = np.r_[np.zeros(100), np.ones(50)].reshape(-1, 1)
    assert steady_state_windows(demand) == [slice(80, 100), slice(140, 150)]


def test_a_last_segment_cut_short_by_the_end_of_the_run_is_left_out():
    # 150 samples at 0, 150 at 1, then a step to 2 the recording stopped 20 samples into.
    demand = np.r_[np.zeros(150), np.ones(150), np.full(20, 2.0)].reshape(-1, 1)
    assert steady_state_windows(demand) == [slice(120, 150), slice(270, 300)]
    t = np.arange(demand.shape[0]) * 0.01
    feedback = demand.copy()
    feedback[300:] = 1.0  # still at the old demand: 1 m "error" in the cut segment
    m = response_metrics(t, demand, feedback, np.full(t.size, 200.0), 200.0, np.zeros((t.size, 4)))
    assert m['steady_state_error_mm'] == {'dof0': 0.0}  # one DOF: not the rig's three
