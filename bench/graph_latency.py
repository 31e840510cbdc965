"""Latency of the running graph: sensor sample -> force_lookup -> controller -> command.

Starts ``force_lookup`` and ``controller`` as their own processes (on a private domain),
publishes MuscleSensors at the given rate, and times each ValveCommand by the stamp of
the sample it answers. Prints p50/p99 and the number of samples left unanswered.
Then the same for a baseline in the same run: the same topology of bare rclpy relays
(``bench/relay_node.py``: no computation), and the ratio of the two; what the baseline
takes is rclpy, its executor and Fast DDS on this machine at this moment. Up to 200 Hz
the two are measured together, their samples interleaved (the baseline's half a period
after the graph's), so that both meet the same machine; above, or throttled, one after
the other.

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


class Chain:
    """One graph under measurement: its processes, this node's ends of its topics, and
    what came back (each answer timed by the stamp of the sample it answers)."""

    def __init__(self, node, ns: str, argvs: list[list[str]], wants_demand: bool, args) -> None:
        from rclpy.qos import QoSProfile

        from tensegrity_msgs.msg import Demand, MuscleForces, MuscleSensors, ValveCommand

        # This node stands in for the DAQ node, so its loop topics are made the same way.
        from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription

        self.ns, self.argvs, self.wants_demand = ns, argvs, wants_demand
        qos = QoSProfile(depth=100)
        self.sensors = loop_publisher(node, MuscleSensors, f'{ns}/muscle/sensors', qos)
        self.demand = node.create_publisher(Demand, f'{ns}/demand', 10)
        self.sent: dict[int, float] = {}
        self.forces_seen: dict[int, float] = {}  # stamp -> when its forces came back
        self.hops: list[tuple[float, float]] = []  # per answer: (sample -> forces, -> command)
        self.latency: list[float] = []
        self.steps: list[bool] = []  # per answer: a valve opened (a control step, not a hold)
        if args.lookup_only:
            loop_subscription(node, MuscleForces, f'{ns}/muscle/forces', self.on_answer, qos)
        else:
            loop_subscription(node, ValveCommand, f'{ns}/valve/command', self.on_answer, qos)
            # To tell, for a sample left unanswered, whether its force reached the graph.
            loop_subscription(
                node,
                MuscleForces,
                f'{ns}/muscle/forces',
                lambda m: self.forces_seen.setdefault(key(m), time.perf_counter()),
                qos,
            )
        self.out_topic = f'{ns}/muscle/forces' if args.lookup_only else f'{ns}/valve/command'
        self.readers = 1 if args.lookup_only or args.fused else 2
        self.procs: list[subprocess.Popen] = []

    def on_answer(self, msg) -> None:
        k = key(msg)
        if k in self.sent:
            now, sent = time.perf_counter(), self.sent.pop(k)
            self.latency.append(now - sent)
            self.steps.append(any(getattr(msg, 'command', ())))
            forces = self.forces_seen.get(k)
            if forces is not None:  # (the hops as this process sees them: both its reads)
                self.hops.append((forces - sent, now - forces))

    def ready(self, node) -> bool:
        return (
            self.sensors.get_subscription_count() >= self.readers
            and (not self.wants_demand or self.demand.get_subscription_count() >= 1)
            and node.count_publishers(self.out_topic) >= 1
        )

    def clear(self) -> None:
        self.sent.clear()
        self.latency.clear()
        self.steps.clear()
        self.hops.clear()


def key(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def measure(
    args, ns: str, argvs: list[list[str]], wants_demand: bool, prefix=(), env=None
) -> dict:
    """Start the processes, stream samples at the rate, time each answer by its stamp."""
    return measure_interleaved(args, [(ns, argvs, wants_demand)], prefix, env)[0]


def measure_interleaved(args, graphs, prefix=(), env=None) -> list[dict]:
    """Each of ``graphs`` ((ns, argvs, wants_demand)) at the rate, in the same run: their
    samples interleaved, each graph's a fraction of a period after the one before, so
    that every graph meets the same machine (a VM's speed drifts by tens of percent over
    minutes: graphs measured one after another are measured on different machines).
    """
    import threading

    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from tensegrity_msgs.msg import Demand, MuscleSensors

    throttled = args.throttle and not prefix
    cpu = os.cpu_count() - 1
    if throttled:  # the nodes on the last CPU, shared with a busy loop; this process not
        prefix = ('taskset', '-c', str(cpu))
        os.sched_setaffinity(0, set(range(cpu)) or {cpu})
    node = rclpy.create_node('latency_bench_' + graphs[0][0].strip('/'))
    chains = [Chain(node, ns, argvs, wants, args) for ns, argvs, wants in graphs]
    for chain in chains:
        chain.procs = launch(chain.argvs, prefix, env)
    hogs = [busy_loop(cpu) for _ in range(args.throttle)] if throttled else []
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and not all(c.ready(node) for c in chains):
        rclpy.spin_once(node, timeout_sec=0.05)
    for _ in range(20):
        for chain in chains:
            if chain.wants_demand:
                chain.demand.publish(Demand(position=[0.0, 0.0, 0.0], force=[200.0]))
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
        voltage=[3.0] * 8,
        channel_status=[0] * 8,
    )
    offset = period / len(chains)

    def stream(count: int) -> int:
        """Publish ``count`` samples to each graph at the rate; returns the first one's
        stamp [ns]."""
        start = time.perf_counter()
        first = 0
        for i in range(count):
            for k, chain in enumerate(chains):
                delay = start + i * period + k * offset - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
                stamp = node.get_clock().now()
                msg.header.stamp = stamp.to_msg()
                chain.sent[stamp.nanoseconds] = time.perf_counter()
                if i == 0 and k == 0:
                    first = stamp.nanoseconds
                chain.sensors.publish(msg)
        return first

    # Warm-up: for about the first half second after discovery, DDS may still be matching
    # the readers of the nodes to this writer, and some samples do not reach the
    # controller (it holds: stale feedback). Counted apart from the measurement.
    stream(int(args.warmup * args.rate))
    time.sleep(0.2)
    warmup_unanswered = [len(c.sent) for c in chains]
    for chain in chains:
        chain.clear()
    procs = [p for c in chains for p in c.procs]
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
    samples = int(args.seconds * args.rate)
    used = {p.pid: (c1 - c0) / samples * 1e6 for p, c0, c1 in zip(procs, cpu0, cpu1)}
    return [
        {
            'cpu_us_per_sample': {_process_name(a): used[p.pid] for a, p in zip(c.argvs, c.procs)},
            'stepped': float(np.mean(c.steps)) if c.steps else 0.0,
            'latency_ms': np.array(c.latency) * 1e3,
            'hops_ms': np.array(c.hops).reshape(-1, 2) * 1e3,
            'unanswered': sorted(round((k - first_stamp) / (period * 1e9)) for k in c.sent),
            'unanswered_with_force': sum(k in c.forces_seen for k in c.sent),
            'warmup_unanswered': w,
        }
        for c, w in zip(chains, warmup_unanswered)
    ]


#: The longest sample period at which graph and baseline are measured one after the other
#: [s]: at shorter ones (above 200 Hz) two graphs half a period apart would share the CPU
#: (an answer takes 1-3 ms), and each would measure the other.
INTERLEAVE_MIN_PERIOD = 5e-3


def sequential(args) -> bool:
    """Whether the baseline is measured after the graph, not interleaved with it: at more
    than 200 Hz (:data:`INTERLEAVE_MIN_PERIOD`), or throttled (both on the one CPU)."""
    return bool(args.throttle) or 1.0 / args.rate < INTERLEAVE_MIN_PERIOD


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
    hops = r['hops_ms']
    if len(hops):
        p50, p99 = np.median(hops, axis=0), np.percentile(hops, 99, axis=0)
        print(
            f'  hops: sample -> forces p50 {p50[0]:.2f} / p99 {p99[0]:.2f} ms, '
            f'forces -> command p50 {p50[1]:.2f} / p99 {p99[1]:.2f} ms'
        )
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
    graphs = [('/bench', graph_commands(args, '/bench'), not args.lookup_only)]
    baseline = ('/baseline', baseline_commands(args, '/baseline'), False)
    if args.no_baseline:
        (graph,) = measure_interleaved(args, graphs)
    elif sequential(args):
        (graph,), (base,) = (
            measure_interleaved(args, graphs),
            measure_interleaved(args, [baseline]),
        )
    else:
        graph, base = measure_interleaved(args, [*graphs, baseline])
    print(f'baseline {"after the graph" if sequential(args) else "interleaved with the graph"}')
    report('graph', graph, args)
    if not args.no_baseline:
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
