"""``tensegrity-stability``: the describing-function criterion (4.13) from the command line.

Inputs in SI units (kg, N/m, N s/m, m/s, m, s): the simplified system of 4.4.1 given, or
identified on the simulated rig (``--structure``: one DOF at a mean muscle tension, see
:mod:`tensegrity_control.analysis.axis_identification`; the delay then defaults to the loop's dead
time, half a sample plus the valves' lag)::

    tensegrity-stability --mass 12 --stiffness 1e3 --damping 50 --speed 0.014 --tolerance 1e-3
    tensegrity-stability --mass 12 --stiffness 1e3 --damping 50 --speed 0.014 --json
    tensegrity-stability --structure rig.yaml --dof bend --force 200 --tolerance 4e-4

Beside the criterion it reports where the controller's adaptive dead band
(``adaptive_dead_band: true``) would start: the recommended B within the adaptation's
bounds (:class:`~tensegrity_control.law.adaptive_dead_band.AdaptiveSettings`).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from tensegrity_control.analysis.describing_function import (
    COAST_RATIO_LIMIT,
    DEFAULT_CRITERION_TARGET,
    stability_report,
)
from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog='tensegrity-stability',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('--mass', type=float, help='m [kg]')
    p.add_argument('--stiffness', type=float, help='k [N/m]')
    p.add_argument('--damping', type=float, help='c [N s/m]')
    p.add_argument('--speed', type=float, help='actuator speed v [m/s]')
    p.add_argument(
        '--structure', help='identify the system on this structure\'s simulated rig instead'
    )
    p.add_argument(
        '--dof',
        help="with --structure: the coordinate to identify, one of its controller's (the "
        "rig's bend, shear, twist; a structure's own, as its file states or as derived); "
        'default its first',
    )
    p.add_argument(
        '--force', type=float, default=200.0, help='mean muscle tension [N], with --structure'
    )
    p.add_argument('--tolerance', type=float, help='dead band B [m] to check')
    p.add_argument(
        '--delay',
        type=float,
        help='loop dead time [s] (default 0, the thesis form; with --structure, '
        'half a sample plus the valves\' lag)',
    )
    p.add_argument(
        '--target',
        type=float,
        default=DEFAULT_CRITERION_TARGET,
        help='criterion value the recommended B aims at (default %(default)s)',
    )
    p.add_argument('--json', action='store_true', help='print JSON')
    return p


def _adaptive_start(r) -> dict:
    """Where the adaptive dead band starts for this system, and its bounds [m]."""
    s = AdaptiveSettings()
    return {'start': s.position_start(r.recommended_tolerance), 'low': s.low, 'high': s.high}


def _text(r) -> str:
    adaptive = _adaptive_start(r)
    lines = [
        f'w_lc                       {r.limit_cycle_frequency:.4g} rad/s',
        f'|D(j w_lc)|                {r.linear_gain_at_wlc:.4g} s',
        f'minimum B (criterion = 1)  {r.minimum_tolerance * 1e3:.4g} mm',
        f'coast distance             {r.coast_distance * 1e3:.4g} mm',
        f'recommended B              {r.recommended_tolerance * 1e3:.4g} mm '
        f'(criterion {r.target:g}, coast ratio <= {COAST_RATIO_LIMIT:g})',
        f'adaptive dead band starts  {adaptive["start"] * 1e3:.4g} mm (the recommended B within '
        f'[{adaptive["low"] * 1e3:g}, {adaptive["high"] * 1e3:g}] mm: set position_tolerance '
        'to it with adaptive_dead_band: true)',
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


def _system(args) -> tuple[tuple[float, float, float, float], float, dict | None]:
    """(m, k, c, v), the delay and the identified axis (None when given)."""
    manual = (args.mass, args.stiffness, args.damping, args.speed)
    if args.structure is None:
        if None in manual:
            raise ValueError('give --mass, --stiffness, --damping and --speed, or --structure')
        return manual, args.delay or 0.0, None
    if any(v is not None for v in manual):
        raise ValueError('--structure identifies m, k, c and v: do not give them too')
    from tensegrity_control.analysis.axis_identification import identify_structure_axis

    axis = identify_structure_axis(args.structure, args.dof or 0, args.force)
    delay = axis.delay if args.delay is None else args.delay
    identified = {
        'dof': args.dof or axis.dof,
        'force': axis.force,
        'natural_frequency': axis.natural_frequency,
    }
    identified |= {'damping_ratio': axis.damping_ratio, 'speed': axis.speed}
    return axis.system, delay, identified


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        (m, k, c, v), delay, axis = _system(args)
        report = stability_report(m, k, c, v, args.tolerance, args.target, delay)
    except (ValueError, OSError) as exc:
        print(f'tensegrity-stability: {exc}', file=sys.stderr)
        return 2
    if args.json:
        extra = {'adaptive_start': _adaptive_start(report), **({'axis': axis} if axis else {})}
        print(json.dumps({**report.as_dict(), **extra}, indent=2))
        return 0
    if axis:
        print(
            f"{axis['dof']} at {axis['force']:g} N, per unit mass: "
            f"w_n {axis['natural_frequency']:.4g} rad/s, zeta {axis['damping_ratio']:.3g}, "
            f"v {axis['speed'] * 1e3:.3g} mm/s; delay {delay * 1e3:g} ms"
        )
    print(_text(report))
    return 0


if __name__ == '__main__':
    sys.exit(main())
