"""Parameters of the pneumatic model: one documented YAML file, checked on load.

The defaults (``data/pneumatics.yaml``) are thesis Table 6.2; see that file for every
entry's meaning and unit (SI throughout). :func:`load_parameters` merges a user file over
the defaults and raises ``ValueError`` naming the field for an unknown key, a wrong type or
a value out of range.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, Mapping

import yaml

from tensegrity_tools.parameter_files import load_yaml
from tensegrity_tools.rig.limits import MUSCLE_NOMINAL_LENGTH

__all__ = [
    'ValveParameters',
    'SupplyLineParameters',
    'MuscleParameters',
    'PneumaticParameters',
    'load_parameters',
    'DEFAULT_FILE',
]

DEFAULT_FILE = Path(__file__).parent / 'data' / 'pneumatics.yaml'


def _check_range(path: str, value: Any, lo: float | None, hi: float | None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'{path}: expected a number, got {value!r}')
    v = float(value)
    if v != v or (lo is not None and v <= lo) or (hi is not None and v > hi):
        raise ValueError(f'{path}: {v!r} out of range ({lo}, {hi}]')
    return v


@dataclass(frozen=True)
class ValveParameters:
    """Solenoid valve flow model (eqs. 6.11-6.13)."""

    discharge_coefficient: float = 0.82
    mass_flow_parameter: float = 0.0405
    mass_flow_ratio: float = 3.864
    critical_pressure_ratio: float = 0.528
    supply_area: float = 0.37e-6
    discharge_area: float = 0.435e-6
    response_time: float = 0.01

    _RANGES = {
        'discharge_coefficient': (0, 1),
        'mass_flow_parameter': (0, 1),
        'mass_flow_ratio': (0, 100),
        'critical_pressure_ratio': (0, 1),
        'supply_area': (0, 1e-3),
        'discharge_area': (0, 1e-3),
        'response_time': (-1e-12, 1),
    }


@dataclass(frozen=True)
class SupplyLineParameters:
    """Lumped-volume supply line with friction (eqs. 6.16-6.21)."""

    enabled: bool = True
    model: str = 'compressible'
    diameter: float = 0.004
    length: float = 3.0
    friction: str = 'fixed'
    friction_factor: float = 0.0083
    loss_scale: float = 50.0

    _RANGES = {
        'diameter': (0, 1),
        'length': (0, 1000),
        'friction_factor': (0, 1),
        'loss_scale': (0, 1e4),
    }
    _CHOICES = {'model': ('compressible', 'incompressible'), 'friction': ('fixed', 'blasius')}


@dataclass(frozen=True)
class MuscleParameters:
    """Muscle volume (eqs. 6.14-6.15) and no-load length (Table 6.1)."""

    nominal_length: float = MUSCLE_NOMINAL_LENGTH
    nominal_diameter: float = 0.020
    volume_slope: float = -0.00568
    volume_intercept: float = 6.735
    no_load_length: tuple[float, ...] = (-0.0219, 0.3793, -2.0976, 2.7791, 28.0692)

    _RANGES = {
        'nominal_length': (0, 10),
        'nominal_diameter': (0, 1),
        'volume_slope': (-1, 1),
        'volume_intercept': (0, 1e3),
    }


@dataclass(frozen=True)
class PneumaticParameters:
    """All parameters of the pneumatic actuation model (thesis Table 6.2)."""

    supply_pressure: float = 7.0e5
    atmospheric_pressure: float = 1.01325e5
    temperature: float = 293.15
    gas_constant: float = 287.0
    heat_capacity_ratio: float = 1.4
    viscosity: float = 18.36e-6
    valve: ValveParameters = ValveParameters()
    supply_line: SupplyLineParameters = SupplyLineParameters()
    muscle: MuscleParameters = MuscleParameters()

    _RANGES = {
        'supply_pressure': (0, 1e8),
        'atmospheric_pressure': (0, 1e7),
        'temperature': (0, 2000),
        'gas_constant': (0, 1e5),
        'heat_capacity_ratio': (1, 2),
        'viscosity': (0, 1),
    }


_SECTIONS = {
    'valve': ValveParameters,
    'supply_line': SupplyLineParameters,
    'muscle': MuscleParameters,
}


def _build(cls, data: Mapping[str, Any], prefix: str, base):
    names = {f.name for f in fields(cls)}
    unknown = set(data) - names
    if unknown:
        raise ValueError(
            f'{prefix.rstrip(".") or "parameters"}: unknown key(s) {sorted(unknown)}; '
            f'known: {sorted(names)}'
        )
    updates = {}
    for key, value in data.items():
        path = prefix + key
        if key in _SECTIONS:
            if not isinstance(value, Mapping):
                raise ValueError(f'{path}: expected a mapping')
            updates[key] = _build(_SECTIONS[key], value, path + '.', getattr(base, key))
        elif key in getattr(cls, '_CHOICES', {}):
            if value not in cls._CHOICES[key]:
                raise ValueError(f'{path}: {value!r} not one of {cls._CHOICES[key]}')
            updates[key] = value
        elif key == 'enabled':
            if not isinstance(value, bool):
                raise ValueError(f'{path}: expected true or false, got {value!r}')
            updates[key] = value
        elif key == 'no_load_length':
            if not isinstance(value, (list, tuple)) or len(value) < 1:
                raise ValueError(f'{path}: expected a list of polynomial coefficients')
            updates[key] = tuple(
                _check_range(f'{path}[{i}]', v, None, None) for i, v in enumerate(value)
            )
        else:
            lo, hi = cls._RANGES[key]
            updates[key] = _check_range(path, value, lo, hi)
    return replace(base, **updates)


def load_parameters(
    path: str | Path | None = None, overrides: Mapping[str, Any] | None = None
) -> PneumaticParameters:
    """Load the defaults, then ``path`` (YAML) and ``overrides`` over them.

    Raises
    ------
    ValueError
        On an unreadable file, an unknown key, a wrong type or an out-of-range value.

    Examples
    --------
    >>> load_parameters(overrides={'muscle': {'volume_intercept': 5.666}}).muscle.volume_intercept
    5.666
    """
    params = _build(
        PneumaticParameters, load_yaml(DEFAULT_FILE.read_text()), '', PneumaticParameters()
    )
    for source in (path, overrides):
        if source is None:
            continue
        if isinstance(source, Mapping):
            data = source
        else:
            try:
                data = load_yaml(Path(source).read_text()) or {}
            except (OSError, yaml.YAMLError) as exc:
                raise ValueError(f'cannot read pneumatic parameters {source}: {exc}') from exc
        if not isinstance(data, Mapping):
            raise ValueError(f'{source}: expected a mapping at the top level')
        params = _build(PneumaticParameters, data, '', params)
    return params
