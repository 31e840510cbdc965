"""``tensegrity-plot BAG [--out DIR]``: figures and metrics of a recorded run.

Reads ``/tensegrity/controller/state`` and ``/tensegrity/muscle/sensors`` (and
``muscle/forces``) from an MCAP bag and writes, like the thesis's figures, demand and
feedback per DOF with the mean force, and muscle pressure, force and displacement; and
``metrics.json``: per DOF the steady-state error (mean |error| over the last 20 % of every
constant-demand segment), the force error, a limit-cycle verdict (sustained valve
reversals in those windows) and, for sinusoidal demands, phase lag and amplitude ratio.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_tools.bag import BagError, BagInfo, read_bag

DOFS = ('bend', 'shear', 'twist')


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
        except (McapError, EOFError, ValueError, struct.error) as exc:   # truncated: keep what was read
            print(f'tensegrity-plot: stopped reading: {exc}', file=sys.stderr)
    return out


def response_metrics(t, demand, feedback, force, force_demand, u) -> dict:
    """Metrics of one run (arrays in SI; see the module docstring)."""
    out: dict = {}
    changes = np.flatnonzero(np.any(np.abs(np.diff(demand, axis=0)) > 1e-12, axis=1)) + 1
    piecewise = len(changes) < 0.05 * len(t)
    if piecewise:
        bounds = np.concatenate([[0], changes, [len(t)]])
        wins = [slice(int(b - 0.2 * (b - a)), int(b)) for a, b in zip(bounds[:-1], bounds[1:]) if b - a > 20]
        err = np.concatenate([np.abs(feedback[w] - demand[w]) for w in wins]) if wins else np.zeros((1, 3))
        out['steady_state_error_mm'] = dict(zip(DOFS, (err.mean(axis=0) * 1e3).round(4).tolist()))
        ferr = np.concatenate([np.abs(force[w] - force_demand[w]) for w in wins]) if wins else np.zeros(1)
        out['force_error_N'] = float(ferr.mean().round(3))
        reversals = 0
        for w in wins:
            seg = u[w]
            for col in seg.T:
                on = col[np.flatnonzero((col[1:] != 0) & (col[1:] != col[:-1])) + 1]
                reversals = max(reversals, int(np.sum(on[1:] != on[:-1])))
        out['limit_cycle'] = reversals >= 3
    else:
        out['sine'] = {}
        for k in range(demand.shape[1]):
            d = demand[:, k]
            if np.ptp(d) < 1e-6:
                continue
            spec = np.abs(np.fft.rfft(d - d.mean()))
            freqs = np.fft.rfftfreq(len(d), np.median(np.diff(t)))
            w = 2 * np.pi * freqs[np.argmax(spec[1:]) + 1]
            A = np.c_[np.sin(w * t), np.cos(w * t), np.ones_like(t)]
            cd = np.linalg.lstsq(A, d, rcond=None)[0]
            cf = np.linalg.lstsq(A, feedback[:, k], rcond=None)[0]
            lag = (np.arctan2(cd[1], cd[0]) - np.arctan2(cf[1], cf[0])) % (2 * np.pi)
            lag = lag - 2 * np.pi if lag > np.pi else lag
            out['sine'][DOFS[k]] = {'amplitude_ratio': float(np.hypot(*cf[:2]) / np.hypot(*cd[:2])),
                                    'phase_lag_s': float(lag / w)}
        out['force_error_N'] = float(np.abs(force - force_demand).mean().round(3))
        out['limit_cycle'] = None
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog='tensegrity-plot', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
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
        ax[k].set_ylabel(f'{DOFS[k]} [mm]')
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
