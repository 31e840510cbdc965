"""``tensegrity-scenario``: a closed-loop scenario offline, or a sweep of one.

``tensegrity-scenario NAME [--json] [--plots DIR] [--duration S] [--noise V] [--seed N]
[--friction N] [--latency MS] [--params FILE] [--structure FILE] [--adaptive]
[--sweep NAME=START:STOP:STEP ... [--workers N] [--scheduler ADDRESS] [--out DIR]]
[--adaptive-study N [--workers N] [--scheduler ADDRESS] [--out DIR]]``.
The scenarios and their metrics: :mod:`tensegrity_control.offline.scenario`; the sweep:
:mod:`tensegrity_control.offline.sweep`; ``--adaptive`` adapts the dead bands from the
scenario's (:mod:`tensegrity_control.law.adaptive_dead_band`); ``--adaptive-study N`` runs
the scenario's demand on N drawn plants, adaptive against fixed bands
(:mod:`tensegrity_control.offline.adaptive_study`). ``tensegrity-scenario --plan FILE``
plays a plan file (``tensegrity-plan``) instead
(:func:`tensegrity_control.planning.plan_playback.play_offline`).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Sequence

from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings
from tensegrity_control.offline import scenario
from tensegrity_control.offline.scenario import SCENARIOS, ScenarioError, run_scenario
from tensegrity_control.offline.sweep import CaseBase, parse_sweep, run_sweep, write_sweep
from tensegrity_pneumatics.plant_config import PlantConfig, plant_config_from_file
from tensegrity_tools.rig.limits import COMMAND_LATENCY, SAMPLE_PERIOD

__all__ = ['main']


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-scenario',
        description=scenario.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('name', nargs='?', choices=sorted(SCENARIOS))
    p.add_argument(
        '--plan',
        type=Path,
        metavar='FILE',
        help='play a plan file (tensegrity-plan) instead of a scenario: its start for 3 s, '
        'its rows, its last row for 3 s; prints the move\'s air, arrival and final error',
    )
    p.add_argument('--json', action='store_true')
    p.add_argument('--plots', type=Path)
    p.add_argument('--duration', type=float)
    p.add_argument(
        '--noise',
        type=float,
        default=0.0,
        help='sensor noise, standard deviation [V] (1 mV = 25 um of displacement, 100 Pa)',
    )
    p.add_argument('--seed', type=int, default=0)
    p.add_argument(
        '--latency',
        type=float,
        default=COMMAND_LATENCY * 1e3,
        metavar='MS',
        help='each command reaches the valves this long after its sample [ms] (default: the '
        "default graph's, 2; 0: none; 10: a DAQ that writes at the next sample)",
    )
    p.add_argument(
        '--friction',
        type=float,
        default=0.0,
        metavar='N',
        help="joint friction along each muscle's travel, Coulomb [N] (plant.py; 0: off)",
    )
    p.add_argument(
        '--params',
        type=Path,
        metavar='FILE',
        help='plant parameter file (tensegrity-twin --fit writes one)',
    )
    p.add_argument(
        '--structure',
        metavar='FILE',
        help="run the scenario on this structure (a path or a packaged name) with its "
        "controller: the transforms its file states or those derived from it (the "
        "scenario's first wave on its first coordinate, and so on); default: the scenario's",
    )
    p.add_argument(
        '--sweep',
        nargs='+',
        metavar='NAME=START:STOP:STEP',
        help='run the grid of these parameters on every core (tensegrity_control.offline.sweep: '
        'B_mm, Bf_N, force_N, friction_N, damping_Nsm, noise_mV, latency_ms); writes '
        'sweep.csv/json/png',
    )
    p.add_argument(
        '--adaptive',
        action='store_true',
        help='adapt the dead bands from the scenario\'s (widen on a limit cycle, narrow once '
        'settled); with --sweep, every case',
    )
    p.add_argument(
        '--adaptive-study',
        type=int,
        metavar='N',
        help='N drawn plants (seeded by --seed), each with fixed bands 0.2-0.8 mm and '
        'adaptive; writes adaptive_study.csv/json/png',
    )
    p.add_argument('--workers', type=int, help='sweep processes (default: every core)')
    p.add_argument(
        '--scheduler',
        metavar='ADDRESS',
        help="--sweep, --adaptive-study on Dask: 'local' (a LocalCluster of --workers), "
        'tcp://HOST:PORT or a scheduler file (an existing cluster); default: a local '
        'process pool',
    )
    p.add_argument('--out', type=Path, help='sweep output folder (default: sweep; adaptive_study)')
    args = p.parse_args(argv)
    if args.noise < 0:
        p.error('--noise must be >= 0')
    if args.friction < 0:
        p.error('--friction must be >= 0')
    if not 0 <= args.latency <= SAMPLE_PERIOD * 1e3:
        p.error(f'--latency must be in [0, {SAMPLE_PERIOD * 1e3:g}] ms')
    try:
        config = plant_config_from_file(args.params) if args.params else PlantConfig()
    except ValueError as exc:
        p.error(str(exc))
    if args.friction:
        config = replace(config, friction_coulomb=args.friction)
    if args.plan is not None:
        return _plan(p, args, config)
    if args.name is None:
        p.error('give a scenario NAME, or --plan FILE')
    if args.adaptive_study is not None:
        return _adaptive_study(p, args)
    if args.sweep:
        return _sweep(p, args, config)
    for option in ('workers', 'out', 'scheduler'):
        if getattr(args, option) is not None:
            p.error(f'--{option} applies to --sweep and --adaptive-study only')
    sc = SCENARIOS[args.name]
    if args.structure:
        sc = replace(sc, structure=args.structure)
    try:
        r = run_scenario(
            sc,
            args.duration,
            plant_config=config,
            noise_voltage=args.noise,
            seed=args.seed,
            command_latency=args.latency * 1e-3,
            adaptive=AdaptiveSettings() if args.adaptive else None,
        )
    except ScenarioError as exc:
        print(f'tensegrity-scenario: {exc}', file=sys.stderr)
        return 1
    except (ValueError, OSError) as exc:  # the structure, its controller, the demand
        print(f'tensegrity-scenario: {exc}', file=sys.stderr)
        return 2
    if args.plots:
        r.plot(args.plots)
    print(
        json.dumps(r.metrics, indent=2)
        if args.json
        else '\n'.join(f'{k}: {v}' for k, v in r.metrics.items())
    )
    return 0


def _plan(p: argparse.ArgumentParser, args, config: PlantConfig) -> int:
    """``--plan FILE``: the plan offline on its own structure and bands."""
    from tensegrity_control.planning.plan_file import read_plan
    from tensegrity_control.planning.plan_playback import play_offline

    for option in (
        'name',
        'sweep',
        'adaptive_study',
        'structure',
        'duration',
        'adaptive',
        'noise',
    ):
        if getattr(args, option):
            p.error(f'--plan plays the plan on its own structure: drop {option}')
    try:
        r, m = play_offline(read_plan(args.plan), plant_config=config)
    except ScenarioError as exc:
        print(f'tensegrity-scenario: {exc}', file=sys.stderr)
        return 1
    except (ValueError, OSError) as exc:
        print(f'tensegrity-scenario: {exc}', file=sys.stderr)
        return 2
    if args.plots:
        r.plot(args.plots)
    # (The scenario's response metrics read a demand as steps or sines; a plan is neither.)
    out = {k: r.metrics[k] for k in ('scenario', 'tolerance_mm', 'force_demand_N')}
    out['move'] = {
        'supply_air_mg': m.supply_air * 1e6,
        'arrival_s': m.arrival if m.arrival != float('inf') else None,
        'final_error_mm': [round(float(e) * 1e3, 4) for e in m.final_error],
    }
    print(
        json.dumps(out, indent=2) if args.json else '\n'.join(f'{k}: {v}' for k, v in out.items())
    )
    return 0 if m.arrival != float('inf') else 1


def _sweep(p: argparse.ArgumentParser, args, config: PlantConfig) -> int:
    """``--sweep``: every other option applies to every case, or is refused."""
    try:
        grid = parse_sweep(args.sweep)
    except ValueError as exc:
        p.error(str(exc))
    latency_given = args.latency != COMMAND_LATENCY * 1e3
    for option, swept in (('noise', 'noise_mV'), ('friction', 'friction_N')):
        if getattr(args, option) and swept in grid:
            p.error(f'--{option} and a sweep of {swept} contradict: give one of them')
    if latency_given and 'latency_ms' in grid:
        p.error('--latency and a sweep of latency_ms contradict: give one of them')
    for option in ('plots', 'json'):
        if getattr(args, option):
            p.error(f'--{option} does not apply to --sweep (it writes sweep.csv, .json, .png)')
    base = CaseBase(
        config, args.noise, args.seed, args.latency * 1e-3, args.adaptive, args.structure
    )
    try:
        rows = run_sweep(
            args.name, grid, args.duration, args.workers, base=base, scheduler=args.scheduler
        )
    except (ValueError, OSError) as exc:  # a bad --workers or --scheduler, no cluster
        print(f'tensegrity-scenario: {exc}', file=sys.stderr)
        return 2
    paths = write_sweep(rows, args.out or Path('sweep'), grid)
    failed = [r for r in rows if 'error' in r]
    print(f'{len(rows)} cases, {len(failed)} failed; ' + ', '.join(map(str, paths)))
    return 1 if failed else 0


def _adaptive_study(p: argparse.ArgumentParser, args) -> int:
    """``--adaptive-study N``: the plants are drawn, so the plant options do not apply."""
    from tensegrity_control.offline.adaptive_study import (
        draw_cases,
        run_study,
        study_summary,
        write_study,
    )

    for option in ('sweep', 'params', 'plots', 'json', 'duration', 'adaptive', 'structure'):
        if getattr(args, option):
            p.error(f'--{option} does not apply to --adaptive-study')
    if args.noise or args.friction:
        p.error('--noise and --friction do not apply to --adaptive-study (it draws them)')
    try:
        cases = draw_cases(args.adaptive_study, args.seed)
    except ValueError as exc:
        p.error(str(exc))
    try:
        rows = run_study(
            cases, args.workers, args.seed, scenario_name=args.name, scheduler=args.scheduler
        )
    except (ValueError, OSError) as exc:
        print(f'tensegrity-scenario: {exc}', file=sys.stderr)
        return 2
    paths = write_study(rows, args.out or Path('adaptive_study'))
    print(json.dumps(study_summary(rows), indent=1))
    print(', '.join(map(str, paths)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
