"""Air in a pneumatic artificial muscle. Thesis section 6.2.1 and 6.2.3.

- volume ``V = pi re^2 L`` (6.14) with ``re^2 = b1 L^2 + b0`` (6.15), L and re in cm
  (b1 = -0.00568, b0 = 6.735 cm^2 for simulation, 5.666 measured);
- pressure dynamics, adiabatic with the temperature held at the supply's (6.10):
  ``P' = -k P V'/V + k Rs T m'/V``;
- mass continuity (6.1): ``m' = m_in - m_out`` (one valve open at a time);
- no-load length polynomial (Table 6.1): L [cm] of P [bar abs].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_pneumatics.parameters import MuscleParameters, PneumaticParameters

__all__ = [
    'volume',
    'volume_derivative',
    'no_load_length',
    'no_load_length_derivative',
    'pressure_rate',
    'air_mass',
]

_CM = 100.0  # cm per m
_BAR = 1.0e5  # Pa per bar


def volume(length: ArrayLike, muscle: MuscleParameters) -> np.ndarray:
    """Muscle air volume [m^3] at ``length`` [m]. Eqs. (6.14)-(6.15).

    Examples
    --------
    >>> from tensegrity_pneumatics.parameters import MuscleParameters
    >>> round(float(volume(0.29, MuscleParameters(volume_intercept=5.666))) * 1e6, 1)   # [cm^3]
    81.0
    """
    L = np.asarray(length, dtype=float) * _CM
    re2 = muscle.volume_slope * L**2 + muscle.volume_intercept
    if np.any(re2 <= 0):
        raise ValueError('length outside the volume model (re^2 <= 0)')
    return np.pi * re2 * L / _CM**3


def volume_derivative(length: ArrayLike, muscle: MuscleParameters) -> np.ndarray:
    """dV/dL [m^3/m]: ``pi (3 b1 L^2 + b0)`` in cm units, converted."""
    L = np.asarray(length, dtype=float) * _CM
    return np.pi * (3.0 * muscle.volume_slope * L**2 + muscle.volume_intercept) / _CM**2


def no_load_length(pressure: ArrayLike, muscle: MuscleParameters) -> np.ndarray:
    """Unloaded muscle length [m] at absolute pressure [Pa]. Thesis Table 6.1.

    Examples
    --------
    >>> from tensegrity_pneumatics.parameters import MuscleParameters
    >>> m = MuscleParameters()
    >>> round(float(no_load_length(1.01325e5, m)), 3), round(float(no_load_length(7e5, m)), 3)
    (0.291, 0.223)
    """
    P = np.asarray(pressure, dtype=float) / _BAR
    return np.polyval(muscle.no_load_length, P) / _CM


def no_load_length_derivative(pressure: ArrayLike, muscle: MuscleParameters) -> np.ndarray:
    """dL/dP of the no-load polynomial [m/Pa]."""
    P = np.asarray(pressure, dtype=float) / _BAR
    return np.polyval(np.polyder(muscle.no_load_length), P) / _CM / _BAR


def pressure_rate(
    pressure: ArrayLike,
    vol: ArrayLike,
    vol_rate: ArrayLike,
    mass_rate: ArrayLike,
    params: PneumaticParameters,
) -> np.ndarray:
    """dP/dt [Pa/s] of the muscle air. Thesis eq. (6.10).

    Parameters
    ----------
    pressure : absolute pressure P [Pa]
    vol, vol_rate : V [m^3] and dV/dt [m^3/s]
    mass_rate : net inflow dm/dt [kg/s] (eq. 6.1)
    """
    k = params.heat_capacity_ratio
    P = np.asarray(pressure, dtype=float)
    V = np.asarray(vol, dtype=float)
    return (
        -k * P * np.asarray(vol_rate) / V
        + k * params.gas_constant * params.temperature * np.asarray(mass_rate) / V
    )


def air_mass(pressure: ArrayLike, vol: ArrayLike, params: PneumaticParameters) -> np.ndarray:
    """Air mass [kg] from the ideal gas law (6.2): ``m = P V / (Rs T)``."""
    return np.asarray(pressure) * np.asarray(vol) / (params.gas_constant * params.temperature)
