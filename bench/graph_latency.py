"""Latency of the running graph: sensor sample -> force_lookup -> controller -> command.

Starts ``force_lookup`` and ``controller`` as their own processes (on a private domain),
publishes MuscleSensors at the given rate, and times each ValveCommand by the stamp of
the sample it answers. Prints p50/p99 and the number of samples left unanswered.
Then the same for a baseline in the same run: the same topology of bare rclpy relays
(``bench/relay_node.py``: no computation), and the ratio of the two; what the baseline
takes is rclpy, its executor and Fast DDS on this machine at this moment.

    python bench/graph_latency.py --rate 100 --seconds 30
    python bench/graph_latency.py --rate 1000 --seconds 30 --no-baseline
    python bench/graph_latency.py --rate 1000 --seconds 60 --fused --state-every 10
    sudo python bench/graph_latency.py --two-hosts --no-baseline   # also across a veth link

With ``--two-hosts`` (root) the same graph is measured a second time in the same run with
this process (the DAQ's stand-in) in one network namespace and the nodes in another,
joined by a veth pair, over UDP (tests/two_hosts.py), and the ratio to one host printed.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from bench_graph import REPO, cpu_seconds, host_only_domain, launch, stop


def graph_commands(args, ns: str) -> list[list[str]]:
    """The real nodes' command lines (optionally under cProfile)."""
    argvs = []
    exes = ('force_lookup',) if args.lookup_only else ('force_lookup', 'controller')
    for exe in ('controller',) if args.fused else exes:
        argv = [exe, '--ros-args', '-r', f'__ns:={ns}']
        if exe == 'controller':
            argv += ['-p', f'sample_period:={1.0 / args.rate}']
            argv += ['-p', f'state_every:={args.state_every}']
            if args.fused:
                argv += ['-p', 'force_lookup:=true']
        if args.profile:
            os.makedirs(args.profile, exist_ok=True)
            argv = [
                sys.executable,
                '-m',
                'cProfile',
                '-o',
                f'{args.profile}/{exe}.prof',
                shutil.which(exe),
                *argv[1:],
            ]
        argvs.append(argv)
    return argvs


def baseline_commands(args, ns: str) -> list[list[str]]:
    roles = ('lookup',) if args.lookup_only else ('lookup', 'controller')
    if args.fused:
        roles = ('echo',)  # one hop: sensors -> command
    return [[sys.executable, str(REPO / 'bench' / 'relay_node.py'), role, ns] for role in roles]


def _process_name(argv: list[str]) -> str:
    """A node's executable, or a relay's script and role."""
    if Path(argv[0]).name.startswith('python'):
        return f'{Path(argv[1]).stem} {argv[2]}'
    return Path(argv[0]).name


def busy_loop(cpu: int) -> subprocess.Popen:
    """A process that keeps ``cpu`` busy (one halves what a node pinned there gets)."""
    return subprocess.Popen(
        ['taskset', '-c', str(cpu), sys.executable, '-c', 'while True: pass'],
        start_new_session=True,
        stderr=subprocess.DEVNULL,
    )


def measure(
    args, ns: str, argvs: list[list[str]], wants_demand: bool, prefix=(), env=None
) -> dict:
    """Start the processes, stream samples at the rate, time each answer by its stamp."""
    import threading

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile

    from tensegrity_msgs.msg import Demand, MuscleForces, MuscleSensors, ValveCommand

    # This node stands in for the DAQ node, so its loop topics are made the same way.
    from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription

    throttled = args.throttle and not prefix
    cpu = os.cpu_count() - 1
    if throttled:  # the nodes on the last CPU, shared with a busy loop; this process not
        prefix = ('taskset', '-c', str(cpu))
        os.sched_setaffinity(0, set(range(cpu)) or {cpu})
    procs = launch(argvs, prefix, env)
    hogs = [busy_loop(cpu) for _ in range(args.throttle)] if throttled else []
    node = rclpy.create_node('latency_bench_' + ns.strip('/'))
    qos = QoSProfile(depth=100)
    sensors = loop_publisher(node, MuscleSensors, f'{ns}/muscle/sensors', qos)
    demand = node.create_publisher(Demand, f'{ns}/demand', 10)
    sent: dict[int, float] = {}
    forces_seen: set[int] = set()
    latency: list[float] = []

    def key(msg) -> int:
        return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec

    steps: list[bool] = []  # per answer: a valve opened (a control step, not a hold)

    def on_answer(msg) -> None:
        if key(msg) in sent:
            latency.append(time.perf_counter() - sent.pop(key(msg)))
            steps.append(any(getattr(msg, 'command', ())))

    if args.lookup_only:
        loop_subscription(node, MuscleForces, f'{ns}/muscle/forces', on_answer, qos)
    else:
        loop_subscription(node, ValveCommand, f'{ns}/valve/command', on_answer, qos)
        # To tell, for a sample left unanswered, whether its force reached the graph.
        loop_subscription(
            node, MuscleForces, f'{ns}/muscle/forces', lambda m: forces_seen.add(key(m)), qos
        )
    deadline = time.monotonic() + 30
    out_topic = f'{ns}/muscle/forces' if args.lookup_only else f'{ns}/valve/command'
    readers = 1 if args.lookup_only or args.fused else 2
    while time.monotonic() < deadline and (
        sensors.get_subscription_count() < readers
        or (wants_demand and demand.get_subscription_count() < 1)
        or node.count_publishers(out_topic) < 1
    ):
        rclpy.spin_once(node, timeout_sec=0.05)
    for _ in range(20):
        demand.publish(Demand(position=[0.0, 0.0, 0.0], force=[200.0]))
        rclpy.spin_once(node, timeout_sec=0.05)
    period = 1.0 / args.rate
    # Receive in an executor thread (as a node would), publish from this one.
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    msg = MuscleSensors(
        pressure=[3e5] * 4,
        displacement=[0.0] * 4,
        voltage=[3.0] * 4 + [5.0] * 4,
        channel_status=[0] * 8,
    )

    def stream(count: int) -> int:
        """Publish ``count`` samples at the rate; returns the first one's stamp [ns]."""
        start = time.perf_counter()
        first = 0
        for i in range(count):
            delay = start + i * period - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            stamp = node.get_clock().now()
            msg.header.stamp = stamp.to_msg()
            sent[stamp.nanoseconds] = time.perf_counter()
            if i == 0:
                first = stamp.nanoseconds
            sensors.publish(msg)
        return first

    # Warm-up: for about the first half second after discovery, DDS may still be matching
    # the readers of the nodes to this writer, and some samples do not reach the
    # controller (it holds: stale feedback). Counted apart from the measurement.
    stream(int(args.warmup * args.rate))
    time.sleep(0.2)
    warmup_unanswered = len(sent)
    sent.clear()
    latency.clear()
    steps.clear()
    cpu0 = [cpu_seconds(p.pid) for p in procs]
    first_stamp = stream(int(args.seconds * args.rate))
    cpu1 = [cpu_seconds(p.pid) for p in procs]
    time.sleep(1.0)
    if hogs:
        stop(hogs, timeout=2.0)
    executor.shutdown(timeout_sec=5.0)
    spinner.join(timeout=5.0)  # before the node goes away under it
    stop(procs)
    node.destroy_node()
    unanswered = sorted(round((k - first_stamp) / (period * 1e9)) for k in sent)
    samples = int(args.seconds * args.rate)
    return {
        'cpu_us_per_sample': {
            _process_name(a): (c1 - c0) / samples * 1e6 for a, c0, c1 in zip(argvs, cpu0, cpu1)
        },
        'stepped': float(np.mean(steps)) if steps else 0.0,
        'latency_ms': np.array(latency) * 1e3,
        'unanswered': unanswered,
        'unanswered_with_force': sum(k in forces_seen for k in sent),
        'warmup_unanswered': warmup_unanswered,
    }


def report(name: str, r: dict, args) -> None:
    lat = r['latency_ms']
    print(
        f'{name}: rate {args.rate:g} Hz, {int(args.seconds * args.rate)} samples: latency '
        f'p50 {np.median(lat):.2f} ms, p99 {np.percentile(lat, 99):.2f} ms, '
        f'max {lat.max():.2f} ms; '
        f'unanswered {len(r["unanswered"])} '
        f'(warm-up: {r["warmup_unanswered"]} of {int(args.warmup * args.rate)})'
    )
    cpu = ', '.join(
        f'{name.split("/")[-1]} {us:.0f} us' for name, us in r['cpu_us_per_sample'].items()
    )
    print(f'  CPU per sample: {cpu}; answers that opened a valve: {100 * r["stepped"]:.1f} %')
    if r['unanswered'] and not args.lookup_only:
        print(
            f'  unanswered: {r["unanswered_with_force"]} had their force; '
            f'sample numbers {r["unanswered"][:20]}'
        )


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--rate', type=float, default=100.0)
    ap.add_argument('--seconds', type=float, default=20.0)
    ap.add_argument('--domain', type=int, default=90)
    ap.add_argument(
        '--warmup',
        type=float,
        default=2.0,
        help='seconds of samples sent first and counted apart [s]',
    )
    ap.add_argument(
        '--profile', metavar='DIR', help='run the nodes under cProfile, writing DIR/<node>.prof'
    )
    ap.add_argument(
        '--lookup-only',
        action='store_true',
        help='time sensor sample -> muscle/forces of the force_lookup node alone',
    )
    ap.add_argument(
        '--no-baseline', action='store_true', help='skip the baseline of bare rclpy relays'
    )
    ap.add_argument(
        '--fused',
        action='store_true',
        help='the controller with its own force lookup (force_lookup:=true): one hop, the '
        '1 kHz mode; baseline one bare relay',
    )
    ap.add_argument(
        '--state-every', type=int, default=1, help="the controller's state_every (1: every step)"
    )
    ap.add_argument(
        '--two-hosts',
        action='store_true',
        help='then measure the graph across a veth link between two network namespaces',
    )
    ap.add_argument(
        '--executor',
        choices=['single', 'events'],
        help="the nodes' executor (TENSEGRITY_EXECUTOR); then also the other one, same run",
    )
    ap.add_argument(
        '--throttle',
        type=int,
        default=0,
        metavar='N',
        help="the graph's nodes pinned to the last CPU beside N busy loops (1: half a core, "
        '3: a quarter), this process on the others',
    )
    ap.add_argument('--inside-host', help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.inside_host:
        return inside_host(args)
    host_only_domain(args.domain)
    if args.executor:
        os.environ['TENSEGRITY_EXECUTOR'] = args.executor
    import rclpy

    rclpy.init(args=[sys.argv[0]])
    graph = measure(
        args, '/bench', graph_commands(args, '/bench'), wants_demand=not args.lookup_only
    )
    report('graph', graph, args)
    if not args.no_baseline:
        base = measure(args, '/baseline', baseline_commands(args, '/baseline'), wants_demand=False)
        report('baseline (bare rclpy relays)', base, args)
        g, b = graph['latency_ms'], base['latency_ms']
        print(
            f'graph / baseline: p50 {np.median(g) / np.median(b):.2f}x, '
            f'p99 {np.percentile(g, 99) / np.percentile(b, 99):.2f}x'
        )
        relay = np.mean(list(base['cpu_us_per_sample'].values()))
        print(
            'CPU per sample against a bare relay (their mean): '
            + ', '.join(f'{n} {us / relay:.2f}x' for n, us in graph['cpu_us_per_sample'].items())
        )
    if args.executor:
        other = 'single' if args.executor == 'events' else 'events'
        os.environ['TENSEGRITY_EXECUTOR'] = other
        alt = measure(
            args, '/bench3', graph_commands(args, '/bench3'), wants_demand=not args.lookup_only
        )
        report(f'graph, {other} executor', alt, args)
        g, a = graph['latency_ms'], alt['latency_ms']
        print(
            f'{args.executor} / {other}: p50 {np.median(g) / np.median(a):.2f}x, '
            f'p99 {np.percentile(g, 99) / np.percentile(a, 99):.2f}x'
        )
    rclpy.shutdown()
    if args.two_hosts:
        split = two_hosts(args)
        report('graph across two hosts (veth, UDP)', split, args)
        g, t = graph['latency_ms'], split['latency_ms']
        print(
            f'two hosts / one host: p50 {np.median(t) / np.median(g):.2f}x, '
            f'p99 {np.percentile(t, 99) / np.percentile(g, 99):.2f}x'
        )
    return 0 if not graph['unanswered'] else 1


def two_hosts(args) -> dict:
    """The graph's nodes on one "host", a copy of this bench (the DAQ's stand-in) on the
    other: run there with --inside-host, it reports its measurement as JSON."""
    import json
    import subprocess

    sys.path.insert(0, str(REPO / 'tests'))
    from two_hosts import TwoHosts

    with TwoHosts('bench') as h:
        argv = [sys.executable, *sys.argv, '--inside-host', ' '.join(h.control.prefix())]
        out = subprocess.run(
            [*h.daq.prefix(), *argv],
            env={
                **os.environ,
                **h.daq.env(h.control),
                'TENSEGRITY_PEER_ENV': json.dumps(h.control.env(h.daq)),
            },
            capture_output=True,
            text=True,
            timeout=args.seconds * 3 + 120,
        )
    if out.returncode not in (0, 1):
        raise RuntimeError(out.stderr[-2000:])
    r = json.loads(out.stdout.splitlines()[-1])
    r['latency_ms'] = np.array(r['latency_ms'])
    return r


def inside_host(args) -> int:
    """--inside-host: measure with the nodes started under the given prefix, print JSON."""
    import json

    import rclpy

    rclpy.init(args=[sys.argv[0]])
    r = measure(
        args,
        '/bench2',
        graph_commands(args, '/bench2'),
        wants_demand=not args.lookup_only,
        prefix=args.inside_host.split(),
        env=json.loads(os.environ['TENSEGRITY_PEER_ENV']),
    )
    rclpy.shutdown()
    r['latency_ms'] = r['latency_ms'].tolist()
    print(json.dumps(r))
    return 0


if __name__ == '__main__':
    sys.exit(main())
