"""Mass flow through an on-off solenoid valve. Thesis section 6.2.2, eqs. (6.11)-(6.13).

``m' = Cd Cm Ao Pu f(Pr) / sqrt(T)`` with ``Pr = Pd / Pu`` and

- choked (``Pr <= Pcr``): ``f = 1``;
- subsonic (``Pr > Pcr``): ``f = Ck Pr^(1/k) sqrt(1 - Pr^((k-1)/k))``.

With Cm = 0.0405 and Ck = 3.864 the two branches meet at Pcr = 0.528 to 0.1 %.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_pneumatics.parameters import PneumaticParameters

__all__ = ['flow_function', 'mass_flow', 'valve_opening_rate']


def flow_function(
    pressure_ratio: ArrayLike,
    critical_ratio: float = 0.528,
    mass_flow_ratio: float = 3.864,
    k: float = 1.4,
) -> np.ndarray:
    """f(Pr) of eq. (6.13): 1 when choked, the subsonic expression above ``critical_ratio``.

    Ratios above 1 (reverse flow) give 0: the caller orders upstream and downstream.

    Examples
    --------
    >>> float(flow_function(0.3)), round(float(flow_function(0.6)), 3)
    (1.0, 0.989)
    """
    pr = np.clip(np.asarray(pressure_ratio, dtype=float), 0.0, 1.0)
    subsonic = (
        mass_flow_ratio * pr ** (1.0 / k) * np.sqrt(np.maximum(1.0 - pr ** ((k - 1.0) / k), 0.0))
    )
    return np.where(pr <= critical_ratio, 1.0, subsonic)


def mass_flow(
    upstream: ArrayLike, downstream: ArrayLike, area: float, params: PneumaticParameters
) -> np.ndarray:
    """Mass flow rate [kg/s] from ``upstream`` to ``downstream`` pressure [Pa abs]. Eq. (6.11).

    Positive from upstream to downstream; zero when ``downstream >= upstream`` (a valve
    does not pump; the model's callers always pass the higher pressure upstream).

    Parameters
    ----------
    upstream, downstream : array_like
        Absolute pressures [Pa].
    area : float
        Orifice area Ao [m^2].
    params : PneumaticParameters

    Examples
    --------
    >>> from tensegrity_pneumatics.parameters import load_parameters
    >>> p = load_parameters()
    >>> # choked, 7 bar abs [1e-4 kg/s]
    >>> round(float(mass_flow(7e5, 1.01325e5, 0.37e-6, p)) * 1e4, 2)
    5.02
    """
    v = params.valve
    pu = np.asarray(upstream, dtype=float)
    pd = np.asarray(downstream, dtype=float)
    ratio = np.divide(pd, pu, out=np.ones_like(pu * pd), where=pu > 0)
    f = flow_function(
        ratio, v.critical_pressure_ratio, v.mass_flow_ratio, params.heat_capacity_ratio
    )
    flow = (
        v.discharge_coefficient
        * v.mass_flow_parameter
        * area
        * pu
        * f
        / np.sqrt(params.temperature)
    )
    return np.where(pu > pd, flow, 0.0)


def valve_opening_rate(opening: ArrayLike, command: ArrayLike, response_time: float) -> np.ndarray:
    """Rate of the valve's opening fraction: a first-order lag towards the command (0 or 1).

    ``s' = (command - s) / response_time`` (Table 6.2: 0.01 s); a zero response time is
    not allowed here (use the command directly instead).
    """
    if response_time <= 0:
        raise ValueError('response_time must be > 0 for the lag model')
    return (np.asarray(command, dtype=float) - np.asarray(opening, dtype=float)) / response_time
