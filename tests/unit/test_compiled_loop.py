"""The compiled offline loop against the supervised one, sample by sample."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.analysis.response_metrics import DOF_NAMES
from tensegrity_control.law.multi_axis import ControllerConfig
from tensegrity_control.offline.compiled_loop import run_compiled
from tensegrity_control.offline.scenario import SCENARIOS, _demand, _loop_parts, run_scenario
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_tools.rig.limits import SAMPLE_PERIOD

SIGNALS = ('feedback', 'force', 'pressure', 'muscle_force', 'displacement', 'u')


def _same_run(name: str, **kwargs) -> None:
    fast = run_scenario(SCENARIOS[name], compiled=True, **kwargs)
    slow = run_scenario(SCENARIOS[name], compiled=False, **kwargs)
    for signal in SIGNALS:
        np.testing.assert_array_equal(getattr(fast, signal), getattr(slow, signal), err_msg=signal)
    np.testing.assert_array_equal(fast.final_positions, slow.final_positions)
    assert fast.hold_reason == slow.hold_reason == [''] * len(slow.t)
    assert fast.metrics == slow.metrics


@pytest.mark.parametrize(
    ('name', 'noise'),
    [('square10-b04', 0.0), ('square10-b02', 0.001), ('mixed-sine', 0.0), ('mixed-square', 0.0)],
)
def test_the_compiled_loop_gives_the_supervised_loops_run_exactly(name, noise):
    # Every signal bit for bit: the same kernels in the same order, the noise drawn in the
    # same order, and no hold in either.
    _same_run(name, noise_voltage=noise)


def test_the_force_and_pressure_limits_act_the_same_in_both_loops():
    # 440 N demanded, near the 450 N force limit: the forces pass the limit while the
    # loop works, and neither loop opens a supply valve above it.
    from dataclasses import replace

    sc = replace(SCENARIOS['square10-b04'], force=440.0)
    SCENARIOS['_limits'] = replace(sc, name='_limits')
    try:
        fast = run_scenario(SCENARIOS['_limits'], duration=4.0)
        slow = run_scenario(SCENARIOS['_limits'], duration=4.0, compiled=False)
    finally:
        del SCENARIOS['_limits']
    for signal in SIGNALS:
        np.testing.assert_array_equal(getattr(fast, signal), getattr(slow, signal), err_msg=signal)
    blocked = (slow.muscle_force > ControllerConfig().force_limit) & (slow.u > 0)
    assert not blocked.any() and slow.muscle_force.max() > 400.0


def test_a_sample_the_supervisor_would_hold_stops_the_compiled_loop():
    # Undamped, the rig shakes itself out of the sensors' range: the compiled loop stops
    # at that sample, and the runner's fallback (the supervised loop) raises as before.
    cfg_plant = PlantConfig(muscle_damping=0.0, member_damping_ratio=0.0)
    sc = SCENARIOS['square10-b02']
    t = np.arange(int(round(sc.duration / SAMPLE_PERIOD))) * SAMPLE_PERIOD
    plant, sensors, estimator = _loop_parts(sc, cfg_plant.dt, cfg_plant, 0.0, 0)
    cfg = ControllerConfig(position_tolerance=sc.tolerance)
    log, stop = run_compiled(
        plant,
        sensors,
        estimator,
        cfg,
        _demand(sc, t, DOF_NAMES),
        np.array([sc.force]),
        SAMPLE_PERIOD,
    )
    assert 0 < stop < t.size
    assert np.all(np.abs(log.displacement[:stop]) < 0.0625)
    assert plant.time == pytest.approx(stop * SAMPLE_PERIOD)
