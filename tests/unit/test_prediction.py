"""The closed-valve predictor and the leak detector on simulated runs (noise off)."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.offline.scenario import SCENARIOS, run_scenario
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_pneumatics.prediction import CLOSED_SAMPLES, ClosedValvePredictor, LeakDetector


def _watch(r):
    """Replay a run through predictor and detector: the first flag, the highest scores."""
    pred, det = ClosedValvePredictor(), LeakDetector(4)
    first, top = None, np.zeros(4)
    for k in range(CLOSED_SAMPLES - 1, len(r.t) - 1):
        closed = np.all(r.u[k - CLOSED_SAMPLES + 1 : k + 1] == 0, axis=0)
        p = pred.predict(r.pressure[k], r.displacement[k], r.displacement[k + 1], closed)
        flagged = det.update(r.pressure[k + 1] - p)
        top = np.maximum(top, det.score)
        if flagged.any() and first is None:
            first = (float(r.t[k + 1]), np.flatnonzero(flagged).tolist())
    return first, top


@pytest.mark.parametrize('name', ['square10-b04', 'mixed-sine'])
def test_a_healthy_run_stays_far_below_the_threshold(name):
    r = run_scenario(SCENARIOS[name], duration=None if 'mixed' in name else 9.0)
    first, top = _watch(r)
    # threshold 1000 Pa; measured 27 Pa (square10-b04) and 160 Pa (mixed-sine; 390 Pa at
    # dt 0.1 ms: the score peaks where the mixed demand reverses)
    assert first is None and top.max() < 500.0


def test_a_leaking_muscle_is_flagged_and_only_that_one():
    leak = PlantConfig(leak_areas=(0.0, 1e-8, 0.0, 0.0))
    r = run_scenario(SCENARIOS['square10-b04'], duration=9.0, plant_config=leak)
    first, top = _watch(r)
    assert first is not None and first[1] == [1]
    assert first[0] < 2.5  # from the start; the first 1.7 s fill with the supply open
    assert top[[0, 2, 3]].max() < 1000.0


def test_the_prediction_is_the_adiabatic_law_and_nan_where_a_valve_moved():
    pred = ClosedValvePredictor()
    p = pred.predict([2e5, 2e5], [0.0, 0.0], [0.005, 0.005], [True, False])
    assert (
        np.isnan(p[1]) and p[0] < 2e5
    )  # contracting: a muscle bulges, more volume, less pressure
    same = pred.predict([3e5], [0.01], [0.01], [True])
    assert same[0] == pytest.approx(3e5)
