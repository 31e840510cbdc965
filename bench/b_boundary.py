"""The dead band's stability boundary with the loop's timing: B 0.1-0.6 mm at 100/200/300 N.

The 10 mm bend square wave (``square10-b04``, 15 s) swept over B and the force demand with
each command reaching the valves 2 ms after its sample (the DAQ writing on arrival, the
default graph's latency) against 10 ms (a DAQ that writes at the next sample, the baseline)
and 0 (the thesis's xPC, for reference), in one run. For each force and timing: the
smallest B from which no case cycles, beside the describing function's B_min with that
timing's dead time (half a sample + latency + the valves' 10 ms lag) and in the thesis's
form. Prints a markdown table and writes the figure (steady-state error against B).

    python bench/b_boundary.py [--out docs/b_boundary.png] [--workers N]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from tensegrity_control.offline.sweep import run_sweep

B_MM = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
FORCES = [100.0, 200.0, 300.0]
LATENCIES_MS = [2.0, 10.0, 0.0]
LABELS = {2.0: 'on arrival, 2 ms', 10.0: 'next sample, 10 ms (baseline)', 0.0: 'none (xPC)'}


def smallest_stable(rows: list[dict]) -> float:
    """The smallest B [mm] from which no larger swept B cycles (nan if every B cycles)."""
    stable = np.nan
    for r in sorted(rows, key=lambda r: -r['B_mm']):
        if r.get('limit_cycle') or 'error' in r:
            break
        stable = r['B_mm']
    return stable


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=Path('docs/b_boundary.png'))
    ap.add_argument('--workers', type=int)
    args = ap.parse_args()
    grid = {'B_mm': B_MM, 'force_N': FORCES, 'latency_ms': LATENCIES_MS}
    rows = run_sweep('square10-b04', grid, workers=args.workers, progress=False)
    print('| force | timing | smallest B without a limit cycle | DF B_min with its dead time '
          '| DF B_min, thesis form |')  # fmt: skip
    print('|---|---|---|---|---|')
    for f in FORCES:
        for lat in LATENCIES_MS:
            sel = [r for r in rows if r['force_N'] == f and r['latency_ms'] == lat]
            b = smallest_stable(sel)
            print(
                f'| {f:.0f} N | {LABELS[lat]} | {b:.1f} mm | '
                f'{sel[0]["df_min_B_delayed_mm"]:.2f} mm | {sel[0]["df_min_B_mm"]:.2f} mm |'
            )
    _figure(rows, args.out)
    print(f'figure: {args.out}')
    return 0


def _figure(rows: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(FORCES), figsize=(12, 3.8), sharey=True)
    for ax, f in zip(axes, FORCES):
        for lat, colour in zip(LATENCIES_MS, ('C0', 'C3', 'C7')):
            sel = sorted(
                (r for r in rows if r['force_N'] == f and r['latency_ms'] == lat),
                key=lambda r: r['B_mm'],
            )
            b = [r['B_mm'] for r in sel]
            e = [r['bend_error_mm'] for r in sel]
            ax.plot(b, e, '-o', color=colour, label=LABELS[lat], ms=4)
            cyc = [(x, y) for x, y, r in zip(b, e, sel) if r['limit_cycle']]
            if cyc:
                ax.plot(*zip(*cyc), 'x', color=colour, ms=9, mew=2)
            ax.axvline(sel[0]['df_min_B_delayed_mm'], color=colour, ls='--', lw=1)
        ax.plot(b, b, ':', color='k', lw=1, label='error = B')
        ax.set_title(f'bend square wave, {f:.0f} N')
        ax.set_xlabel('dead band B [mm]')
        ax.grid(alpha=0.3)
    axes[0].set_ylabel('steady-state bend error [mm]')
    axes[0].legend(fontsize=8, title='command to the valves', title_fontsize=8)
    fig.suptitle(
        'x: limit cycle; dashed: the describing function\'s B_min with that dead time',
        fontsize=9,
    )
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)


if __name__ == '__main__':
    raise SystemExit(main())
