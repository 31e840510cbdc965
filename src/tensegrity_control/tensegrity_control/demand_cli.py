"""``tensegrity-demand``: send demands without ros2cli (mm and N here, SI on the wire).

    tensegrity-demand constant --bend 10 --force 200 --once      # one message
    tensegrity-demand square --dof bend --amplitude 10 --period 3 --delay 3 --force 200
    tensegrity-demand sine --dof shear --amplitude 10 --period 3
    tensegrity-demand mixed --wave square --amplitude 14 12 10 --period 10 --force 150

Without ``--once`` it publishes at ``--rate`` Hz until Ctrl-C (or ``--duration`` s).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Sequence

from tensegrity_control.demand_signal import DemandSignal, DofWave

DOFS = ('bend', 'shear', 'twist')
MM = 1e-3


def build_signal(args) -> DemandSignal:
    """The demand the arguments describe (ValueError for a contradictory set)."""
    constant = {k: getattr(args, k) for k in DOFS if getattr(args, k)}
    if constant and args.kind != 'constant':
        raise ValueError(
            f'--{"/--".join(constant)} set a constant demand; a {args.kind} takes '
            f'--dof and --amplitude (e.g. {args.kind} --dof bend --amplitude 2)'
        )
    if args.kind == 'constant':
        waves = [DofWave('constant', offset=v * MM) for v in (args.bend, args.shear, args.twist)]
    elif args.kind == 'mixed':
        amps = args.amplitude if len(args.amplitude) == 3 else args.amplitude * 3
        waves = [
            DofWave(args.wave, a * MM, args.period, args.offset * MM, args.delay) for a in amps
        ]
    else:
        waves = [DofWave('constant')] * 3
        waves[DOFS.index(args.dof)] = DofWave(
            args.kind, args.amplitude[0] * MM, args.period, args.offset * MM, args.delay
        )
    return DemandSignal(tuple(waves), tuple(args.force))


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-demand',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('kind', choices=['constant', 'step', 'square', 'sine', 'ramp', 'mixed'])
    p.add_argument('--dof', choices=DOFS, default='bend')
    p.add_argument('--bend', type=float, default=0.0, help='[mm] (constant)')
    p.add_argument('--shear', type=float, default=0.0, help='[mm] (constant)')
    p.add_argument('--twist', type=float, default=0.0, help='[mm] (constant)')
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
    p.add_argument('--topic', default='/tensegrity/demand')
    p.add_argument('--rate', type=float, default=50.0)
    p.add_argument('--duration', type=float, default=0.0)
    p.add_argument('--once', action='store_true')
    args = p.parse_args(argv)
    try:
        signal_ = build_signal(args)
    except ValueError as exc:
        print(f'tensegrity-demand: {exc}', file=sys.stderr)
        return 2
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from tensegrity_msgs.msg import Demand
    from tensegrity_tools.ros_delivery import wait_acknowledged

    rclpy.init(args=['tensegrity-demand'])  # not sys.argv (rcl parses A:=B there)
    node = rclpy.create_node('tensegrity_demand_cli')
    pub = node.create_publisher(Demand, args.topic, 10)
    try:
        deadline = time.monotonic() + 10
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        start = time.monotonic()
        while True:
            t = time.monotonic() - start
            position, force = signal_.at(t)
            msg = Demand(position=position, force=force)  # unstamped: at the next sample
            pub.publish(msg)
            if args.once or (args.duration and t >= args.duration):
                break
            rclpy.spin_once(node, timeout_sec=1.0 / args.rate)
        wait_acknowledged([pub], 2.0)  # before the writer goes away
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
