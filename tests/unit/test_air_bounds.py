"""The least-air and quickest-move bounds against the filling and emptying reproductions of
thesis 6.4.2-6.4.3 (an independent integration of the same model: the muscle's mass and
pressure as their own states) and against closed forms."""

import numpy as np
import pytest

from tensegrity_pneumatics import muscle
from tensegrity_pneumatics.air_bounds import (
    air_along,
    air_change,
    fill_time,
    least_air,
    quickest_move,
)
from tensegrity_pneumatics.filling import simulate_emptying, simulate_filling
from tensegrity_pneumatics.parameters import load_parameters
from tensegrity_pneumatics.valve_flow import mass_flow

PARAMS = load_parameters()
#: The reproductions' output step [s]: their time to a fraction is the first sample past it.
OUTPUT_STEP = 1e-3


def _no_load_path(P):
    """The unloaded muscle's volume and dV/dP at pressure P (the reproductions' path)."""
    m = PARAMS.muscle
    L = float(muscle.no_load_length(P, m))
    dv_dp = muscle.volume_derivative(L, m) * muscle.no_load_length_derivative(P, m)
    return float(muscle.volume(L, m)), float(dv_dp)


@pytest.fixture(scope='module', params=[False, True], ids=['no line', 'line'])
def filling(request):
    return request.param, simulate_filling(PARAMS, supply_line=request.param)


def test_the_quickest_fill_is_the_filling_reproductions_time(filling):
    line, run = filling
    for fraction in (0.5, 0.9):
        target = run.pressure[0] + fraction * (run.pressure[-1] - run.pressure[0])
        t = fill_time(
            run.pressure[0], run.volume[0], target, 0.0, PARAMS, line, volume_path=_no_load_path
        )
        assert 0.0 <= run.time_to_fraction(fraction) - t <= OUTPUT_STEP


def test_the_quickest_emptying_is_the_emptying_reproductions_time():
    closed = 0.5
    run = simulate_emptying(PARAMS, closed_time=closed)
    target = run.pressure[0] + 0.9 * (run.pressure[-1] - run.pressure[0])
    t = fill_time(run.pressure[0], run.volume[0], target, 0.0, PARAMS, volume_path=_no_load_path)
    assert 0.0 <= run.time_to_fraction(0.9) - closed - t <= OUTPUT_STEP


def test_the_air_identity_is_the_filling_reproductions_integrated_flow(filling):
    """k Rs T dm = d(PV) + (k - 1) P dV along the reproduction's own path (its mass is a
    state of its own there): the trapezoid's error over 6,000 samples is below 1e-6."""
    _, run = filling
    gained = air_along(run.pressure, run.volume, PARAMS)
    assert gained == pytest.approx(run.inflow_integral[-1], rel=1e-6)
    bound = float(
        air_change(run.pressure[0], run.volume[0], run.pressure[-1], run.volume[-1], PARAMS)
    )
    # The bound holds; on this path (the volume grows by a third) its P0 dV term is 4 % low.
    assert bound <= gained and bound == pytest.approx(gained, rel=0.05)


def test_at_a_fixed_volume_the_least_air_is_the_adiabatic_gain():
    V, k, rst = 80e-6, PARAMS.heat_capacity_ratio, PARAMS.gas_constant * PARAMS.temperature
    change = air_change([3e5, 4e5], V, [4e5, 2e5], V, PARAMS)
    np.testing.assert_allclose(change, np.array([1e5, -2e5]) * V / (k * rst), rtol=1e-12)


def test_the_bound_holds_on_any_monotone_path_and_misses_by_at_most_its_path_term():
    """Random monotone (P, V) paths between two states of a small move: the model's air
    along each is at least the bound and above it by at most (k - 1) |dP dV| / (k Rs T),
    the path term's range (here 0.9 % of the gain)."""
    rng = np.random.default_rng(7)
    p0, p1 = 3.0e5, 3.6e5
    v0, v1 = 80e-6, 82e-6  # a few per cent of volume, as a 10 mm move
    k, rst = PARAMS.heat_capacity_ratio, PARAMS.gas_constant * PARAMS.temperature
    bound = float(air_change(p0, v0, p1, v1, PARAMS))
    spread = (k - 1) * (p1 - p0) * (v1 - v0) / (k * rst)
    gains = []
    for _ in range(200):
        s = np.sort(rng.random((2, 50)), axis=1)
        P = p0 + (p1 - p0) * np.r_[0, s[0], 1]
        V = v0 + (v1 - v0) * np.r_[0, s[1], 1]
        gains.append(air_along(P, V, PARAMS))
    gains = np.array(gains)
    assert np.all(gains >= bound * (1 - 1e-12)) and np.all(gains <= bound + spread * (1 + 1e-9))
    assert spread / bound < 0.01


def test_least_air_sums_the_gains_and_the_losses():
    b = least_air([3e5, 3e5], [80e-6, 80e-6], [3.5e5, 2.5e5], [80e-6, 80e-6], PARAMS)
    assert b.supply == pytest.approx(b.per_muscle[0]) and b.discharged == pytest.approx(
        -b.per_muscle[1]
    )
    assert b.per_muscle[0] > 0 > b.per_muscle[1]


def test_the_quickest_move_is_its_slowest_muscle_and_a_choked_fill_is_closed_form():
    t, each = quickest_move([3e5, 3e5, 3e5], 80e-6, [3.5e5, 2.5e5, 3e5], 80e-6, PARAMS)
    assert t == each.max() and each[2] == 0.0 and each[0] > 0 and each[1] > 0
    # At a fixed volume, a choked fill is closed-form: m' constant, P' = k Rs T m' / V, with
    # the valve's lag: the opening's integral t - tau (1 - exp(-t / tau)).
    rise = fill_time(1.5e5, 80e-6, 2.5e5, 80e-6, PARAMS, supply_line=False)
    rate = PARAMS.heat_capacity_ratio * PARAMS.gas_constant * PARAMS.temperature / 80e-6
    full = rate * float(mass_flow(PARAMS.supply_pressure, 2.0e5, PARAMS.valve.supply_area, PARAMS))
    tau = PARAMS.valve.response_time
    opened = rise - tau * (1 - np.exp(-rise / tau))
    assert full * opened == pytest.approx(1e5, rel=1e-5)


def test_an_end_beyond_the_valve_cannot_be_reached():
    assert fill_time(3e5, 80e-6, 8e5, 80e-6, PARAMS) == float('inf')
    assert fill_time(3e5, 80e-6, 0.9e5, 80e-6, PARAMS) == float('inf')
    assert fill_time(3e5, 80e-6, 3e5 + 0.5, 80e-6, PARAMS) == 0.0


def test_the_plants_supply_air_is_the_models_gain_along_its_own_path():
    """The simulated rig (its own integrator, the structure moving): one muscle filled for
    0.3 s and another emptied; the supply air it books is the identity's gain along its
    sampled (P, V) path, within the path's 1 ms sampling (0.1 %)."""
    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure
    from tensegrity_pneumatics.plant import Plant

    plant = Plant(Structure.load(resolve_structure('rig.yaml')))
    m = plant.cfg.pneumatics
    P, V = [plant.pressure.copy()], [muscle.volume(plant.length, m.muscle)]
    for _ in range(300):
        plant.advance([1, -1, 0, 0], 1e-3)
        P.append(plant.pressure.copy())
        V.append(muscle.volume(plant.length, m.muscle))
    P, V = np.array(P), np.array(V)
    assert plant.supplied_air == pytest.approx(air_along(P[:, 0], V[:, 0], m), rel=1e-3)
    assert plant.discharged_air == pytest.approx(-air_along(P[:, 1], V[:, 1], m), rel=1e-3)
    assert plant.supplied_air >= float(air_change(P[0, 0], V[0, 0], P[-1, 0], V[-1, 0], m))


@pytest.mark.parametrize('line', [False, True])
def test_one_muscle_alone_moves_as_quickly_together_as_alone(line):
    """quickest_move of one muscle is fill_time (its own integration), rise and fall; two
    muscles filling together through the line are slower than either alone."""
    for p1 in (3.6e5, 2.4e5):
        alone = fill_time(3e5, 80e-6, p1, 82e-6, PARAMS, supply_line=line)
        together, each = quickest_move([3e5], [80e-6], [p1], [82e-6], PARAMS, supply_line=line)
        assert together == pytest.approx(alone, abs=1e-6) and each[0] == together
    if line:
        two, _ = quickest_move([3e5] * 2, [80e-6] * 2, [3.6e5] * 2, [82e-6] * 2, PARAMS, True)
        # (7 % slower here: the line's pressure falls with the doubled flow)
        assert two > 1.05 * fill_time(3e5, 80e-6, 3.6e5, 82e-6, PARAMS, supply_line=True)
