"""Reproductions of thesis 6.4.2 (filling) and 6.4.3 (emptying)."""

import numpy as np
import pytest

from tensegrity_pneumatics.filling import simulate_emptying, simulate_filling
from tensegrity_pneumatics.parameters import load_parameters

MEASURED_PEAK = 4.7176e-4  # kg/s, thesis 6.3


def _params(b0):
    return load_parameters(overrides={'muscle': {'volume_intercept': b0}})


@pytest.fixture(scope='module')
def runs():
    return {
        (line, b0): simulate_filling(_params(b0), supply_line=line)
        for line in (False, True)
        for b0 in (5.666, 6.735)
    }


def test_peak_inflow_with_supply_line_near_measured(runs):
    peak = runs[True, 6.735].peak_flow
    assert peak == pytest.approx(MEASURED_PEAK, rel=0.03)
    # Without the line the valve sees 7 bar: the choked 5.0e-4 kg/s.
    assert runs[False, 6.735].peak_flow == pytest.approx(5.0e-4, rel=0.01)
    summary = runs[True, 6.735].summary(_params(6.735))
    assert summary['peak_reynolds'] == pytest.approx(8179, rel=0.03)
    assert summary['friction_factor_at_peak'] == pytest.approx(0.0083, abs=1e-4)


def test_larger_b0_slows_pressure_rise(runs):
    for line in (False, True):
        assert runs[line, 6.735].time_to_fraction(0.9) > runs[line, 5.666].time_to_fraction(0.9)
    # The supply line slows it too.
    assert runs[True, 6.735].time_to_fraction(0.9) > runs[False, 6.735].time_to_fraction(0.9)


def test_fills_to_supply_and_contracts(runs):
    r = runs[True, 6.735]
    assert r.pressure[-1] == pytest.approx(7e5, rel=1e-3)
    assert r.length[0] == pytest.approx(0.291, abs=1e-3)
    assert r.length[-1] == pytest.approx(0.223, abs=1e-3)


def test_mass_equals_integrated_flow(runs):
    for r in runs.values():
        np.testing.assert_allclose(r.mass - r.mass[0], r.inflow_integral, rtol=1e-6, atol=1e-10)


def test_emptying_from_7_bar():
    p = load_parameters()
    r = simulate_emptying(p)
    closed = r.t < 0.5
    np.testing.assert_allclose(r.pressure[closed], 7e5, rtol=1e-9)
    assert r.pressure[-1] < 1.1 * p.atmospheric_pressure
    assert np.all(np.diff(r.pressure) <= 1e-2)  # [Pa], integrator noise
    np.testing.assert_allclose(r.mass - r.mass[0], r.inflow_integral, rtol=1e-6, atol=1e-10)
    assert r.length[-1] > r.length[0]  # the muscle extends as it empties
