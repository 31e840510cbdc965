"""``tensegrity-design SPEC.yaml``: search a family of structures for a task.

Runs NSGA-II over the spec's cell stacks (:mod:`tensegrity_control.design`), then as many
random designs (the baseline; ``--no-baseline`` skips it), and writes into ``--out`` the
picked design as a structure file and a plant file that every tool of the toolkit runs,
the designs as CSV, the fronts as a figure and a summary. Prints the counts, both fronts'
hypervolumes and the pick. The designs are judged on this PC's cores (``--workers``), on a
Dask LocalCluster (``--scheduler local``) or on an existing Dask cluster (``--scheduler
tcp://HOST:PORT`` or a scheduler file). Exit codes: 0 a design picked, 1 none meets the
spec, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from tensegrity_control.design.design_spec import load_spec
from tensegrity_control.design.study import run_study, write_study
from tensegrity_tools.cli_args import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK

__all__ = ['main']


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='tensegrity-design', description=__doc__.split('\n')[0])
    p.add_argument('spec', type=Path, help='design spec (YAML, SI units)')
    p.add_argument('--out', type=Path, default=Path('design'), help='folder for the results')
    p.add_argument('--workers', type=int, default=None, help='processes (default: every core)')
    p.add_argument(
        '--scheduler',
        default=None,
        help="'local' (a Dask LocalCluster), or an existing scheduler's tcp://HOST:PORT or file",
    )
    p.add_argument('--seed', type=int, default=None, help="override the spec's search.seed")
    p.add_argument('--no-baseline', action='store_true', help='skip the random sampling')
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        spec = load_spec(args.spec)
        if args.seed is not None:
            from dataclasses import replace

            spec = replace(spec, search=replace(spec.search, seed=args.seed))
        if args.workers is not None and args.workers < 1:
            raise ValueError(f'--workers must be >= 1, got {args.workers}')
        if args.out.exists() and not args.out.is_dir():
            raise ValueError(f'--out {args.out}: is a file, not a folder')
    except ValueError as exc:
        print(f'tensegrity-design: {exc}', file=sys.stderr)
        return EXIT_BAD_INPUT

    def progress(generation: int, judged: int) -> None:
        print(f'generation {generation}: {judged} designs judged', flush=True)

    try:
        result = run_study(spec, args.workers, args.scheduler, not args.no_baseline, progress)
    except (ValueError, OSError) as exc:
        print(f'tensegrity-design: {exc}', file=sys.stderr)
        return EXIT_BAD_INPUT
    written = write_study(result, args.out)
    for name, judged in result.searches.items():
        feasible = sum(e.feasible for e in judged)
        print(
            f'{name}: {len(judged)} designs judged, {feasible} feasible, '
            f'{len(result.fronts[name])} on the front, hypervolume '
            f'{result.hypervolumes[name]:.4f}, {result.seconds[name]:.1f} s'
        )
    if result.pick is None:
        print(f'no pick: {result.pick_message}')
        return EXIT_FAILED
    p = result.pick
    print(f'picked: {p.design.describe()}; {p.mass:.3f} kg, reach margin {p.margin * 100:.0f} %')
    print('wrote ' + ', '.join(str(w) for w in written))
    return EXIT_OK


if __name__ == '__main__':
    sys.exit(main())
