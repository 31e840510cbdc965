import numpy as np
import pytest

from tensegrity_pneumatics.parameters import load_parameters
from tensegrity_pneumatics.valve_flow import flow_function, mass_flow

P = load_parameters()


def test_branches_meet_at_critical_ratio():
    below = flow_function(0.528)
    above = flow_function(0.528 + 1e-12)
    assert above == pytest.approx(below, rel=1e-3)


def test_choked_flow_7_bar_matches_equations_md():
    # 7 bar abs through 0.37 mm^2 with Cd = 0.82: 5.0e-4 kg/s.
    assert mass_flow(7e5, 1.01325e5, 0.37e-6, P) == pytest.approx(5.0e-4, rel=0.01)


def test_flow_zero_without_pressure_difference_and_monotonic():
    assert mass_flow(3e5, 3e5, 0.37e-6, P) == 0.0
    assert mass_flow(2e5, 3e5, 0.37e-6, P) == 0.0
    pd = np.linspace(1e5, 7e5, 200)
    flow = mass_flow(7e5, pd, 0.37e-6, P)
    # (the subsonic branch meets the choked one to 0.1 %, so allow that much)
    assert np.all(np.diff(flow) <= 1e-3 * flow.max())


def test_subsonic_formula_independent_check():
    # Standard isentropic nozzle flow (ISO 6358 form) for k = 1.4, compared in ratio:
    # f(Pr) / f(Pcr) = Pr^(1/k) sqrt(1 - Pr^((k-1)/k)) / (Pcr^(1/k) sqrt(1 - Pcr^((k-1)/k)))
    k, pcr = 1.4, 0.528
    for pr in (0.6, 0.8, 0.95):
        expected = (pr ** (1 / k) * np.sqrt(1 - pr ** ((k - 1) / k))) / (
            pcr ** (1 / k) * np.sqrt(1 - pcr ** ((k - 1) / k))
        )
        assert flow_function(pr) == pytest.approx(expected, rel=2e-3)
