"""``tensegrity-bag``: record, play and inspect MCAP bags (rosbag2 conventions) without rosbag2.

Usage::

    tensegrity-bag record [-o DIR] [--use-sim-time] [TOPICS...]
                        # default: /tensegrity/*, /diagnostics and /clock
    tensegrity-bag play BAG [--rate R] [--start S] [--loop] [--topics T ...] [--remap A:=B]
                        [--clock]
                        [--delay S] [--wait-subscribers S] [--ack-timeout S]
    tensegrity-bag info BAG                        # exit 1 if damaged, 2 if unreadable
    tensegrity-bag recover BAG [-o OUT]            # a damaged bag -> a valid one

Recording uses raw (serialized) subscriptions, so messages are stored byte for byte.
Ctrl-C or SIGTERM closes the file cleanly. After a SIGKILL the file has no summary: at most
the last second (the chunk being written) is lost, ``info`` says DAMAGED and exits 1, and
``recover`` rewrites it into a valid, summarised MCAP (the damaged file kept as
``*.mcap.damaged``) that every reader opens. A bag is a folder readable by ``ros2 bag
info`` / ``ros2 bag play`` on a full Jazzy install.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Sequence

from tensegrity_tools.bag import (
    BagError,
    BagInfo,
    BagWriter,
    bag_info,
    leading_stamp,
    leads_with_stamp,
    qos_profile_yaml,
    read_bag,
    recover_bag,
)
from tensegrity_tools.messages import import_type

DEFAULT_PREFIXES = ('/tensegrity/', '/diagnostics', '/clock')
DISCOVERY_PERIOD_S = 0.5
_ROS_ARGV = ['tensegrity-bag']


#: Message types that move valves: not played unless --allow-actuation.
ACTUATION_TYPES = frozenset({'tensegrity_msgs/msg/ValveCommand'})


def _wanted(topic: str, explicit: list[str]) -> bool:
    if explicit:
        return topic in explicit
    return topic.startswith(DEFAULT_PREFIXES[0]) or topic in DEFAULT_PREFIXES[1:]


def subscription_qos(offered: list) -> 'QoSProfile':  # noqa: F821 (rclpy imported late)
    """The QoS that receives from every offering publisher, as ``ros2 bag record`` picks it:
    reliable only if all publishers are, transient-local (latched messages too) only if
    all are; a deep queue.
    """
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    reliable = all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
    latched = all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
    return QoSProfile(
        depth=1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def cmd_record(args) -> int:
    import collections

    import rclpy
    from rclpy.parameter import Parameter

    out = Path(args.output or f'rosbag2_{datetime.now():%Y_%m_%d-%H_%M_%S}')
    try:
        writer = BagWriter(out)
    except FileExistsError:
        print(f'tensegrity-bag: {out} exists', file=sys.stderr)
        return 2
    stop = []
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda *_: stop.append(True))
    # (only the program name: rcl would read a topic argument like A:=B as a remap rule)
    rclpy.init(args=_ROS_ARGV, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node(
        'tensegrity_bag_recorder',
        parameter_overrides=[Parameter('use_sim_time', value=bool(args.use_sim_time))],
    )
    clock = node.get_clock()
    last_log = [0]
    subs = {}
    received: collections.deque = collections.deque()

    def log_time(data: bytes, stamped: bool) -> int:
        """Wall time at receipt; with --use-sim-time the message's own stamp (a header or a
        Clock; 0 is a time like any other there: the run's first sample), else /clock's
        time at receipt: on the run's one clock, whatever the lag.
        """
        if not args.use_sim_time:
            return time.time_ns()
        stamp = leading_stamp(data) if stamped else None
        if stamp is not None:
            return stamp
        last_log[0] = max(last_log[0], clock.now().nanoseconds)
        return last_log[0]

    def subscribe_new():
        for name, types in node.get_topic_names_and_types():
            if name in subs or not types or not _wanted(name, args.topics):
                continue
            publishers = node.get_publishers_info_by_topic(name)
            if not publishers:
                continue  # nothing to record yet
            offered = publishers[0].qos_profile
            qos = subscription_qos([p.qos_profile for p in publishers])
            try:
                cls = import_type(types[0])
                with lock:
                    writer.add_topic(
                        name,
                        types[0],
                        qos_profile_yaml(
                            reliability=offered.reliability.name.lower(),
                            durability=offered.durability.name.lower(),
                            depth=int(offered.depth) or 10,
                            history=offered.history.name.lower(),
                        ),
                    )
            except (ValueError, BagError) as exc:
                node.get_logger().warn(f'not recording {name}: {exc}')
                subs[name] = None
                continue

            stamped = leads_with_stamp(types[0])

            def callback(data, topic=name, stamped=stamped):
                data = bytes(data)
                received.append((topic, data, log_time(data, stamped)))  # no lock, no disk

            subs[name] = node.create_subscription(cls, name, callback, qos, raw=True)
            print(f'recording {name} [{types[0]}]', file=sys.stderr, flush=True)

    # Everything ROS (discovery, new subscriptions, callbacks) runs in the executor thread;
    # a callback only queues the message with its log time. This thread writes the queue
    # to the file and closes a chunk (fsync) once a second, so that the disk never delays
    # taking messages (nor, in lockstep, their log times).
    import threading

    from rclpy.clock import Clock, ClockType
    from rclpy.executors import SingleThreadedExecutor

    lock = threading.Lock()
    # discovery on the steady clock: in lockstep, sim time waits for this very recorder
    node.create_timer(
        DISCOVERY_PERIOD_S / 5, subscribe_new, clock=Clock(clock_type=ClockType.STEADY_TIME)
    )
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()

    def drain() -> None:
        with lock:
            while received:
                topic, data, stamp = received.popleft()
                writer.write(topic, data, stamp, flush=False)
            if writer.due_for_flush():
                writer.flush()

    try:
        while not stop:
            time.sleep(0.02)
            drain()
    finally:
        executor.shutdown(timeout_sec=1.0)
        drain()
        with lock:
            writer.close()
        node.destroy_node()
        rclpy.try_shutdown()
    total = sum(t.count for t in writer.topics.values())
    print(f'wrote {out} ({total} messages)', file=sys.stderr)
    return 0


def cmd_info(args) -> int:
    try:
        info = bag_info(args.bag)
    except BagError as exc:
        print(f'tensegrity-bag: {exc}', file=sys.stderr)
        return 2
    print(f'bag:       {info.path}')
    print(f'duration:  {info.duration:.3f} s')
    print(f'messages:  {sum(n for _, n in info.topics.values())}')
    for name, (typ, n) in sorted(info.topics.items()):
        print(f'  {name:40s} {typ:40s} {n}')
    if info.damaged:
        print(f'DAMAGED (read what could be read): {info.damaged}')
        print(
            f'tensegrity-bag: {args.bag} is damaged (a recorder killed?): '
            f'run  tensegrity-bag recover {args.bag}',
            file=sys.stderr,
        )
        return 1
    return 0


def cmd_recover(args) -> int:
    try:
        report = recover_bag(args.bag, args.output)
    except BagError as exc:
        print(f'tensegrity-bag: {exc}', file=sys.stderr)
        return 2
    print(f'recovered {report.messages} messages into {report.path}')
    print(f'damage found: {report.damage or "none (the bag was already valid)"}')
    if report.kept_original is not None:
        print(f'the damaged file is kept as {report.kept_original}')
    return 0


def playback_qos(offered_yaml: str) -> 'QoSProfile':  # noqa: F821 (rclpy imported late)
    """The publisher QoS for a recorded topic: its recorded reliability and durability (a
    latched topic is replayed latched), a deep queue.
    """
    import yaml
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    try:
        profile = (yaml.safe_load(offered_yaml) or [{}])[0]
    except (yaml.YAMLError, IndexError, TypeError, KeyError):
        profile = {}
    latched = profile.get('durability') == 'transient_local'
    best_effort = profile.get('reliability') == 'best_effort'
    return QoSProfile(
        depth=1000,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def cmd_play(args) -> int:
    import rclpy
    from rclpy.time import Time

    remap = dict(r.split(':=', 1) for r in args.remap or [])
    report = BagInfo(Path(args.bag))
    try:
        messages = list(read_bag(args.bag, args.topics or None, report))
    except BagError as exc:
        print(f'tensegrity-bag: {exc}', file=sys.stderr)
        return 2
    if report.damaged:
        print(
            f'tensegrity-bag: the bag is damaged ({report.damaged}); playing the '
            f'{len(messages)} messages that could be read',
            file=sys.stderr,
        )
    actuation = sorted({m.topic for m in messages if m.type in ACTUATION_TYPES})
    if actuation and not args.allow_actuation:
        print(
            f'tensegrity-bag: not playing {", ".join(actuation)} (valve commands: they would '
            'drive a live rig; --allow-actuation plays them)',
            file=sys.stderr,
        )
        messages = [m for m in messages if m.type not in ACTUATION_TYPES]
    elif actuation:
        print(
            f'tensegrity-bag: WARNING: playing valve commands on {", ".join(actuation)} '
            '(--allow-actuation); a DAQ or plant applies only commands that answer its own '
            'newest samples, so recorded ones are dropped there',
            file=sys.stderr,
        )
    if not messages:
        print('tensegrity-bag: no messages to play', file=sys.stderr)
        return 1
    if args.rate <= 0:
        print('tensegrity-bag: --rate must be > 0', file=sys.stderr)
        return 2
    rclpy.init(args=_ROS_ARGV)  # not sys.argv: rcl would take --remap's A:=B as its own
    node = rclpy.create_node('tensegrity_bag_player')
    pubs = {}
    clock_pub = None
    if args.clock:
        from rosgraph_msgs.msg import Clock

        clock_pub = node.create_publisher(Clock, '/clock', 10)
        messages = [m for m in messages if m.topic != '/clock']  # --clock replaces it
    for m in messages:
        if m.topic not in pubs:
            pubs[m.topic] = node.create_publisher(
                import_type(m.type),
                remap.get(m.topic, m.topic),
                playback_qos(report.qos.get(m.topic, '')),
            )
    messages.sort(key=lambda m: m.log_time)  # (sim-time bags log by stamp: not in file order)
    t0 = messages[0].log_time + int(args.start * 1e9)
    messages = [m for m in messages if m.log_time >= t0]
    deadline = time.monotonic() + args.wait_subscribers
    while time.monotonic() < deadline and not all(
        p.get_subscription_count() for p in pubs.values()
    ):
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(args.delay)
    try:
        while True:
            wall0 = time.monotonic()
            for m in messages:
                due = wall0 + (m.log_time - t0) * 1e-9 / args.rate
                while (now := time.monotonic()) < due:
                    rclpy.spin_once(node, timeout_sec=min(0.01, due - now))
                if clock_pub is not None:
                    from rosgraph_msgs.msg import Clock

                    clock_pub.publish(Clock(clock=Time(nanoseconds=m.log_time).to_msg()))
                pubs[m.topic].publish(m.data)
            if not args.loop:
                break
        from tensegrity_tools.ros_delivery import wait_acknowledged

        for topic in wait_acknowledged(pubs.values(), args.ack_timeout):
            print(
                f'tensegrity-bag: {topic}: not every message acknowledged within '
                f'{args.ack_timeout:g} s',
                file=sys.stderr,
            )
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog='tensegrity-bag',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest='command', required=True)
    r = sub.add_parser('record')
    r.add_argument('-o', '--output', help='bag folder (must not exist)')
    r.add_argument(
        '--use-sim-time',
        action='store_true',
        help="log times on the run's clock (a lockstep graph): a message's own stamp "
        '(header or Clock), else /clock at receipt',
    )
    r.add_argument('topics', nargs='*')
    r.set_defaults(func=cmd_record)
    i = sub.add_parser('info')
    i.add_argument('bag')
    i.set_defaults(func=cmd_info)
    rc = sub.add_parser('recover', help='rewrite a damaged bag (killed recorder) into a valid one')
    rc.add_argument('bag')
    rc.add_argument(
        '-o',
        '--output',
        help='write a new bag folder here (default: repair in place, keep *.mcap.damaged)',
    )
    rc.set_defaults(func=cmd_recover)
    pl = sub.add_parser('play')
    pl.add_argument('bag')
    pl.add_argument('--rate', type=float, default=1.0)
    pl.add_argument('--start', type=float, default=0.0, help='skip the first S seconds')
    pl.add_argument('--loop', action='store_true')
    pl.add_argument('--topics', nargs='*')
    pl.add_argument('--remap', action='append', metavar='FROM:=TO')
    pl.add_argument('--clock', action='store_true', help='publish /clock from the bag times')
    pl.add_argument(
        '--allow-actuation',
        action='store_true',
        help='also play valve commands (tensegrity_msgs/msg/ValveCommand), which are left out '
        'by default',
    )
    pl.add_argument('--delay', type=float, default=0.5, help='wait S seconds before playing')
    pl.add_argument(
        '--wait-subscribers',
        type=float,
        default=0.0,
        help='first wait up to S seconds for a subscriber on every topic',
    )
    pl.add_argument(
        '--ack-timeout',
        type=float,
        default=5.0,
        help='at the end wait up to S seconds until reliable subscribers have '
        'acknowledged every message (0: do not wait)',
    )
    pl.set_defaults(func=cmd_play)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == '__main__':
    sys.exit(main())
