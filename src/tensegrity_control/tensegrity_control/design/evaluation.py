"""One design judged against its spec, by the toolkit's own pieces.

:func:`evaluate_design` takes a cell stack (:mod:`~tensegrity_control.design.cell_stack`)
through:

1. **geometry**: a muscle member must hold the muscle at mid-stroke with at least
   ``min_fitting`` of clevis, rod eye and node halves (else nothing more is computed);
2. **form-finding and statics**: the neutral shape (:func:`~tensegrity_formfind.solver.form_find`,
   in :class:`~tensegrity_pneumatics.rig_model.RigModel`), then the equilibrium at the
   operating pressure (the one at which the force table pulls ``prestress`` at mid-stroke)
   with gravity and the task's loads spread over the tip nodes
   (:meth:`~tensegrity_pneumatics.kinematics.ActuatedStatics.forward`): stable
   (thesis 3.3) and within every muscle's stroke, force and pressure limits;
3. **reach**: the tip plate's reach along each target of the task (the corners of its
   box and the ends of each axis) by a linear programme on the Jacobian at that
   equilibrium (``J dp = s t``, the pressures, strokes and forces linearised within their
   limits, :func:`scipy.optimize.linprog`); the margin is ``min s - 1`` (0.2: every target
   within the linearised range with 20 % to spare: a measure to rank designs by, first
   order in the pose); each target itself is then solved without the linearisation, by
   inverse kinematics (:meth:`~tensegrity_pneumatics.kinematics.ActuatedStatics.inverse`,
   from the programme's pressures): every one must be reached, stable and within the
   limits;
4. **sizing** (thesis 3.6): one strut tube, at the longest strut's length, for the
   largest compression over the operating point and the targets times ``safety_factor``
   (eqs. 3.44-3.46 with a least wall,
   :func:`~tensegrity_formfind.sizing.strut_with_min_wall`), one cable for the largest
   tension (eq. 3.47); the design is built again with their stiffness (E A over each
   member's length) and mass,
   and steps 2 and 3 repeat on it;
5. **stiffness** under the loads: the tip plate's, along each axis the task names
   (:func:`~tensegrity_pneumatics.workspace.plate_stiffness`);
6. **stability everywhere**: a workspace sample (``workspace_samples`` random pressure
   sets): every equilibrium within the limits must be stable.

Objectives (all minimised): the number of muscles, the mass [kg] (nodes, sized members,
muscles: the plant's mass matrix) and minus the reach margin. Constraints (feasible when
every one is <= 0): :data:`CONSTRAINTS`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import lru_cache
from itertools import product

import numpy as np

from tensegrity_control.design.cell_stack import CellStackDesign, cell_stack, longest_strut
from tensegrity_control.design.design_spec import DesignSpec
from tensegrity_formfind.sizing import (
    MATERIALS,
    TubeSize,
    cable_diameter,
    strut_with_min_wall,
)
from tensegrity_formfind.structure import Structure
from tensegrity_pneumatics.kinematics import (
    MIN_MUSCLE_FORCE,
    MIN_PRESSURE,
    POSE_NAMES,
    ActuatedStatics,
    StaticEquilibrium,
)
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_pneumatics.rig_model import mass_matrix
from tensegrity_pneumatics.workspace import plate_stiffness

__all__ = [
    'CONSTRAINTS',
    'OBJECTIVES',
    'DesignEvaluation',
    'evaluate_design',
    'design_statics',
    'operating_pressure',
    'reach_targets',
    'tip_loads',
]

#: What is minimised.
OBJECTIVES = ('muscles', 'mass', 'negative_margin')
#: What must be <= 0: the span within the task's (m outside), the muscle fits its member
#: (m short), the design builds and stands (1: no), every target reached (-margin, or the
#: targets inverse kinematics does not reach), the tip as stiff as asked (1 - k / k_req),
#: unstable equilibria within the limits (count), limits passed at the operating point and
#: the targets (count), members past their strength (largest load over capacity, - 1).
CONSTRAINTS = ('span', 'fitting', 'builds', 'reach', 'stiffness', 'unstable', 'limits', 'strength')
#: The rig's member rigidities E A [N] (rig.yaml: 4.1e6 N/m over 654.4 mm struts, 1.6e6 N/m
#: over 566.7 mm cables), the first pass's members before sizing.
RIG_STRUT_RIGIDITY = 4.1e6 * 0.6544
RIG_CABLE_RIGIDITY = 1.6e6 * 0.5667
#: The pressure scale of the reach programme's unknowns [Pa] (bar).
_BAR = 1.0e5
#: A failed design's objectives' stand-ins: no muscles' worth of reach, no mass saved.
_FAILED_MASS = 1.0e3


@dataclass(frozen=True)
class DesignEvaluation:
    """A design's objectives, constraints and what they came from (SI)."""

    design: CellStackDesign
    objectives: np.ndarray  # OBJECTIVES
    constraints: np.ndarray  # CONSTRAINTS, feasible where all <= 0
    mass: float = float('nan')  # [kg]
    margin: float = -1.0  # the least target reach over the target, - 1
    stiffness: tuple[float, float, float] = (float('nan'),) * 3  # tip plate x, y, z [N/m]
    operating_pressure: float = float('nan')  # [Pa gauge]
    strut: TubeSize | None = None
    cable_diameter: float = float('nan')  # [m]
    message: str = ''

    @property
    def feasible(self) -> bool:
        """Every constraint met."""
        return bool(np.all(self.constraints <= 0.0))


@lru_cache(maxsize=1)
def _base_config() -> PlantConfig:
    """The plant's defaults (Tables 6.2, 6.3 and the packaged force table), read once."""
    return PlantConfig()


def operating_pressure(config: PlantConfig, prestress: float) -> float:
    """The gauge pressure [Pa] at which the force table pulls ``prestress`` [N] at
    mid-stroke (the muscle's neutral length), by bisection on the table's rows.

    Raises
    ------
    ValueError
        A prestress beyond the table's pull at its highest pressure.
    """
    from scipy.optimize import brentq

    table, muscle = config.table, config.pneumatics.muscle
    contraction = 1.0 - config.muscle_zero_length / muscle.nominal_length

    def excess(p):
        return float(table.force_and_slopes([p], [contraction])[0][0]) - prestress

    low, high = float(table.pressures[0]), float(table.pressures[-1])
    if excess(high) < 0 or excess(low) > 0:
        raise ValueError(f'a prestress of {prestress:g} N is beyond the force table at mid-stroke')
    return float(brentq(excess, low, high, xtol=1.0))


def tip_loads(spec: DesignSpec, top: list[str]) -> dict[str, np.ndarray]:
    """The task's loads, their sum spread equally over the tip nodes [N]."""
    total = spec.task.total_load()
    return {label: total / len(top) for label in top}


def reach_targets(spec: DesignSpec) -> tuple[np.ndarray, np.ndarray]:
    """The task's reach coordinates (indices into ``POSE_NAMES``) and its targets (one
    row each, [m] or [rad]): the corners of the reach box and each axis's two ends.
    """
    names = list(spec.task.reach)
    index = np.array([POSE_NAMES.index(n) for n in names])
    ranges = [spec.task.reach[n] for n in names]
    corners = [list(c) for c in product(*ranges)] if len(names) > 1 else []
    ends = []
    for i, (low, high) in enumerate(ranges):
        for value in (low, high):
            row = [0.0] * len(names)
            row[i] = value
            ends.append(row)
    return index, np.array(corners + ends, dtype=float)


def _member_config(family, strut: TubeSize | None, cable: float | None) -> PlantConfig:
    """The plant config with the sized members' masses (one tube, one cable)."""
    base = _base_config()
    if strut is None or cable is None:
        return base
    strut_m, cable_m = MATERIALS[family.strut_material], MATERIALS[family.cable_material]
    solid = np.pi * strut.diameter**2 / 4
    return replace(
        base,
        strut_diameter=strut.diameter,
        strut_density=strut_m.density * strut.area / solid,  # the tube as an equal rod
        cable_side=cable * np.sqrt(np.pi) / 2,  # a square of the cable's area
        cable_density=cable_m.density,
    )


def design_statics(
    spec: DesignSpec,
    design: CellStackDesign,
    strut: TubeSize | None = None,
    cable: float | None = None,
) -> tuple[Structure, PlantConfig, ActuatedStatics]:
    """The design's structure (members of ``strut`` and ``cable`` size, else the rig's
    stiffness), its plant config and its statics with gravity and the task's loads.

    Raises
    ------
    ValueError
        No neutral equilibrium, a muscle that does not fit (from :class:`RigModel`).
    """
    f = spec.family
    if strut is None or cable is None:
        strut_ea, cable_ea = RIG_STRUT_RIGIDITY, RIG_CABLE_RIGIDITY  # for the first pass
    else:
        strut_ea = MATERIALS[f.strut_material].youngs_modulus * strut.area
        cable_ea = MATERIALS[f.cable_material].youngs_modulus * np.pi * cable**2 / 4
    structure = cell_stack(
        design,
        strut_ea,
        cable_ea,
        f.muscle_stiffness,
        f.cable_shortening,
        f.node_size,
        f.node_mass,
    )
    config = _member_config(f, strut, cable)
    limits = spec.limits
    top = list(structure.actuation.top)
    statics = ActuatedStatics.from_structure(
        structure,
        config,
        stroke=limits.stroke,
        force_limit=limits.force_limit,
        pressure_limit=limits.pressure_limit,
        loads=tip_loads(spec, top),
    )
    return structure, config, statics


def _fitting(design: CellStackDesign) -> float:
    """The muscle members' fittings [m] (all four diagonals of a cell are equal)."""
    diagonal = np.hypot(design.cell_length, design.chord / 2)
    return float(diagonal - _base_config().muscle_zero_length)


def _outside_span(spec: DesignSpec, design: CellStackDesign) -> float:
    """How far the design's span lies outside the task's range [m] (<= 0: inside)."""
    if spec.task.span is None:
        return 0.0
    low, high = spec.task.span
    return max(low - design.span, design.span - high)


def _failed(design, constraint: str, value: float, message: str) -> DesignEvaluation:
    g = np.zeros(len(CONSTRAINTS))
    g[CONSTRAINTS.index(constraint)] = value
    g[CONSTRAINTS.index('reach')] = max(g[CONSTRAINTS.index('reach')], 1.0)
    f = np.array([design.muscles, _FAILED_MASS, 1.0])
    return DesignEvaluation(design, f, g, message=message)


def evaluate_design(job: tuple[DesignSpec, CellStackDesign]) -> DesignEvaluation:
    """Judge one design against its spec (see the module); ``job`` is ``(spec, design)``
    (one picklable argument: a task of :func:`tensegrity_tools.case_runner.run_cases`).

    A design that cannot be built (no equilibrium, a muscle that does not fit) gets its
    constraint violated and a message; no exception leaves here for a bad design.
    """
    spec, design = job
    outside = _outside_span(spec, design)
    if outside > 0:
        return _failed(
            design, 'span', outside, f'the span is {outside * 1e3:.0f} mm outside the task\'s'
        )
    short = spec.family.min_fitting - _fitting(design)
    if short > 0:
        return _failed(design, 'fitting', short, f'the muscle does not fit: {short * 1e3:.0f} mm')
    if design.muscles < len(spec.task.reach) + 1:
        return _failed(
            design,
            'reach',
            1.0,
            f'{design.muscles} muscles cannot hold {len(spec.task.reach)} '
            'coordinates and a prestress',
        )
    try:
        first = _judge(spec, design, None, None)  # the rig's members: the loads to size for
        strut, cable = _sizes(spec, first['compression'], first['tension'], design)
        final = _judge(spec, design, strut, cable)
    except ValueError as exc:
        return _failed(design, 'builds', 1.0, str(exc).splitlines()[0])
    return _verdict(spec, design, final, strut, cable)


def _sizes(spec, compression: float, tension: float, design) -> tuple[TubeSize, float]:
    """The strut tube and cable diameter for the largest loads (thesis 3.6)."""
    f = spec.family
    strut = strut_with_min_wall(
        max(compression, 1.0) * f.safety_factor,
        longest_strut(design),
        MATERIALS[f.strut_material],
        f.min_wall,
    )
    cable = max(
        cable_diameter(max(tension, 1.0), MATERIALS[f.cable_material]), f.min_cable_diameter
    )
    return strut, cable


def _judge(spec, design, strut, cable) -> dict:
    """Steps 2 and 3 of the module on the design built with these members: what sizing
    needs (the largest loads) and what the verdict judges.
    """
    structure, config, statics = design_statics(spec, design, strut, cable)
    a = design.muscles
    p0 = operating_pressure(config, design.prestress)
    eq0 = statics.forward(np.full(a, p0))
    margins, at_targets, unreached = _reach(spec, statics, eq0)
    loaded = [eq0] + at_targets
    forces = np.array([eq.member_forces for eq in loaded])
    struts = structure.kinds == 'strut'
    cables = structure.kinds == 'cable'
    return {
        'structure': structure,
        'config': config,
        'statics': statics,
        'p0': p0,
        'eq0': eq0,
        'margins': margins,
        'loaded': loaded,
        'unreached': unreached,
        'compression': float(np.max(-forces[:, struts], initial=0.0)),
        'tension': float(np.max(forces[:, cables], initial=0.0)),
    }


def _reach(spec, statics: ActuatedStatics, eq0: StaticEquilibrium):
    """Each target's reach ``s`` (the linear programme of the module), the equilibrium
    inverse kinematics finds for each target within it, and how many targets are not
    reached.
    """
    from scipy.optimize import linprog

    index, targets = reach_targets(spec)
    limits, a = spec.limits, statics.muscle_members.size
    J = statics.jacobian(eq0)[0][index] * _BAR
    D = -statics.length_slopes(eq0) * _BAR  # displacements per bar
    F = statics.force_slopes(eq0) * _BAR
    d0, f0, p0 = eq0.displacement, eq0.muscle_forces, eq0.pressures
    A_ub = np.vstack([np.c_[D, np.zeros(a)], np.c_[-D, np.zeros(a)], np.c_[F, np.zeros(a)],
                      np.c_[-F, np.zeros(a)]])  # fmt: skip
    b_ub = np.r_[limits.stroke - d0, limits.stroke + d0, limits.force_limit - f0,
                 f0 - MIN_MUSCLE_FORCE]  # fmt: skip
    bounds = [((MIN_PRESSURE - p) / _BAR, (limits.pressure_limit - p) / _BAR) for p in p0]
    margins, at_targets, unreached = [], [], 0
    for t in targets:
        lp = linprog(
            np.r_[np.zeros(a), -1.0],
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=np.c_[J, -t],
            b_eq=np.zeros(t.size),
            bounds=bounds + [(0.0, None)],
            method='highs',
        )
        s = float(lp.x[-1]) if lp.status == 0 else 0.0
        margins.append(s)
        if s < 1.0:
            unreached += 1
            continue
        # The target itself without the linearisation: inverse kinematics from the
        # programme's pressures for it (reached, within the limits and stable).
        want = np.full(len(POSE_NAMES), np.nan)
        want[index] = t
        start = statics.forward(p0 + lp.x[:a] * _BAR / s, start=eq0)
        found = statics.inverse(want, start=start)
        unreached += not found.reachable
        at_targets.append(found.equilibrium)
    return np.array(margins), at_targets, unreached


def _unstable_count(spec, statics: ActuatedStatics, loaded) -> int:
    """Unstable equilibria within the limits: among ``loaded`` and a seeded sample."""
    limits, a = spec.limits, statics.muscle_members.size
    rng = np.random.default_rng(spec.search.seed)
    samples = rng.uniform(
        limits.low_pressure, limits.pressure_limit, (spec.search.workspace_samples, a)
    )
    count = sum(1 for eq in loaded if not eq.stable)
    for p in samples:
        try:
            eq = statics.forward(p, start=loaded[0])
        except ValueError:
            continue  # no equilibrium (a muscle slack): outside the workspace
        if statics.within_limits(eq) and not eq.stable:
            count += 1
    return count


def _verdict(spec, design, judged: dict, strut: TubeSize, cable: float) -> DesignEvaluation:
    """Objectives and constraints from the sized design's judgement (steps 5 and 6 here:
    the first, unsized pass only sizes).
    """
    f = spec.family
    statics, loaded = judged['statics'], judged['loaded']
    unstable = _unstable_count(spec, statics, loaded)
    limits = sum(len(statics.limits_exceeded(eq)) for eq in loaded)
    margin = float(judged['margins'].min()) - 1.0
    k = plate_stiffness(statics, judged['eq0'])
    axes = {'x': 0, 'y': 1, 'z': 2}
    stiff = [1.0 - k[axes[ax]] / need for ax, need in spec.task.stiffness.items()]
    capacity_c = strut.load / f.safety_factor
    capacity_t = MATERIALS[f.cable_material].strength * np.pi * cable**2 / 4
    strength = max(judged['compression'] / capacity_c, judged['tension'] / capacity_t) - 1.0
    mass = float(mass_matrix(judged['structure'], judged['config']).sum())
    g = np.array(
        [
            _outside_span(spec, design),
            f.min_fitting - _fitting(design),
            0.0,
            max(-margin, float(judged['unreached'])),
            max(stiff, default=0.0),
            float(unstable),
            float(limits),
            strength - 1e-3,  # the resized design's loads move a little: 0.1 % allowed
        ]
    )
    objectives = np.array([design.muscles, mass, -margin])
    return DesignEvaluation(
        design,
        objectives,
        g,
        mass=mass,
        margin=margin,
        stiffness=tuple(float(v) for v in k),
        operating_pressure=judged['p0'],
        strut=strut,
        cable_diameter=cable,
        message='feasible' if np.all(g <= 0) else _why(g),
    )


def _why(g: np.ndarray) -> str:
    return 'violates ' + ', '.join(n for n, v in zip(CONSTRAINTS, g) if v > 0)
