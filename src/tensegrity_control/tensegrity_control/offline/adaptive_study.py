"""The adaptive dead band against fixed ones, on plants it does not know (thesis 8.2).

``tensegrity-scenario square10-b04 --adaptive-study N [--out DIR]`` (and
``bench/adaptive_dead_band.py``) draws ``N`` plants (seeded) across

- the force demand, 100-400 N;
- the node masses, x0.5-2 (log-uniform);
- Coulomb joint friction, 0-20 N;
- the valves' areas, x0.7-1.3;
- the muscles' damping, x0.5-2 (log-uniform);
- sensor noise, 0-2 mV;

and runs each with every fixed B of :data:`FIXED_BANDS` and with the adaptive bands
(:mod:`tensegrity_control.law.adaptive_dead_band`, starting from :func:`adaptive_start`:
the describing-function rule's recommended B for the nominal rig's bend axis at 200 N
with the loop's dead time, as ``tensegrity-stability --structure rig.yaml`` prints it;
the adaptation knows nothing of each case's plant), on the scenario's demand (the 10 mm
bend square wave of 3 s period, ``square10-b04``, by default) for :data:`DURATION`. Each
run is judged on its last :data:`JUDGED` seconds, after the adaptation has had its time:

- ``cycle``: the run ends in a limit cycle of the dead-band loops (in its last period,
  :data:`END`); ``bursts``: any in the judged part (the adaptive controller's included,
  that it detected and stopped). A limit cycle is one relay's output, recomputed from
  the logged feedback and the bands in force (``G(C e)``, ``Gf(D e_f)``), reversing at
  least :data:`CYCLE_REVERSALS` times (two periods) in the settled part of a demand segment
  (:func:`~tensegrity_control.analysis.relay_simulation.detect_limit_cycle`, one relay at a
  time: the overshoot of one relay and a correction of another are not a cycle);
  independent of the adaptation's own online detector;
- ``valves``: the scenarios' verdict on the valve commands ``u = sign(uc + ud)``, which
  also counts the two relays taking turns while a slow approach (near the pressure limit,
  with friction) has not settled;
- the steady-state error of the demanded DOF (the bend, for ``square10-b04``).

The oracle of a case is the fixed B of least error whose loops do not cycle anywhere in
the judged part.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_tools.case_runner import Progress, run_cases

__all__ = [
    'adaptive_start',
    'FIXED_BANDS',
    'PlantCase',
    'draw_cases',
    'run_study',
    'summarise',
    'write_study',
]

#: The fixed position dead bands each case also runs with [m].
FIXED_BANDS = (0.2e-3, 0.3e-3, 0.4e-3, 0.5e-3, 0.6e-3, 0.8e-3)


def adaptive_start(structure: str = 'rig.yaml', force: float = 200.0) -> float:
    """The adaptive bands' start [m]: the recommended B (criterion 0.7, the loop's dead
    time) of the structure's bend axis identified at ``force``, within the bounds.
    """
    from tensegrity_control.analysis.axis_identification import identify_structure_axis

    axis = identify_structure_axis(structure, 0, force)
    return AdaptiveSettings().position_start(axis.report(None, axis.delay).recommended_tolerance)


#: The run's length, the part of its end that is judged, and its final period, in which a
#: cycle is one the run ends in [s].
DURATION, JUDGED, END = 60.0, 12.0, 3.0
#: Reversals of one relay in the settled part of a segment that make a limit cycle.
CYCLE_REVERSALS = 4


@dataclass(frozen=True)
class PlantCase:
    """One plant of the study (the factors scale the nominal rig's)."""

    index: int
    force: float  # [N]
    node_mass_scale: float
    friction: float  # [N]
    valve_area_scale: float
    damping_scale: float
    noise: float  # [V]

    def plant(self) -> PlantConfig:
        """The plant settings of this case."""
        base = PlantConfig()
        pp = base.pneumatics
        valve = replace(
            pp.valve,
            supply_area=pp.valve.supply_area * self.valve_area_scale,
            discharge_area=pp.valve.discharge_area * self.valve_area_scale,
        )
        return replace(
            base,
            pneumatics=replace(pp, valve=valve),
            node_mass_scale=self.node_mass_scale,
            friction_coulomb=self.friction,
            muscle_damping=base.muscle_damping * self.damping_scale,
        )


def draw_cases(n: int, seed: int = 0) -> list[PlantCase]:
    """``n`` plants drawn across the ranges of the module (seeded)."""
    if n < 1:
        raise ValueError(f'need at least one case, got {n}')
    rng = np.random.default_rng(seed)

    def log_uniform(lo: float, hi: float) -> float:
        return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))

    return [
        PlantCase(
            i,
            force=float(rng.uniform(100.0, 400.0)),
            node_mass_scale=log_uniform(0.5, 2.0),
            friction=float(rng.uniform(0.0, 20.0)),
            valve_area_scale=float(rng.uniform(0.7, 1.3)),
            damping_scale=log_uniform(0.5, 2.0),
            noise=float(rng.uniform(0.0, 2.0e-3)),
        )
        for i in range(n)
    ]


def _run(args) -> dict:
    """One run (in a worker): a case with a fixed band (metres) or adaptive (None)."""
    from tensegrity_control.analysis.relay_simulation import detect_limit_cycle
    from tensegrity_control.analysis.response_metrics import response_metrics
    from tensegrity_control.offline.scenario import SCENARIOS, ScenarioError, run_scenario

    case, band, seed, start, name = args
    start = start if band is None else band
    sc = replace(SCENARIOS[name], force=case.force, tolerance=start, duration=DURATION)
    adaptive = AdaptiveSettings() if band is None else None
    row = {'case': case.index, 'B_mm': 'adaptive' if band is None else band * 1e3}
    try:
        r = run_scenario(
            sc, plant_config=case.plant(), noise_voltage=case.noise, seed=seed, adaptive=adaptive
        )
    except ScenarioError as exc:
        return {**row, 'error': str(exc)}
    judged = r.t >= DURATION - JUDGED
    t, dem, fb, u = r.t[judged], r.demand[judged], r.feedback[judged], r.u[judged]
    m = response_metrics(t, dem, fb, r.force[judged], case.force, u)
    relays = _relay_outputs(r, case.force)[judged]
    end = t >= DURATION - END

    def cycles(rows: np.ndarray) -> bool:
        return any(
            detect_limit_cycle(t[rows], col, dem[rows], 0.6, CYCLE_REVERSALS).limit_cycle
            for col in relays[rows].T
        )

    moving = next((i for i, (kind, *_) in enumerate(sc.waves) if kind != 'constant'), 0)
    row.update(
        error_mm=list(m['steady_state_error_mm'].values())[moving],
        force_error_N=m['force_error_N'],
        limit_cycle=cycles(end),
        cycle_bursts=cycles(np.ones(t.size, bool)),
        valve_switching=bool(detect_limit_cycle(t, u, dem, settle_fraction=0.6).limit_cycle),
        final_B_mm=float(r.position_tolerance[-1].max() * 1e3),
        final_Bf_N=float(r.force_tolerance[-1].max()),
        band_changes=len(r.band_changes),
        changes_per_settle=_changes_per_settle(r),
    )
    return row


def _relay_outputs(r, force_demand: float) -> np.ndarray:
    """(n, 2a): ``G(C e)`` and ``Gf(D e_f)`` per sample, from the logged feedback and the
    bands in force (eq. 4.2; the rig's transforms, as the scenario's).
    """
    from tensegrity_control.law.dead_band import relay
    from tensegrity_control.law.transforms import rig_transforms

    t = rig_transforms()
    ea = (r.demand - r.feedback) @ t.C.T
    efa = (force_demand - r.muscle_force @ t.Q.T) @ t.D.T
    return np.hstack([relay(ea, r.position_tolerance), relay(efa, r.force_tolerance)])


def _changes_per_settle(r) -> int:
    """The most changes of one position band within one constant-demand segment."""
    edges = np.concatenate(
        [[0.0], r.t[1:][np.any(np.diff(r.demand, axis=0) != 0, axis=1)], [np.inf]]
    )
    most = 0
    for channel in range(r.u.shape[1]):
        times = [c.time for c in r.band_changes if c.loop == 'position' and c.channel == channel]
        if times:
            most = max(most, int(np.bincount(np.searchsorted(edges, times, side='right')).max()))
    return most


def run_study(
    cases: list[PlantCase],
    workers: int | None = None,
    seed: int = 0,
    progress: bool | Progress = True,
    scenario_name: str = 'square10-b04',
    scheduler: str | None = None,
) -> list[dict]:
    """Every case with every fixed band and adaptive, the demand of scenario
    ``scenario_name``, on ``workers`` local processes or a Dask cluster (``scheduler``,
    :func:`tensegrity_tools.case_runner.run_cases`): one row per case (:func:`summarise`).
    """
    from tensegrity_control.offline.scenario import SCENARIOS

    start = adaptive_start(SCENARIOS[scenario_name].structure)
    jobs = [
        (c, b, seed + c.index, start, scenario_name) for c in cases for b in (*FIXED_BANDS, None)
    ]
    runs = run_cases(_run, jobs, workers, scheduler, progress, desc='adaptive study')
    return [summarise(c, [r for r in runs if r['case'] == c.index]) for c in cases]


def summarise(case: PlantCase, runs: list[dict]) -> dict:
    """One case's row: its plant, each run's error and verdict, the oracle."""
    row = {
        'case': case.index,
        'force_N': round(case.force, 1),
        'node_mass_x': round(case.node_mass_scale, 3),
        'friction_N': round(case.friction, 2),
        'valve_area_x': round(case.valve_area_scale, 3),
        'damping_x': round(case.damping_scale, 3),
        'noise_mV': round(case.noise * 1e3, 3),
    }
    stable = []
    for r in runs:
        key = 'adaptive' if r['B_mm'] == 'adaptive' else f"B{r['B_mm']:.1f}"
        if 'error' in r:
            row[f'{key}_failed'] = r['error']
            continue
        row[f'{key}_error_mm'] = r['error_mm']
        row[f'{key}_cycle'] = r['limit_cycle']
        row[f'{key}_bursts'] = r['cycle_bursts']
        row[f'{key}_valves'] = r['valve_switching']
        if key == 'adaptive':
            for k in ('final_B_mm', 'final_Bf_N', 'band_changes', 'changes_per_settle'):
                row[k] = r[k]
        elif not r['cycle_bursts']:
            stable.append((r['error_mm'], r['B_mm']))
    if stable:
        row['oracle_error_mm'], row['oracle_B_mm'] = min(stable)
    return row


def study_summary(rows: list[dict]) -> dict:
    """The study's figures: limit cycles per controller, errors against the oracle."""
    keys = [f'B{b * 1e3:.1f}' for b in FIXED_BANDS] + ['adaptive']
    out: dict = {'cases': len(rows)}
    for k in keys:
        done = [r for r in rows if f'{k}_cycle' in r]
        out[f'{k}_cycles'] = sum(r[f'{k}_cycle'] for r in done)
        out[f'{k}_cycle_bursts'] = sum(r[f'{k}_bursts'] for r in done)
        out[f'{k}_valve_switching'] = sum(r[f'{k}_valves'] for r in done)
        out[f'{k}_mean_error_mm'] = float(np.mean([r[f'{k}_error_mm'] for r in done]))
    judged = [r for r in rows if 'oracle_error_mm' in r and 'adaptive_error_mm' in r]
    excess = np.array([r['adaptive_error_mm'] - r['oracle_error_mm'] for r in judged])
    out['cases_with_oracle'] = len(judged)
    out['adaptive_within_0.05mm_of_oracle'] = int(np.count_nonzero(excess <= 0.05))
    out['adaptive_excess_over_oracle_mm_p50_p90_max'] = (
        [round(float(np.percentile(excess, q)), 4) for q in (50, 90, 100)] if excess.size else []
    )
    out['max_changes_per_settle'] = max((r.get('changes_per_settle', 0) for r in rows), default=0)
    return out


def write_study(rows: list[dict], out: Path) -> list[Path]:
    """``adaptive_study.csv``, ``.json`` (rows and summary) and ``.png`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    paths = [out / f'adaptive_study.{ext}' for ext in ('csv', 'json', 'png')]
    with open(paths[0], 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)
    paths[1].write_text(json.dumps({'summary': study_summary(rows), 'rows': rows}, indent=1))
    _figure(rows, paths[2])
    return paths


def _figure(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    rows = sorted(rows, key=lambda r: r.get('oracle_B_mm', np.inf))
    x = np.arange(len(rows))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for key, style in (('B0.2', 'C3'), ('B0.4', 'C1'), ('B0.6', 'C2'), ('adaptive', 'C0')):
        err = [r.get(f'{key}_error_mm', np.nan) for r in rows]
        ends = np.array([r.get(f'{key}_cycle', False) for r in rows], bool)
        bursts = np.array([r.get(f'{key}_bursts', False) for r in rows], bool) & ~ends
        label = 'adaptive' if key == 'adaptive' else f'fixed B = {key[1:]} mm'
        top.plot(x, err, '.-' if key == 'adaptive' else '.', color=style, label=label, lw=0.8)
        top.plot(x[ends], np.array(err)[ends], 'x', color=style, ms=8)
        top.plot(x[bursts], np.array(err)[bursts], 'o', mfc='none', color=style, ms=8)
    top.plot(
        x, [r.get('oracle_error_mm', np.nan) for r in rows], 'k_', label='oracle (best fixed B)'
    )
    top.set(
        ylabel='steady-state error of the demanded DOF [mm]',
        title=f'x: ends in a limit cycle (last {END:g} s); o: a cycle in the last {JUDGED:g} s',
    )
    top.legend(fontsize=8, ncol=3)
    bottom.plot(
        x,
        [r.get('final_B_mm', np.nan) for r in rows],
        '.-',
        color='C0',
        label='adaptive B at the end',
    )
    bottom.plot(x, [r.get('oracle_B_mm', np.nan) for r in rows], 'k_', label="oracle's B")
    bottom.set(xlabel='case (sorted by the oracle\'s B)', ylabel='B [mm]')
    bottom.legend(fontsize=8)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
