"""DAQ node timing with the fake backend: sample publish jitter and command -> DO write time.

Starts the ``daq`` node (fake board) as its own process at 100 Hz and 1 kHz; measures the
sample stamps' period jitter and the receive-time jitter here, then publishes valve
commands, each stamped with the newest sample (as a controller answers it), and reads the
fake board's output log (CLOCK_MONOTONIC) to time each command's arrival at the digital
outputs: the DAQ writes a command that answers its newest sample on arrival.

    python bench/daq_timing.py [--seconds S]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from bench_graph import host_only_domain

from tensegrity_tools.processes import stop_groups


def run(rate: float, seconds: float, repo: Path) -> None:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    from tensegrity_msgs.msg import MuscleSensors, ValveCommand

    tmp = Path(tempfile.mkdtemp())
    log = tmp / 'out.jsonl'
    ns = f'/daqbench{int(rate)}'
    proc = subprocess.Popen(
        [
            'daq',
            '--ros-args',
            '-r',
            f'__ns:={ns}',
            '-p',
            'backend:=fake',
            '-p',
            f'sample_rate:={rate}',
            '-p',
            'watchdog_timeout:=10.0',
            '-p',
            f'calibration_file:={repo}/config/daq_calibration.yaml',
            '-p',
            f'fake_output_log:={log}',
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        node = rclpy.create_node(f'daq_bench_{int(rate)}')
        stamps, arrivals, newest = [], [], []

        def on_sample(msg):
            newest[:] = [msg.header.stamp]
            stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
            arrivals.append(time.monotonic())

        node.create_subscription(MuscleSensors, f'{ns}/muscle/sensors', on_sample, 1000)
        pub = node.create_publisher(ValveCommand, f'{ns}/valve/command', 10)
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        threading.Thread(target=ex.spin, daemon=True).start()
        deadline = time.monotonic() + 30
        while (
            len(stamps) < 20 or pub.get_subscription_count() < 1
        ) and time.monotonic() < deadline:
            time.sleep(0.05)
        stamps.clear()
        arrivals.clear()
        time.sleep(seconds)
        period = np.diff(stamps)
        recv = np.diff(arrivals)
        sent = []
        for i in range(200):
            u = [1, 0, 0, 0] if i % 2 == 0 else [0, 1, 0, 0]
            command = ValveCommand(command=u)
            command.header.stamp = newest[0]
            sent.append((time.monotonic(), u))
            pub.publish(command)
            time.sleep(0.02 + 0.003 * (i % 7))
        time.sleep(0.2)
        outputs = [json.loads(x) for x in log.read_text().splitlines()]
        delays = []
        for t, u in sent:
            match = [
                o['t'] for o in outputs if o['t'] >= t and o['supply'] == [bool(x > 0) for x in u]
            ]
            if match:
                delays.append(match[0] - t)
    finally:
        stop_groups([('daq', proc)], signal.SIGTERM)
    ex.shutdown(timeout_sec=1)
    node.destroy_node()
    d = np.array(delays) * 1e3
    print(
        f'{rate:g} Hz: sample period p50 {np.median(period) * 1e3:.3f} ms, jitter p99 '
        f'{np.percentile(np.abs(period - 1 / rate), 99) * 1e3:.3f} ms (stamps), '
        'receive jitter p99 '
        f'{np.percentile(np.abs(recv - 1 / rate), 99) * 1e3:.3f} ms; command -> DO write p50 '
        f'{np.median(d):.2f} ms, p99 {np.percentile(d, 99):.2f} ms ({len(d)}/{len(sent)} matched)'
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seconds', type=float, default=10.0)
    args = ap.parse_args()
    host_only_domain(int(os.environ.get('ROS_DOMAIN_ID', 91)))
    import rclpy

    rclpy.init()
    repo = Path(__file__).resolve().parents[1]
    for rate in (100.0, 1000.0):
        run(rate, args.seconds, repo)
    rclpy.shutdown()


if __name__ == '__main__':
    main()
