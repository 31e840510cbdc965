"""Sample -> valve write through the rig's default graph, on the fake board.

Starts ``daq`` (fake board, ``config/daq.yaml`` otherwise), ``force_lookup`` and
``controller`` with their shipped parameter files as their own processes on a private
domain, sends a bend demand that alternates every 0.5 s (so the valves switch), and reads
``valve/command`` and ``valve/state`` here for ``--seconds``. Then the same graph again with
``write_on_arrival:=false`` (the one-sample delay, the baseline, same run). For each:

- the share of commands written in the sample they answer (a ``valve/state`` that answers
  the command's sample and carries that command);
- sample -> command latency (the command's arrival here minus its sample's stamp: one
  host, one clock) and sample -> valve write (``write_time`` minus the stamp), p50 / p99,
  and what the write adds (their p50 difference: the DAQ's receipt, interlocks, write).

    python bench/daq_write_timing.py [--seconds 600] [--baseline-seconds 60] [--rate 100]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from bench_graph import host_only_domain, launch, stop


def _ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def measure(seconds: float, rate: float, on_arrival: bool, ns: str) -> dict:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from tensegrity_msgs.msg import Demand, ValveCommand, ValveState

    common = ['--ros-args', '-r', f'__ns:={ns}']
    procs = launch(
        [
            ['daq', *common, '--params-file', 'config/daq.yaml', '-p', 'backend:=fake',
             '-p', f'sample_rate:={rate}', '-p', f'write_on_arrival:={str(on_arrival).lower()}'],
            ['force_lookup', *common, '--params-file', 'config/force_lookup.yaml'],
            ['controller', *common, '--params-file', 'config/controller.yaml',
             '-p', f'sample_period:={1.0 / rate}'],
        ]
    )  # fmt: skip
    node = rclpy.create_node(f'daq_write_timing_{int(on_arrival)}')
    commands: list[tuple[int, int]] = []  # (stamp, arrival here) [ns]
    states: list[tuple[int, int, int]] = []  # (stamp, command stamp, write time) [ns]
    clock = node.get_clock()

    def on_command(msg) -> None:
        commands.append((_ns(msg.header.stamp), clock.now().nanoseconds))

    def on_state(msg) -> None:
        states.append((_ns(msg.header.stamp), _ns(msg.command_stamp), _ns(msg.write_time)))

    node.create_subscription(ValveCommand, f'{ns}/valve/command', on_command, 1000)
    node.create_subscription(ValveState, f'{ns}/valve/state', on_state, 1000)
    demand = node.create_publisher(Demand, f'{ns}/controller/demand', 10)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    try:
        deadline = time.monotonic() + 60
        while len(commands) < 20 and time.monotonic() < deadline:
            bend = 0.005 if int(time.monotonic() * 2) % 2 else -0.005
            demand.publish(Demand(position=[bend, 0.0, 0.0], force=[150.0]))
            ex.spin_once(timeout_sec=0.05)
        commands.clear()
        states.clear()
        end = time.monotonic() + seconds
        last = 0.0
        while time.monotonic() < end:
            if time.monotonic() - last >= 0.5:
                last = time.monotonic()
                bend = 0.005 if int(last * 2) % 2 else -0.005
                demand.publish(Demand(position=[bend, 0.0, 0.0], force=[150.0]))
            ex.spin_once(timeout_sec=0.01)
    finally:
        stop(procs)
        ex.shutdown(timeout_sec=1)
        node.destroy_node()
    answered = {s for s, _ in commands}
    in_sample = {s for s, c, _ in states if s == c and s in answered}
    write = np.array([w - s for s, c, w in states if s == c and s in answered]) * 1e-6
    command = np.array([a - s for s, a in commands]) * 1e-6
    first_write = {}
    for s, c, w in states:  # baseline: the first write that carries the command
        if c in answered and c not in first_write:
            first_write[c] = w - c
    carried = np.array(list(first_write.values())) * 1e-6
    return {
        'commands': len(answered),
        'in_sample': len(in_sample),
        'command_ms': command,
        'write_ms': write if on_arrival else carried,
    }


def _p(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) if x.size else float('nan')


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=60.0)
    ap.add_argument('--baseline-seconds', type=float, help='the baseline run (default: --seconds)')
    ap.add_argument('--rate', type=float, default=100.0)
    ap.add_argument('--domain', type=int, default=87)
    args = ap.parse_args()
    host_only_domain(args.domain)
    import rclpy

    rclpy.init()
    try:
        for on_arrival in (True, False):
            seconds = args.seconds if on_arrival else args.baseline_seconds or args.seconds
            r = measure(seconds, args.rate, on_arrival, f'/dwt{int(on_arrival)}')
            label = 'on arrival' if on_arrival else 'at the next sample (baseline)'
            c, w = r['command_ms'], r['write_ms']
            share = 100.0 * r['in_sample'] / max(r['commands'], 1)
            print(
                f'{label}: {r["commands"]} commands, {share:.2f} % written in the sample they '
                f'answer; sample -> command p50 {_p(c, 50):.2f} ms, p99 {_p(c, 99):.2f} ms; '
                f'sample -> valve write p50 {_p(w, 50):.2f} ms, p99 {_p(w, 99):.2f} ms '
                f'(the write adds {_p(w, 50) - _p(c, 50):.2f} ms at p50)'
            )
    finally:
        rclpy.shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
