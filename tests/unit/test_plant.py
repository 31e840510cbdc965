"""The simulated rig's plant model (structure dynamics + pneumatics)."""

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from tensegrity_control.offline.scenario import SCENARIOS, run_scenario
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig


@pytest.fixture(scope='module')
def rig(repo):
    return Structure.load(STRUCTURES_DIR / 'rig.yaml')


def test_consistent_mass_matrix_gives_rod_inertia(rig):
    p = Plant(rig)
    # Rigid rotation of a strut about its centre: kinetic energy = 1/2 (m L^2 / 12) w^2.
    i = int(np.flatnonzero(rig.kinds == 'strut')[0])
    a, b = rig.connectivity[i]
    L = np.linalg.norm(rig.positions[b] - rig.positions[a])
    m = p.cfg.strut_density * np.pi * p.cfg.strut_diameter**2 / 4 * L
    block = m / 6 * np.array([[2, 1], [1, 2]])
    v = np.array([1.0, -1.0]) * L / 2  # end speeds for w = 1 rad/s
    assert 0.5 * v @ block @ v == pytest.approx(0.5 * m * L**2 / 12)


def test_energy_is_conserved_without_damping(rig):
    cfg = PlantConfig(member_damping_ratio=0.0, muscle_damping=0.0, ideal_muscles=True)
    p = Plant(rig, cfg)
    p.advance([0, 0, 0, 0], 0.01)  # released under gravity: the motion starts
    e0 = p.mechanical_energy()
    energies = []
    for _ in range(1000):  # 10 s
        p.advance([0, 0, 0, 0], 0.01)
        energies.append(p.mechanical_energy())
    moving = 0.5 * sum(p.V[:, c] @ p.mass_matrix @ p.V[:, c] for c in range(3))
    assert np.max(np.abs(np.array(energies) - e0)) / abs(e0) < 1e-3
    assert moving > 0  # it did move


def test_rest_state_and_valves(rig):
    p = Plant(rig)
    p.advance([0, 0, 0, 0], 0.5)
    assert p.gauge_pressure() == pytest.approx(np.full(4, 2.0e5 - 1325), rel=0.01)  # 3 bar abs
    closed = p.pressure.copy()
    p.advance([1, 1, 0, 0], 0.5)
    assert np.all(p.pressure[:2] > closed[:2] + 0.2e5)
    p.advance([0, 0, -1, -1], 0.5)
    assert np.all(p.pressure[2:] < closed[2:] - 0.2e5)
    with pytest.raises(ValueError, match='commands'):
        p.advance([2, 0, 0, 0], 0.01)


@pytest.fixture(scope='module')
def square10(rig):
    return run_scenario(SCENARIOS['square10-b04'], duration=9.0)


def test_closed_loop_square_wave_meets_the_thesis_figures(square10):
    m = square10.metrics
    assert not m['limit_cycle']
    assert all(e < 0.4 for e in m['steady_state_error_mm'].values())  # thesis: < 0.4 mm
    assert m['force_error_N'] < 10.0
    # It really moved: at the end of the +10 mm half period the bend is near +10 mm.
    i = int(5.9 / 0.01)
    assert square10.feedback[i, 0] == pytest.approx(-0.010, abs=0.5e-3)


@pytest.mark.parametrize(
    'name, nodes', [('onecell-square10-b02', 6), ('example-square10-b04', 12)]
)
def test_variants_track_the_square_wave(repo, name, nodes):
    # The one-cell rig (thesis 7.2) and the thesis example at rig scale (3 cells, the
    # muscles in the middle one): the same controller, other structures.
    scenario = SCENARIOS[name]
    assert Structure.load(STRUCTURES_DIR / scenario.structure).num_nodes == nodes
    r = run_scenario(scenario, duration=9.0)
    m = r.metrics
    assert not m['limit_cycle'] and m['force_error_N'] < 10.0
    assert all(e < 0.4 for e in m['steady_state_error_mm'].values())
    assert r.feedback[int(5.9 / 0.01), 0] == pytest.approx(-0.010, abs=0.5e-3)


def test_mixed_demands_at_the_thesis_period_reproduce_it_within_the_dead_band(rig):
    """6.6.6 at a 10 s period: every DOF within B = 0.4 mm (thesis 0.01 / 0.11 / 0.21 mm),
    sine ratios 0.95-1.05 (thesis 0.96-1.00); docs "Results" 0.11 / 0.22 / 0.12 mm with
    each command 2 ms after its sample (where in the band a DOF stops is sensitive to any
    detail: without the latency 0.13 / 0.08 / 0.17)."""
    m = run_scenario(SCENARIOS['mixed-square']).metrics
    assert not m['limit_cycle']
    errors = m['steady_state_error_mm']
    assert all(e < 0.4 for e in errors.values())
    assert errors == pytest.approx({'bend': 0.11, 'shear': 0.22, 'twist': 0.12}, abs=0.03)
    sine = run_scenario(SCENARIOS['mixed-sine']).metrics['sine']
    ratios = {k: v['amplitude_ratio'] for k, v in sine.items()}
    assert ratios == pytest.approx({'bend': 0.991, 'shear': 0.999, 'twist': 0.999}, abs=0.01)
    assert all(0.95 < r < 1.05 for r in ratios.values())


def test_mixed_demands_at_3_s_are_beyond_the_valves(rig):
    """The 3 s reading: a muscle must move about 1 g of air per half period; it cannot."""
    m = run_scenario(SCENARIOS['mixed-square-3s']).metrics
    assert min(m['steady_state_error_mm'].values()) > 2.0


def _settling_time(r) -> float:
    """From the first step (3 s) until the bend is within 0.5 mm of its demand [s]."""
    err = np.abs(r.feedback[:, 0] - r.demand[:, 0])
    return float(r.t[np.flatnonzero((r.t > 3.0) & (err < 0.5e-3))[0]] - 3.0)


def test_joint_friction_is_off_by_default_and_slows_the_square_wave(square10):
    """Zero friction is the model without it; 20 N of Coulomb friction along each muscle
    (the thesis's explanation of the slower rig, 7.2.2) settles the 10 mm step later."""
    off = run_scenario(
        SCENARIOS['square10-b04'],
        duration=9.0,
        plant_config=PlantConfig(friction_coulomb=0.0, friction_viscous=0.0),
    )
    np.testing.assert_array_equal(off.feedback, square10.feedback)
    rubbing = run_scenario(
        SCENARIOS['square10-b04'], duration=9.0, plant_config=PlantConfig(friction_coulomb=20.0)
    )
    assert _settling_time(square10) == pytest.approx(0.33, abs=0.02)
    assert _settling_time(rubbing) == pytest.approx(0.45, abs=0.03)
    # (Whether it then rests or cycles inside the band is marginal at B = 0.4 mm: with each
    # command 2 ms after its sample it cycles, 0.39 mm; without the latency it rested.)
    with pytest.raises(ValueError, match='friction'):
        Plant(Structure.load(STRUCTURES_DIR / 'rig.yaml'), PlantConfig(friction_coulomb=-1.0))


def test_sine_tracking(rig):
    r = run_scenario(SCENARIOS['sine10'], duration=9.0)
    s = r.metrics['sine']['bend']
    assert 0.9 < s['amplitude_ratio'] < 1.05 and 0.0 < s['phase_lag_s'] < 0.15


@settings(max_examples=200, deadline=None)
@given(
    pu=st.floats(1.02e5, 7.0e5),
    total_in=st.floats(0.0, 5e-3),
    dt=st.sampled_from([1e-4, 2e-4, 1e-3]),
)
# Found by hypothesis: one ulp below the supply pressure, where the inflow's slope is near
# infinite and Newton's steps shrink while the root is still 0.028 Pa away.
@example(pu=np.nextafter(7.0e5, 0.0), total_in=3.7e-7, dt=2e-4)
def test_implicit_supply_line_step_matches_brentq(pu, total_in, dt):
    # The compiled safeguarded Newton step of (6.16) against SciPy's root finder on the
    # same implicit Euler equation, written here from (6.16) and (6.19).
    from scipy.optimize import brentq

    from tensegrity_pneumatics.parameters import load_parameters
    from tensegrity_pneumatics.plant import LINE_TOLERANCE, _line_step
    from tensegrity_pneumatics.supply_line import line_area, supply_inflow

    prm = load_parameters()
    line = prm.supply_line
    rst = prm.gas_constant * prm.temperature
    area, ps, patm = line_area(prm), prm.supply_pressure, prm.atmospheric_pressure
    c = dt * rst / (area * line.length)
    pu = min(pu, ps)

    def g(p):
        return p - pu - c * (supply_inflow(p, prm) - total_in)

    # (The line pressure stays within [patm, ps].)
    expected = ps if g(ps) <= 0 else patm if g(patm) >= 0 else brentq(g, patm, ps, xtol=1e-9)
    resistance = line.loss_scale * 4 * line.friction_factor * line.length / line.diameter
    got = _line_step(pu, total_in, dt, ps, patm, area, line.length, rst, resistance)
    assert got == pytest.approx(expected, abs=2 * LINE_TOLERANCE)  # [Pa], the step's own


def test_integration_error_is_below_the_sensor_resolution(rig):
    # A 1.5 s valve pattern (new commands every 50 ms) at the default step (0.2 ms) and at a
    # step eight times smaller: the default's error is under one least-significant bit of
    # the DAQ (16 bits over +-10 V: 7.6 um of displacement, 30 Pa of pressure). Halving the
    # step cuts the displacement error by more than 3 (second order: 4) and the pressure
    # error by more than 2.5 (the muscles second order, the supply line first order).
    from tensegrity_pneumatics.sensor_model import ADC_LSB

    rng = np.random.default_rng(1)
    commands = np.repeat(rng.integers(-1, 2, (30, 4)), 5, axis=0)

    def run(dt):
        p = Plant(rig, PlantConfig(dt=dt))
        out = []
        for u in commands:
            p.advance(u, 0.01)
            out.append(np.r_[p.displacement(), p.gauge_pressure()])
            np.testing.assert_allclose(p.muscle_lengths(), p._lengths_from_positions(), atol=1e-15)
        return np.array(out)

    dt = PlantConfig().dt
    ref = run(dt / 8)
    errors = {}
    for step in (dt, dt / 2):
        diff = np.abs(run(step) - ref)
        errors[step] = diff[:, :4].max(), diff[:, 4:].max()
    disp_err, p_err = errors[dt]
    assert disp_err < ADC_LSB / 0.04 * 1e-3  # 0.04 V/mm
    assert p_err < ADC_LSB * 1e5  # 1 V/bar
    assert errors[dt / 2][0] < disp_err / 3 and errors[dt / 2][1] < p_err / 2.5


def test_the_plant_refuses_a_step_beyond_the_structures_highest_mode(rig):
    # The rig's highest mode from the tangent stiffness and the mass matrix (1.14 kHz) bounds
    # the leapfrog's step at 2 / w_max = 0.279 ms. Just below the margin the integration is
    # stable; just above the bound (checked here with the check bypassed) it diverges.
    import tensegrity_pneumatics.plant as plant_module

    p = Plant(rig, PlantConfig())
    assert p.highest_mode / (2 * np.pi) == pytest.approx(1142, abs=1)
    with pytest.raises(ValueError, match=r'too long for this structure: its highest mode, 1142'):
        Plant(rig, PlantConfig(dt=plant_module.STEP_MARGIN * p.step_limit * 1.01))

    def final_speed(dt: float, margin: float) -> float:
        old = plant_module.STEP_MARGIN
        plant_module.STEP_MARGIN = margin
        try:
            q = Plant(rig, PlantConfig(dt=dt))
        finally:
            plant_module.STEP_MARGIN = old
        for _ in range(20):
            q.advance([1, -1, 1, -1], 0.01)
        return float(np.abs(q.V).max())

    assert final_speed(plant_module.STEP_MARGIN * p.step_limit, 0.9) < 1.0  # [m/s]
    assert not final_speed(1.03 * p.step_limit, 1.1) < 1.0  # diverged (or NaN)


def test_with_sensor_noise_b02_cycles_and_b04_settles():
    # Thesis 6.6.2 and 7.7: B = 0.2 mm gives a limit cycle, B = 0.4 mm settles. Our
    # noise-free model settles at both; with 1 mV of sensor noise (25 um, 100 Pa, a
    # plausible level for the rig's analogue inputs) it reproduces the thesis's finding.
    tight = run_scenario(SCENARIOS['square10-b02'], noise_voltage=0.001)
    wide = run_scenario(SCENARIOS['square10-b04'], noise_voltage=0.001)
    assert tight.metrics['limit_cycle'] and not wide.metrics['limit_cycle']
    assert all(e < 0.4 for e in wide.metrics['steady_state_error_mm'].values())


def test_a_run_that_leaves_the_sensor_range_stops_with_a_clear_error():
    # No damping at all: the rig shakes itself out of the draw-wire sensors' range.
    from tensegrity_control.offline.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=r'at t = .* left the sensors\' range'):
        run_scenario(
            SCENARIOS['square10-b02'],
            plant_config=PlantConfig(muscle_damping=0.0, member_damping_ratio=0.0),
        )


def test_compiled_valve_flow_matches_the_model_module():
    # The plant's compiled valve flow is a second writing of (6.11)-(6.13): it must agree
    # with tensegrity_pneumatics.valve_flow.mass_flow, choked and subsonic, both valves.
    from tensegrity_pneumatics.parameters import load_parameters
    from tensegrity_pneumatics.plant import _valve_flow
    from tensegrity_pneumatics.valve_flow import mass_flow

    p = load_parameters()
    v = p.valve
    for area in (v.supply_area, v.discharge_area):
        for pu in np.linspace(1.2e5, 7e5, 13):
            for pd in np.linspace(1.0e5, 7e5, 13):
                expected = float(mass_flow(pu, pd, area, p))
                got = _valve_flow(
                    pu,
                    pd,
                    area,
                    v.discharge_coefficient,
                    v.mass_flow_parameter,
                    v.mass_flow_ratio,
                    v.critical_pressure_ratio,
                    p.heat_capacity_ratio,
                    p.temperature,
                )
                assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_compiled_line_inflow_matches_the_model_module_and_its_slope():
    # The plant's compiled (6.19) with fixed friction against supply_line.supply_inflow,
    # and its slope against a central difference (step 1 Pa: truncation ~1e-9 relative).
    from tensegrity_pneumatics.parameters import load_parameters
    from tensegrity_pneumatics.plant import _line_inflow_and_slope
    from tensegrity_pneumatics.supply_line import line_area, supply_inflow

    p = load_parameters()
    line = p.supply_line
    res = line.loss_scale * 4 * line.friction_factor * line.length / line.diameter
    args = (line_area(p), p.gas_constant * p.temperature, res)
    for pu in np.linspace(1.2e5, 6.99e5, 25):
        flow, slope = _line_inflow_and_slope(p.supply_pressure, pu, *args)
        assert flow == pytest.approx(supply_inflow(pu, p), rel=1e-12)
        up = _line_inflow_and_slope(p.supply_pressure, pu + 1.0, *args)[0]
        down = _line_inflow_and_slope(p.supply_pressure, pu - 1.0, *args)[0]
        assert slope == pytest.approx((up - down) / 2.0, rel=1e-6)
    assert _line_inflow_and_slope(p.supply_pressure, p.supply_pressure, *args) == (0.0, -np.inf)


def test_compiled_muscle_volume_matches_the_model_module():
    from tensegrity_pneumatics.muscle import volume, volume_derivative
    from tensegrity_pneumatics.parameters import load_parameters
    from tensegrity_pneumatics.plant import _muscle_volume

    m = load_parameters().muscle
    for length in np.linspace(0.20, 0.29, 10):
        vol, dvdl = _muscle_volume(length, m.volume_slope, m.volume_intercept)
        assert vol == pytest.approx(float(volume(length, m)), rel=1e-12)
        assert dvdl == pytest.approx(float(volume_derivative(length, m)), rel=1e-12)


def test_a_switch_within_the_sample_is_the_two_spans_one_after_the_other(rig):
    """advance_switching(held, command, s, T) is held for s, then command for T - s, in whole
    steps (the same kernel calls: equal to the last bit); s = 0 is the command alone, s
    beyond T is clipped to the sample."""
    held, command = np.array([1, 0, -1, 0]), np.array([-1, 1, 0, 1])

    def states(run) -> np.ndarray:
        p = Plant(rig)
        run(p)
        return np.r_[p.X.ravel(), p.pressure, p.pu]

    split = states(lambda p: p.advance_switching(held, command, 0.002, 0.01))
    spans = states(lambda p: (p.advance(held, 0.002), p.advance(command, 0.008)))
    np.testing.assert_array_equal(split, spans)
    at_once = states(lambda p: p.advance_switching(held, command, 0.0, 0.01))
    np.testing.assert_array_equal(at_once, states(lambda p: p.advance(command, 0.01)))
    clipped = states(lambda p: p.advance_switching(held, command, 0.5, 0.01))
    np.testing.assert_array_equal(clipped, states(lambda p: p.advance(held, 0.01)))
    assert not np.array_equal(split, at_once)  # the 2 ms of held valves are seen
    with pytest.raises(ValueError, match='commands must be'):
        Plant(rig).advance_switching([2, 0, 0, 0], command, 0.002, 0.01)


@pytest.mark.parametrize(
    'name, value',
    [('friction_coulomb', 20.0), ('supply_area', 0.26e-6), ('muscle_damping', 300.0)],
)
def test_a_change_mid_run_is_the_plant_built_with_it(rig, name, value):
    """Plant.change: from the next step, the plant moves as one built with the value
    (same process, same kernels: to round-off)."""
    from dataclasses import replace

    cfg = PlantConfig()
    built = (
        replace(
            cfg,
            pneumatics=replace(
                cfg.pneumatics, valve=replace(cfg.pneumatics.valve, supply_area=value)
            ),
        )
        if name == 'supply_area'
        else replace(cfg, **{name: value})
    )
    changed, reference = Plant(rig, cfg), Plant(rig, built)
    changed.change(**{name: value})
    for u in ([1, 1, -1, -1], [0, 0, 0, 0], [-1, 1, 1, -1]):
        changed.advance(u, 0.3)
        reference.advance(u, 0.3)
    np.testing.assert_allclose(changed.X, reference.X, rtol=0, atol=1e-12)
    np.testing.assert_allclose(changed.pressure, reference.pressure, rtol=1e-12)


def test_a_change_of_anything_else_is_refused(rig):
    p = Plant(rig)
    with pytest.raises(ValueError, match='cannot change'):
        p.change(node_mass_scale=2.0)
    with pytest.raises(ValueError, match='finite'):
        p.change(friction_coulomb=-1.0)


def test_node_mass_scale_scales_the_nodes_own_masses_only(rig):
    from tensegrity_pneumatics.rig_model import mass_matrix

    one, two = mass_matrix(rig, PlantConfig()), mass_matrix(rig, PlantConfig(node_mass_scale=2.0))
    np.testing.assert_allclose(two - one, np.diag(rig.masses), rtol=1e-12)
    with pytest.raises(ValueError, match='node_mass_scale'):
        mass_matrix(rig, PlantConfig(node_mass_scale=0.0))
