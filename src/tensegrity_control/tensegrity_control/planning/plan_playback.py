"""A plan played offline, and a played move's measures (the same offline and on a graph).

:func:`play_offline` runs a plan file through the offline scenario's loop
(:func:`~tensegrity_control.offline.scenario.run_scenario` with the plan's demands: its
start held for ``settle`` seconds, then its rows, then its last row for ``after``
seconds), as the demand generator plays it to the graph. :func:`move_measures` gives a
move's supply air, arrival and final error from the per-sample records of a run: the
scenario's, or the messages of the nodes (the plant's ``plant/air``, the controller's
feedback), so the two compare one to one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tensegrity_control.offline.scenario import Scenario, ScenarioResult, run_scenario
from tensegrity_control.planning.move_loop import arrival_index
from tensegrity_control.planning.plan_file import PlanFile
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_tools.rig.limits import SAMPLE_PERIOD

__all__ = ['MoveMeasures', 'play_offline', 'move_measures']

#: The start held before a plan [s], and the run after its last row [s].
SETTLE, AFTER = 3.0, 3.0


@dataclass(frozen=True)
class MoveMeasures:
    """A played move, from the plan's first row (SI)."""

    supply_air: float  # [kg]
    arrival: float  # [s] (inf: not arrived)
    final_error: np.ndarray  # per position [m]


def play_offline(
    plan: PlanFile,
    settle: float = SETTLE,
    after: float = AFTER,
    plant_config: PlantConfig | None = None,
) -> tuple[ScenarioResult, MoveMeasures]:
    """Run ``plan`` offline on its structure (module docstring): the result and the move's
    measures. Raises ValueError for a plan its structure's controller cannot play.
    """
    if abs(plan.sample_period - SAMPLE_PERIOD) > 1e-12:
        raise ValueError(
            f'the plan is sampled at {plan.sample_period:g} s; the loop at {SAMPLE_PERIOD:g} s'
        )
    h = plan.header
    signal = plan.signal(settle)
    n = int(round((signal.duration + after) / SAMPLE_PERIOD))
    rows = [signal.at(k * SAMPLE_PERIOD) for k in range(n)]
    demands = (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]))
    sc = Scenario(
        f'plan ({h.get("objective", "?")})', (), float(h['mean_force_N']),
        float(h.get('tolerance_m', 0.4e-3)), float(h.get('force_tolerance_N', 3.0)),
        delay=settle, duration=n * SAMPLE_PERIOD, structure=str(h.get('structure', 'rig.yaml')),
    )  # fmt: skip
    r = run_scenario(sc, plant_config=plant_config, demands=demands)
    start = int(round(settle / SAMPLE_PERIOD))
    virtual = r.muscle_force @ r.transforms.Q.T
    measures = move_measures(
        r.supply_air, r.feedback, virtual, start, _target(plan), plan.start_force,
        sc.tolerance, sc.force_tolerance,
    )  # fmt: skip
    return r, measures


def move_measures(
    supply_air: np.ndarray,
    feedback: np.ndarray,
    virtual_force: np.ndarray,
    start: int,
    target: np.ndarray,
    force: np.ndarray,
    tolerance: float,
    force_tolerance: float,
) -> MoveMeasures:
    """A move's measures from per-sample records (one row per sample): the supply air
    drawn by each sample's end [kg], the position feedback [m], the virtual forces [N];
    the move starts at sample ``start`` (``supply_air[start - 1]`` is the air before it).
    """
    air = float(supply_air[-1] - (supply_air[start - 1] if start > 0 else 0.0))
    i = arrival_index(
        feedback[start:], virtual_force[start:], target, force, tolerance, force_tolerance
    )
    arrival = np.inf if i is None else i * SAMPLE_PERIOD
    return MoveMeasures(air, arrival, feedback[-1] - np.asarray(target))


def _target(plan: PlanFile) -> np.ndarray:
    """The end shape's position demand (the header's; else the last row)."""
    t = plan.header.get('target_m')
    return np.asarray(t, dtype=float) if t is not None else plan.position[-1]
