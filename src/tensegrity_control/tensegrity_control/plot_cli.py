"""``tensegrity-plot BAG [--out DIR]``: figures and metrics of a recorded run.

Reads ``/tensegrity/controller/state`` and ``/tensegrity/muscle/sensors`` (and
``muscle/forces``) from an MCAP bag and writes, like the thesis's figures, demand and
feedback per DOF with the mean force, and muscle pressure, force and displacement; and
``metrics.json`` (:mod:`tensegrity_control.response_metrics`, as ``tensegrity-scenario``):
per DOF the steady-state error (mean |error| over the last 20 % of every constant-demand
segment), the force error, a limit-cycle verdict and, for sinusoidal demands, phase lag
and amplitude ratio.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_control.response_metrics import DOF_NAMES, response_metrics
from tensegrity_tools.bag import BagError, BagInfo, read_bag


def _decode(bag: Path, topics: list[str]):
    import struct

    from mcap.exceptions import McapError
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out = {t: [] for t in topics}
    files = sorted(bag.glob('*.mcap')) if bag.is_dir() else [bag]
    with open(files[0], 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        try:
            for _, channel, message, msg in reader.iter_decoded_messages(topics=topics):
                out[channel.topic].append((message.log_time, msg))
        except (
            McapError,
            EOFError,
            ValueError,
            struct.error,
        ) as exc:  # truncated: keep what was read
            print(f'tensegrity-plot: stopped reading: {exc}', file=sys.stderr)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-plot',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('bag', type=Path)
    p.add_argument('--out', type=Path)
    p.add_argument('--namespace', default='/tensegrity')
    args = p.parse_args(argv)
    ns = args.namespace.rstrip('/')
    topics = [f'{ns}/controller/state', f'{ns}/muscle/sensors', f'{ns}/muscle/forces']
    try:
        report = BagInfo(args.bag)
        if not any(True for _ in read_bag(args.bag, topics[:1], report)):
            raise BagError(f'{args.bag}: no {topics[0]} messages')
    except BagError as exc:
        print(f'tensegrity-plot: {exc}', file=sys.stderr)
        return 2
    data = _decode(args.bag, topics)
    states = [m for _, m in data[topics[0]] if not m.holding and len(m.position_demand)]
    if len(states) < 10:
        print('tensegrity-plot: fewer than 10 control steps in the bag', file=sys.stderr)
        return 2
    t = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in states])
    t = t - t[0]
    demand = np.array([m.position_demand for m in states])
    feedback = np.array([m.position_feedback for m in states])
    force = np.array([m.force_feedback[0] for m in states])
    force_demand = np.array([m.force_demand[0] for m in states])
    u = np.array([m.u for m in states])
    metrics = response_metrics(t, demand, feedback, force, force_demand, u)
    metrics['samples'] = len(states)
    out = args.out or args.bag.parent / f'{args.bag.name}_plots'
    out.mkdir(parents=True, exist_ok=True)
    (out / 'metrics.json').write_text(json.dumps(metrics, indent=2))
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for k in range(min(3, demand.shape[1])):
        ax[k].plot(t, demand[:, k] * 1e3, 'k--', label='demand')
        ax[k].plot(t, feedback[:, k] * 1e3, label='feedback')
        ax[k].set_ylabel(f'{DOF_NAMES[k]} [mm]')
    ax[0].legend()
    ax[3].plot(t, force)
    ax[3].plot(t, force_demand, 'k--')
    ax[3].set(ylabel='mean force [N]', xlabel='time [s]')
    fig.savefig(out / 'response.png', dpi=100)
    sensors = data[topics[1]]
    if sensors:
        ts = np.array([lt for lt, _ in sensors]) * 1e-9
        ts = ts - ts[0]
        fig2, ax2 = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
        ax2[1].plot(ts, np.array([m.pressure for _, m in sensors]) / 1e5)
        ax2[1].set_ylabel('pressure [bar gauge]')
        ax2[2].plot(ts, np.array([m.displacement for _, m in sensors]) * 1e3)
        ax2[2].set(ylabel='displacement [mm]', xlabel='time [s]')
        forces = data[topics[2]]
        if forces:
            tf = np.array([lt for lt, _ in forces]) * 1e-9
            ax2[0].plot(tf - tf[0], np.array([m.force for _, m in forces]))
        ax2[0].set_ylabel('muscle force [N]')
        fig2.savefig(out / 'muscles.png', dpi=100)
    plt.close('all')
    print(json.dumps(metrics, indent=2))
    print(f'plots and metrics in {out}', file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
