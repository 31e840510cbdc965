"""Settings of the simulated rig (:class:`PlantConfig`) and its parameter files (SI).

A plant parameter file (``tensegrity-twin --fit`` writes one; the plant node's
``plant_file`` and ``tensegrity-scenario --params`` read it) sets the pneumatics over Table
6.2 and the fields of :data:`PLANT_FILE_KEYS`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tensegrity_pneumatics.force_table import ForceTable, default_table
from tensegrity_pneumatics.parameters import PneumaticParameters, load_parameters
from tensegrity_tools.parameter_files import load_yaml
from tensegrity_tools.rig.limits import MID_STROKE_LENGTH

__all__ = ['PlantConfig', 'MUSCLE_MASS', 'plant_config_from_file', 'PLANT_FILE_KEYS']

#: Muscle moving mass from Table 6.3 [kg]: cylinders of 40 mm x 200 mm and 40 mm x 245 mm
#: at 400 kg/m^3 plus the short grey cylinder 14 mm x 100 mm at 2000 kg/m^3.
MUSCLE_MASS = 400.0 * np.pi * 0.02**2 * (0.200 + 0.245) + 2000.0 * np.pi * 0.007**2 * 0.100


@dataclass
class PlantConfig:
    """Settings of the simulated rig (SI)."""

    dt: float = 2e-4  # integration step [s]
    # [m/s^2]; None: the structure's (its file's gravity, or 9.81 towards its supports)
    gravity: tuple[float, float, float] | None = None
    member_damping_ratio: float = 0.02  # of each strut/cable's axial mode
    muscle_damping: float = 150.0  # [N s/m] along each muscle (Table 6.3)
    friction_coulomb: float = 0.0  # [N] joint friction along each muscle's travel (off)
    friction_viscous: float = 0.0  # [N s/m] its viscous part (off)
    friction_velocity: float = 0.002  # [m/s] Coulomb regularisation v_s
    strut_density: float = 2025.0  # [kg/m^3] solid 12.8 mm rods (Table 6.3)
    strut_diameter: float = 0.0128
    cable_density: float = 1000.0  # [kg/m^3] 3 mm square section (Table 6.3)
    cable_side: float = 0.003
    muscle_mass: float = MUSCLE_MASS
    node_mass_scale: float = 1.0  # the structure's node masses times this (studies)
    initial_pressure: float = 3.0e5  # [Pa abs] all muscles at 3 bar abs (6.6.1)
    muscle_zero_length: float = MID_STROKE_LENGTH  # mid-stroke [m]
    # Per muscle: how much longer than muscle_zero_length it really is at the neutral shape
    # [m] (the sensors still read from muscle_zero_length); () = none. A twin fits these.
    muscle_length_offsets: tuple[float, ...] = ()
    # Per muscle: an orifice to atmosphere [m^2] (a leaking fitting; tests of the live
    # twin's fault detector); () = none.
    leak_areas: tuple[float, ...] = ()
    ideal_muscles: bool = False  # muscles as linear springs (energy checks)
    ideal_muscle_stiffness: float = 1e4  # [N/m]
    pneumatics: PneumaticParameters = field(default_factory=load_parameters)
    table: ForceTable = field(default_factory=default_table)


#: The PlantConfig fields a plant parameter file may set (besides ``pneumatics``).
PLANT_FILE_KEYS = (
    'leak_areas',
    'muscle_damping',
    'friction_coulomb',
    'friction_viscous',
    'muscle_length_offsets',
    'member_damping_ratio',
    'initial_pressure',
    'node_mass_scale',
    'strut_density',
    'strut_diameter',
    'cable_density',
    'cable_side',
    'muscle_mass',
)


def plant_config_from_file(path, **base) -> PlantConfig:
    """A PlantConfig from a plant parameter file (``tensegrity-twin --fit`` writes them).

    For example::

        pneumatics: {valve: {supply_area: 3.1e-7}, supply_line: {loss_scale: 1.1}}
        plant: {muscle_damping: 180.0, muscle_length_offsets: [0.002, 0, 0, 0]}

    ``pneumatics`` is merged over Table 6.2 (:func:`load_parameters`); ``plant`` sets the
    fields in :data:`PLANT_FILE_KEYS`; ``base`` other PlantConfig fields (``dt``...).

    Raises
    ------
    ValueError
        An unreadable file, an unknown key or a bad value (naming it).
    """
    import yaml

    try:
        with open(path) as f:
            data = load_yaml(f.read()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f'cannot read plant parameters {path}: {exc}') from exc
    if not isinstance(data, dict) or set(data) - {'pneumatics', 'plant'}:
        raise ValueError(f'{path}: expected the keys pneumatics and plant')
    plant = data.get('plant') or {}
    unknown = sorted(set(plant) - set(PLANT_FILE_KEYS))
    if unknown:
        raise ValueError(f'{path}: unknown plant key(s) {unknown}: known are {PLANT_FILE_KEYS}')
    values = {}
    for key, value in plant.items():
        if key in ('muscle_length_offsets', 'leak_areas'):
            values[key] = tuple(float(v) for v in value)
        else:
            values[key] = float(value)
    return PlantConfig(
        pneumatics=load_parameters(overrides=data.get('pneumatics') or {}), **values, **base
    )
