"""What the pneumatics allow any controller: the least air and the quickest move between
two static states of the muscles (thesis 6.2; the planning of thesis 8.2).

Each muscle has its own supply and discharge valve and no air passes between muscles, so
a move from one set of muscle states (pressure, volume) to another is bounded, muscle by
muscle, by the model of :mod:`tensegrity_pneumatics.muscle`:

- **Air.** The pressure dynamics (6.10), ``V P' = -k P V' + k Rs T m'``, with
  ``(PV)' = P'V + PV'``, give the air a muscle gains between two states::

      k Rs T dm = d(PV) + (k - 1) P dV

  (the air enters at the supply's temperature and no heat leaves, thesis 6.2's third
  assumption). Along any path on which the muscle's pressure stays between its start and
  end values, ``integral(P dV) >= min(P0 dV, P1 dV)`` with ``dV = V1 - V0``, so a muscle
  must gain at least ``[P1 V1 - P0 V0 + (k - 1) min(P0 dV, P1 dV)] / (k Rs T)``
  (:func:`air_change`). The supply delivers at least the sum of the positive gains; the
  rest is discharged and lost (:func:`least_air`). The path term is small beside
  ``V dP`` for moves of a few millimetres (the volume changes by a few per cent), so the
  bound is nearly reached by any path without overshoot. :func:`air_along` is the
  model's exact gain along a sampled path (the check of the identity).
- **Time.** A muscle reaches its end state soonest with its valve opened fully at once:
  supply for a rise (choked or subsonic flow (6.11)-(6.13) from the supply line, here
  drawn on by this muscle alone, (6.16)-(6.19)), discharge to the atmosphere for a fall,
  the valve opening with its first-order lag (Table 6.2). :func:`fill_time` integrates
  (6.10) with the volume moving from start to end in proportion to the pressure (the
  quasi-static path; ``volume_path`` gives another), until the end pressure.
  :func:`quickest_move` opens every muscle's valve at once, the rising muscles drawing
  together on the one supply line (whose pressure falls with their total flow), and is
  the slowest muscle's time. The structure's own dynamics and a controller's settling
  come on top.

All pressures absolute [Pa], volumes [m^3], masses [kg], times [s].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from tensegrity_pneumatics.parameters import PneumaticParameters
from tensegrity_pneumatics.supply_line import supply_inflow, upstream_pressure_rate
from tensegrity_pneumatics.valve_flow import mass_flow

__all__ = ['AirBound', 'air_change', 'air_along', 'least_air', 'fill_time', 'quickest_move']

#: Pressures closer than this [Pa] are one state: the muscle need not move.
SAME_PRESSURE = 1.0
#: Largest integration step [s] of :func:`fill_time` (the valve's 10 ms lag resolved), and
#: of :func:`quickest_move` (whose error control at rtol 1e-8 resolves the lag itself;
#: its times agree with :func:`fill_time`'s to 1e-6 s, tests/unit/test_air_bounds.py).
MAX_STEP = 1e-3
JOINT_MAX_STEP = 5e-3


@dataclass(frozen=True)
class AirBound:
    """The least air of a move (:func:`least_air`)."""

    per_muscle: np.ndarray  # the least air each muscle gains [kg] (negative: it loses)
    supply: float  # the least the supply must deliver: sum of the gains [kg]
    discharged: float  # the least discharged (lost): sum of the losses [kg]


def air_change(
    p0: ArrayLike, v0: ArrayLike, p1: ArrayLike, v1: ArrayLike, params: PneumaticParameters
) -> np.ndarray:
    """The least air [kg] each muscle gains from state (p0, v0) to (p1, v1).

    ``[P1 V1 - P0 V0 + (k - 1) min(P0 dV, P1 dV)] / (k Rs T)``, from (6.10) for any path on
    which the pressure stays between P0 and P1 (module docstring). At a fixed volume it is
    the model's exact ``V dP / (k Rs T)``.

    Examples
    --------
    >>> from tensegrity_pneumatics.parameters import load_parameters
    >>> p = load_parameters()
    >>> round(float(air_change(3e5, 80e-6, 4e5, 80e-6, p)) * 1e6, 2)   # [mg]
    67.92
    """
    P0, V0, P1, V1 = (np.asarray(x, dtype=float) for x in (p0, v0, p1, v1))
    k = params.heat_capacity_ratio
    dV = V1 - V0
    work = np.minimum(P0 * dV, P1 * dV)
    return (P1 * V1 - P0 * V0 + (k - 1.0) * work) / (k * params.gas_constant * params.temperature)


def air_along(pressure: ArrayLike, vol: ArrayLike, params: PneumaticParameters) -> float:
    """The air [kg] a muscle gains along a sampled path of pressures and volumes: the
    identity ``k Rs T dm = d(PV) + (k - 1) P dV`` of (6.10), ``P dV`` by the trapezoid rule.
    """
    P, V = np.asarray(pressure, dtype=float), np.asarray(vol, dtype=float)
    k = params.heat_capacity_ratio
    work = np.sum(0.5 * (P[1:] + P[:-1]) * np.diff(V))
    return float(
        (P[-1] * V[-1] - P[0] * V[0] + (k - 1.0) * work)
        / (k * params.gas_constant * params.temperature)
    )


def least_air(
    p0: ArrayLike, v0: ArrayLike, p1: ArrayLike, v1: ArrayLike, params: PneumaticParameters
) -> AirBound:
    """The least air of a move of every muscle from (p0, v0) to (p1, v1) (:func:`air_change`):
    the supply must deliver the sum of the gains, the losses are discharged.
    """
    change = np.atleast_1d(air_change(p0, v0, p1, v1, params))
    return AirBound(
        change, float(np.sum(np.maximum(change, 0.0))), float(np.sum(np.maximum(-change, 0.0)))
    )


def fill_time(
    p0: float,
    v0: float,
    p1: float,
    v1: float,
    params: PneumaticParameters,
    supply_line: bool | None = None,
    volume_path: Callable[[float], tuple[float, float]] | None = None,
    max_time: float = 10.0,
) -> float:
    """The least time [s] a muscle needs from pressure ``p0`` to ``p1``: its supply valve
    (a rise) or discharge valve (a fall) commanded open at t = 0 and held (6.10)-(6.13),
    the opening lagging by the valve's response time.

    Parameters
    ----------
    p0, v0, p1, v1 : float
        Start and end pressure [Pa abs] and volume [m^3].
    params : PneumaticParameters
    supply_line : bool, optional
        Fill through the supply line's model (6.16)-(6.19) with this muscle the only one
        drawing on it (default: ``params.supply_line.enabled``); else from the supply
        pressure itself.
    volume_path : callable, optional
        ``V, dV/dP`` at a pressure; default: the volume in proportion to the pressure
        between the two states (the quasi-static path).
    max_time : float
        Give up after this long [s]: the end is not reached (returns ``inf``).

    Returns
    -------
    float
        0 if the pressures are the same, ``inf`` if the valve cannot get there (an end above
        the supply pressure, below the atmosphere's, or beyond ``max_time``).
    """
    if abs(p1 - p0) < SAME_PRESSURE:
        return 0.0
    rise = p1 > p0
    patm, ps = params.atmospheric_pressure, params.supply_pressure
    if (rise and p1 >= ps) or (not rise and p1 <= patm):
        return float('inf')
    path = volume_path or _linear_path(p0, v0, p1, v1)
    line = params.supply_line.enabled if supply_line is None else supply_line
    line = line and rise
    area = params.valve.supply_area if rise else params.valve.discharge_area
    tau, k = params.valve.response_time, params.heat_capacity_ratio
    rst = params.gas_constant * params.temperature

    def rhs(t, y):
        P, pu, s = y
        if rise:
            mdot = s * float(mass_flow(pu if line else ps, P, area, params))
        else:
            mdot = -s * float(mass_flow(P, patm, area, params))
        V, VP = path(P)
        Pdot = k * rst * mdot / V / (1.0 + k * P * VP / V)
        pudot = upstream_pressure_rate(supply_inflow(pu, params), mdot, params) if line else 0.0
        sdot = (1.0 - s) / tau if tau > 0 else 0.0
        return [Pdot, pudot, sdot]

    def arrived(t, y):
        return y[0] - p1

    arrived.terminal = True
    s0 = 0.0 if tau > 0 else 1.0
    sol = solve_ivp(
        rhs, (0.0, max_time), [p0, ps, s0], events=arrived, max_step=MAX_STEP, rtol=1e-8,
        atol=[1e-3, 1e-3, 1e-10],
    )  # fmt: skip
    return float(sol.t_events[0][0]) if sol.t_events[0].size else float('inf')


def quickest_move(
    p0: ArrayLike,
    v0: ArrayLike,
    p1: ArrayLike,
    v1: ArrayLike,
    params: PneumaticParameters,
    supply_line: bool | None = None,
    max_time: float = 10.0,
) -> tuple[float, np.ndarray]:
    """The least time [s] of a move of every muscle from (p0, v0) to (p1, v1), and each
    muscle's: every valve commanded open at t = 0 (supply for a rise, discharge for a
    fall), each closed the moment its muscle reaches its end pressure, the rising muscles
    drawing together on the one supply line (6.16)-(6.19) (``supply_line``; default
    ``params.supply_line.enabled``), each volume moving in proportion to its pressure.

    With one muscle it is :func:`fill_time`. Together, the line's pressure falls with their
    total flow, so muscles filling at once are slower than each alone.
    """
    P0, V0, P1, V1 = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(x, dtype=float)) for x in (p0, v0, p1, v1))
    )
    n = P0.size
    times = np.where(np.abs(P1 - P0) < SAME_PRESSURE, 0.0, np.inf)
    rise = P1 > P0
    patm, ps = params.atmospheric_pressure, params.supply_pressure
    if np.any(np.isinf(times) & ((rise & (P1 >= ps)) | (~rise & (P1 <= patm)))):
        return float('inf'), np.where(np.isinf(times), np.inf, times)
    line = params.supply_line.enabled if supply_line is None else supply_line
    tau, k = params.valve.response_time, params.heat_capacity_ratio
    rst = params.gas_constant * params.temperature
    with np.errstate(divide='ignore', invalid='ignore'):
        slope = np.where(P1 != P0, (V1 - V0) / (P1 - P0), 0.0)
    areas = np.where(rise, params.valve.supply_area, params.valve.discharge_area)
    moving = np.isinf(times)

    def rhs(t, y):
        P, pu, s = y[:n], y[n], y[n + 1 :]
        up = np.where(rise, pu if line else ps, P)
        down = np.where(rise, P, patm)
        flow = np.where(moving, s * mass_flow(up, down, 1.0, params), 0.0) * areas
        mdot = np.where(rise, flow, -flow)
        V = V0 + slope * (P - P0)
        Pdot = k * rst * mdot / V / (1.0 + k * P * slope / V)
        drawn = float(np.sum(np.where(rise, flow, 0.0)))
        pudot = upstream_pressure_rate(supply_inflow(pu, params), drawn, params) if line else 0.0
        sdot = np.where(moving, (1.0 - s) / tau, 0.0) if tau > 0 else np.zeros(n)
        return np.r_[Pdot, pudot, sdot]

    def arrival(j):
        def event(t, y):
            return y[j] - P1[j] if moving[j] else 1.0

        event.terminal = True
        return event

    y = np.r_[P0, ps, np.zeros(n) if tau > 0 else np.ones(n)]
    t = 0.0
    while moving.any() and t < max_time:
        events = [arrival(j) for j in range(n)]
        sol = solve_ivp(rhs, (t, max_time), y, events=events, max_step=JOINT_MAX_STEP, rtol=1e-8)
        t, y = sol.t[-1], sol.y[:, -1].copy()
        done = [j for j in range(n) if sol.t_events[j].size and moving[j]]
        if not done:
            break
        for j in done:
            times[j], moving[j] = sol.t_events[j][0], False
            y[j], y[n + 1 + j] = P1[j], 0.0  # arrived: its valve closes (at once: a bound)
    return float(times.max()), times


def _linear_path(p0: float, v0: float, p1: float, v1: float):
    slope = (v1 - v0) / (p1 - p0)

    def path(P: float) -> tuple[float, float]:
        return v0 + slope * (P - p0), slope

    return path
