"""Moves on the simulated rig, closed loop, against their physical limits (thesis 8.2).

Each move starts settled (the demands held from rest for ``settle`` seconds) and changes
the position demand once, by a step or a linear ramp; the loop is the offline scenario's
(:func:`~tensegrity_control.offline.scenario.run_scenario`: the full plant, sensors, force
lookup and controller). Measured per run, from the move's start:

- the supply air [kg], from the plant's valve flows;
- the arrival time [s]: from then on every channel stays in its band (each position within
  B of its end demand, the virtual forces within Bf;
  :func:`~tensegrity_control.planning.plan_playback.move_measures`);
- the final error of each position [m].

:func:`study_move` sets them beside :func:`~tensegrity_control.planning.move_bounds.move_bounds`
from the run's own start state (its sensors at the move's start).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tensegrity_control.offline.scenario import (
    SAMPLE_PERIOD,
    Scenario,
    ScenarioResult,
    controller_of,
    run_scenario,
)
from tensegrity_control.planning.move_bounds import MoveBounds, MuscleStates, move_bounds
from tensegrity_control.planning.plan_playback import move_measures
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics import muscle
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.plant import Plant

__all__ = ['Move', 'MOVES', 'MoveRun', 'run_move', 'start_states', 'study_move']


@dataclass(frozen=True)
class Move:
    """A move of the position demands from 0 to ``end`` [m] at a mean muscle force [N]."""

    name: str
    end: tuple[float, ...]
    force: float = 200.0
    tolerance: float = 0.4e-3  # B [m]
    force_tolerance: float = 3.0  # Bf [N]
    structure: str = 'rig.yaml'
    settle: float = 3.0  # [s] held at 0 before the move
    after: float = 4.0  # [s] run after the move's start


#: The issue's five moves on the rig (bend, shear, twist in its coordinates, [m]).
MOVES = {
    m.name: m
    for m in (
        Move('bend10', (0.010, 0.0, 0.0)),
        Move('shear10', (0.0, 0.010, 0.0)),
        Move('twist10', (0.0, 0.0, 0.010)),
        Move('mixed', (0.008, -0.006, 0.005)),
        Move('bend10-300N', (0.010, 0.0, 0.0), force=300.0),
    )
}


@dataclass
class MoveRun:
    """One closed-loop run of a move (SI; times from the move's start)."""

    method: str
    supply_air: float  # [kg]
    arrival: float  # [s] (inf: never settled in the run)
    final_error: np.ndarray  # per position [m]
    result: ScenarioResult


def _scenario(move: Move, kind: str, duration: float) -> Scenario:
    waves = tuple((kind, amp, duration) if amp else ('constant', 0.0, 1.0) for amp in move.end)
    return Scenario(
        f'{move.name}-{kind}', waves, move.force, move.tolerance, move.force_tolerance,
        delay=move.settle, duration=move.settle + move.after, structure=move.structure,
    )  # fmt: skip


def run_move(move: Move, method: str = 'step', ramp_time: float = 1.0) -> MoveRun:
    """Run ``move`` closed loop with a ``'step'`` or a ``'ramp'`` over ``ramp_time`` [s]."""
    if method not in ('step', 'ramp'):
        raise ValueError(f"method must be 'step' or 'ramp', got {method!r}")
    r = run_scenario(_scenario(move, method, ramp_time))
    start = int(round(move.settle / SAMPLE_PERIOD))
    m = move_measures(
        r.supply_air, r.feedback, r.muscle_force @ r.transforms.Q.T, start,
        np.asarray(move.end, dtype=float), r.transforms.force_demand(move.force),
        move.tolerance, move.force_tolerance,
    )  # fmt: skip
    label = method if method == 'step' else f'ramp {ramp_time:g} s'
    return MoveRun(label, m.supply_air, m.arrival, m.final_error, r)


def start_states(r: ScenarioResult, start: int, plant: Plant) -> MuscleStates:
    """The muscles' states as the sensors read them at sample ``start``."""
    pp = plant.cfg.pneumatics
    L = plant.cfg.muscle_zero_length - r.displacement[start]
    return MuscleStates(
        r.pressure[start] + pp.atmospheric_pressure, L, muscle.volume(L, pp.muscle)
    )


def study_move(move: Move, ramp_times=(0.5, 1.0)) -> tuple[MoveBounds, list[MoveRun]]:
    """The step and the ramps of ``move``, and its bounds from the runs' start state."""
    runs = [run_move(move, 'step')] + [run_move(move, 'ramp', t) for t in ramp_times]
    plant = Plant(Structure.load(resolve_structure(move.structure)))
    statics = ActuatedStatics(plant)
    transforms, _ = controller_of(plant)
    start = start_states(runs[0].result, int(round(move.settle / SAMPLE_PERIOD)), plant)
    bounds = move_bounds(
        statics, transforms, start, move.end, transforms.force_demand(move.force),
        move.tolerance, move.force_tolerance,
    )  # fmt: skip
    return bounds, runs
