"""The closed loop on the full plant, settled at a move's start, from which plans run.

:class:`MoveLoop` settles the offline scenario's loop (:mod:`tensegrity_control.offline`:
the plant, its sensors, the force lookup and the controller, in the compiled loop) at the
start demands, keeps the plant's state, and runs each candidate's demands from there
(:meth:`MoveLoop.run`: about 10 ms of CPU for 4 s of the rig). A run is judged as a
move's measurement is (:func:`arrival_index`): it has arrived when every channel stays in
its band to the end of the run and the valves rest over its last half second, and it must
stay within every limit at every sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_control.law.multi_axis import ControllerConfig
from tensegrity_control.offline.compiled_loop import LoopLog, run_compiled
from tensegrity_control.offline.scenario import controller_of, demand_problem, loop_parts
from tensegrity_control.planning.move_bounds import MuscleStates
from tensegrity_pneumatics import muscle
from tensegrity_pneumatics.kinematics import MIN_MUSCLE_FORCE, ActuatedStatics
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_tools.rig.limits import COMMAND_LATENCY, SAMPLE_PERIOD

__all__ = ['MoveLoop', 'LoopRun', 'arrival_index', 'limit_problem']

#: The valves must rest over this last part of a run [s]: no limit cycle.
REST_TIME = 0.5


@dataclass
class LoopRun:
    """One candidate's run from the settled start (SI; times from the move's start)."""

    supply_air: float  # [kg]
    arrival: float  # [s] (inf: not arrived)
    final_error: np.ndarray  # per position [m]
    problem: str  # '' or what kept it from arriving (a limit, a hold, no rest)
    log: LoopLog | None

    @property
    def arrived(self) -> bool:
        """Arrived, within every limit, the valves at rest at the end."""
        return np.isfinite(self.arrival) and not self.problem

    @property
    def worst_error(self) -> float:
        """The largest final position error [m]."""
        return float(np.abs(self.final_error).max())


def arrival_index(
    position: np.ndarray,
    force: np.ndarray,
    target: ArrayLike,
    mean: ArrayLike,
    tolerance: float,
    force_tolerance: float,
) -> int | None:
    """The first sample from which every position (rows of ``position``) stays within
    ``tolerance`` of ``target`` and every virtual force within ``force_tolerance`` of
    ``mean``; None if the last sample is outside.
    """
    inside = np.all(np.abs(position - np.asarray(target)) <= tolerance, axis=1)
    inside &= np.all(
        np.abs(np.atleast_2d(force.T).T - np.asarray(mean)) <= force_tolerance, axis=1
    )
    outside = np.flatnonzero(~inside)
    if outside.size and outside[-1] == inside.size - 1:
        return None
    return int(outside[-1] + 1) if outside.size else 0


def limit_problem(log: LoopLog, statics: ActuatedStatics, start: int = 0) -> str:
    """The first sample of ``log`` (a loop's log or a scenario's result: the same records)
    from sample ``start`` on past a limit, said in a line ('' if none): gauge pressure
    above the limit, a muscle beyond its stroke, pulling below 20 N or above the limit.
    """
    f = log.muscle_force[start:]
    checks = (
        (log.pressure[start:] > statics.pressure_limit + 1.0, 'pressure above the limit'),
        (np.abs(log.displacement[start:]) > statics.stroke, 'beyond the stroke'),
        (f > statics.force_limit, 'force above the limit'),
        (f < MIN_MUSCLE_FORCE, f'force below {MIN_MUSCLE_FORCE:g} N'),
    )
    for bad, what in checks:
        if bad.any():
            i, j = np.argwhere(bad)[0]
            return f'muscle {j} {what} at {(start + i) * SAMPLE_PERIOD:.2f} s'
    return ''


class MoveLoop:
    """The offline closed loop of ``structure`` settled at the ``start`` position demand [m]
    (default: 0) and ``mean_force`` [N], with the bands B [m] and Bf [N].

    Raises
    ------
    ValueError
        A start the controller refuses, or one it does not settle at (the supervisor would
        hold on the way: a sensor out of range).
    """

    def __init__(
        self,
        structure: str = 'rig.yaml',
        start: ArrayLike | None = None,
        mean_force: float = 200.0,
        tolerance: float = 0.4e-3,
        force_tolerance: float = 3.0,
        settle: float = 3.0,
        horizon: float = 1.5,
        plant_config: PlantConfig | None = None,
        command_latency: float = COMMAND_LATENCY,
    ):
        self.structure = structure
        self.plant, self.sensors, self.estimator = loop_parts(structure, plant_config)
        self.transforms, self.names = controller_of(self.plant)
        d = self.transforms.num_dofs
        self.start = np.zeros(d) if start is None else np.asarray(start, dtype=float)
        if self.start.shape != (d,):
            raise ValueError(f'the start needs {d} coordinates ({", ".join(self.names)})')
        self.force = self.transforms.force_demand(mean_force)
        self.config = ControllerConfig(
            position_tolerance=tolerance, force_tolerance=force_tolerance,
            transforms=self.transforms,
        )  # fmt: skip
        problem = demand_problem(self.config, self.start[None, :], self.force)
        if problem:
            raise ValueError(f'the start demand: {problem}')
        self.statics = ActuatedStatics(self.plant)
        self.params = self.plant.cfg.pneumatics
        self.sample, self.latency = SAMPLE_PERIOD, command_latency
        self.horizon = int(round(horizon / SAMPLE_PERIOD))
        n = int(round(settle / SAMPLE_PERIOD))
        _, stop = self._loop(np.tile(self.start, (n, 1)), np.tile(self.force, (n, 1)))
        if stop >= 0:
            raise ValueError(f'the loop does not settle at the start (a hold at sample {stop})')
        self.snapshot = self.plant.snapshot()
        self.air0 = self.plant.supplied_air
        L = self.plant.length.copy()
        self.start_states = MuscleStates(
            self.plant.pressure.copy(), L, muscle.volume(L, self.params.muscle)
        )

    def _loop(self, positions: np.ndarray, forces: np.ndarray) -> tuple[LoopLog, int]:
        return run_compiled(
            self.plant, self.sensors, self.estimator, self.config, positions, forces,
            self.sample, self.latency,
        )  # fmt: skip

    def run(
        self, positions: np.ndarray, forces: np.ndarray, target: ArrayLike, tail: float = 1.0
    ) -> LoopRun:
        """Run the demand rows from the settled start, then the last row held for ``tail``
        [s] (at least to the loop's ``horizon``), judged against the move's ``target`` [m]
        and the start's mean force.
        """
        self.plant.restore(self.snapshot)
        n = max(self.horizon, positions.shape[0] + int(round(max(tail, REST_TIME) / self.sample)))
        pos = np.vstack([positions, np.tile(positions[-1], (n - positions.shape[0], 1))])
        frc = np.vstack([forces, np.tile(forces[-1], (n - forces.shape[0], 1))])
        if demand_problem(self.config, pos, frc[-1]):
            return LoopRun(np.inf, np.inf, np.full(pos.shape[1], np.inf), 'refused', None)
        log, stop = self._loop(pos, frc)
        air = self.plant.supplied_air - self.air0
        target = np.asarray(target, dtype=float)
        if stop >= 0:
            return LoopRun(air, np.inf, log.feedback[stop - 1] - target, 'a hold', log)
        virtual = log.muscle_force @ self.transforms.Q.T
        i = arrival_index(
            log.feedback, virtual, target, self.force, self.config.position_tolerance,
            self.config.force_tolerance,
        )  # fmt: skip
        problem = limit_problem(log, self.statics)
        rest = int(round(REST_TIME / self.sample))
        if not problem and np.any(log.u[-rest:]):
            problem = 'the valves still switch at the end (a limit cycle)'
        arrival = np.inf if i is None else i * self.sample
        return LoopRun(air, arrival, log.feedback[-1] - target, problem, log)
