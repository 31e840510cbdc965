"""The live simulated graph: does the plant hold the 10 ms period, is every sample answered?

Starts plant (realtime), force_lookup, controller and a demand generator (10 mm bend
square wave) as their own processes on a private domain, and records every
``muscle/sensors`` sample, ``valve/command`` and ``controller/state`` for ``--seconds``.
Prints the jitter of the sample period, |interval - 10 ms|, p50/p99/max, from the sample
stamps (when the plant published) and from the arrival times here; the samples missing;
the samples no command answered; the holds by reason (stale feedback among them); and
each process's CPU time per sample from its own counters.

``--confine F`` (root) puts the controller and the force lookup each in a cgroup of its
own with a CFS quota of F of a core (``--quota-period`` 100 ms, as ``docker --cpus``
sets), and prints how many quota periods ran out (cpu.stat's nr_throttled).

    python bench/plant_node_timing.py [--seconds 60]
    sudo python bench/plant_node_timing.py --seconds 900 --confine 0.5
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from contextlib import ExitStack

import numpy as np
from bench_graph import (
    cpu_quota,
    cpu_seconds,
    host_only_domain,
    launch,
    square_wave_graph,
    stop,
    throttled_periods,
)

PERIOD = 0.01  # [s] the plant's sample period (config/plant.yaml)
CONFINED = ('force_lookup', 'controller')


def _jitter(name: str, t: np.ndarray, period: float) -> None:
    d = np.abs(np.diff(t) - period) * 1e3
    print(
        f'{name}: jitter p50 {np.median(d):.3f} ms, p99 {np.percentile(d, 99):.3f} ms, '
        f'max {d.max():.3f} ms'
    )


def _commands() -> list[list[str]]:
    return square_wave_graph('/timing')


class Recording:
    """What the bench saw: sensor stamps and arrivals, answered stamps, hold reasons."""

    def __init__(self) -> None:
        self.stamps: list[int] = []
        self.arrivals: list[float] = []
        self.answered: set[int] = set()
        self.holds: Counter[str] = Counter()
        self.window = 0  # samples in the measured window

    def clear(self) -> None:
        self.stamps.clear()
        self.arrivals.clear()
        self.answered.clear()
        self.holds.clear()

    def on_sample(self, m) -> None:
        self.arrivals.append(time.monotonic())
        self.stamps.append(m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)

    def on_command(self, m) -> None:
        self.answered.add(m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)

    def on_state(self, m) -> None:
        if m.holding:
            # The reason's kind, without the figures it carries ("... 3 samples (31 ms)").
            self.holds[m.hold_reason.split(' (')[0].split(':')[0]] += 1


def _record(args, procs, groups) -> tuple[Recording, dict[str, float], dict[str, tuple]]:
    """Record ``args.seconds`` after start-up: what came, each process's CPU time per
    sample, and each cgroup's (periods, throttled periods) over the same window."""
    import rclpy

    from tensegrity_msgs.msg import ControllerState, MuscleSensors, ValveCommand
    from tensegrity_tools.ros_loop_entities import loop_subscription

    rclpy.init()
    node = rclpy.create_node('plant_timing_bench')
    rec = Recording()
    loop_subscription(node, MuscleSensors, '/timing/muscle/sensors', rec.on_sample, 100)
    loop_subscription(node, ValveCommand, '/timing/valve/command', rec.on_command, 100)
    loop_subscription(node, ControllerState, '/timing/controller/state', rec.on_state, 100)
    try:
        deadline = time.monotonic() + 30
        while len(rec.stamps) < 200 and time.monotonic() < deadline:  # start-up
            rclpy.spin_once(node, timeout_sec=0.05)
        rec.clear()
        cpu0 = [cpu_seconds(p.pid) for p in procs]
        quota0 = {k: throttled_periods(g) for k, g in groups.items()}
        end = time.monotonic() + args.seconds
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
        cpu1 = [cpu_seconds(p.pid) for p in procs]
        quota = {
            k: tuple(b - a for a, b in zip(quota0[k], throttled_periods(g)))
            for k, g in groups.items()
        }
        rec.window = len(rec.stamps)  # the answers to these may come after the window
        n = max(rec.window, 1)
        cpu = {c[0]: (b - a) / n * 1e6 for c, a, b in zip(_commands(), cpu0, cpu1)}
        stop_at = time.monotonic() + 0.5  # the last samples' answers
        while time.monotonic() < stop_at:
            rclpy.spin_once(node, timeout_sec=0.05)
        return rec, cpu, quota
    finally:
        node.destroy_node()
        rclpy.shutdown()


def _report(rec: Recording, cpu: dict[str, float]) -> None:
    s = np.array(rec.stamps[: rec.window]) * 1e-9
    a = np.array(rec.arrivals[: rec.window])
    expected = int(round((s[-1] - s[0]) / PERIOD)) + 1
    print(f'{len(s)} samples in {s[-1] - s[0]:.1f} s ({expected - len(s)} missing)')
    _jitter('plant stamps', s, PERIOD)
    _jitter('arrivals here', a, PERIOD)
    unanswered = [k for k in rec.stamps[: rec.window] if k not in rec.answered]
    print(f'unanswered: {len(unanswered)} of {len(s)} samples')
    stale = sum(n for reason, n in rec.holds.items() if reason.startswith('feedback older'))
    print(f'holds for stale feedback: {stale}; all holds by reason: {dict(rec.holds)}')
    print('CPU per sample: ' + ', '.join(f'{k} {us:.0f} us' for k, us in cpu.items()))


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seconds', type=float, default=60.0)
    ap.add_argument('--domain', type=int, default=94)
    ap.add_argument(
        '--confine',
        type=float,
        metavar='F',
        help='the controller and the force lookup each limited to F of a core (root)',
    )
    ap.add_argument(
        '--quota-period', type=float, default=0.1, help='the CFS quota period [s] (--confine)'
    )
    args = ap.parse_args()
    host_only_domain(args.domain)
    procs = launch(_commands())
    try:
        with ExitStack() as quotas:
            groups = {}
            if args.confine:
                for cmd, p in zip(_commands(), procs):
                    if cmd[0] in CONFINED:
                        groups[cmd[0]] = quotas.enter_context(
                            cpu_quota(p.pid, cmd[0], args.confine, args.quota_period)
                        )
            rec, cpu, quota = _record(args, procs, groups)
            for name, (periods, throttled) in quota.items():
                print(
                    f'{name}: confined to {args.confine:g} of a core; quota ran out in '
                    f'{throttled} of {periods} periods of {args.quota_period * 1e3:.0f} ms'
                )
    finally:
        stop(procs)
    _report(rec, cpu)
    return 0


if __name__ == '__main__':
    sys.exit(main())
