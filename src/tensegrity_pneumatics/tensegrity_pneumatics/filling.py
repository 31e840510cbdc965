"""Reproductions of the muscle filling and emptying tests. Thesis sections 6.4.2-6.4.3.

An unloaded muscle, its length given by the no-load polynomial of Table 6.1, is filled
from atmospheric pressure through the supply valve (with or without the supply-line
model), or emptied from 7 bar abs through the discharge valve after 0.5 s closed. The
valve opening follows a first-order lag of the valve response time.

Because the length is a function of pressure, ``V' = dV/dL dL/dP P'`` and (6.10) is solved
for P': ``P' (1 + k P V_P / V) = k Rs T m' / V`` with ``V_P = dV/dL dL/dP``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from tensegrity_pneumatics import muscle
from tensegrity_pneumatics.parameters import PneumaticParameters
from tensegrity_pneumatics.supply_line import (
    blasius_friction,
    reynolds_number,
    supply_inflow,
    upstream_pressure_rate,
)
from tensegrity_pneumatics.valve_flow import mass_flow

__all__ = ['FillingResult', 'simulate_filling', 'simulate_emptying']

#: Largest integration step [s], as the thesis's solver (Table 6.4).
MAX_STEP = 1e-3


@dataclass(frozen=True)
class FillingResult:
    """Time histories (SI, absolute pressures) and summary figures of a filling/emptying run."""

    t: np.ndarray
    pressure: np.ndarray  # muscle [Pa abs]
    upstream: np.ndarray  # valve upstream [Pa abs] (supply pressure without the line)
    mass: np.ndarray  # air in the muscle [kg]
    mass_flow: np.ndarray  # into the muscle (negative: out) [kg/s]
    length: np.ndarray  # [m]
    volume: np.ndarray  # [m^3]
    inflow_integral: np.ndarray  # integral of mass_flow from 0 [kg]

    @property
    def peak_flow(self) -> float:
        """Largest ``|mass flow|`` [kg/s]."""
        return float(np.max(np.abs(self.mass_flow)))

    def time_to_fraction(self, fraction: float = 0.9) -> float:
        """Time [s] at which the pressure has covered ``fraction`` of its total change."""
        p0, p1 = self.pressure[0], self.pressure[-1]
        target = p0 + fraction * (p1 - p0)
        crossed = np.flatnonzero((self.pressure - target) * np.sign(p1 - p0) >= 0)
        return float(self.t[crossed[0]]) if crossed.size else float('nan')

    def summary(self, params: PneumaticParameters) -> dict:
        """The run's figures (peak flow, times) as plain values."""
        re = reynolds_number(self.peak_flow, params)
        return {
            'peak_flow_kg_s': self.peak_flow,
            'peak_reynolds': re,
            'friction_factor_at_peak': blasius_friction(re),
            'time_to_90_percent_s': self.time_to_fraction(0.9),
            'final_pressure_pa': float(self.pressure[-1]),
            'final_length_m': float(self.length[-1]),
        }

    def plot(self, ax=None, label: str = ''):
        """Plot the pressure against time [bar, s] on ``ax``."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(3, 1, figsize=(6, 8), sharex=True)
        ax[0].plot(self.t, self.mass_flow * 1e4, label=label)
        ax[0].set_ylabel('mass flow [1e-4 kg/s]')
        ax[1].plot(self.t, self.pressure / 1e5, label=label)
        ax[1].set_ylabel('pressure [bar abs]')
        ax[2].plot(self.t, self.length * 1e3, label=label)
        ax[2].set(ylabel='length [mm]', xlabel='time [s]')
        return ax


def _pressure_rate(
    P: float, mdot: float, params: PneumaticParameters
) -> tuple[float, float, float]:
    m = params.muscle
    L = float(muscle.no_load_length(P, m))
    V = float(muscle.volume(L, m))
    VP = float(muscle.volume_derivative(L, m) * muscle.no_load_length_derivative(P, m))
    k = params.heat_capacity_ratio
    Pdot = k * params.gas_constant * params.temperature * mdot / V / (1.0 + k * P * VP / V)
    return Pdot, L, V


def _run(params: PneumaticParameters, rhs, y0, duration: float, n_out: int) -> tuple:
    t_eval = np.linspace(0.0, duration, n_out)
    sol = solve_ivp(
        rhs,
        (0.0, duration),
        y0,
        t_eval=t_eval,
        max_step=MAX_STEP,
        rtol=1e-6,
        atol=[1.0, 1e-12, 1.0, 1e-9, 1e-12][: len(y0)],
        method='RK45',
    )
    if not sol.success:
        raise RuntimeError(f'integration failed: {sol.message}')
    return sol


def simulate_filling(
    params: PneumaticParameters,
    supply_line: bool | None = None,
    duration: float = 6.0,
    n_out: int = 6001,
) -> FillingResult:
    """Fill an unloaded muscle from atmospheric pressure (thesis 6.4.2, Figs. 6.6-6.8).

    ``supply_line`` overrides ``params.supply_line.enabled``. State: muscle pressure P, air
    mass m, upstream pressure Pu, valve opening s, integrated inflow.
    """
    use_line = params.supply_line.enabled if supply_line is None else supply_line
    area = params.valve.supply_area
    tau = params.valve.response_time
    P0 = params.atmospheric_pressure
    L0 = float(muscle.no_load_length(P0, params.muscle))
    m0 = float(muscle.air_mass(P0, muscle.volume(L0, params.muscle), params))

    def rhs(t, y):
        P, _, Pu, s, _ = y
        pu = Pu if use_line else params.supply_pressure
        mdot = s * float(mass_flow(pu, P, area, params))
        Pdot, _, _ = _pressure_rate(P, mdot, params)
        Pudot = (
            upstream_pressure_rate(supply_inflow(Pu, params), mdot, params) if use_line else 0.0
        )
        sdot = (1.0 - s) / tau if tau > 0 else 0.0
        return [Pdot, mdot, Pudot, sdot, mdot]

    s0 = 0.0 if tau > 0 else 1.0
    sol = _run(params, rhs, [P0, m0, params.supply_pressure, s0, 0.0], duration, n_out)
    return _result(sol, params, use_line, area, into_muscle=True)


def simulate_emptying(
    params: PneumaticParameters,
    initial_pressure: float | None = None,
    closed_time: float = 0.5,
    duration: float = 8.0,
    n_out: int = 8001,
) -> FillingResult:
    """Empty an unloaded muscle through the discharge valve (thesis 6.4.3, Fig. 6.9).

    Both valves are closed for ``closed_time``, then the discharge valve opens to the
    atmosphere (no line model: the discharge line is short).
    """
    P0 = params.supply_pressure if initial_pressure is None else float(initial_pressure)
    area = params.valve.discharge_area
    tau = params.valve.response_time
    L0 = float(muscle.no_load_length(P0, params.muscle))
    m0 = float(muscle.air_mass(P0, muscle.volume(L0, params.muscle), params))

    def rhs(t, y):
        P, _, _, s, _ = y
        mdot = -s * float(mass_flow(P, params.atmospheric_pressure, area, params))
        Pdot, _, _ = _pressure_rate(P, mdot, params)
        command = 1.0 if t >= closed_time else 0.0
        sdot = (command - s) / tau if tau > 0 else 0.0
        return [Pdot, mdot, 0.0, sdot, mdot]

    sol = _run(params, rhs, [P0, m0, params.atmospheric_pressure, 0.0, 0.0], duration, n_out)
    return _result(sol, params, False, area, into_muscle=False)


def _result(
    sol, params: PneumaticParameters, use_line: bool, area: float, into_muscle: bool
) -> FillingResult:
    P, m, Pu, s, integral = sol.y
    if into_muscle:
        pu = Pu if use_line else np.full_like(P, params.supply_pressure)
        flow = s * mass_flow(pu, P, area, params)
    else:
        pu = np.full_like(P, params.atmospheric_pressure)
        flow = -s * mass_flow(P, params.atmospheric_pressure, area, params)
    L = muscle.no_load_length(P, params.muscle)
    return FillingResult(
        sol.t, P, Pu if use_line else pu, m, flow, L, muscle.volume(L, params.muscle), integral
    )
