"""Parameter sweeps of a scenario on every core: a table and a figure.

``tensegrity-scenario NAME --sweep B_mm=0.1:0.6:0.1 force_N=100:200:50`` runs the grid
(every combination) in a process pool with a progress bar (tqdm), or on a Dask cluster
(``--scheduler local`` or ``--scheduler tcp://HOST:PORT``:
:mod:`tensegrity_tools.case_runner`). It writes
``sweep.csv`` and ``sweep.json`` (one row per case: the parameters and the metrics) and
``sweep.png`` (the steady-state bend error against the first parameter, one line per value
of the second, limit cycles marked).

Beside each case's simulation, the describing function's prediction for it: the moving DOF
is identified on the case's plant as the simplified system of 4.4.1
(:mod:`tensegrity_control.analysis.axis_identification`) and the criterion (4.13) evaluated
at the case's B, in the thesis's form and with the loop's dead time (half a sample, the
case's command latency and the valves' lag). The rows carry ``df_criterion``,
``df_min_B_mm`` and their ``_delayed`` counterparts; the figure rings the cases the delayed
criterion (>= 1) says may cycle and, against ``B_mm``, draws each series' smallest stable B
of both forms. With Coulomb friction the coast sticks and there is no linear axis: those
rows carry ``df_error`` instead.

Sweepable (names carry their units, as on the command line):

- ``B_mm``: the position dead band;
- ``Bf_N``: the force dead band;
- ``force_N``: the force demand;
- ``friction_N``: Coulomb joint friction;
- ``damping_Nsm``: muscle damping;
- ``noise_mV``: sensor noise;
- ``latency_ms``: how long after its sample each command reaches the valves (default 2,
  the default graph's; 10 is a DAQ that writes at the next sample).
"""

from __future__ import annotations

import csv
import itertools
import json
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_tools.case_runner import Progress, run_cases
from tensegrity_tools.rig.limits import COMMAND_LATENCY, SAMPLE_PERIOD

__all__ = [
    'SWEEPABLE',
    'CaseBase',
    'parse_sweep',
    'run_sweep',
    'write_sweep',
    'sweep_figure',
    'parameter_label',
    'metric_label',
]

#: Sweepable name -> what it sets (documented in the module).
SWEEPABLE = ('B_mm', 'Bf_N', 'force_N', 'friction_N', 'damping_Nsm', 'noise_mV', 'latency_ms')


def parse_sweep(specs: Sequence[str]) -> dict[str, list[float]]:
    """``['B_mm=0.1:0.6:0.1', 'force_N=100,200']`` -> the values of each parameter.

    Raises
    ------
    ValueError
        For an unknown name, a malformed range, or a range of no value.
    """
    grid = {}
    for spec in specs:
        name, _, text = spec.partition('=')
        if name not in SWEEPABLE:
            raise ValueError(f'cannot sweep {name!r}: choose from {SWEEPABLE}')
        try:
            if ':' in text:
                start, stop, step = (float(x) for x in text.split(':'))
                if step <= 0:
                    raise ValueError('the step must be > 0')
                values = np.arange(start, stop + step / 2, step).round(12).tolist()
            else:
                values = [float(x) for x in text.split(',')]
        except ValueError as exc:
            raise ValueError(
                f'{spec}: expected NAME=START:STOP:STEP or NAME=A,B,C ({exc})'
            ) from exc
        if not values:
            raise ValueError(f'{spec}: no values')
        grid[name] = values
    return grid


@dataclass(frozen=True)
class CaseBase:
    """What every case of a sweep starts from (the scenario CLI's other options): the
    plant (``--params``, ``--friction``), the sensor noise [V] (``--noise``) and its seed.
    A swept parameter overrides its part of it; ``adaptive`` (``--adaptive``) adapts the
    bands of every case from its B and Bf.
    """

    plant: PlantConfig = field(default_factory=PlantConfig)
    noise_voltage: float = 0.0
    seed: int = 0
    command_latency: float = COMMAND_LATENCY
    adaptive: bool = False  # every case with the adaptive dead bands (from its B)
    structure: str | None = None  # every case on this structure (--structure)


def _case(args) -> dict:
    """One case (in a worker process): the scenario with these values, its metrics."""
    from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings
    from tensegrity_control.offline.scenario import SCENARIOS, ScenarioError, run_scenario

    name, values, duration, *rest = args
    base = rest[0] if rest else CaseBase()
    sc = SCENARIOS[name]
    if base.structure:
        sc = replace(sc, structure=base.structure)
    plant = base.plant
    noise, latency = base.noise_voltage, base.command_latency
    for key, v in values.items():
        if key == 'B_mm':
            sc = replace(sc, tolerance=v * 1e-3)
        elif key == 'Bf_N':
            sc = replace(sc, force_tolerance=v)
        elif key == 'force_N':
            sc = replace(sc, force=v)
        elif key == 'friction_N':
            plant = replace(plant, friction_coulomb=v)
        elif key == 'damping_Nsm':
            plant = replace(plant, muscle_damping=v)
        elif key == 'latency_ms':
            latency = v * 1e-3
        else:
            noise = v * 1e-3
    try:
        m = run_scenario(
            sc,
            duration,
            plant_config=plant,
            noise_voltage=noise,
            seed=base.seed,
            command_latency=latency,
            adaptive=AdaptiveSettings() if base.adaptive else None,
        ).metrics
    except ScenarioError as exc:
        return {**values, 'error': str(exc)}
    row = dict(values)
    for dof, e in m.get('steady_state_error_mm', {}).items():
        row[f'{dof}_error_mm'] = e
    for dof, s in (m.get('sine') or {}).items():
        row[f'{dof}_ratio'] = s['amplitude_ratio']
        row[f'{dof}_lag_s'] = s['phase_lag_s']
    row['force_error_N'] = m['force_error_N']
    row['limit_cycle'] = m['limit_cycle']
    if 'adaptive' in m:
        row['final_B_mm'] = max(m['adaptive']['final_tolerance_mm'])
        row['widenings'] = m['adaptive']['widenings']
    return {**row, **_prediction(sc, plant, latency)}


#: Identified axes of this worker process, by (structure, DOF, force, plant settings):
#: the identification does not depend on the dead band, the swept parameter most often.
_AXES: dict = {}


def _prediction(sc, plant_config, latency: float) -> dict:
    """The describing function's verdict for scenario ``sc`` on ``plant_config``, each
    command ``latency`` [s] after its sample.
    """
    from tensegrity_control.analysis.axis_identification import (
        identify_structure_axis,
        loop_delay,
    )

    if plant_config.friction_coulomb > 0:  # the coast sticks: no linear axis to identify
        return {'df_error': 'Coulomb friction: the axis of 4.4.1 is linear'}
    dof = next((i for i, (kind, *_) in enumerate(sc.waves) if kind != 'constant'), 0)
    key = (sc.structure, dof, sc.force, repr(plant_config))
    try:
        if key not in _AXES:
            _AXES[key] = identify_structure_axis(sc.structure, dof, sc.force, plant_config)
    except ValueError as exc:
        return {'df_error': str(exc)}
    axis = _AXES[key]
    delay = loop_delay(SAMPLE_PERIOD, plant_config.pneumatics.valve.response_time, latency)
    thesis, delayed = axis.report(sc.tolerance), axis.report(sc.tolerance, delay)
    return {
        'df_criterion': thesis.criterion,
        'df_min_B_mm': thesis.minimum_tolerance * 1e3,
        'df_criterion_delayed': delayed.criterion,
        'df_min_B_delayed_mm': delayed.minimum_tolerance * 1e3,
    }


def run_sweep(
    name: str,
    grid: dict[str, list[float]],
    duration: float | None = None,
    workers: int | None = None,
    progress: bool | Progress = True,
    base: CaseBase | None = None,
    scheduler: str | None = None,
) -> list[dict]:
    """Every combination of ``grid`` for scenario ``name``, each case from ``base``
    (default: the nominal plant, no noise) with its swept values, on ``workers`` local
    processes or a Dask cluster (``scheduler``: ``'local'`` or an address;
    :func:`tensegrity_tools.case_runner.run_cases`).
    """
    keys = list(grid)
    cases = [dict(zip(keys, combo)) for combo in itertools.product(*grid.values())]
    jobs = [(name, c, duration, base or CaseBase()) for c in cases]
    return run_cases(_case, jobs, workers, scheduler, progress, desc=f'{name} sweep')


def write_sweep(rows: list[dict], out: Path, grid: dict[str, list[float]]) -> list[Path]:
    """``sweep.csv``, ``sweep.json`` and ``sweep.png`` in ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    columns = list(dict.fromkeys(k for r in rows for k in r))
    with open(out / 'sweep.csv', 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        w.writerows(rows)
    (out / 'sweep.json').write_text(json.dumps(rows, indent=1))
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig = sweep_figure(rows, grid)
    fig.savefig(out / 'sweep.png', dpi=100)
    plt.close(fig)
    return [out / 'sweep.csv', out / 'sweep.json', out / 'sweep.png']


#: Axis labels, in words and units, of the sweepable parameters.
PARAMETER_LABELS = {
    'B_mm': ('position dead band B', 'mm'),
    'Bf_N': ('force dead band Bf', 'N'),
    'force_N': ('force demand', 'N'),
    'friction_N': ('Coulomb joint friction', 'N'),
    'damping_Nsm': ('muscle damping', 'N s/m'),
    'noise_mV': ('sensor noise', 'mV'),
    'latency_ms': ('command latency', 'ms'),
}
#: Marker shapes of the series, in turn.
SERIES_MARKERS = ('o', 's', '^', 'D', 'v', 'P')


def parameter_label(key: str) -> str:
    """``'B_mm'`` -> ``'position dead band B [mm]'`` (an unknown key as it is)."""
    words, unit = PARAMETER_LABELS.get(key, (key, ''))
    return f'{words} [{unit}]' if unit else words


def metric_label(metric: str) -> str:
    """``'bend_error_mm'`` -> ``'steady-state bend error [mm]'``, ``'force_error_N'`` ->
    ``'steady-state force error [N]'``, ``'bend_ratio'`` -> ``'bend amplitude ratio'``.
    """
    for suffix, unit in (('_error_mm', 'mm'), ('_error_N', 'N')):
        if metric.endswith(suffix):
            return f'steady-state {metric[: -len(suffix)]} error [{unit}]'
    if metric.endswith('_ratio'):
        return f'{metric[: -len("_ratio")]} amplitude ratio'
    return metric


def sweep_figure(rows: list[dict], grid: dict[str, list[float]]):
    """The sweep's metric against its first parameter, a series per value of the second:
    each series its own marker and a small sideways offset (so that equal values do not
    hide each other), a simulated limit cycle an x over the point, the describing
    function's predicted cycle a ring round it; legends to the right of the data.
    Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt

    keys = list(grid)
    x_key, series_key = keys[0], (keys[1] if len(keys) > 1 else None)
    metric = next((k for k in rows[0] if k.endswith('_error_mm')), None) if rows else None
    metric = metric or next((k for k in rows[0] if k.endswith('_ratio')), 'force_error_N')
    values = grid[series_key] if series_key else [None]
    xs_all = np.asarray(grid[x_key], dtype=float)
    step = np.min(np.diff(np.unique(xs_all))) if np.unique(xs_all).size > 1 else 1.0
    fig, ax = plt.subplots(figsize=(10, 4.8))
    for k, value in enumerate(values):
        sel = [r for r in rows if series_key is None or r[series_key] == value]
        sel = [r for r in sel if metric in r]
        dodge = 0.08 * step * (k - 0.5 * (len(values) - 1))
        xs, ys = [r[x_key] + dodge for r in sel], [r[metric] for r in sel]
        label = _series_label(series_key, value) if series_key else metric_label(metric)
        marker = SERIES_MARKERS[k % len(SERIES_MARKERS)]
        (line,) = ax.plot(xs, ys, marker=marker, ms=5, label=label)
        colour = line.get_color()
        cyc = [(r[x_key] + dodge, r[metric]) for r in sel if r.get('limit_cycle')]
        if cyc:
            ax.plot(*zip(*cyc), 'x', color=colour, ms=10, mew=1.8, zorder=4)
        predicted = [
            (r[x_key] + dodge, r[metric]) for r in sel if r.get('df_criterion_delayed', 0) >= 1
        ]
        if predicted:
            ax.plot(*zip(*predicted), 'o', mfc='none', color=colour, ms=14, mew=1.0, zorder=3)
        if x_key == 'B_mm' and sel and 'df_min_B_mm' in sel[0]:
            ax.axvline(sel[0]['df_min_B_mm'], color=colour, ls=':', lw=1)
            ax.axvline(sel[0]['df_min_B_delayed_mm'], color=colour, ls='--', lw=1)
    ax.set(
        xlabel=parameter_label(x_key),
        ylabel=metric_label(metric),
        title=f'{_words(metric_label(metric))} against the {_words(parameter_label(x_key))}',
    )
    series = ax.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8)
    ax.add_artist(series)
    _prediction_legend(ax, x_key == 'B_mm')
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _words(label: str) -> str:
    """A label without its ``[unit]``."""
    return label.split(' [')[0]


def _series_label(key: str, value: float) -> str:
    words, unit = PARAMETER_LABELS.get(key, (key, ''))
    return f'{words} = {value:g} {unit}'.rstrip()


def _prediction_legend(ax, lines: bool) -> None:
    """What the marks mean, in a second legend below the series' (both off the data)."""
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], ls='none', marker='x', color='k', ms=8, mew=1.8,
               label='limit cycle (simulated)'),
        Line2D([], [], ls='none', marker='o', mfc='none', color='k', ms=12,
               label='limit cycle predicted:\ncriterion (4.13) with the dead time >= 1'),
    ]  # fmt: skip
    if lines:
        handles += [
            Line2D([], [], ls=':', color='k', label='smallest stable B, thesis form (4.13)'),
            Line2D([], [], ls='--', color='k', label='smallest stable B, with the dead time'),
        ]
    ax.legend(handles=handles, loc='lower left', bbox_to_anchor=(1.01, 0.0), borderaxespad=0.0,
              fontsize=8)  # fmt: skip
