"""``tensegrity-topic``: list, echo, publish and call without ros2cli.

The same jobs as ``ros2 topic list/echo/pub`` and ``ros2 service call`` for machines that
have rclpy but no ros2cli (ROS 2 from the Python package index). Message data is YAML, as
with ros2cli::

    tensegrity-topic pub /tensegrity/demand tensegrity_msgs/msg/Demand \\
        "{position: [0.01, 0.0, 0.0], force: [200.0]}"
    tensegrity-topic echo /tensegrity/valve/command --count 5 --json
    tensegrity-topic call /tensegrity/form_find tensegrity_msgs/srv/FormFind \\
        "{structure_path: rig.yaml}"
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any, Sequence

import yaml

from tensegrity_tools.messages import data_to_message, import_type, message_to_data
from tensegrity_tools.parameter_files import load_yaml

DISCOVERY_TIMEOUT_S = 10.0


def _parse_data(text: str) -> Any:
    try:
        return load_yaml(text) if text else {}
    except yaml.YAMLError as exc:
        raise ValueError(f'message data is not valid YAML: {exc}') from exc


def _print(data: Any, as_json: bool) -> None:
    if as_json:
        print(json.dumps(data), flush=True)
    else:
        print(yaml.safe_dump(data, sort_keys=False).rstrip() + '\n---', flush=True)


def _spin_until(node: Any, condition, timeout: float) -> bool:
    import rclpy

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        rclpy.spin_once(node, timeout_sec=0.02)
    return condition()


def _topic_type(node: Any, topic: str, timeout: float) -> str:
    found: list[str] = []

    def discovered() -> bool:
        for name, types in node.get_topic_names_and_types():
            if name == topic and types:
                found.append(types[0])
                return True
        return False

    if not _spin_until(node, discovered, timeout):
        raise ValueError(f'topic {topic} not found within {timeout:g} s; give --type')
    return found[0]


def cmd_list(node: Any, args: argparse.Namespace) -> int:
    _spin_until(node, lambda: False, args.wait)
    for name, types in sorted(node.get_topic_names_and_types()):
        print(f"{name} [{', '.join(types)}]" if args.types else name)
    return 0


def cmd_echo(node: Any, args: argparse.Namespace) -> int:
    import rclpy

    cls = import_type(
        args.type or _topic_type(node, args.topic, args.timeout or DISCOVERY_TIMEOUT_S)
    )
    received: list[Any] = []
    node.create_subscription(cls, args.topic, received.append, 100)
    printed = 0
    deadline = time.monotonic() + args.timeout if args.timeout > 0 else None
    while args.count <= 0 or printed < args.count:
        rclpy.spin_once(node, timeout_sec=0.05)
        while received and (args.count <= 0 or printed < args.count):
            _print(message_to_data(received.pop(0)), args.json)
            printed += 1
        if deadline is not None and time.monotonic() > deadline:
            print(
                f'tensegrity-topic: {printed} message(s) within {args.timeout:g} s',
                file=sys.stderr,
            )
            return 0 if printed else 1
    return 0


def cmd_pub(node: Any, args: argparse.Namespace) -> int:
    import rclpy

    cls = import_type(args.type)
    msg = data_to_message(cls, _parse_data(args.data))
    pub = node.create_publisher(cls, args.topic, 10)
    if args.wait_subscribers > 0:
        _spin_until(node, lambda: pub.get_subscription_count() > 0, args.wait_subscribers)
    times = 1 if args.rate <= 0 and args.times <= 0 else args.times
    sent = 0
    while times <= 0 or sent < times:
        if hasattr(msg, 'header') and args.stamp:
            msg.header.stamp = node.get_clock().now().to_msg()
        pub.publish(msg)
        sent += 1
        if times > 0 and sent >= times:
            break
        end = time.monotonic() + 1.0 / args.rate if args.rate > 0 else time.monotonic()
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=max(0.0, end - time.monotonic()))
    from tensegrity_tools.ros_delivery import wait_acknowledged

    wait_acknowledged([pub], 2.0)  # before the writer goes away
    print(f'published {sent} message(s) on {args.topic}', file=sys.stderr)
    return 0


def cmd_call(node: Any, args: argparse.Namespace) -> int:
    import rclpy

    srv = import_type(args.type)
    client = node.create_client(srv, args.service)
    if not client.wait_for_service(timeout_sec=args.timeout):
        print(f'tensegrity-topic: service {args.service} not available', file=sys.stderr)
        return 1
    request = data_to_message(srv.Request, _parse_data(args.data))
    future = client.call_async(request)
    rclpy.spin_until_future_complete(node, future, timeout_sec=args.timeout)
    if not future.done():
        print(f'tensegrity-topic: no response within {args.timeout:g} s', file=sys.stderr)
        return 1
    _print(message_to_data(future.result()), args.json)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='tensegrity-topic',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest='command', required=True)
    p = sub.add_parser('list', help='list topics and their types')
    p.add_argument('--types', '-t', action='store_true', help='show types')
    p.add_argument('--wait', type=float, default=1.0, help='discovery time [s]')
    p.set_defaults(func=cmd_list)
    p = sub.add_parser('echo', help='print messages of a topic')
    p.add_argument('topic')
    p.add_argument('--type', help='pkg/msg/Type (default: discovered)')
    p.add_argument('--count', '-n', type=int, default=0, help='stop after N messages')
    p.add_argument('--timeout', type=float, default=0.0, help='give up after S seconds')
    p.add_argument('--json', action='store_true', help='one JSON object per line')
    p.set_defaults(func=cmd_echo)
    p = sub.add_parser('pub', help='publish a message (YAML data)')
    p.add_argument('topic')
    p.add_argument('type')
    p.add_argument('data', nargs='?', default='{}')
    p.add_argument('--rate', '-r', type=float, default=0.0, help='repeat at R Hz')
    p.add_argument(
        '--times',
        '-t',
        type=int,
        default=0,
        help='publish N times (0: once, or forever with --rate)',
    )
    p.add_argument(
        '--wait-subscribers',
        type=float,
        default=DISCOVERY_TIMEOUT_S,
        help='wait up to S seconds for a subscriber first',
    )
    p.add_argument('--stamp', action='store_true', help='set header.stamp to now')
    p.set_defaults(func=cmd_pub)
    p = sub.add_parser('call', help='call a service (YAML request)')
    p.add_argument('service')
    p.add_argument('type')
    p.add_argument('data', nargs='?', default='{}')
    p.add_argument('--timeout', type=float, default=30.0)
    p.add_argument('--json', action='store_true')
    p.set_defaults(func=cmd_call)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=['tensegrity-topic'])  # not sys.argv: rcl parses A:=B there
    node = rclpy.create_node('tensegrity_topic_cli', start_parameter_services=False)
    try:
        return args.func(node, args)
    except ValueError as exc:
        print(f'tensegrity-topic: {exc}', file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
