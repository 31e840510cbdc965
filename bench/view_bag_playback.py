"""The view under a bag played fast: does the Foxglove stream keep up, or does a queue grow?

Records a run first (``scripts/demo.sh``'s lockstep square wave, or ``--bag``), then plays
its ``muscle/sensors`` at ``--rate`` times real time (``tensegrity-bag play``) into the
shape node and the view node, and reads the view's Foxglove WebSocket as a client would
(subscribed to ``/structure/scene``). Prints the shapes due (one per 40 ms of sample
stamps), those the shape node published, the markers the view published, the scenes the
client received, and how far the client fell behind the play: a queue that grows makes
the scenes' span at the client longer than the run's over the rate.

    python bench/view_bag_playback.py [--rate 10] [--bag runs/<run>/bag]
"""

from __future__ import annotations

import argparse
import json
import re
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from bench_graph import REPO, host_only_domain, launch, stop

from tensegrity_tools.processes import start_options

NS = '/tensegrity'


def _demo_bag(runs: Path) -> Path:
    subprocess.run(
        ['bash', str(REPO / 'scripts' / 'demo.sh'), '--runs', str(runs)],
        check=True,
        stdout=subprocess.DEVNULL,
        timeout=300,
    )
    return next(runs.glob('*/bag'))


def _port(log: Path, timeout: float = 30.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = re.search(r'Foxglove on ws://127\.0\.0\.1:(\d+)', log.read_text())
        if found:
            return int(found.group(1))
        time.sleep(0.1)
    raise RuntimeError('the view node logged no Foxglove port')


def _client(port: int, arrivals: list, stop_event: threading.Event) -> None:
    """Subscribe to the scene; record (arrival [s], the scene's log time [ns])."""
    import websocket

    ws = websocket.create_connection(
        f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'], timeout=1
    )
    try:
        while True:
            op = json.loads(ws.recv())
            if op['op'] == 'advertise':
                scene = [c for c in op['channels'] if c['topic'] == '/structure/scene']
                if scene:
                    break
        ws.send(
            json.dumps(
                {'op': 'subscribe', 'subscriptions': [{'id': 1, 'channelId': scene[0]['id']}]}
            )
        )
        while not stop_event.is_set():
            try:
                data = ws.recv()
            except websocket.WebSocketTimeoutException:
                continue
            if isinstance(data, bytes) and data[0] == 1:
                _, log_time = struct.unpack_from('<IQ', data, 1)
                arrivals.append((time.monotonic(), log_time))
    finally:
        ws.close()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--rate', type=float, default=10.0)
    ap.add_argument('--bag', type=Path)
    ap.add_argument('--domain', type=int, default=96)
    args = ap.parse_args()
    host_only_domain(args.domain)
    with tempfile.TemporaryDirectory() as tmp:
        bag = args.bag or _demo_bag(Path(tmp) / 'runs')
        log = Path(tmp) / 'view.log'
        ns = ['--ros-args', '-r', f'__ns:={NS}']
        procs = launch([['shape', *ns]])
        with open(log, 'w') as out:
            procs.append(
                subprocess.Popen(
                    ['view', *ns, '-p', 'foxglove_port:=0'],
                    cwd=REPO,
                    stdout=out,
                    stderr=out,
                    **start_options('view'),
                )
            )
        arrivals: list = []
        done = threading.Event()
        import rclpy

        from tensegrity_msgs.msg import StructureState

        rclpy.init()
        node = rclpy.create_node('view_bag_bench')
        from visualization_msgs.msg import MarkerArray

        shapes: list = []
        markers: list = []
        node.create_subscription(
            StructureState, f'{NS}/structure/state', lambda m: shapes.append(m), 1000
        )
        node.create_subscription(
            MarkerArray, f'{NS}/structure/markers', lambda m: markers.append(m), 1000
        )

        spinner = threading.Thread(target=_spin, args=(node, done), daemon=True)
        spinner.start()
        try:
            client = threading.Thread(target=_client, args=(_port(log), arrivals, done))
            client.start()
            time.sleep(3.0)  # the nodes discover each other
            play = [
                'tensegrity-bag',
                'play',
                str(bag),
                '--rate',
                str(args.rate),
                '--topics',
                f'{NS}/muscle/sensors',
                '--wait-subscribers',
                '10',
            ]
            subprocess.run(play, check=True, stdout=subprocess.DEVNULL, timeout=300)
            time.sleep(1.0)
        finally:
            done.set()
            client.join(timeout=5)
            spinner.join(timeout=5)
            stop(procs)
            node.destroy_node()
            rclpy.shutdown()
        due = _due_shapes(bag)
    print(
        f'{due} shapes due (one per 40 ms of sample stamps); the shape node published '
        f'{len(shapes)}, the view {len(markers)} marker arrays, the Foxglove client got '
        f'{len(arrivals)} scenes, at {args.rate:g}x'
    )
    _report(arrivals, args.rate)
    return 0


def _due_shapes(bag: Path) -> int:
    """How many samples the shape node's 25 Hz of sample stamps picks from the bag."""
    from tensegrity_tools.bag import read_bag

    stamps = [m.log_time for m in read_bag(bag, [f'{NS}/muscle/sensors'])]
    span = (max(stamps) - min(stamps)) * 1e-9
    return int(span / 0.04) + 1


def _spin(node, done: threading.Event) -> None:
    import rclpy

    while not done.is_set():
        rclpy.spin_once(node, timeout_sec=0.05)


def _report(arrivals: list, rate: float) -> None:
    """The scenes' pace at the client against the run's: a queue that grows makes the
    client's span longer than the run's over the rate, and the gaps grow through it."""
    if len(arrivals) < 20:
        print(f'only {len(arrivals)} scenes arrived')
        return
    a = np.array([x for x, _ in arrivals])
    t = np.array([y for _, y in arrivals]) * 1e-9
    behind = (a - a[0]) - (t - t[0]) / rate  # [s] how far the client fell behind the play
    print(
        f'the scenes span {a[-1] - a[0]:.2f} s at the client for {(t[-1] - t[0]) / rate:.2f} s '
        f'of played run; behind the play at the end {behind[-1] * 1e3:.0f} ms, '
        f'most {behind.max() * 1e3:.0f} ms'
    )


if __name__ == '__main__':
    sys.exit(main())
