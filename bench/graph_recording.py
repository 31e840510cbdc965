"""The whole simulated graph with the recorder: recorder CPU and bag size per minute at
100 Hz (real time), replay timing error, and the lockstep real-time factor of the graph.

    python bench/graph_recording.py [--seconds S]
    python bench/graph_recording.py --lockstep-only [--fused]   # the lockstep RTF alone

``--fused``: the controller with its own force lookup (``force_lookup:=true``), no
force_lookup node: one hop less per sample.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_graph import cpu_seconds, host_only_domain, launch, stop


def _graph(mode: str, fused: bool = False) -> list[subprocess.Popen]:
    ns = ['--ros-args', '-r', '__ns:=/tensegrity']
    sim = 'true' if mode == 'lockstep' else 'false'
    controller = ['controller', *ns, '--params-file', 'config/controller.yaml']
    controller += ['-p', f'use_sim_time:={sim}']
    cmds = [['plant', *ns, '--params-file', 'config/plant.yaml', '-p', f'mode:={mode}']]
    if fused:
        cmds.append(controller + ['-p', 'force_lookup:=true'])
    else:
        cmds += [['force_lookup', *ns, '-p', f'use_sim_time:={sim}'], controller]
    cmds.append(['demand_generator', *ns, '-p', f'use_sim_time:={sim}'])
    return launch(cmds)


def record(seconds: float, tmp: Path) -> Path:
    procs = _graph('realtime')
    bag = tmp / 'bag'
    try:
        time.sleep(6)
        rec = subprocess.Popen(
            ['tensegrity-bag', 'record', '-o', str(bag)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        procs.insert(0, rec)  # stopped first: it closes the bag
        time.sleep(2)
        c0, t0 = cpu_seconds(rec.pid), time.monotonic()
        time.sleep(seconds)
        c1, t1 = cpu_seconds(rec.pid), time.monotonic()
    finally:
        stop(procs)
    size = sum(f.stat().st_size for f in bag.glob('*.mcap'))
    minutes = (t1 - t0) / 60
    print(
        f'recorder: CPU {100 * (c1 - c0) / (t1 - t0):.1f} % of a core; '
        f'bag {size / 1e6 / minutes:.2f} MB per minute'
    )
    return bag


def replay_error(bag: Path) -> None:
    import rclpy

    from tensegrity_msgs.msg import MuscleSensors
    from tensegrity_tools.bag import read_bag

    rec = [m for m in read_bag(bag, ['/tensegrity/muscle/sensors'])]
    rclpy.init()
    node = rclpy.create_node('replay_bench')
    arrivals = []
    node.create_subscription(
        MuscleSensors, '/bench/replayed', lambda m: arrivals.append(time.monotonic()), 1000
    )
    player = subprocess.Popen(
        [
            'tensegrity-bag',
            'play',
            str(bag),
            '--topics',
            '/tensegrity/muscle/sensors',
            '--remap',
            '/tensegrity/muscle/sensors:=/bench/replayed',
            '--wait-subscribers',
            '20',
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    give_up = time.monotonic() + 30 + len(rec) / 100  # the bag's length at 100 Hz, and more
    try:
        while player.poll() is None and time.monotonic() < give_up:
            rclpy.spin_once(node, timeout_sec=0.01)
    finally:
        stop([player])
    end = time.monotonic() + 1
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.01)
    node.destroy_node()
    rclpy.shutdown()
    n = min(len(arrivals), len(rec))
    want = np.array([m.log_time for m in rec[:n]]) * 1e-9
    got = np.array(arrivals[:n])
    err = (got - got[0]) - (want - want[0])
    err -= np.median(err)
    print(
        f'replay: {n}/{len(rec)} messages, '
        f'timing error p50 {np.median(np.abs(err)) * 1e3:.2f} ms, '
        f'p99 {np.percentile(np.abs(err), 99) * 1e3:.2f} ms'
    )


def lockstep_rtf(seconds: float, fused: bool = False) -> None:
    import rclpy
    from rosgraph_msgs.msg import Clock

    procs = _graph('lockstep', fused)
    rclpy.init()
    node = rclpy.create_node('rtf_bench')
    clock = []
    node.create_subscription(
        Clock,
        '/clock',
        lambda m: clock.append((time.monotonic(), m.clock.sec + 1e-9 * m.clock.nanosec)),
        10,
    )
    while not clock or clock[-1][1] < 2.0:
        rclpy.spin_once(node, timeout_sec=0.05)
    w0, s0 = clock[-1]
    while clock[-1][1] < s0 + seconds:
        rclpy.spin_once(node, timeout_sec=0.05)
    w1, s1 = clock[-1]
    node.destroy_node()
    rclpy.shutdown()
    stop(procs)
    print(
        f'lockstep graph{" (fused)" if fused else ""}: {s1 - s0:.1f} s simulated in '
        f'{w1 - w0:.1f} s: real-time factor {(s1 - s0) / (w1 - w0):.2f}'
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seconds', type=float, default=30.0)
    ap.add_argument('--lockstep-only', action='store_true')
    ap.add_argument('--fused', action='store_true', help='the controller does the force lookup')
    args = ap.parse_args()
    host_only_domain(int(os.environ.get('ROS_DOMAIN_ID', 92)))
    if args.lockstep_only:
        lockstep_rtf(min(args.seconds, 20.0), args.fused)
        return
    tmp = Path(tempfile.mkdtemp())
    bag = record(args.seconds, tmp)
    replay_error(bag)
    lockstep_rtf(min(args.seconds, 20.0))


if __name__ == '__main__':
    main()
