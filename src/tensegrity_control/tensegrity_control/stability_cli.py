"""``tensegrity-stability``: the describing-function criterion (4.13) from the command line.

Inputs in SI units (kg, N/m, N s/m, m/s, m, s)::

    tensegrity-stability --mass 12 --stiffness 1e3 --damping 50 --speed 0.014 --tolerance 1e-3
    tensegrity-stability --mass 12 --stiffness 1e3 --damping 50 --speed 0.014 --json
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from tensegrity_control.describing_function import (
    COAST_RATIO_LIMIT,
    DEFAULT_CRITERION_TARGET,
    stability_report,
)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog='tensegrity-stability',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('--mass', type=float, required=True, help='m [kg]')
    p.add_argument('--stiffness', type=float, required=True, help='k [N/m]')
    p.add_argument('--damping', type=float, required=True, help='c [N s/m]')
    p.add_argument('--speed', type=float, required=True, help='actuator speed v [m/s]')
    p.add_argument('--tolerance', type=float, help='dead band B [m] to check')
    p.add_argument(
        '--delay',
        type=float,
        default=0.0,
        help='loop dead time [s] (sample + valve; 0 = thesis form)',
    )
    p.add_argument(
        '--target',
        type=float,
        default=DEFAULT_CRITERION_TARGET,
        help='criterion value the recommended B aims at (default %(default)s)',
    )
    p.add_argument('--json', action='store_true', help='print JSON')
    return p


def _text(r) -> str:
    lines = [
        f'w_lc                       {r.limit_cycle_frequency:.4g} rad/s',
        f'|D(j w_lc)|                {r.linear_gain_at_wlc:.4g} s',
        f'minimum B (criterion = 1)  {r.minimum_tolerance * 1e3:.4g} mm',
        f'coast distance             {r.coast_distance * 1e3:.4g} mm',
        f'recommended B              {r.recommended_tolerance * 1e3:.4g} mm '
        f'(criterion {r.target:g}, coast ratio <= {COAST_RATIO_LIMIT:g})',
    ]
    if r.tolerance is not None:
        verdict = 'stable' if r.stable else 'limit cycle possible'
        lines += [
            f'B                          {r.tolerance * 1e3:.4g} mm',
            f'N_max = 2/(pi B)           {r.describing_function_max:.4g} 1/m',
            f'criterion (4.13)           {r.criterion:.4g}  -> {verdict}',
            f'meets recommendation       {"yes" if r.meets_recommendation else "no"}',
        ]
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        report = stability_report(
            args.mass,
            args.stiffness,
            args.damping,
            args.speed,
            args.tolerance,
            args.target,
            args.delay,
        )
    except ValueError as exc:
        print(f'tensegrity-stability: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(report.as_dict(), indent=2) if args.json else _text(report))
    return 0


if __name__ == '__main__':
    sys.exit(main())
