"""The supply line as a lumped volume with friction. Thesis section 6.3, eqs. (6.16)-(6.21).

The valve's upstream pressure Pu obeys ``Pu' = Rs T / (A l) (ms' - m_in')`` (6.16) with
the flow into the line ``ms' = rho v A`` (6.17), ``rho = Pu / (Rs T)``. The mean velocity v
follows from the frictional loss between the supply Ps and Pu, times the loss scale of
Table 6.2 (which stands for the fittings and bends):

- incompressible (6.18): ``Ps - Pu = s 2 f l rho v^2 / D``;
- isothermal compressible (6.19): ``Ps^2 - Pu^2 = (ms'/A)^2 Rs T (s 4 f l / D + 2 ln(Ps/Pu))``.

f is the Fanning friction factor: fixed (Table 6.2: 0.0083) or Blasius
``f = 0.079 Re^-0.25`` (6.21) with ``Re = 4 m' / (pi D mu)`` (6.20).
"""

from __future__ import annotations

import numpy as np

from tensegrity_pneumatics.parameters import PneumaticParameters

__all__ = [
    'reynolds_number',
    'blasius_friction',
    'supply_inflow',
    'upstream_pressure_rate',
    'line_area',
]


def line_area(params: PneumaticParameters) -> float:
    """Tube cross-section A = pi D^2 / 4 [m^2] (Table 6.2: 1.2566e-5 m^2)."""
    return np.pi * params.supply_line.diameter**2 / 4.0


def reynolds_number(mass_rate: float, params: PneumaticParameters) -> float:
    """Re = 4 m' / (pi D mu). Eq. (6.20).

    Examples
    --------
    >>> from tensegrity_pneumatics.parameters import load_parameters
    >>> round(reynolds_number(4.7176e-4, load_parameters()))
    8179
    """
    return 4.0 * abs(mass_rate) / (np.pi * params.supply_line.diameter * params.viscosity)


def blasius_friction(reynolds: float) -> float:
    """Fanning friction factor of a smooth tube, f = 0.079 Re^-0.25. Eq. (6.21).

    Examples
    --------
    >>> round(blasius_friction(8179), 4)
    0.0083
    """
    if reynolds <= 0:
        raise ValueError('Reynolds number must be > 0')
    return 0.079 * reynolds**-0.25


#: Fixed-point iterations for the Blasius friction factor (f depends on the flow weakly,
#: as Re^-0.25, so a few iterations converge to machine precision).
_BLASIUS_ITERATIONS = 8


def supply_inflow(upstream: float, params: PneumaticParameters) -> float:
    """Mass flow ms' [kg/s] from the supply into the line with the valve end at ``upstream``.

    Solves (6.18) or (6.19) for the flow (positive towards the valve; negative if
    ``upstream`` exceeds the supply). With Blasius friction the flow and f are found by
    fixed-point iteration.
    """
    flow = _inflow_at(upstream, params, params.supply_line.friction_factor)
    if params.supply_line.friction == 'blasius':
        for _ in range(_BLASIUS_ITERATIONS):
            flow = _inflow_at(
                upstream, params, blasius_friction(max(reynolds_number(flow, params), 1.0))
            )
    return flow


def _inflow_at(upstream: float, params: PneumaticParameters, f: float) -> float:
    line = params.supply_line
    ps, pu = params.supply_pressure, float(upstream)
    sign = 1.0 if ps >= pu else -1.0
    hi, lo = max(ps, pu), min(ps, pu)
    if hi == lo:
        return 0.0
    A = line_area(params)
    rst = params.gas_constant * params.temperature
    if line.model == 'incompressible':
        rho = pu / rst
        v = np.sqrt((hi - lo) * line.diameter / (line.loss_scale * 2.0 * f * line.length * rho))
        return sign * rho * v * A
    resistance = line.loss_scale * 4.0 * f * line.length / line.diameter + 2.0 * np.log(hi / lo)
    return sign * A * np.sqrt((hi**2 - lo**2) / (rst * resistance))


def upstream_pressure_rate(inflow: float, outflow: float, params: PneumaticParameters) -> float:
    """dPu/dt = Rs T / (A l) (ms' - m_in') [Pa/s]. Eq. (6.16)."""
    line = params.supply_line
    return (
        params.gas_constant
        * params.temperature
        / (line_area(params) * line.length)
        * (inflow - outflow)
    )
