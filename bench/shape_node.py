"""The shape node on the live simulated rig at 100 Hz: does it keep up, how close is it?

Starts the plant (real time, its own ``plant/structure_state`` at every sample), the force
lookup, the controller, a 10 mm bend square wave and the shape node solving every sample
(``publish_rate`` 100 Hz), as their own processes on a private domain, and records both
structure states for ``--seconds``. Prints: samples solved (of the sensor samples sent),
the shape's latency (arrival here less the sample's stamp) p50/p99, the shape node's CPU
time per sample against the plant's (its own counters, the same run), and the node
positions solved from the sensors against the plant's own at the same stamps: at rest
(every node of the plant slower than 1 mm/s and every pressure steady within 200 Pa over
the last 200 ms) and over the whole run
(in motion the statics leave out the structure's inertia and damping).

    python bench/shape_node.py [--seconds 60]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np
from bench_graph import cpu_seconds, host_only_domain, launch, square_wave_graph, stop

NS = '/shapebench'
REST_SPEED = 1e-3  # [m/s] at rest: every node slower than this
REST_PRESSURE = 200.0  # [Pa] and every muscle's pressure steady within this
REST_WINDOW = 20  # [samples] for this long (200 ms: a turning point is not rest)


def _commands() -> list[list[str]]:
    graph = square_wave_graph(NS, ['-p', 'structure_state_rate:=100.0'])
    ros = ['--ros-args', '-r', f'__ns:={NS}']
    return [*graph, ['shape', *ros, '-p', 'publish_rate:=100.0']]


def _stamp(m) -> int:
    return m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec


def _record(seconds: float, procs) -> tuple[dict, dict, dict, list[float], float]:
    import rclpy

    from tensegrity_msgs.msg import MuscleSensors, StructureState
    from tensegrity_tools.ros_loop_entities import loop_subscription

    rclpy.init()
    node = rclpy.create_node('shape_bench')
    solved, truth, sensors, latency = {}, {}, {}, []

    def on_shape(m) -> None:
        latency.append(time.time() - _stamp(m) * 1e-9)
        solved[_stamp(m)] = np.asarray(m.node_positions)

    loop_subscription(node, StructureState, f'{NS}/structure/state', on_shape, 1000)
    loop_subscription(
        node,
        StructureState,
        f'{NS}/plant/structure_state',
        lambda m: truth.__setitem__(
            _stamp(m), (np.asarray(m.node_positions), np.asarray(m.muscle_pressure))
        ),
        1000,
    )
    loop_subscription(
        node,
        MuscleSensors,
        f'{NS}/muscle/sensors',
        lambda m: sensors.__setitem__(_stamp(m), 1),
        1000,
    )
    try:
        deadline = time.monotonic() + 60
        while len(solved) < 200 and time.monotonic() < deadline:  # start-up
            rclpy.spin_once(node, timeout_sec=0.05)
        for d in (solved, truth, sensors):
            d.clear()
        latency.clear()
        shape = procs[-1].pid
        cpu0 = (cpu_seconds(shape), cpu_seconds(procs[0].pid))
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        cpu1 = (cpu_seconds(shape), cpu_seconds(procs[0].pid))
        cpu = {'shape': cpu1[0] - cpu0[0], 'plant': cpu1[1] - cpu0[1]}
        settle = time.monotonic() + 0.5
        while time.monotonic() < settle:
            rclpy.spin_once(node, timeout_sec=0.05)
        return solved, truth, sensors, latency, cpu
    finally:
        node.destroy_node()
        rclpy.shutdown()


def _report(solved, truth, sensors, latency, cpu) -> None:
    common = sorted(set(solved) & set(truth))
    n = len(sensors)
    print(f'solved {len(set(solved) & set(sensors))} of {n} sensor samples')
    lat = np.array(latency) * 1e3
    print(
        f'shape latency (arrival - stamp): p50 {np.median(lat):.2f} ms, '
        f'p99 {np.percentile(lat, 99):.2f} ms'
    )
    print(
        f"CPU a sample: shape node {cpu['shape'] / n * 1e6:.0f} us, "
        f"plant {cpu['plant'] / n * 1e6:.0f} us (shape / plant {cpu['shape'] / cpu['plant']:.2f}x)"
    )
    err = np.array([np.abs(solved[k] - truth[k][0]).max() for k in common]) * 1e3
    speed, change = _rest_measures(truth, common)
    rest = err[(speed < REST_SPEED) & (change < REST_PRESSURE)]
    if rest.size == 0:
        rest = np.array([np.nan])
    print(
        f'node positions, solved - plant [mm]: at rest (every node slower than '
        f'{REST_SPEED * 1e3:g} mm/s, every pressure within {REST_PRESSURE:g} Pa, over the '
        f'last 200 ms) p50 {np.median(rest):.4f}, max '
        f'{rest.max():.4f} ({rest.size} samples); whole run p50 {np.median(err):.4f}, '
        f'max {err.max():.4f} ({err.size})'
    )


def _rest_measures(truth: dict, stamps: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """The plant's fastest node speed [m/s] and largest pressure change [Pa] over the
    ``REST_WINDOW`` samples before each stamp (inf where the record is too short)."""
    order = sorted(truth)
    index = {k: i for i, k in enumerate(order)}
    X = np.array([truth[k][0] for k in order])
    P = np.array([truth[k][1] for k in order])
    t = np.array(order) * 1e-9
    speed, change = [], []
    for k in stamps:
        i = index[k]
        if i < REST_WINDOW:
            speed.append(np.inf)
            change.append(np.inf)
            continue
        w = slice(i - REST_WINDOW, i + 1)
        v = np.abs(np.diff(X[w], axis=0)).max(axis=1) / np.diff(t[w])
        speed.append(v.max())
        change.append(np.ptp(P[w], axis=0).max())
    return np.array(speed), np.array(change)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seconds', type=float, default=60.0)
    ap.add_argument('--domain', type=int, default=95)
    args = ap.parse_args()
    host_only_domain(args.domain)
    procs = launch(_commands())
    try:
        result = _record(args.seconds, procs)
    finally:
        stop(procs)
    _report(*result)
    return 0


if __name__ == '__main__':
    sys.exit(main())
