"""The adaptive dead band (law/adaptive_dead_band.py): its rule against the describing
function, its detector on simulated relay loops, noise and moving demands, its bounds, and
the Supervisor and the offline loop that run it.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from tensegrity_control.analysis.describing_function import (
    describing_function,
    limit_cycle_frequency,
    linear_part,
    minimum_tolerance,
)
from tensegrity_control.analysis.relay_simulation import simulate_simplified
from tensegrity_control.law.adaptive_dead_band import (
    CRITERION_TARGET,
    AdaptiveDeadBands,
    AdaptiveSettings,
    RelayBand,
    widened_tolerance,
)
from tensegrity_control.law.dead_band import relay
from tensegrity_control.law.multi_axis import ControllerConfig, control_step
from tensegrity_control.law.supervisor import Supervisor, SupervisorSettings

TABLE_4_2 = dict(stiffness=1e3, damping=50.0, speed=0.014)  # 12 kg cycles at B = 1 mm
SAMPLE = 0.01


def _band(start=1e-3, **settings) -> RelayBand:
    s = AdaptiveSettings(**{'low': 1e-5, 'high': 1e-2, **settings})
    return RelayBand(start, s.low, s.high, s)


def _feed(band: RelayBand, t, x, demand=None):
    """The band sees x sampled at t through its own relay; returns the changes."""
    changes = []
    demand = np.zeros_like(t) if demand is None else demand
    for ti, xi, di in zip(t, x, demand):
        r = int(relay(np.array(xi), band.tolerance))
        change = band.observe(float(ti), float(xi), r, float(di))
        if change is not None:
            changes.append(change)
    return changes


@pytest.mark.parametrize('mass', [8.0, 12.0, 20.0])
def test_the_widening_rule_recovers_the_criterion_boundary_from_the_cycle_s_amplitude(mass):
    """(4.7), (4.13): the describing function's own cycle of amplitude M under band B
    (the larger root of N(M) v |D(j w_lc)| = 1) must give back the B at criterion 1 that
    minimum_tolerance computes from the system itself."""
    m, k, c, v = mass, TABLE_4_2['stiffness'], TABLE_4_2['damping'], TABLE_4_2['speed']
    gain = v * abs(linear_part(limit_cycle_frequency(m, k, c), m, k, c))
    B = 0.5 * minimum_tolerance(m, k, c, v)  # a band that cycles
    M = brentq(lambda M: describing_function(M, B) * gain - 1.0, np.sqrt(2) * B, 1e3 * B)
    assert widened_tolerance(M, B, target=1.0) == pytest.approx(minimum_tolerance(m, k, c, v))
    assert widened_tolerance(M, B) == pytest.approx(
        minimum_tolerance(m, k, c, v) / CRITERION_TARGET
    )


def test_the_widening_is_at_least_one_over_the_target():
    # Below M = sqrt(2) B (the unstable branch) the rule takes M = sqrt(2) B: B' = B / target.
    assert widened_tolerance(1.01, 1.0) == pytest.approx(1.0 / CRITERION_TARGET)
    with pytest.raises(ValueError):
        widened_tolerance(0.0, 1.0)


def _cycling(B=1e-3, m=12.0):
    """Table 4.2's 12 kg system at B (cycles at 1 mm, thesis Fig. 4.14), sampled at 10 ms."""
    sim = simulate_simplified(
        m, **TABLE_4_2, tolerance=B, demand=lambda t: 0.01 + 0 * t, duration=20.0
    )
    every = int(round(SAMPLE / (sim.t[1] - sim.t[0])))
    return sim, sim.t[::every], (sim.demand - sim.y)[::every]


def test_a_simulated_limit_cycle_is_measured_at_its_frequency_and_amplitude():
    """A band that may not widen (high = B) keeps measuring the cycle: its estimate of the
    settled cycle is the simulation's own (its relay reversals, the error's swing); that it
    cannot widen is reported once, not at every cycle."""
    B = 1e-3
    sim, t, e = _cycling(B)
    band = _band(B, high=B)
    (report,) = _feed(band, t, e)
    assert report.old == report.new == B and 'upper bound' in report.reason
    assert band.tolerance == B
    settled = sim.t > 10.0
    assert band.last_cycle.frequency == pytest.approx(
        sim.limit_cycle(settle_fraction=0.5).frequency, rel=0.05
    )
    amplitude = 0.5 * np.ptp((sim.demand - sim.y)[settled])
    assert band.last_cycle.amplitude == pytest.approx(amplitude, rel=0.05)


def test_a_simulated_limit_cycle_is_widened_to_a_band_that_rests():
    """Detected within its first periods, widened by the rule; the same system at the new
    band holds at rest."""
    B = 1e-3
    sim, t, e = _cycling(B)
    changes = _feed(_band(B), t, e)
    widen = [c for c in changes if c.cycle is not None]
    assert widen, 'the limit cycle was not detected'
    first = widen[0]
    assert first.time < 3.0  # the cycle starts at about 1 s
    assert first.new >= B / CRITERION_TARGET * (1 - 1e-9)
    again = simulate_simplified(
        12.0, **TABLE_4_2, tolerance=first.new, demand=lambda t: 0.01 + 0 * t, duration=20.0
    )
    assert not again.limit_cycle(settle_fraction=0.5).limit_cycle


def test_a_stable_loop_is_never_widened():
    """6 kg settles at B = 1 mm (Table 4.2): no cycle, so no widening."""
    sim = simulate_simplified(
        6.0, **TABLE_4_2, tolerance=1e-3, demand=lambda t: 0.01 + 0 * t, duration=20.0
    )
    band = _band(1e-3)
    every = int(round(SAMPLE / (sim.t[1] - sim.t[0])))
    changes = _feed(band, sim.t[::every], (sim.demand - sim.y)[::every])
    assert not [c for c in changes if c.cycle is not None]


@pytest.mark.parametrize('sigma_mV', [1.0, 2.0])
def test_sensor_noise_chatter_is_not_a_cycle(sigma_mV):
    """The relay input's noise at 1-2 mV on the draw-wire channels (25 mm/V; 0.043 mm
    on C e for 2 mV, AdaptiveSettings.low's reason): 10 minutes of it about zero, under
    the lowest band, never widen it."""
    rng = np.random.default_rng(1)
    sigma = 0.043e-3 * sigma_mV / 2.0
    t = np.arange(60_000) * SAMPLE
    band = RelayBand(AdaptiveSettings.low, AdaptiveSettings.low, 2e-3, AdaptiveSettings())
    changes = _feed(band, t, rng.normal(0.0, sigma, t.size))
    assert not [c for c in changes if c.cycle is not None]
    assert band.tolerance == AdaptiveSettings.low


def test_tracking_a_moving_demand_is_not_a_cycle():
    """A relay that reverses at a sine demand's turning points, and between them several
    times a second, while the demand moves by more than the band: not a cycle."""
    t = np.arange(3000) * SAMPLE
    demand = 0.01 * np.sin(2 * np.pi * t / 0.8)  # moves 10 mm in 0.2 s
    x = 1.5e-3 * np.sign(np.sin(2 * np.pi * t / 0.4))  # reversals every 0.2 s, steady
    band = _band(1e-3)
    changes = _feed(band, t, x, demand)
    assert not [c for c in changes if c.cycle is not None]
    # ... and the same reversals under a constant demand are one
    assert [c for c in _feed(_band(1e-3), t, x) if c.cycle is not None]


def test_narrowing_steps_once_a_settle_and_stops_at_its_floors():
    s = AdaptiveSettings(low=0.2e-3, high=2e-3, settle_time=0.5, min_interval=0.5)
    band = RelayBand(0.6e-3, s.low, s.high, s)
    t = 0.0
    steps = []
    for _ in range(10):  # a move (the relay acts), then 1 s at rest
        for x in [1e-3] * 5 + [0.0] * 100:
            r = int(relay(np.array(x), band.tolerance))
            change = band.observe(t, x, r, 0.0)
            t += SAMPLE
            if change is not None:
                steps.append(change)
    assert [round(c.new / c.old, 9) for c in steps[:3]] == [s.narrow_ratio] * 3
    assert all(c.cycle is None for c in steps)
    assert band.tolerance == s.low  # and not below
    # no relay action: no narrowing, however long the rest
    quiet = RelayBand(0.6e-3, s.low, s.high, s)
    assert all(quiet.observe(i * SAMPLE, 0.0, 0, 0.0) is None for i in range(1000))


def test_after_a_cycle_the_band_never_narrows_back_into_it():
    B = 1e-3
    _, t, e = _cycling(B)
    band = _band(B, settle_time=0.2, min_interval=0.2)
    stop = next(
        i for i in range(t.size) if any(c.cycle for c in _feed(band, t[i : i + 1], e[i : i + 1]))
    )
    assert t[stop] < 3.0  # widened once (then no more of the recorded cycle)
    cycled_at, widened = band.largest_cycled, band.tolerance
    t = 100.0
    for _ in range(50):  # settles again and again
        for x in [2 * widened] * 3 + [0.0] * 50:
            band.observe(t, x, int(relay(np.array(x), band.tolerance)), 0.0)
            t += SAMPLE
    floor = max(band.settings.hysteresis * cycled_at, band.cycle_floor)
    assert band.tolerance == pytest.approx(floor)
    assert band.cycle_floor == pytest.approx(widened * CRITERION_TARGET)


def test_changes_are_bounded_and_rate_limited():
    s = AdaptiveSettings(low=0.2e-3, high=0.5e-3, min_interval=1.0)
    band = RelayBand(0.4e-3, s.low, s.high, s)
    t = np.arange(2000) * SAMPLE
    x = 3e-3 * np.sign(np.sin(2 * np.pi * 5 * t))  # a big steady cycle
    changes = _feed(band, t, x)
    assert changes and all(c.new <= s.high for c in changes)
    times = [c.time for c in changes]
    assert all(b - a >= s.min_interval - 1e-9 for a, b in zip(times, times[1:]))
    assert band.tolerance == s.high


@pytest.mark.parametrize(
    'bad',
    [
        dict(low=0.0),
        dict(low=2e-3, high=1e-3),
        dict(narrow_ratio=1.0),
        dict(hysteresis=1.0),
        dict(reversals=2),
    ],
)
def test_bad_settings_are_refused(bad):
    with pytest.raises(ValueError):
        AdaptiveSettings(**bad)


def test_per_channel_bands_act_channel_by_channel():
    """control_step with a band per relay: each channel's relay against its own band,
    as eq. (4.2) written out in numpy."""
    cfg = ControllerConfig()
    B = np.array([0.1e-3, 1e-3, 5e-3, 0.5e-3])
    Bf = np.array([1.0, 3.0, 10.0, 30.0])
    out = control_step(cfg, [2e-3, 0, 0], [210.0], [0.0] * 4, [200.0] * 4, tolerances=(B, Bf))
    t = cfg.transforms
    np.testing.assert_array_equal(out.uc, relay(t.C @ out.position_error, B))
    np.testing.assert_array_equal(out.ud, relay(t.D @ out.force_error, Bf))
    np.testing.assert_array_equal(out.position_tolerance, B)
    with pytest.raises(ValueError, match='tolerances'):
        control_step(cfg, [0, 0, 0], [200.0], [0.0] * 4, [200.0] * 4, tolerances=(B[:3], Bf))


def _supervisor(B=0.4e-3, adaptive=True) -> Supervisor:
    cfg = ControllerConfig(position_tolerance=B)
    return Supervisor(SupervisorSettings(cfg, adaptive=AdaptiveSettings() if adaptive else None))


def test_a_band_set_by_hand_overrides_the_adapted_one():
    sup = _supervisor()
    bands = sup.bands
    bands.position[0].tolerance = 1.2e-3  # as if adapted
    sup.configure(replace(sup.settings, stale_samples=7))  # another parameter: kept
    assert sup.bands is bands
    new = replace(sup.settings, config=ControllerConfig(position_tolerance=0.3e-3))
    sup.configure(new)  # the band by hand: adaptation starts again from it
    assert sup.bands is not bands
    np.testing.assert_array_equal(sup.bands.position_tolerances, 0.3e-3)
    sup.configure(replace(new, adaptive=None))
    assert sup.bands is None


def test_adaptive_bands_start_where_asked():
    bands = AdaptiveDeadBands(3, [0.3e-3, 0.4e-3, 5e-3], 3.0, AdaptiveSettings(high=2e-3))
    np.testing.assert_allclose(bands.position_tolerances, [0.3e-3, 0.4e-3, 2e-3])
    with pytest.raises(ValueError):
        AdaptiveDeadBands(3, [0.3e-3, 0.0, 1e-3], 3.0, AdaptiveSettings())


def test_offline_the_rig_that_cycles_at_0_2_mm_ends_at_rest():
    """square10-b02 (B = 0.2 mm) cycles on the simulated rig; adapting from there, the
    loop ends without a cycle, the bands widened by the rule and logged per sample."""
    from tensegrity_control.analysis.relay_simulation import detect_limit_cycle
    from tensegrity_control.offline.scenario import SCENARIOS, run_scenario

    sc = replace(SCENARIOS['square10-b02'], duration=30.0)
    fixed = run_scenario(sc)
    assert fixed.metrics['limit_cycle']
    r = run_scenario(sc, adaptive=AdaptiveSettings())
    widened = [c for c in r.band_changes if c.cycle is not None and c.loop == 'position']
    assert widened and all(c.new > c.old for c in widened)
    end = r.t >= 24.0
    assert not detect_limit_cycle(r.t[end], r.u[end], r.demand[end], 0.6).limit_cycle
    assert r.position_tolerance.shape == r.u.shape
    assert r.position_tolerance[0, 0] == sc.tolerance
    assert r.position_tolerance[-1].min() > sc.tolerance


def test_the_cycle_found_on_the_simulated_rig_is_the_describing_function_s():
    """The first cycle the adaptation measures on the simulated rig at 0.2 mm, against the
    describing function's limit-cycle frequency for the rig's identified bend axis with the
    loop's dead time (6 % apart: 49.6 against 52.8 rad/s)."""
    from tensegrity_control.analysis.axis_identification import identify_structure_axis
    from tensegrity_control.offline.scenario import SCENARIOS, run_scenario

    r = run_scenario(replace(SCENARIOS['square10-b02'], duration=8.0), adaptive=AdaptiveSettings())
    first = next(c.cycle for c in r.band_changes if c.cycle is not None and c.loop == 'position')
    axis = identify_structure_axis('rig.yaml', 0, 200.0)
    predicted = axis.report(None, axis.delay).limit_cycle_frequency
    assert first.frequency == pytest.approx(predicted, rel=0.1)  # 49.6 against 52.8 rad/s


def test_the_controller_s_parameters_switch_it_on_and_bad_bounds_are_refused():
    from tensegrity_control.law.supervisor import settings_from_parameters
    from tensegrity_control.nodes.controller_node import PARAMETERS

    values = {name: spec.default for name, spec in PARAMETERS.items()}
    assert settings_from_parameters(values).adaptive is None  # off by default
    values['adaptive_dead_band'] = True
    on = settings_from_parameters(values).adaptive
    assert (on.low, on.high, on.force_low, on.force_high) == (
        values['adaptive_position_low'],
        values['adaptive_position_high'],
        values['adaptive_force_low'],
        values['adaptive_force_high'],
    )
    values['adaptive_position_low'] = 3e-3  # above the high bound: the node refuses it
    with pytest.raises(ValueError, match='low <= high'):
        settings_from_parameters(values)
