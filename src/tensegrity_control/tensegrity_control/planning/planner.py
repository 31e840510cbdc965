"""Plans: the demands that move the structure between two held shapes for the least air or
the quickest arrival, through the unchanged controller (thesis 8.2: "the optimal path for
actuation with minimal energy or fastest response").

A plan is a timed demand trajectory, one row per sample: the workspace positions and the
virtual forces the controller is asked to hold (eqs. 4.16-4.17). It is built in two steps.

1. **The reduced model** (quasi-static kinematics plus the muscles' air): along the
   straight path from the start to the end demands the muscles' states move from their
   held start to their held end (:func:`~tensegrity_control.planning.move_bounds.held_states`),
   and the air each must gain per unit of path is (6.10)'s
   ``k Rs T dm/ds = V dP/ds + k P dV/ds``. Its valve passes at most the flow of
   (6.11)-(6.13) with the valve fully open, so the path can be followed no faster than
   ``ds/dt = min_i m'_max,i / |dm_i/ds|`` (:func:`valve_pace`: the time-optimal scaling of
   the path, in closed form). The structure must be stable at every point of the path
   (its tangent stiffness, checked at :data:`PATH_CHECKS` points along it).
2. **The plan family and its search on the full plant.** A plan demands a fraction
   ``jump`` of the path at once, follows the rest at ``1 / stretch`` of the valves' pace,
   and ends short of the target by ``undershoot`` of B on each moving position and by
   ``force_undershoot`` of Bf on the virtual forces (towards the least-air corner of the
   arrival box, :mod:`~tensegrity_control.planning.move_bounds`); a negative undershoot
   ends past the target, where the relays, which act on the combinations ``C e`` of the
   errors (eq. 4.18), would otherwise come to rest with a coordinate just outside B.
   Every member of a grid over the family is run closed loop from the settled start on
   the full plant (the offline scenario's compiled loop: sensors, force lookup, the
   controller, 0.2 ms dynamics; about 10 ms of CPU per run) and kept only if it arrives
   (every channel in its band from then on, the valves at rest over the last half
   second: no limit cycle; the last sample within :data:`END_MARGIN` of each band, so
   that another machine's arithmetic, which may move a valve pulse, still arrives)
   within every limit at every sample (pressure, stroke, 20 N to the force limit). The
   plan with the least air, or the earliest arrival, or the least weighted sum of the
   two (each over its bound), wins: an exhaustive search of the grid (a tie goes to the
   first member). The search's runs hold each plan's end for 1 s; the winner is run again
   holding it 3 s (:data:`VERIFY_TAIL`) and must still be at rest in its bands, else the
   next best is taken.

Why an exhaustive search rather than a gradient-based transcription (CasADi's
collocation with IPOPT, or SLSQP on a spline): through a relay the closed loop's air
and arrival are piecewise constant in the demands (a plan changes them only when it adds
or removes a valve pulse), so their gradients are zero almost everywhere; and where the
arrival lands inside the dead band, which decides most of the air the bound leaves (the
box's corner), is not in any quasi-static model. The reduced model sets the pace the
family is scaled by; the full plant chooses and verifies at once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_control.planning.move_bounds import (
    MoveBounds,
    MuscleStates,
    held_states,
    move_bounds,
)
from tensegrity_control.planning.move_loop import LoopRun, MoveLoop
from tensegrity_pneumatics.valve_flow import mass_flow

__all__ = [
    'OBJECTIVES',
    'PlanShape',
    'Plan',
    'valve_pace',
    'plan_rows',
    'plan_move',
]

#: What a plan minimises: the supply air, the arrival time; or a weight w for
#: ``air / least air + w * arrival / quickest``.
OBJECTIVES = ('air', 'time')
#: A plan must end this far inside its bands (as a fraction of B and of Bf), so that it
#: still arrives where another machine's arithmetic moves a valve pulse.
END_MARGIN = 0.85
#: The chosen plan is run again with its last row held this long [s] (the playback's
#: :data:`~tensegrity_control.planning.plan_playback.AFTER`): it must still be at rest in
#: its bands, or the next best is taken. The search's own runs hold 1 s.
VERIFY_TAIL = 3.0
#: Points along the path for the reduced model's pace.
PATH_POINTS = 41
#: The family's grid per objective (module docstring): the least air comes slowly and
#: short of the target, the quickest arrival at once and at or past it; a weighted sum
#: searches both.
GRIDS = {
    'air': {
        'jump': (0.0, 0.25, 0.5),
        'stretch': (1.0, 1.5, 2.0, 3.0),
        'undershoot': (-0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0),
        'force_undershoot': (0.0, 0.2, 0.4, 0.6),
    },
    'time': {
        'jump': (0.5, 0.8, 1.0),
        'stretch': (1.0, 1.5, 2.5),
        'undershoot': (-0.5, -0.25, 0.0),
        'force_undershoot': (0.0, 0.4),
    },
}


@dataclass(frozen=True)
class PlanShape:
    """One member of the plan family (module docstring)."""

    jump: float = 1.0  # the fraction of the path demanded at once
    stretch: float = 1.0  # the rest at 1 / stretch of the valves' pace (>= 1)
    undershoot: float = 0.0  # the end short of the target by this fraction of B (< 0: past)
    force_undershoot: float = 0.0  # the forces' end below their demand by this of Bf


@dataclass
class Plan:
    """A timed demand trajectory from a move's start, one row per sample (SI)."""

    t: np.ndarray  # (n,) [s] from the move's start
    position: np.ndarray  # (n, d) workspace position demands [m]
    force: np.ndarray  # (n, a - d) virtual force demands [N]
    names: tuple[str, ...]  # the position coordinates
    objective: str
    structure: str
    start: np.ndarray  # the position demand held before the move [m]
    start_force: np.ndarray  # the virtual force demands held before it [N]
    target: np.ndarray  # the end shape's position demand [m]
    mean_force: float  # the end shape's mean muscle force [N]
    tolerance: float  # B [m]
    force_tolerance: float  # Bf [N]
    shape: PlanShape = field(default_factory=PlanShape)
    bounds: MoveBounds | None = None
    predicted: dict = field(default_factory=dict)  # the full plant's air, arrival, error

    @property
    def sample_period(self) -> float:
        """[s]."""
        return float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0


def valve_pace(
    start: MuscleStates, end: MuscleStates, params, points: int = PATH_POINTS
) -> tuple[np.ndarray, np.ndarray]:
    """The least time along the straight path between two sets of muscle states: the path
    parameter ``s`` in [0, 1] and the time [s] at each (module docstring, step 1; the valve
    fully open, from the supply pressure, without its opening lag: the reduced model).
    """
    s = np.linspace(0.0, 1.0, points)[:, None]
    dP = end.pressure - start.pressure
    dV = end.volume - start.volume
    P = start.pressure + s * dP
    V = start.volume + s * dV
    k = params.heat_capacity_ratio
    dm_ds = (V * dP + k * P * dV) / (k * params.gas_constant * params.temperature)
    supply = mass_flow(params.supply_pressure, P, params.valve.supply_area, params)
    discharge = mass_flow(P, params.atmospheric_pressure, params.valve.discharge_area, params)
    capacity = np.where(dm_ds > 0, supply, discharge)
    need = np.abs(dm_ds)
    with np.errstate(divide='ignore', invalid='ignore'):
        rate = np.where(need > 0, capacity / need, np.inf).min(axis=1)  # ds/dt
    if not np.all(rate > 0):
        raise ValueError('a valve cannot move its muscle along this path (no flow)')
    dt = np.diff(s[:, 0]) * 0.5 * (1.0 / rate[1:] + 1.0 / rate[:-1])
    dt[~np.isfinite(dt)] = 0.0
    return s[:, 0], np.r_[0.0, np.cumsum(dt)]


def plan_rows(
    start: np.ndarray,
    target: np.ndarray,
    force: np.ndarray,
    shape: PlanShape,
    pace: tuple[np.ndarray, np.ndarray],
    tolerance: float,
    force_tolerance: float,
    sample: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The demands of ``shape`` from the move's start (position rows, force rows), one per
    ``sample`` [s], until the end demand is reached (then held by whoever plays it).
    """
    moving = np.abs(target - start) > 0
    goal = target - shape.undershoot * tolerance * np.sign(target - start) * moving
    force_goal = force - shape.force_undershoot * force_tolerance
    s_grid, t_grid = pace
    t_jump = float(np.interp(shape.jump, s_grid, t_grid))
    length = (t_grid[-1] - t_jump) * shape.stretch
    n = max(int(np.ceil(length / sample)) + 1, 1)
    t = np.arange(n) * sample
    if length <= 0:
        s = np.ones(n)
    else:
        s = np.interp(t_jump + t / shape.stretch, t_grid, s_grid)
        s = np.maximum(s, shape.jump)
    s[-1] = 1.0
    positions = start + s[:, None] * (goal - start)
    forces = force + s[:, None] * (force_goal - force)
    return positions, forces


def plan_move(
    target: ArrayLike,
    mean_force: float = 200.0,
    start: ArrayLike | None = None,
    objective: str | float = 'air',
    structure: str = 'rig.yaml',
    tolerance: float = 0.4e-3,
    force_tolerance: float = 3.0,
    grid: dict | None = None,
    loop: MoveLoop | None = None,
) -> Plan:
    """Plan the move from ``start`` (default: 0) to the position demand ``target`` [m] at
    ``mean_force`` [N] for ``objective`` (:data:`OBJECTIVES` or a weight), with the
    controller's bands B [m] and Bf [N] (module docstring).

    Returns
    -------
    Plan
        The best member of the family, with the move's bounds and the full plant's
        prediction (``predicted``: ``supply_air_kg``, ``arrival_s``, ``final_error_m``).

    Raises
    ------
    ValueError
        An unknown objective; a start or target the controller cannot hold (out of
        reach, beyond a limit, unstable), or a path through an unstable shape; no member
        of the family that arrives within the limits (the message says what came closest).
    """
    weight = _weight(objective)
    loop = loop or MoveLoop(structure, start, mean_force, tolerance, force_tolerance)
    target = np.asarray(target, dtype=float)
    if target.shape != loop.start.shape:
        raise ValueError(
            f'the target needs {loop.start.size} coordinates ({", ".join(loop.names)}), '
            f'got {target.size}'
        )
    end = held_states(loop.statics, loop.transforms, target, loop.force)
    _check_path(loop, target)
    bounds = move_bounds(
        loop.statics, loop.transforms, loop.start_states, target, loop.force, tolerance,
        force_tolerance,
    )  # fmt: skip
    pace = valve_pace(held_states(loop.statics, loop.transforms, loop.start, loop.force), end,
                      loop.params)  # fmt: skip
    if grid is not None:
        shapes = _shapes(grid)
    elif weight is None:
        shapes = _shapes(GRIDS[objective])
    else:
        shapes = list(dict.fromkeys(_shapes(GRIDS['air']) + _shapes(GRIDS['time'])))

    def cost_of(run: LoopRun) -> float:
        if not run.arrived or not _inside(run, loop, END_MARGIN):
            return np.inf
        if weight is None:
            return run.supply_air if objective == 'air' else run.arrival
        return run.supply_air / bounds.least_air + weight * run.arrival / bounds.quickest

    tried = []  # (cost, index, rows, run) of every member of the grid
    for i, shape in enumerate(shapes):
        rows = plan_rows(loop.start, target, loop.force, shape, pace, tolerance,
                         force_tolerance, loop.sample)  # fmt: skip
        run = loop.run(*rows, target)
        tried.append((cost_of(run), i, rows, run))
    run = None
    for c, i, rows, _ in sorted(tried, key=lambda x: x[:2]):  # the best that holds longer
        if not np.isfinite(c):
            break
        run = loop.run(*rows, target, tail=VERIFY_TAIL)
        if run.arrived and _inside(run, loop, END_MARGIN):
            break
        run = None
    if run is None:
        closest = min((t[3] for t in tried), key=lambda r: r.worst_error)
        raise ValueError(
            f'no plan of the family arrives within B = {tolerance * 1e3:g} mm and the '
            f'limits ({len(shapes)} tried; the closest ends {closest.worst_error * 1e3:.3f} mm '
            f'off{": " + closest.problem if closest.problem else ""})'
        )
    n = rows[0].shape[0]
    return Plan(
        np.arange(n) * loop.sample, rows[0], rows[1], loop.names,
        objective if weight is None else f'{weight:g}', structure, loop.start.copy(),
        loop.force.copy(), target,
        mean_force, tolerance, force_tolerance, shapes[i], bounds,
        {'supply_air_kg': run.supply_air, 'arrival_s': run.arrival,
         'final_error_m': run.final_error.tolist()},
    )  # fmt: skip


def _inside(run: LoopRun, loop: MoveLoop, margin: float) -> bool:
    """The run's last sample within ``margin`` of each band."""
    virtual = run.log.muscle_force[-1] @ loop.transforms.Q.T
    c = loop.config
    return bool(
        np.all(np.abs(run.final_error) <= margin * c.position_tolerance)
        and np.all(np.abs(virtual - loop.force) <= margin * c.force_tolerance)
    )


def _weight(objective) -> float | None:
    if isinstance(objective, str):
        if objective in OBJECTIVES:
            return None
        try:
            objective = float(objective)
        except ValueError:
            raise ValueError(
                f'objective must be one of {OBJECTIVES} or a weight >= 0, got {objective!r}'
            ) from None
    w = float(objective)
    if not (np.isfinite(w) and w >= 0):
        raise ValueError(f'the weight of the time must be finite and >= 0, got {objective!r}')
    return w


def _shapes(grid: dict) -> list[PlanShape]:
    out = []
    for jump, stretch, under, force_under in product(
        grid['jump'], grid['stretch'], grid['undershoot'], grid['force_undershoot']
    ):
        if jump == 1.0 and stretch != grid['stretch'][0]:
            continue  # a step has no rest to stretch
        out.append(PlanShape(jump, stretch, under, force_under))
    return out


#: Interior points of the straight path where the held shape must be stable.
PATH_CHECKS = 9


def _check_path(loop: MoveLoop, target: np.ndarray) -> None:
    """The structure stable, reachable and within its limits at :data:`PATH_CHECKS` points
    along the path (held_states checks each: positive tangent stiffness, thesis 3.3).
    """
    for s in np.linspace(0.0, 1.0, PATH_CHECKS + 2)[1:-1]:
        try:
            held_states(loop.statics, loop.transforms, loop.start + s * (target - loop.start),
                        loop.force)  # fmt: skip
        except ValueError as exc:
            raise ValueError(f'the straight path passes a shape it cannot hold: {exc}') from None
