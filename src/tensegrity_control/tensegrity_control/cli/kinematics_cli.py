"""``tensegrity-kinematics``: forward and inverse kinematics, and kinematic transforms.

    tensegrity-kinematics forward rig.yaml 3.2 3.55 4.1 4.7         # gauge pressures [bar]
    tensegrity-kinematics inverse rig.yaml --pose 20 nan 0 nan 1 nan --force 200 \
        --controller-config config/controller.yaml config/controller_kinematic.yaml
    tensegrity-kinematics forward rig.yaml 4 4 4 4 --load A2=0,-5,0 --load B2=0,-5,0
    tensegrity-kinematics transforms rig.yaml --out controller_kinematic.yaml

``forward`` prints the top plate's pose (mm, degrees), the muscles' displacements, forces
and stability at those pressures; ``inverse`` the pressures (and the demands, in the
coordinates of the controller whose parameter files ``--controller-config`` names) for a
pose, or the nearest reachable one; ``transforms`` writes a controller parameter
file whose P and C are kinematic (lateral x, z in metres and the twist about y as the arc
its nodes travel), to give after ``config/controller.yaml``:
``controller --ros-args --params-file config/controller.yaml --params-file FILE``.
SI inside; mm, degrees and bar here only.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_control.analysis.kinematic_transforms import KINEMATIC_DOFS, kinematic_transforms
from tensegrity_control.demand.pose_demand import pose_demand, pose_from_user_units
from tensegrity_control.law.transforms import (
    CONTROLLER_NODE,
    Transforms,
    rig_transforms,
    transforms_from_files,
)
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics, StaticEquilibrium

__all__ = ['main', 'transforms_yaml']

MM, BAR = 1e-3, 1e5


def _statics(name: str, loads: Sequence[str] = ()) -> ActuatedStatics:
    """The model of ``name``, with ``NODE=FX,FY,FZ`` loads [N]."""
    forces = {}
    for item in loads:
        node, sep, vector = item.partition('=')
        try:
            forces[node] = [float(v) for v in vector.split(',')]
        except ValueError:
            sep = ''
        if not sep or len(forces[node]) != 3:
            raise ValueError(f'--load {item!r}: expected NODE=FX,FY,FZ [N]')
    return ActuatedStatics.from_structure(Structure.load(resolve_structure(name)), loads=forces)


def _summary(eq: StaticEquilibrium) -> dict:
    return {
        'pose_mm_deg': [round(v / MM, 4) for v in eq.pose[:3]]
        + [round(float(np.degrees(v)), 4) for v in eq.pose[3:]],
        'displacement_mm': [round(v / MM, 4) for v in eq.displacement],
        'pressure_bar': [round(v / BAR, 4) for v in eq.pressures],
        'muscle_force_N': [round(float(v), 3) for v in eq.muscle_forces],
        'stable': bool(eq.stable),
        'min_eigenvalue_N_per_m': round(eq.min_eigenvalue, 3),
    }


def transforms_yaml(structure: str) -> str:
    """The controller parameter file with kinematic P and C for ``structure``."""
    t, radius = kinematic_transforms(_statics(structure))
    rows = ',\n        '.join(', '.join(f'{v:.9g}' for v in row) for row in t.P)
    crows = ',\n        '.join(', '.join(f'{v:.9g}' for v in row) for row in t.C)
    return (
        f'# Kinematic P and C for {structure} (tensegrity-kinematics transforms; do not edit).\n'
        f'# Workspace coordinates: {", ".join(KINEMATIC_DOFS)} of the top plate -- lateral x, z\n'
        f'# [m] and the twist about y as the arc at the plate radius {radius:.6f} m [m];\n'
        '# P = the pose Jacobian with respect to the muscle displacements at 4 bar, C = P^+.\n'
        '# Give after config/controller.yaml (a later --params-file overrides).\n'
        '/**:\n  ros__parameters:\n'
        f'    P: [{rows}]\n'
        f'    C: [{crows}]\n'
    )


def _controller_transforms(files: Sequence[Path] | None) -> tuple[Transforms, str]:
    """The transforms of the controller started with ``files``, and a note of where from."""
    if not files:
        return rig_transforms(), (
            "the controller node's defaults (thesis P, Q: config/controller.yaml); "
            '--controller-config FILE ... for those of another controller'
        )
    names = ', '.join(str(f) for f in files)
    return transforms_from_files(files), f'{CONTROLLER_NODE} started with {names}'


def _add_load(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        '--load',
        action='append',
        default=[],
        metavar='NODE=FX,FY,FZ',
        help='an external force [N] on a node (repeatable)',
    )


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-kinematics',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest='command', required=True)
    fwd = sub.add_parser('forward', help='the pose at given pressures')
    fwd.add_argument('structure')
    fwd.add_argument('pressures', type=float, nargs='+', help='gauge pressure per muscle [bar]')
    _add_load(fwd)
    inv = sub.add_parser('inverse', help='the pressures for a pose')
    inv.add_argument('structure')
    inv.add_argument(
        '--pose',
        type=float,
        nargs=6,
        required=True,
        metavar='V',
        help='x y z [mm] roll pitch yaw [deg] from neutral, nan = free',
    )
    inv.add_argument('--force', type=float, default=200.0, help='mean muscle force [N]')
    inv.add_argument(
        '--controller-config',
        type=Path,
        nargs='+',
        metavar='FILE',
        help="the controller's parameter files, in order: the demands in its coordinates "
        "(its P and Q; default: the controller node's defaults, the thesis's P and Q)",
    )
    _add_load(inv)
    tr = sub.add_parser('transforms', help='write a controller file with kinematic P, C')
    tr.add_argument('structure')
    tr.add_argument('--out', type=Path, help='the file (default: print it)')
    args = p.parse_args(argv)
    try:
        if args.command == 'transforms':
            text = transforms_yaml(args.structure)
            if args.out:
                args.out.write_text(text)
                print(f'wrote {args.out}')
            else:
                print(text, end='')
            return 0
        statics = _statics(args.structure, args.load)
        if args.command == 'forward':
            eq = statics.forward(np.asarray(args.pressures) * BAR)
            exceeded = statics.limits_exceeded(eq)
            out = {'within_limits': not exceeded, 'limits_exceeded': exceeded, **_summary(eq)}
            print(json.dumps(out, indent=2))
            return 0
        transforms, source = _controller_transforms(args.controller_config)
        demand = pose_demand(statics, pose_from_user_units(args.pose), args.force, transforms)
    except (OSError, ValueError) as exc:
        print(f'tensegrity-kinematics: {exc}', file=sys.stderr)
        return 2
    out = {
        'reachable': demand.reachable,
        'message': demand.inverse.message,
        **_summary(demand.inverse.equilibrium),
        'demand_position_mm': [round(v / MM, 4) for v in demand.position],
        'demand_force_N': [round(float(v), 3) for v in demand.force],
        'demand_transforms': source,
    }
    _print(out)
    return 0 if demand.reachable else 1


def _print(values: dict) -> None:
    """JSON, a key per line."""
    lines = [f'  {json.dumps(k)}: {json.dumps(v)}' for k, v in values.items()]
    print('{\n' + ',\n'.join(lines) + '\n}')


if __name__ == '__main__':
    raise SystemExit(main())
