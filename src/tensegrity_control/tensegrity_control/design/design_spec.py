"""A design spec: the family to search, the task, the limits and the search's settings.

A spec is a YAML file (SI units: m, N, rad, N/m, Pa); every key but ``task.reach`` has a
default. The shipped example is the active winglet of thesis 8.2
(``tensegrity_control/design/specs/winglet.yaml``)::

    name: active winglet
    family:                          # the cell stack (tensegrity_control.design.cell_stack)
      cells: [1, 3]                  # cells along the span, fewest and most
      cell_length: [0.35, 0.60]      # [m] span per cell (the rig's 0.4627)
      chord: [0.50, 0.90]            # [m] the A-B strut (the rig's 0.6544)
      thickness: [0.25, 0.60]        # [m] width across (the rig's 0.4627)
      prestress: [100.0, 300.0]      # [N] each muscle's pull at the neutral shape
      placements: [none, pair_ab, pair_c, all]   # allowed per cell
    task:
      span: [0.9, 1.4]               # [m] root to tip
      reach:                         # tip-plate pose coordinates to reach, both ways
        rz: [-0.035, 0.035]          # [rad] cant (bend about the chord), +-2 deg
        ry: [-0.035, 0.035]          # [rad] twist about the span
      loads:                         # [N] each load's total, spread over the tip nodes
        lift: [25.0, 0.0, 0.0]
        drag: [0.0, 0.0, 6.0]
      stiffness: {x: 2000.0}         # [N/m] the tip plate's, under the loads, at least
    pick: {min_margin: 0.2}          # the pick: a reach margin of 20 % at least
    search: {population: 40, generations: 25, seed: 1}

Checked up front: an unknown key, a range that is not two increasing numbers, an unknown
pose coordinate, placement or material gets a ValueError naming the key.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from tensegrity_control.design.cell_stack import PLACEMENTS
from tensegrity_formfind.actuation import POSE_COORDINATES
from tensegrity_formfind.sizing import MATERIALS
from tensegrity_tools.rig.limits import FORCE_LIMIT, MAX_DISPLACEMENT, PRESSURE_LIMIT

__all__ = [
    'Family',
    'Task',
    'Limits',
    'Search',
    'DesignSpec',
    'SPECS',
    'load_spec',
    'resolve_spec',
    'spec_from_dict',
]


@dataclass(frozen=True)
class Family:
    """The cell stacks to search (ranges as (low, high), SI)."""

    cells: tuple[int, int] = (1, 3)
    cell_length: tuple[float, float] = (0.35, 0.60)  # [m]
    chord: tuple[float, float] = (0.50, 0.90)  # [m]
    thickness: tuple[float, float] = (0.25, 0.60)  # [m]
    prestress: tuple[float, float] = (100.0, 300.0)  # [N]
    placements: tuple[str, ...] = PLACEMENTS
    node_size: float = 0.054  # [m] the rig's ABS cubes
    node_mass: float = 0.126  # [kg]
    strut_material: str = 'aluminium'
    cable_material: str = 'steel_wire_rope'
    min_wall: float = 1.0e-3  # [m] the thinnest strut wall
    min_cable_diameter: float = 1.0e-3  # [m]
    cable_shortening: float = 2.5e-4  # [m] each cable's rest length short (the rig's)
    muscle_stiffness: float = 1.0e4  # [N/m] the force table's slope at mid-stroke
    min_fitting: float = 0.02  # [m] a muscle member's clevis, rod eye and node halves
    safety_factor: float = 2.0  # on strut buckling


@dataclass(frozen=True)
class Task:
    """What the tip must do: reach, carry, resist."""

    reach: Mapping[str, tuple[float, float]] = field(default_factory=dict)  # [m] or [rad]
    span: tuple[float, float] | None = None  # [m] root to tip, least and most
    loads: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)  # [N]
    stiffness: Mapping[str, float] = field(default_factory=dict)  # axis -> [N/m]

    def total_load(self) -> np.ndarray:
        """The loads' sum [N]."""
        return np.sum([np.asarray(v, float) for v in self.loads.values()] or [np.zeros(3)], 0)


@dataclass(frozen=True)
class Limits:
    """The muscles' limits (the toolkit's: Table 5.4's stroke, 450 N, 6 bar)."""

    stroke: float = MAX_DISPLACEMENT  # [m] either way from mid-stroke
    force_limit: float = FORCE_LIMIT  # [N]
    pressure_limit: float = PRESSURE_LIMIT  # [Pa gauge]
    low_pressure: float = 1.0e5  # [Pa gauge] the workspace sample's least pressure


@dataclass(frozen=True)
class Search:
    """NSGA-II's settings and the per-design checks' sizes."""

    population: int = 40
    generations: int = 25
    seed: int = 1
    workspace_samples: int = 12  # random pressure sets per design (stability everywhere)


@dataclass(frozen=True)
class DesignSpec:
    """A design study (see the module)."""

    name: str
    family: Family
    task: Task
    limits: Limits
    search: Search
    min_margin: float = 0.2  # the pick's least reach margin

    @property
    def evaluations(self) -> int:
        """Designs the search evaluates (population x generations)."""
        return self.search.population * self.search.generations


_TOP_KEYS = ('name', 'description', 'family', 'task', 'limits', 'pick', 'search')


def load_spec(path: str | Path) -> DesignSpec:
    """Read and check a design spec (see the module).

    Raises
    ------
    ValueError
        An unreadable file, an unknown key or a bad value (naming it).
    """
    import yaml

    path = resolve_spec(path)
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f'cannot read design spec {path}: {exc}') from exc
    if not isinstance(data, dict):
        raise ValueError(f'{path}: a design spec is a mapping with the keys {_TOP_KEYS}')
    return spec_from_dict(data, source=str(path))


#: The packaged specs' folder (``tensegrity-design winglet.yaml`` finds the example).
SPECS = Path(__file__).parent / 'specs'


def resolve_spec(path: str | Path) -> Path:
    """``path`` itself, or a packaged spec of that name (:data:`SPECS`)."""
    path = Path(path)
    if not path.exists() and path.parent == Path('.') and (SPECS / path.name).is_file():
        return SPECS / path.name
    return path


def spec_from_dict(data: Mapping[str, Any], source: str = 'spec') -> DesignSpec:
    """A :class:`DesignSpec` from a spec's mapping, checked (see :func:`load_spec`)."""
    _known(source, data, _TOP_KEYS)
    family = _family(source, data.get('family') or {})
    task = _task(source, data.get('task') or {})
    limits = _section(source, 'limits', Limits, data.get('limits') or {})
    search = _section(source, 'search', Search, data.get('search') or {})
    for key in ('population', 'generations', 'workspace_samples'):
        if getattr(search, key) < 1:
            raise ValueError(f'{source}: search.{key} must be >= 1')
    pick = data.get('pick') or {}
    _known(f'{source}: pick', pick, ('min_margin',))
    margin = _positive(f'{source}: pick.min_margin', pick.get('min_margin', 0.2), zero=True)
    return DesignSpec(str(data.get('name', 'design')), family, task, limits, search, margin)


def _known(where: str, data: Mapping, keys) -> None:
    if not isinstance(data, Mapping):
        raise ValueError(f'{where}: expected a mapping, got {data!r}')
    unknown = sorted(set(data) - set(keys))
    if unknown:
        raise ValueError(f'{where}: unknown key(s) {unknown}: known are {list(keys)}')


def _positive(where: str, value, zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{where}: expected a number, got {value!r}') from None
    if not np.isfinite(v) or v < 0 or (v == 0 and not zero):
        raise ValueError(f'{where}: expected a finite number {">=" if zero else ">"} 0, got {v}')
    return v


def _range(where: str, value, positive: bool = True) -> tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise ValueError(f'{where}: expected [low, high], got {value!r}')
    low, high = (float(v) for v in value)
    if not (np.isfinite(low) and np.isfinite(high) and low < high):
        raise ValueError(f'{where}: expected finite low < high, got {list(value)}')
    if positive and low <= 0:
        raise ValueError(f'{where}: expected sizes > 0, got {list(value)}')
    return low, high


def _section(source: str, name: str, cls, data: Mapping):
    keys = [f.name for f in fields(cls)]
    _known(f'{source}: {name}', data, keys)
    values = {}
    for f in fields(cls):
        if f.name in data:
            number = _positive(f'{source}: {name}.{f.name}', data[f.name], zero=True)
            values[f.name] = int(number) if f.type == 'int' else number
    return cls(**values)


def _family(source: str, data: Mapping) -> Family:
    where = f'{source}: family'
    _known(where, data, [f.name for f in fields(Family)])
    values: dict[str, Any] = {}
    for key in ('cell_length', 'chord', 'thickness', 'prestress'):
        if key in data:
            values[key] = _range(f'{where}.{key}', data[key])
    if 'cells' in data:
        low, high = _range(f'{where}.cells', data['cells'])
        if low != int(low) or high != int(high):
            raise ValueError(f'{where}.cells: expected whole numbers, got {data["cells"]}')
        values['cells'] = (int(low), int(high))
    if 'placements' in data:
        chosen = tuple(str(p) for p in data['placements'])
        bad = [p for p in chosen if p not in PLACEMENTS]
        if bad or not any(p != 'none' for p in chosen):
            raise ValueError(f'{where}.placements: {list(chosen)}: choose from {PLACEMENTS}')
        values['placements'] = chosen
    for key in ('strut_material', 'cable_material'):
        if key in data:
            if data[key] not in MATERIALS:
                raise ValueError(f'{where}.{key}: {data[key]!r}: known are {list(MATERIALS)}')
            values[key] = str(data[key])
    for f in fields(Family):
        if f.name not in values and f.name in data:
            values[f.name] = _positive(f'{where}.{f.name}', data[f.name], zero=True)
    return Family(**values)


def _task(source: str, data: Mapping) -> Task:
    where = f'{source}: task'
    _known(where, data, ('reach', 'span', 'loads', 'stiffness'))
    reach = data.get('reach') or {}
    _known(f'{where}.reach', reach, POSE_COORDINATES)
    if not reach:
        raise ValueError(f'{where}.reach: name at least one pose coordinate {POSE_COORDINATES}')
    ranges = {k: _range(f'{where}.reach.{k}', v, positive=False) for k, v in reach.items()}
    for k, (low, high) in ranges.items():
        if not low < 0 < high:
            raise ValueError(f'{where}.reach.{k}: the range must hold 0 (the neutral shape)')
    loads = {}
    for name, vector in (data.get('loads') or {}).items():
        v = np.asarray(vector, dtype=float) if isinstance(vector, (list, tuple)) else None
        if v is None or v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f'{where}.loads.{name}: expected 3 finite numbers [N]')
        loads[str(name)] = tuple(float(x) for x in v)
    stiffness = data.get('stiffness') or {}
    _known(f'{where}.stiffness', stiffness, ('x', 'y', 'z'))
    stiff = {k: _positive(f'{where}.stiffness.{k}', v) for k, v in stiffness.items()}
    span = _range(f'{where}.span', data['span']) if 'span' in data else None
    return Task(ranges, span, loads, stiff)
