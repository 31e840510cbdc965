import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tensegrity_pneumatics import muscle
from tensegrity_pneumatics.parameters import load_parameters
from tensegrity_pneumatics.supply_line import (
    blasius_friction,
    line_area,
    reynolds_number,
    supply_inflow,
)

P = load_parameters()


def test_no_load_length_table_6_1():
    assert muscle.no_load_length(1.01325e5, P.muscle) == pytest.approx(0.291, abs=5e-4)
    assert muscle.no_load_length(7e5, P.muscle) == pytest.approx(0.223, abs=5e-4)


def test_volume_derivative_by_finite_difference():
    L, h = 0.26, 1e-7
    fd = (muscle.volume(L + h, P.muscle) - muscle.volume(L - h, P.muscle)) / (2 * h)
    assert muscle.volume_derivative(L, P.muscle) == pytest.approx(fd, rel=1e-7)
    fd = (muscle.no_load_length(3e5 + 1, P.muscle) - muscle.no_load_length(3e5 - 1, P.muscle)) / 2
    assert muscle.no_load_length_derivative(3e5, P.muscle) == pytest.approx(fd, rel=1e-6)


def test_closed_muscle_keeps_pv_k_constant():
    # No flow, the volume driven through a change: P V^k stays constant (adiabatic 6.10).
    k = P.heat_capacity_ratio

    def volume_of(t):
        return muscle.volume(0.27 - 0.03 * np.sin(3 * t), P.muscle)

    def rate(t, y):
        h = 1e-6
        vdot = (volume_of(t + h) - volume_of(t - h)) / (2 * h)
        return [muscle.pressure_rate(y[0], volume_of(t), vdot, 0.0, P)]

    sol = solve_ivp(rate, (0, 2), [3e5], rtol=1e-10, atol=1e-6, dense_output=True)
    t = np.linspace(0, 2, 50)
    pvk = sol.sol(t)[0] * volume_of(t) ** k
    np.testing.assert_allclose(pvk, pvk[0], rtol=1e-7)


def test_reynolds_and_friction_of_thesis():
    assert reynolds_number(4.7176e-4, P) == pytest.approx(8179, abs=1)
    assert blasius_friction(8179) == pytest.approx(0.0083, abs=5e-5)
    assert line_area(P) == pytest.approx(1.2566e-5, rel=1e-4)


@pytest.mark.parametrize('model', ['compressible', 'incompressible'])
def test_supply_inflow_solves_its_loss_equation(model):
    p = load_parameters(overrides={'supply_line': {'model': model}})
    pu = 6.5e5
    flow = supply_inflow(pu, p)
    line, rst, A = p.supply_line, p.gas_constant * p.temperature, line_area(p)
    if model == 'incompressible':
        rho = pu / rst
        v = flow / (rho * A)
        loss = (
            line.loss_scale * 2 * line.friction_factor * line.length * rho * v**2 / line.diameter
        )
        assert p.supply_pressure - pu == pytest.approx(loss, rel=1e-10)
    else:
        rhs = (
            (flow / A) ** 2
            * rst
            * (
                line.loss_scale * 4 * line.friction_factor * line.length / line.diameter
                + 2 * np.log(p.supply_pressure / pu)
            )
        )
        assert p.supply_pressure**2 - pu**2 == pytest.approx(rhs, rel=1e-10)
    assert supply_inflow(p.supply_pressure, p) == 0.0
    assert supply_inflow(7.2e5, p) < 0


def test_blasius_fixed_point_is_consistent():
    p = load_parameters(overrides={'supply_line': {'friction': 'blasius'}})
    flow = supply_inflow(6.5e5, p)
    f = blasius_friction(reynolds_number(flow, p))
    q = load_parameters(overrides={'supply_line': {'friction_factor': f}})
    assert supply_inflow(6.5e5, q) == pytest.approx(flow, rel=1e-9)
