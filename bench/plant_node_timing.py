"""Real-time mode of the plant node in the closed loop: does it hold the 10 ms period?

Starts plant (realtime), force_lookup, controller and a demand generator (10 mm bend
square wave) as their own processes on a private domain, and records every
``muscle/sensors`` sample for ``--seconds``. Prints the jitter of the sample period,
|interval - 10 ms|, p50/p99/max, from the sample stamps (when the plant published) and
from the arrival times here, and the samples missing.

    python bench/plant_node_timing.py [--seconds 60]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from bench_graph import host_only_domain, launch, stop


def _jitter(name: str, t: np.ndarray, period: float) -> None:
    d = np.abs(np.diff(t) - period) * 1e3
    print(
        f'{name}: jitter p50 {np.median(d):.3f} ms, p99 {np.percentile(d, 99):.3f} ms, '
        f'max {d.max():.3f} ms'
    )


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seconds', type=float, default=60.0)
    ap.add_argument('--domain', type=int, default=94)
    args = ap.parse_args()
    host_only_domain(args.domain)
    ns = ['--ros-args', '-r', '__ns:=/timing']
    cmds = [
        ['plant', *ns, '--params-file', 'config/plant.yaml'],
        ['force_lookup', *ns],
        ['controller', *ns, '--params-file', 'config/controller.yaml'],
        [
            'demand_generator',
            *ns,
            '-p',
            "kinds:=['square', 'constant', 'constant']",
            '-p',
            'amplitudes:=[0.01, 0.0, 0.0]',
            '-p',
            'periods:=[3.0, 3.0, 3.0]',
        ],
    ]
    procs = launch(cmds)
    import rclpy

    from tensegrity_msgs.msg import MuscleSensors
    from tensegrity_tools.ros_loop_entities import loop_subscription

    rclpy.init()
    node = rclpy.create_node('plant_timing_bench')
    stamps, arrivals = [], []

    def on_sample(m: MuscleSensors) -> None:
        arrivals.append(time.monotonic())
        stamps.append(m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec)

    loop_subscription(node, MuscleSensors, '/timing/muscle/sensors', on_sample, 100)
    try:
        deadline = time.monotonic() + 30
        while len(stamps) < 200 and time.monotonic() < deadline:  # start-up
            rclpy.spin_once(node, timeout_sec=0.05)
        stamps.clear()
        arrivals.clear()
        end = time.monotonic() + args.seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    finally:
        stop(procs)
        node.destroy_node()
        rclpy.shutdown()
    s, a = np.array(stamps), np.array(arrivals)
    expected = int(round((s[-1] - s[0]) / 0.01)) + 1
    print(f'{len(s)} samples in {s[-1] - s[0]:.1f} s ({expected - len(s)} missing)')
    _jitter('plant stamps', s, 0.01)
    _jitter('arrivals here', a, 0.01)
    return 0


if __name__ == '__main__':
    sys.exit(main())
