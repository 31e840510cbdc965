"""Reproductions of thesis sections 4.3 and 4.4 by fixed-step (1 ms) simulation."""

from functools import partial

import numpy as np
import pytest

from tensegrity_control.analysis.describing_function import (
    recommended_tolerance,
    stability_criterion,
)
from tensegrity_control.analysis.relay_simulation import (
    detect_limit_cycle,
    simulate_antagonistic,
    simulate_simplified,
    simulate_simplified_batch,
)
from tensegrity_control.demand.waveforms import square

SQUARE_10MM = partial(square, amplitude=0.01, period=10.0)


@pytest.mark.parametrize(
    'mass, B, cycles', [(6.0, 1e-3, False), (12.0, 1e-3, True), (12.0, 1.2e-3, False)]
)
def test_table_4_2_simplified_system(mass, B, cycles):
    r = simulate_simplified(mass, 1e3, 50.0, 0.014, B, SQUARE_10MM, 30.0)
    verdict = r.limit_cycle()
    assert verdict.limit_cycle is cycles
    if cycles:
        # The describing function predicts the frequency: w_lc = 10.26 rad/s.
        assert verdict.frequency == pytest.approx(10.26, rel=0.1)
    else:
        # Settled: inside the dead band at the end of each demand level.
        ends = np.flatnonzero(np.diff(r.demand) != 0)
        assert np.all(np.abs(r.y[ends] - r.demand[ends]) <= B)


@pytest.mark.parametrize(
    'mass, amplitude, force, cycles',
    [(10.0, 0.005, 150.0, False), (10.0, 0.03, 500.0, False), (15.0, 0.03, 500.0, True)],
)
def test_table_4_1_two_antagonistic_actuators(mass, amplitude, force, cycles):
    r = simulate_antagonistic(
        mass,
        1e4,
        50.0,
        0.014,
        5e-4,
        0.5,
        partial(square, amplitude=amplitude, period=20.0),
        force,
        60.0,
    )
    assert r.limit_cycle().limit_cycle is cycles
    if not cycles:
        ends = np.flatnonzero(np.diff(r.demand) != 0)
        assert np.all(np.abs(r.y[ends] - r.demand[ends]) <= 5e-4)
        assert np.all(np.abs(r.force[ends] - force) <= 0.5 + 1.0)  # within Bf (+ damper)


def test_issue_case_cycles_although_criterion_below_one():
    # m = 12 kg, c = 100 N s/m, B = 0.2 mm: (4.13) gives 0.89, yet a limit cycle near 20 rad/s.
    assert stability_criterion(12.0, 1e3, 100.0, 0.014, 0.2e-3) < 1.0
    r = simulate_simplified(12.0, 1e3, 100.0, 0.014, 0.2e-3, SQUARE_10MM, 30.0)
    verdict = r.limit_cycle()
    assert verdict.limit_cycle
    assert verdict.frequency == pytest.approx(20.0, rel=0.2)


def _grid():
    m, k, c, v, B = np.meshgrid(
        [2.0, 6.0, 12.0, 25.0],
        [3e2, 1e3, 1e4],
        [10.0, 50.0, 150.0],
        [0.007, 0.014, 0.028],
        [0.1e-3, 0.4e-3, 1.2e-3, 3e-3],
        indexing='ij',
    )
    return [a.ravel() for a in (m, k, c, v, B)]


@pytest.fixture(scope='module')
def grid_outcome():
    m, k, c, v, B = _grid()
    r = simulate_simplified_batch(m, k, c, v, B, SQUARE_10MM, 30.0)
    cycles = np.array(
        [detect_limit_cycle(r.t, r.command[:, i], r.demand).limit_cycle for i in range(m.size)]
    )
    return (m, k, c, v, B), cycles


def test_grid_recommended_tolerance_settles(grid_outcome):
    """Property over a grid: a loop whose B is at least the recommended one settles."""
    (m, k, c, v, B), cycles = grid_outcome
    ok = np.array([b >= recommended_tolerance(*p, delay=1e-3) for b, p in zip(B, zip(m, k, c, v))])
    assert ok.sum() > 30  # the property is exercised on many cases
    bad = np.flatnonzero(ok & cycles)
    assert bad.size == 0, [tuple(float(x[i]) for x in (m, k, c, v, B)) for i in bad]


def test_grid_thesis_criterion_below_0_8_settles_when_not_heavily_damped(grid_outcome):
    """The thesis's criterion below 0.8 settles, except in heavily damped loops (found on
    this grid and listed in the README), which the coast ratio catches."""
    (m, k, c, v, B), cycles = grid_outcome
    crit = np.array([stability_criterion(*p) for p in zip(m, k, c, v, B)])
    zeta = c / (2 * np.sqrt(k * m))
    light = (crit < 0.8) & (zeta < 0.3)
    assert light.sum() > 30
    assert not np.any(cycles & light)
    # And the describing function is not exact: some loops below 1 still cycle.
    assert np.any(cycles & (crit < 1.0))
    # Most loops predicted unstable (criterion > 1.5) do cycle.
    assert cycles[crit > 1.5].mean() > 0.8
