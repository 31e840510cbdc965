"""Closed-loop scenarios of thesis 6.6 and 7.2, offline: controller core + plant in lockstep.

``tensegrity-scenario NAME [--json] [--plots DIR] [--duration S] [--noise V] [--seed N]``
(:mod:`tensegrity_control.cli.scenario_cli`).
Every 10 ms sample: the plant's sensors (quantised, as the DAQ would report them), the
force lookup, the controller's :class:`~tensegrity_control.law.supervisor.Supervisor` (so
every hold of the rig's controller applies offline too: a stale sensor stream, missing or
invalid forces) and its control step, the valve command held over the next sample for at
most the plant's command watchdog (50 ms), as the DAQ does.

Metrics per scenario (:mod:`tensegrity_control.analysis.response_metrics`, the same as
``tensegrity-plot`` computes from a bag): per DOF the steady-state error, the force error,
a limit-cycle verdict, and for sines the phase lag and amplitude ratio of each demanded DOF
(fitted after the first period).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tensegrity_control.analysis.response_metrics import response_metrics
from tensegrity_control.demand.pose_demand import PoseDemand
from tensegrity_control.demand.waveforms import waveform
from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings, BandChange
from tensegrity_control.law.multi_axis import ControllerConfig, workspace_feedback
from tensegrity_control.law.supervisor import (
    ForceSample,
    SensorSample,
    Supervisor,
    SupervisorSettings,
)
from tensegrity_control.law.transforms import Transforms
from tensegrity_control.offline.compiled_loop import run_compiled
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.force_estimation import ForceEstimator
from tensegrity_pneumatics.force_table import default_table
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_pneumatics.sensor_model import SensorModel
from tensegrity_tools.rig.limits import COMMAND_LATENCY, COMMAND_WATCHDOG, SAMPLE_PERIOD

__all__ = [
    'Scenario',
    'SCENARIOS',
    'run_scenario',
    'run_pose_demand',
    'ScenarioResult',
    'ScenarioError',
]


class ScenarioError(RuntimeError):
    """A scenario run that cannot go on (the model left its valid range)."""


@dataclass(frozen=True)
class Scenario:
    """A demand: per DOF (kind, amplitude [m], period [s]) after ``delay``; force [N]; B."""

    name: str
    waves: tuple[tuple[str, float, float], ...]
    force: float
    tolerance: float
    force_tolerance: float = 3.0
    delay: float = 3.0
    duration: float = 15.0
    structure: str = 'rig.yaml'


def _per_dof(kind, amp, period, dof):
    w = [('constant', 0.0, period)] * 3
    w[dof] = (kind, amp, period)
    return tuple(w)


def _mixed(name, kind, period, duration=15.0):
    """6.6.6: 14 / 12 / 10 mm in bend / shear / twist at once, 150 N, B = 0.4 mm."""
    waves = tuple((kind, amp, period) for amp in (0.014, 0.012, 0.010))
    return Scenario(name, waves, 150.0, 0.4e-3, duration=duration)


SCENARIOS = {
    'square10-b02': Scenario('square10-b02', _per_dof('square', 0.010, 3.0, 0), 200.0, 0.2e-3),
    'square10-b04': Scenario('square10-b04', _per_dof('square', 0.010, 3.0, 0), 200.0, 0.4e-3),
    'square10-shear-b04': Scenario(
        'square10-shear-b04', _per_dof('square', 0.010, 3.0, 1), 200.0, 0.4e-3
    ),
    'square10-twist-b04': Scenario(
        'square10-twist-b04', _per_dof('square', 0.010, 3.0, 2), 200.0, 0.4e-3
    ),
    'sine10': Scenario('sine10', _per_dof('sine', 0.010, 3.0, 0), 200.0, 0.4e-3),
    'square40': Scenario(
        'square40', _per_dof('square', 0.040, 10.0, 0), 100.0, 0.4e-3, duration=23.0
    ),
    'sine40': Scenario('sine40', _per_dof('sine', 0.040, 10.0, 0), 100.0, 0.4e-3, duration=23.0),
    # Mixed demands (6.6.6): the thesis restates a period whenever it changes one, and
    # 6.6.6 carries over only the tolerances, so 10 s (as 6.6.4-6.6.5) is the reading the
    # text supports; 3 s cannot be met with Table 6.2's valves (README "Results").
    'mixed-square': _mixed('mixed-square', 'square', 10.0, duration=23.0),
    'mixed-sine': _mixed('mixed-sine', 'sine', 10.0, duration=23.0),
    # The same at a 3 s period: beyond the valves' capacity (about 1 g of air to move in
    # 1.5 s through a choked supply valve of at most ~5e-4 kg/s), kept to show it.
    'mixed-square-3s': _mixed('mixed-square-3s', 'square', 3.0),
    'mixed-sine-3s': _mixed('mixed-sine-3s', 'sine', 3.0),
    'onecell-square10-b02': Scenario(
        'onecell-square10-b02',
        _per_dof('square', 0.010, 3.0, 0),
        200.0,
        0.2e-3,
        structure='rig_one_cell.yaml',
    ),
    # The thesis example (three cells, muscles in the middle one) at rig scale.
    'example-square10-b04': Scenario(
        'example-square10-b04',
        _per_dof('square', 0.010, 3.0, 0),
        200.0,
        0.4e-3,
        structure='rig_three_cell.yaml',
    ),
    'example-sine10': Scenario(
        'example-sine10',
        _per_dof('sine', 0.010, 3.0, 0),
        200.0,
        0.4e-3,
        structure='rig_three_cell.yaml',
    ),
}


@dataclass
class ScenarioResult:
    """The signals of one scenario run, one row per 10 ms sample, and its metrics."""

    scenario: Scenario
    t: np.ndarray
    demand: np.ndarray  # (n, d) [m]
    feedback: np.ndarray  # (n, d) [m]
    force: np.ndarray  # (n,) mean muscle force [N]
    pressure: np.ndarray  # (n, a) gauge [Pa]
    muscle_force: np.ndarray  # (n, a) [N]
    displacement: np.ndarray  # (n, a) [m]
    u: np.ndarray  # (n, a) valve commands applied
    hold_reason: list[str] = field(default_factory=list)  # per sample: '' = controlling
    metrics: dict = field(default_factory=dict)
    final_positions: np.ndarray | None = None  # (n_nodes, 3) the plant's nodes at the end [m]
    command_latency: float = 0.0  # [s] each command reached the valves after its sample
    # The bands in force per sample and channel (an adaptive run's change; else constant)
    position_tolerance: np.ndarray | None = None  # (n, a) [m]
    force_tolerance: np.ndarray | None = None  # (n, a) [N]
    band_changes: list[BandChange] = field(default_factory=list)  # an adaptive run's
    adaptive: bool = False  # the bands adapted (AdaptiveSettings given)
    dof_names: tuple[str, ...] = ()  # the controlled coordinates (the structure's)
    transforms: Transforms | None = None  # the controller's P, C, Q, D
    # (n,) air drawn from the supply by each sample's end [kg]
    supply_air: np.ndarray | None = None

    def plot(self, out: str | Path) -> list[Path]:
        """Write ``<name>_response.png`` and ``<name>_muscles.png`` into the folder ``out``
        (made if needed); returns their paths.
        """
        import matplotlib

        matplotlib.use('Agg')
        import matplotlib.pyplot as plt

        from tensegrity_control.offline.run_figures import (
            muscles_figure,
            response_figure,
            run_title,
        )

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        sc = self.scenario
        name = sc.name if sc.structure == Scenario.structure else f'{sc.name} on {sc.structure}'
        title = run_title(name, sc.tolerance, sc.force_tolerance, sc.force)
        paths = [out / f'{sc.name}_response.png', out / f'{sc.name}_muscles.png']
        names = self.dof_names or None
        fig = response_figure(
            self.t, self.demand, self.feedback, self.force, sc.force, title, names
        )
        fig.savefig(paths[0], dpi=100)
        muscles_figure(self.t, self.muscle_force, self.pressure, self.displacement, title).savefig(
            paths[1], dpi=100
        )
        plt.close('all')
        return paths


def _demand(sc: Scenario, t: np.ndarray, names: tuple[str, ...]) -> np.ndarray:
    """The scenario's waves on the controller's ``names`` DOFs: the scenario's first wave
    on the first DOF, and so on; DOFs beyond its waves held at 0.

    Raises
    ------
    ValueError
        If the scenario moves a DOF the structure's controller does not have.
    """
    waves = list(sc.waves)
    extra = [k for k, (kind, amp, _) in enumerate(waves[len(names) :], len(names)) if amp]
    if extra:
        raise ValueError(
            f'{sc.name} moves DOF {extra[0]} ({sc.waves[extra[0]][0]} of '
            f'{sc.waves[extra[0]][1] * 1e3:g} mm) but the controller of {sc.structure} holds '
            f'{len(names)} coordinates ({", ".join(names)}): choose a scenario on those'
        )
    waves = waves[: len(names)] + [('constant', 0.0, 1.0)] * (len(names) - len(waves))
    cols = []
    for kind, amp, period in waves:
        if kind == 'constant':
            cols.append(np.zeros_like(t))
        else:
            cols.append(waveform(kind, t, amplitude=amp, period=period, delay=sc.delay))
    return np.stack(cols, axis=1)


def controller_of(plant: Plant) -> tuple[Transforms, tuple[str, ...]]:
    """The transforms and DOF names a structure's controller runs (its file's ``control``,
    or derived: :func:`~tensegrity_control.analysis.kinematic_transforms.structure_transforms`).
    """
    from tensegrity_control.analysis.kinematic_transforms import structure_transforms

    return structure_transforms(ActuatedStatics(plant))


def run_scenario(
    sc: Scenario,
    duration: float | None = None,
    dt: float = PlantConfig.dt,
    plant_config: PlantConfig | None = None,
    noise_voltage: float = 0.0,
    seed: int = 0,
    sensor_dropout: tuple[float, float] | None = None,
    transforms: Transforms | None = None,
    compiled: bool = True,
    command_latency: float = COMMAND_LATENCY,
    adaptive: AdaptiveSettings | None = None,
    demands: tuple[np.ndarray, np.ndarray] | None = None,
) -> ScenarioResult:
    """Run one scenario offline and compute its metrics.

    ``plant_config`` replaces the default plant settings (then ``dt`` is its own);
    ``noise_voltage`` adds Gaussian noise [V] to every sensor voltage (seeded), for studies
    of the model's sensitivity; ``sensor_dropout = (start, end)`` [s] delivers no sensor
    sample to the controller in that window (a stalled DAQ or link), whose holds the
    result's ``hold_reason`` records; ``transforms`` replaces the thesis's P, C, Q, D (e.g.
    :func:`tensegrity_control.analysis.kinematic_transforms.kinematic_transforms`).
    ``command_latency`` [s] is how long after its sample each command reaches the valves
    (the previous valves hold until then), as the graph's DAQ writes on arrival; 0 is the
    loop without latency, ``SAMPLE_PERIOD`` the one-sample delay of a DAQ that writes at
    the next sample. ``adaptive`` adapts the dead bands from the scenario's
    (:mod:`tensegrity_control.law.adaptive_dead_band`; the supervised loop runs it).
    ``demands`` = (positions (n, d) [m], virtual forces (n, f) [N]), one row per sample of
    the run, replaces the scenario's waves and force (a plan's playback: its delay and the
    plan's rows, :class:`~tensegrity_control.demand.plan_signal.PlanSignal`).

    With ``compiled`` (default) a run without a dropout goes through the compiled loop
    (:mod:`tensegrity_control.offline.compiled_loop`: the same kernels, 10-20 times faster), and
    falls back to the supervised loop from the start at the first sample the supervisor
    would hold; ``compiled=False`` always runs the supervised loop.
    """
    if not (0.0 <= command_latency <= SAMPLE_PERIOD):
        raise ValueError(f'command_latency must be in [0, {SAMPLE_PERIOD:g}] s')
    T = duration or sc.duration
    n = int(round(T / SAMPLE_PERIOD))
    t = np.arange(n) * SAMPLE_PERIOD
    plant, sensors, estimator = _loop_parts(sc, dt, plant_config, noise_voltage, seed)
    if transforms is None:
        transforms, names = controller_of(plant)
    else:
        names = _names_for(transforms, plant)
    if demands is None:
        demand = _demand(sc, t, names)
        forces = np.tile(transforms.force_demand(sc.force), (n, 1))
    else:
        demand, forces = (np.asarray(x, dtype=float) for x in demands)
        if demand.shape != (n, len(names)) or forces.shape != (n, transforms.num_forces):
            raise ValueError(
                f'demands for {n} samples of {len(names)} positions and '
                f'{transforms.num_forces} forces, got {demand.shape} and {forces.shape}'
            )
    cfg = ControllerConfig(
        position_tolerance=sc.tolerance,
        force_tolerance=sc.force_tolerance,
        transforms=transforms,
    )
    r = None
    fast = compiled and sensor_dropout is None and adaptive is None
    if fast and not demand_problem(cfg, demand, forces):
        log, stop = run_compiled(
            plant,
            sensors,
            estimator,
            cfg,
            demand,
            forces,
            SAMPLE_PERIOD,
            command_latency,
        )
        if stop < 0:
            r = ScenarioResult(
                sc, t, demand, log.feedback, log.force, log.pressure, log.muscle_force,
                log.displacement, log.u, [''] * n,
            )  # fmt: skip
            r.supply_air = log.supply_air
    if r is None:
        plant, sensors, estimator = _loop_parts(sc, dt, plant_config, noise_voltage, seed)
        settings = SupervisorSettings(cfg, sample_period=SAMPLE_PERIOD, adaptive=adaptive)
        r = _supervised(
            sc, t, demand, forces, settings, plant, sensors, estimator, sensor_dropout,
            command_latency,
        )  # fmt: skip
    if r.position_tolerance is None:
        r.position_tolerance = np.full(r.u.shape, sc.tolerance)
        r.force_tolerance = np.full(r.u.shape, sc.force_tolerance)
    r.final_positions = plant.X.copy()
    r.command_latency = command_latency
    r.adaptive = adaptive is not None
    r.dof_names, r.transforms = names, transforms
    r.metrics = metrics(r)
    return r


def _names_for(transforms: Transforms, plant: Plant) -> tuple[str, ...]:
    """DOF names for caller-given transforms: the structure's, if the same number."""
    spec = plant.model.structure.actuation.control
    names = spec.names or spec.coordinates
    if len(names) == transforms.num_dofs:
        return tuple(names)
    from tensegrity_control.analysis.response_metrics import dof_names

    return dof_names(transforms.num_dofs)


def demand_problem(cfg: ControllerConfig, demand: np.ndarray, forces: np.ndarray) -> str:
    """The supervisor's objection to any of the run's demands ('' if none): position rows
    ``demand`` (n, d) [m] with the virtual ``forces`` [N], one row for all or one per row.
    """
    check = Supervisor(SupervisorSettings(cfg, sample_period=SAMPLE_PERIOD)).demand_problem
    forces = np.broadcast_to(
        np.asarray(forces, dtype=float), (demand.shape[0], cfg.transforms.num_forces)
    )
    for row in np.unique(np.hstack([demand, forces]), axis=0):
        problem = check(row[: demand.shape[1]], row[demand.shape[1] :])
        if problem:
            return problem
    return ''


def _loop_parts(
    sc: Scenario,
    dt: float,
    plant_config: PlantConfig | None,
    noise_voltage: float,
    seed: int,
) -> tuple[Plant, SensorModel, ForceEstimator]:
    return loop_parts(sc.structure, plant_config or PlantConfig(dt=dt), noise_voltage, seed)


def loop_parts(
    structure: str,
    plant_config: PlantConfig | None = None,
    noise_voltage: float = 0.0,
    seed: int = 0,
) -> tuple[Plant, SensorModel, ForceEstimator]:
    """A fresh plant of ``structure`` (a path or a packaged name) at rest, its sensors
    (``noise_voltage`` [V], seeded) and the force lookup: the offline loop's parts.
    """
    plant = Plant(Structure.load(resolve_structure(structure)), plant_config or PlantConfig())
    a = plant.num_muscles
    sensors = SensorModel(a, noise_voltage, seed)
    estimator = ForceEstimator(default_table(), np.full(a, plant.cfg.muscle_zero_length))
    return plant, sensors, estimator


def _supervised(
    sc: Scenario,
    t: np.ndarray,
    demand: np.ndarray,
    forces: np.ndarray,
    settings: SupervisorSettings,
    plant: Plant,
    sensors: SensorModel,
    estimator: ForceEstimator,
    sensor_dropout: tuple[float, float] | None,
    command_latency: float,
) -> ScenarioResult:
    """The loop through the controller node's Supervisor, one sample at a time."""
    n, a = t.size, plant.num_muscles
    supervisor = Supervisor(settings)
    transforms = settings.config.transforms
    bands = np.empty((n, a)), np.empty((n, a))
    fb = np.zeros((n, transforms.num_dofs))
    force = np.zeros(n)
    pressure = np.zeros((n, a))
    mforce = np.zeros((n, a))
    disp = np.zeros((n, a))
    u_log = np.zeros((n, a), dtype=np.int8)
    air = np.zeros(n)
    holds = [''] * n
    u, u_time = np.zeros(a, dtype=np.int8), -np.inf
    held = np.zeros(a, dtype=np.int8)  # the valves as each sample finds them
    for i in range(n):
        now = int(round(t[i] * 1e9))
        _, p, d, status = sensors.measure(plant.gauge_pressure(), plant.displacement())
        f, flags, problems = estimator.estimate(p, d)
        if problems:  # the node would hold every valve; offline, the run is over
            raise ScenarioError(
                f'{sc.name}: at t = {t[i]:.2f} s the simulated rig left the '
                f'sensors\' range ({"; ".join(problems)})'
            )
        changed = (
            i == 0 or (demand[i] != demand[i - 1]).any() or (forces[i] != forces[i - 1]).any()
        )
        if changed:  # a new demand, as a node gets one
            supervisor.on_demand(demand[i], forces[i])
        delivered = sensor_dropout is None or not (sensor_dropout[0] <= t[i] < sensor_dropout[1])
        commands = [supervisor.on_tick(now)]
        if delivered:
            commands += [
                supervisor.on_sensors(SensorSample(now, d, p, status), now),
                supervisor.on_forces(ForceSample(now, f, flags), now),
            ]
        for command in commands:
            if command is not None:
                u, u_time, holds[i] = command.u, t[i], command.hold_reason
        bands[0][i], bands[1][i] = _bands_in_force(supervisor)
        applied = u if t[i] - u_time <= COMMAND_WATCHDOG else np.zeros(a, dtype=np.int8)
        dc, fd = workspace_feedback(transforms, d, f)  # as the law computes them
        fb[i], force[i], pressure[i], mforce[i], disp[i], u_log[i] = dc, fd[0], p, f, d, applied
        plant.advance_switching(held, applied, command_latency, SAMPLE_PERIOD)
        held = applied
        air[i] = plant.supplied_air
    r = ScenarioResult(sc, t, demand, fb, force, pressure, mforce, disp, u_log, holds)
    r.supply_air = air
    r.position_tolerance, r.force_tolerance = bands
    r.band_changes = list(supervisor.bands.changes) if supervisor.bands is not None else []
    return r


def _bands_in_force(supervisor: Supervisor) -> tuple[np.ndarray | float, np.ndarray | float]:
    """The position and force bands the supervisor's next step uses (per channel)."""
    if supervisor.bands is not None:
        return supervisor.bands.position_tolerances, supervisor.bands.force_tolerances
    c = supervisor.config
    return c.position_tolerance, c.force_tolerance


def metrics(r: ScenarioResult) -> dict:
    """The run's metrics (:func:`tensegrity_control.analysis.response_metrics.response_metrics`);
    sines are fitted after their first period.
    """
    sc = r.scenario
    sine_periods = [period for kind, _, period in sc.waves if kind == 'sine']
    out: dict = {
        'scenario': sc.name,
        'tolerance_mm': sc.tolerance * 1e3,
        'force_demand_N': sc.force,
    }
    out.update(
        response_metrics(
            r.t,
            r.demand,
            r.feedback,
            r.force,
            sc.force,
            r.u,
            period=sine_periods[0] if sine_periods else None,
            fit_after=sc.delay + (sine_periods[0] if sine_periods else 0.0),
            names=r.dof_names or None,
        )
    )
    if r.supply_air is not None and r.supply_air.size:
        out['supply_air_g'] = float(r.supply_air[-1]) * 1e3
    if r.adaptive:
        out['adaptive'] = {
            'final_tolerance_mm': (r.position_tolerance[-1] * 1e3).round(4).tolist(),
            'final_force_tolerance_N': r.force_tolerance[-1].round(3).tolist(),
            'widenings': sum(c.cycle is not None for c in r.band_changes),
            'narrowings': sum(c.cycle is None for c in r.band_changes),
        }
    return out


def run_pose_demand(
    statics: ActuatedStatics,
    demand: PoseDemand,
    transforms: Transforms,
    tolerance: float = 0.3e-3,
    duration: float = 8.0,
):
    """The demand held by the dead-band controller on the simulated rig, offline
    (:func:`run_scenario`: steps at 0.5 s, dead band
    ``tolerance`` [m]) with ``transforms`` (those ``demand`` was made for); returns the
    run and the top plate's pose at its end [m, rad].
    """
    waves = tuple(('step', float(v), 1.0) for v in demand.position)
    sc = Scenario('pose', waves, float(demand.force[0]), tolerance, delay=0.5, duration=duration)
    run = run_scenario(sc, transforms=transforms)
    return run, statics.pose(run.final_positions)
