"""The rig's DOFs as the simplified system of 4.4.1, identified on the plant model."""

from dataclasses import replace

import numpy as np
import pytest

from tensegrity_control.analysis.axis_identification import (
    fit_second_order,
    identify_axis,
    loop_delay,
)
from tensegrity_control.offline.scenario import SCENARIOS, run_scenario
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_tools.rig.limits import SAMPLE_PERIOD


def free_response(wn: float, zeta: float, t: np.ndarray) -> np.ndarray:
    """y'' + 2 zeta wn y' + wn^2 y = 0 from y = 1, y' = 0, about a rest value of 0.3."""
    s = np.roots([1.0, 2 * zeta * wn, wn**2]).astype(complex)
    # y = A e^(s1 t) + B e^(s2 t), A + B = 1, A s1 + B s2 = 0
    a = s[1] / (s[1] - s[0])
    return 0.3 + (a * np.exp(s[0] * t) + (1 - a) * np.exp(s[1] * t)).real


@pytest.mark.parametrize('wn, zeta', [(50.0, 0.4), (20.0, 0.05), (30.0, 2.0)])
def test_the_recurrence_fit_recovers_an_analytic_free_response(wn, zeta):
    t = np.arange(300) * 0.002
    fitted = fit_second_order(free_response(wn, zeta, t), 0.002)
    np.testing.assert_allclose(fitted, (wn, zeta), rtol=1e-6)


def test_a_growing_response_is_refused():
    t = np.arange(100) * 0.002
    with pytest.raises(ValueError, match='stable'):
        fit_second_order(np.exp(3 * t) * np.cos(40 * t), 0.002)


def limit_cycle_frequency_simulated(force: float, tolerance: float) -> float:
    """The bend's limit-cycle frequency [rad/s] on the square wave's plateaus."""
    sc = replace(SCENARIOS['square10-b04'], tolerance=tolerance, force=force)
    r = run_scenario(sc)
    assert r.metrics['limit_cycle']
    error = r.demand[:, 0] - r.feedback[:, 0]
    edges = np.flatnonzero(np.diff(r.demand[:, 0]))
    rates = []
    for a, b in zip(edges, [*edges[1:], error.size - 1]):
        plateau = error[a + 60 : b] - error[a + 60 : b].mean()  # 0.6 s after each edge
        up = np.flatnonzero(np.diff(np.sign(plateau)) > 0)
        rates.append((up.size - 1) / ((up[-1] - up[0]) * SAMPLE_PERIOD))
    return 2 * np.pi * float(np.median(rates))


def test_with_the_loops_dead_time_the_describing_function_predicts_the_rigs_limit_cycle():
    """The bend at 200 N: the describing function of the identified axis, with the loop's
    17 ms dead time (the command written 2 ms after its sample), gives the frequency of the
    plant's limit cycle at B = 0.1 mm (52.8 against 47.5 rad/s: 11 % high; at 100 N 49.4
    against 41.9, 18 %)."""
    config = PlantConfig()
    plant = Plant(Structure.load(STRUCTURES_DIR / 'rig.yaml'), config)
    axis = identify_axis(plant, 0, 200.0)
    # README: v = 32 mm/s (the square wave's own rate between 8 and 12 mm is 35 mm/s),
    # w_n = 59 rad/s, zeta = 0.41 (the muscles' 150 N s/m on the structure)
    assert axis.speed == pytest.approx(0.032, rel=0.03)
    assert axis.natural_frequency == pytest.approx(59.0, rel=0.02)
    assert axis.damping_ratio == pytest.approx(0.41, abs=0.01)
    delay = loop_delay(SAMPLE_PERIOD, config.pneumatics.valve.response_time)
    assert delay == pytest.approx(0.017)
    predicted = axis.report(1e-4, delay).limit_cycle_frequency
    simulated = limit_cycle_frequency_simulated(200.0, 1e-4)
    assert predicted == pytest.approx(simulated, rel=0.13)
    # without the dead time (the thesis's form) it is twice as fast: the delay matters
    assert axis.report(1e-4).limit_cycle_frequency > 1.8 * simulated


def test_the_tension_stiffens_the_axis_and_slows_its_relay():
    plants = [Plant(Structure.load(STRUCTURES_DIR / 'rig.yaml')) for _ in range(2)]
    soft, stiff = (identify_axis(p, 0, f) for p, f in zip(plants, (100.0, 200.0)))
    assert stiff.natural_frequency > 1.05 * soft.natural_frequency
    assert stiff.speed < 0.95 * soft.speed  # more air to move at a higher pressure (7.2.1)
