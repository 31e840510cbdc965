"""``tensegrity-plan --to X,Y,Z``: plan a move for the least air or the quickest arrival.

Plans the demands that move the structure from ``--from`` (default: 0) to ``--to`` (the
position demands, in mm on the command line, one per controlled coordinate) at the mean
force ``--force`` [N], for ``--objective`` air, time or a weight w of the time
(``air / least air + w * arrival / quickest``), through the unchanged controller
(:mod:`tensegrity_control.planning.planner`), and writes the plan file ``--out``
(:mod:`tensegrity_control.planning.plan_file`). Prints the move's bounds and the plan's
air, arrival and final error on the full plant. Exit codes: 0 a plan written, 1 no plan
of the family arrives, 2 bad input.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_control.planning.plan_file import write_plan
from tensegrity_control.planning.planner import plan_move
from tensegrity_tools.cli_args import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK

__all__ = ['main']


def _millimetres(text: str) -> np.ndarray:
    try:
        values = np.array([float(v) for v in text.split(',')]) * 1e-3
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected numbers in mm, comma separated: {text!r}')
    if not np.all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f'not finite: {text!r}')
    return values


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='tensegrity-plan', description=__doc__.split('\n')[0])
    p.add_argument('--to', type=_millimetres, required=True, help='end position demands [mm]')
    p.add_argument('--from', dest='start', type=_millimetres, default=None,
                   help='start position demands [mm] (default: 0)')  # fmt: skip
    p.add_argument('--force', type=float, default=200.0, help='mean muscle force [N]')
    p.add_argument('--objective', default='air', help="'air', 'time' or a weight of the time")
    p.add_argument('--structure', default='rig.yaml', help='structure file or packaged name')
    p.add_argument('--tolerance', type=float, default=0.4, help='B [mm]')
    p.add_argument('--force-tolerance', type=float, default=3.0, help='Bf [N]')
    p.add_argument('--out', type=Path, default=Path('plan.csv'), help='the plan file to write')
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    began = time.perf_counter()
    try:
        if not (args.tolerance > 0 and args.force_tolerance > 0 and args.force > 0):
            raise ValueError('--tolerance, --force-tolerance and --force must be > 0')
        plan = plan_move(
            args.to, args.force, args.start, args.objective, args.structure,
            args.tolerance * 1e-3, args.force_tolerance,
        )  # fmt: skip
    except (ValueError, OSError) as exc:
        message = str(exc)
        print(f'tensegrity-plan: {message}', file=sys.stderr)
        return EXIT_FAILED if message.startswith('no plan of the family') else EXIT_BAD_INPUT
    path = write_plan(plan, args.out)
    b, p = plan.bounds, plan.predicted
    print(
        f'bounds: least air {b.least_air * 1e6:.1f} mg, quickest {b.quickest:.3f} s\n'
        f'plan ({plan.objective}): air {p["supply_air_kg"] * 1e6:.1f} mg '
        f'({p["supply_air_kg"] / b.least_air:.2f}x), arrival {p["arrival_s"]:.2f} s '
        f'({p["arrival_s"] / b.quickest:.2f}x), final error '
        f'{np.abs(p["final_error_m"]).max() * 1e3:.3f} mm; {plan.t.size} samples\n'
        f'planned in {time.perf_counter() - began:.1f} s; wrote {path}'
    )
    return EXIT_OK
