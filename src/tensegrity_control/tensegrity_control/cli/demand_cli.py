"""``tensegrity-demand``: send demands without ros2cli (mm and N here, SI on the wire).

Usage::

    tensegrity-demand constant --bend 10 --force 200 --once      # one message
    tensegrity-demand square --dof bend --amplitude 10 --period 3 --delay 3 --force 200
    tensegrity-demand sine --dof shear --amplitude 10 --period 3
    tensegrity-demand mixed --wave square --amplitude 14 12 10 --period 10 --force 150
    tensegrity-demand constant --pose 20 nan 0 nan 2 nan --force 200   # top plate: x 20 mm,
                                     # z 0, 2 degrees of twist about y (inverse kinematics),
                                     # in the running controller's coordinates (its P, Q)
    tensegrity-demand constant --pose 20 nan 0 nan 2 nan --dry-run \
        --controller-config config/controller.yaml config/controller_kinematic.yaml
    tensegrity-demand plan --plan plan.csv --delay 3    # a tensegrity-plan file: its start
                                     # for 3 s, then its rows at its own rate, then its last

Without ``--once`` it publishes at ``--rate`` Hz until Ctrl-C (or ``--duration`` s).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from tensegrity_control.demand.demand_signal import DemandSignal, DofWave
from tensegrity_control.law.transforms import CONTROLLER_NODE

DOFS = ('bend', 'shear', 'twist')
MM = 1e-3


def pose_transforms(args, node=None):
    """The transforms of the controller that ``--pose`` commands, and where they came from:
    its parameter files (``--controller-config``) or, without them, the running node
    ``--controller`` asked over ROS from ``node``.
    """
    from tensegrity_control.law.transforms import (
        TRANSFORM_PARAMETERS,
        transforms_from_files,
        transforms_from_parameters,
    )

    if args.controller_config:
        files = ', '.join(str(f) for f in args.controller_config)
        return transforms_from_files(args.controller_config, args.controller), (
            f'transforms of {args.controller} started with {files}'
        )
    if node is None:
        raise ValueError('--pose needs the controller\'s transforms: --controller-config FILE')
    from tensegrity_tools.ros_parameters import fetch_parameters

    try:
        values = fetch_parameters(node, args.controller, list(TRANSFORM_PARAMETERS))
    except TimeoutError as exc:
        raise ValueError(
            f'{exc}: --pose needs the transforms of the controller it commands; start it, '
            'or give its parameter files with --controller-config FILE [FILE ...]'
        ) from None
    return transforms_from_parameters(values), f'transforms of the running {args.controller}'


def pose_signal(args, node=None) -> tuple[DemandSignal, str]:
    """The demand for ``--pose`` (inverse kinematics on ``--structure``, in the
    coordinates of the controller it commands: :func:`pose_transforms`) and a report;
    ValueError for an unreachable pose unless ``--nearest``.
    """
    import numpy as np

    from tensegrity_control.demand.pose_demand import pose_demand, pose_from_user_units
    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure
    from tensegrity_pneumatics.kinematics import ActuatedStatics

    if args.kind != 'constant' or any(getattr(args, k) for k in DOFS) or len(args.force) != 1:
        raise ValueError(
            '--pose takes the constant kind, one --force and no --bend/--shear/--twist'
        )
    transforms, source = pose_transforms(args, node)
    statics = ActuatedStatics.from_structure(Structure.load(resolve_structure(args.structure)))
    demand = pose_demand(statics, pose_from_user_units(args.pose), args.force[0], transforms)
    eq = demand.inverse.equilibrium
    got = np.concatenate([eq.pose[:3] / MM, np.degrees(eq.pose[3:])])
    report = (
        f'{demand.inverse.message}: pose x y z {got[0]:.2f} {got[1]:.2f} {got[2]:.2f} mm, '
        f'rx ry rz {got[3]:.3f} {got[4]:.3f} {got[5]:.3f} deg; muscles '
        f'{" ".join(f"{v / MM:.2f}" for v in eq.displacement)} mm, '
        f'{" ".join(f"{v * 1e-5:.2f}" for v in eq.pressures)} bar, '
        f'mean force {eq.muscle_forces.mean():.1f} N; demand in the {source}'
    )
    if not demand.reachable and not args.nearest:
        raise ValueError(report + ' (not sent: --nearest sends the nearest pose)')
    waves = tuple(DofWave('constant', offset=float(v)) for v in demand.position)
    return DemandSignal(waves, tuple(float(f) for f in demand.force)), report


def coordinate_names(args) -> tuple[str, ...]:
    """The coordinates of the controller of ``--structure`` (the rig's bend, shear, twist;
    a structure's own: its file's ``control``, or derived).
    """
    from tensegrity_control.analysis.kinematic_transforms import controller_names

    return controller_names(getattr(args, 'structure', None) or 'rig.yaml')


def _constant_values(args, names: tuple[str, ...]) -> dict[str, float]:
    """``--bend/--shear/--twist`` and ``--set NAME=MM`` as {name: mm}."""
    values = {k: getattr(args, k, 0.0) for k in DOFS if getattr(args, k, 0.0)}
    for item in getattr(args, 'set', None) or []:
        name, sep, mm = item.partition('=')
        try:
            values[name] = float(mm)
        except ValueError:
            sep = ''
        if not sep:
            raise ValueError(f'--set {item}: expected NAME=MM (e.g. --set {names[0]}=5)')
    unknown = [k for k in values if k not in names]
    if unknown:
        raise ValueError(
            f'no coordinate {", ".join(unknown)}: the controller has {", ".join(names)}'
        )
    return values


def plan_signal(args):
    """The plan file of ``--plan`` as a signal, its first row at ``--delay``; the publishing
    rate becomes the plan's own (ValueError: no file, or not a plan for ``--structure``).
    """
    from tensegrity_control.planning.plan_file import read_plan

    if args.plan is None:
        raise ValueError('the plan kind plays a plan file: --plan FILE (tensegrity-plan)')
    plan = read_plan(args.plan)
    names = coordinate_names(args)
    if plan.position.shape[1] != len(names):
        raise ValueError(
            f'{args.plan} is for {", ".join(plan.names)}; the controller of '
            f'{args.structure} has {", ".join(names)}'
        )
    args.rate = 1.0 / plan.sample_period
    return plan.signal(args.delay)


def build_signal(args) -> DemandSignal:
    """The demand the arguments describe (ValueError for a contradictory set)."""
    if args.kind == 'plan':
        return plan_signal(args)
    if getattr(args, 'plan', None) is not None:
        raise ValueError('--plan goes with the plan kind: tensegrity-demand plan --plan FILE')
    names = coordinate_names(args)
    constant = _constant_values(args, names)
    if constant and args.kind != 'constant':
        raise ValueError(
            f'--{"/--".join(constant)} set a constant demand; a {args.kind} takes '
            f'--dof and --amplitude (e.g. {args.kind} --dof {names[0]} --amplitude 2)'
        )
    d = len(names)
    if args.kind == 'constant':
        waves = [DofWave('constant', offset=constant.get(n, 0.0) * MM) for n in names]
    elif args.kind == 'mixed':
        amps = args.amplitude if len(args.amplitude) == d else args.amplitude * d
        if len(amps) != d:
            raise ValueError(f'--amplitude: one value, or one per coordinate ({d})')
        waves = [
            DofWave(args.wave, a * MM, args.period, args.offset * MM, args.delay) for a in amps
        ]
    else:
        dof = getattr(args, 'dof', None) or names[0]
        if dof not in names:
            raise ValueError(f'--dof {dof}: the controller has {", ".join(names)}')
        waves = [DofWave('constant')] * d
        waves[names.index(dof)] = DofWave(
            args.kind, args.amplitude[0] * MM, args.period, args.offset * MM, args.delay
        )
    return DemandSignal(tuple(waves), tuple(args.force))


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-demand',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('kind', choices=['constant', 'step', 'square', 'sine', 'ramp', 'mixed', 'plan'])
    p.add_argument('--plan', type=Path, metavar='FILE', help='the plan kind: a plan file')
    p.add_argument(
        '--dof',
        help="the coordinate a wave moves: the rig's bend (default), shear, twist; a "
        "structure's own with --structure",
    )
    p.add_argument('--bend', type=float, default=0.0, help='[mm] (constant)')
    p.add_argument('--shear', type=float, default=0.0, help='[mm] (constant)')
    p.add_argument('--twist', type=float, default=0.0, help='[mm] (constant)')
    p.add_argument(
        '--set',
        nargs='+',
        metavar='NAME=MM',
        help="constant demands by coordinate name (any structure's: --set rx=5 ry=-2) [mm]",
    )
    p.add_argument('--amplitude', type=float, nargs='+', default=[10.0], help='[mm]')
    p.add_argument('--period', type=float, default=3.0, help='[s]')
    p.add_argument('--offset', type=float, default=0.0, help='[mm]')
    p.add_argument('--delay', type=float, default=0.0, help='[s]')
    p.add_argument(
        '--wave',
        default='square',
        choices=['step', 'square', 'sine', 'ramp'],
        help='waveform of mixed demands',
    )
    p.add_argument('--force', type=float, nargs='+', default=[200.0], help='[N]')
    p.add_argument(
        '--pose',
        type=float,
        nargs=6,
        metavar=('X', 'Y', 'Z', 'ROLL', 'PITCH', 'YAW'),
        help='top-plate pose from neutral [mm, deg] (nan: free), by inverse kinematics; '
        'with 4 muscles up to 3 coordinates and --force (the mean muscle force)',
    )
    p.add_argument(
        '--structure',
        default='rig.yaml',
        help="the structure commanded: its controller's coordinates name --dof and --set, "
        'and --pose is solved on it (default rig.yaml)',
    )
    p.add_argument('--nearest', action='store_true', help='--pose: send the nearest reachable')
    p.add_argument('--dry-run', action='store_true', help='print the demand, send nothing')
    p.add_argument('--topic', default='/tensegrity/demand')
    p.add_argument('--rate', type=float, default=50.0)
    p.add_argument('--duration', type=float, default=0.0)
    p.add_argument('--once', action='store_true')
    p.add_argument(
        '--controller-config',
        type=Path,
        nargs='+',
        metavar='FILE',
        help='--pose: the parameter files the controller runs with, in order (its P and Q '
        'make the demand); default: ask the running controller for them',
    )
    p.add_argument(
        '--controller',
        default=CONTROLLER_NODE,
        help=f'--pose: the controller commanded (default {CONTROLLER_NODE})',
    )
    args = p.parse_args(argv)
    if args.pose is not None and not args.controller_config or not args.dry_run:
        return _with_ros(args)
    try:
        return _dry_run(_signal(args, None))
    except (OSError, ValueError) as exc:
        print(f'tensegrity-demand: {exc}', file=sys.stderr)
        return 2


def _signal(args, node) -> DemandSignal:
    """The demand of ``args`` (a pose's report printed)."""
    if args.pose is None:
        return build_signal(args)
    signal_, report = pose_signal(args, node)
    print(report)
    return signal_


def _dry_run(signal_: DemandSignal) -> int:
    position, force = signal_.at(0.0)
    print(f'demand: position {[round(v / MM, 4) for v in position]} mm, force {list(force)} N')
    return 0


def _with_ros(args) -> int:
    """Build the demand (asking the controller where ``--pose`` needs it) and send it."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=['tensegrity-demand'])  # not sys.argv (rcl parses A:=B there)
    node = rclpy.create_node('tensegrity_demand_cli')
    try:
        try:
            signal_ = _signal(args, node)
        except (OSError, ValueError) as exc:
            print(f'tensegrity-demand: {exc}', file=sys.stderr)
            return 2
        if args.dry_run:
            return _dry_run(signal_)
        _publish(node, args, signal_)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _publish(node, args, signal_: DemandSignal) -> None:
    """Publish ``signal_`` once (``--once``) or at ``--rate`` until Ctrl-C / ``--duration``."""
    import rclpy

    from tensegrity_msgs.msg import Demand
    from tensegrity_tools.ros_delivery import wait_acknowledged

    pub = node.create_publisher(Demand, args.topic, 10)
    deadline = time.monotonic() + 10
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    start = time.monotonic()
    while True:
        t = time.monotonic() - start
        position, force = signal_.at(t)
        pub.publish(Demand(position=position, force=force))  # unstamped: the next sample
        if args.once or (args.duration and t >= args.duration):
            break
        rclpy.spin_once(node, timeout_sec=1.0 / args.rate)
    wait_acknowledged([pub], 2.0)  # before the writer goes away


if __name__ == '__main__':
    sys.exit(main())
