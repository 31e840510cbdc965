"""The planner on the issue's five moves: air and arrival against both bounds, and its cost.

For each move of :data:`tensegrity_control.planning.move_study.MOVES` (settled 3 s, then
the move; the full plant, closed loop): the step demand, a linear ramp over the least-air
plan's duration, the least-air plan and the quickest plan, each with its supply air and
arrival over the bounds and its final error (a markdown table). Then the planning cost:
wall and CPU time per plan, the candidates it ran, and their CPU each against one
scenario run of the same move in the same process (the baseline). ``--figure PNG`` draws
the air against time of every run, with both bounds.

    python bench/plan_moves.py --figure docs/plan_moves.png
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from tensegrity_control.planning.move_loop import MoveLoop
from tensegrity_control.planning.move_study import MOVES, run_move
from tensegrity_control.planning.plan_file import read_plan, write_plan
from tensegrity_control.planning.plan_playback import SETTLE, play_offline
from tensegrity_control.planning.planner import GRIDS, _shapes, plan_move
from tensegrity_tools.rig.limits import SAMPLE_PERIOD


def _curve(result, start: int) -> tuple[np.ndarray, np.ndarray]:
    air = result.supply_air[start - 1 :] - result.supply_air[start - 1]
    return np.arange(air.size) * SAMPLE_PERIOD, air


def _runs(name: str, plans: dict) -> list[tuple[str, float, float, float, tuple]]:
    """(method, air, arrival, worst final error, curve) of the four ways to move."""
    move = MOVES[name]
    start = int(round(move.settle / SAMPLE_PERIOD))
    out = []
    ramp_time = plans['air'].t.size * SAMPLE_PERIOD
    for method, r in (
        ('step', run_move(move, 'step')),
        (f'ramp {ramp_time:.2f} s', run_move(move, 'ramp', ramp_time)),
    ):
        out.append((method, r.supply_air, r.arrival, np.abs(r.final_error).max(),
                    _curve(r.result, start)))  # fmt: skip
    folder = Path(tempfile.mkdtemp())
    for objective in ('air', 'time'):
        plan = read_plan(write_plan(plans[objective], folder / f'{objective}.csv'))
        r, m = play_offline(plan, SETTLE)
        label = 'least-air plan' if objective == 'air' else 'quickest plan'
        first = int(round(SETTLE / SAMPLE_PERIOD))
        out.append((label, m.supply_air, m.arrival, np.abs(m.final_error).max(),
                    _curve(r, first)))  # fmt: skip
    return out


def _ratio(value: float, bound: float) -> str:
    return f'{value / bound:.2f}x' if np.isfinite(value) else 'never'


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--figure', type=Path, help='write the air-against-time figure here')
    args = p.parse_args()
    print('| move | bounds: air [mg], time [s] | run | air [mg] | x air bound | arrival [s] '
          '| x time bound | final error [mm] |')  # fmt: skip
    print('|---|---|---|---|---|---|---|---|')
    costs, figure = [], {}
    for name, move in MOVES.items():
        loop = MoveLoop(move.structure, None, move.force, move.tolerance, move.force_tolerance)
        cpu = time.process_time()  # the baseline: one closed-loop run of the move (a step)
        loop.run(np.tile(move.end, (1, 1)), np.tile(loop.force, (1, 1)), move.end)
        base = time.process_time() - cpu
        plans = {}
        for objective in ('air', 'time'):
            wall, cpu = time.perf_counter(), time.process_time()
            plans[objective] = plan_move(move.end, move.force, objective=objective)
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            costs.append((name, objective, wall, cpu, len(_shapes(GRIDS[objective])), base))
        b = plans['air'].bounds
        runs = _runs(name, plans)
        figure[name] = (b, runs)
        for k, (method, air, arrival, error, _) in enumerate(runs):
            head = f'| {name} | {b.least_air * 1e6:.1f}, {b.quickest:.3f} |' if k == 0 else '| | |'
            when = f'{arrival:.2f}' if np.isfinite(arrival) else 'never'
            print(f'{head} {method} | {air * 1e6:.1f} | {_ratio(air, b.least_air)} | {when} | '
                  f'{_ratio(arrival, b.quickest)} | {error * 1e3:.3f} |')  # fmt: skip
    print('\n| move | objective | planning wall [s] | CPU [s] | candidates | CPU per candidate '
          '[ms] | one run of the move (baseline) [ms] | ratio |')  # fmt: skip
    print('|---|---|---|---|---|---|---|---|')
    for name, objective, wall, cpu, n, base in costs:
        each = cpu / n
        print(f'| {name} | {objective} | {wall:.2f} | {cpu:.2f} | {n} | {each * 1e3:.1f} | '
              f'{base * 1e3:.1f} | {each / base:.2f}x |')  # fmt: skip
    if args.figure:
        _figure(figure, args.figure)
        print(f'\nwrote {args.figure}')


def _figure(figure: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(figure), figsize=(3.6 * len(figure), 3.4), sharey=False)
    for ax, (name, (b, runs)) in zip(np.atleast_1d(axes), figure.items()):
        for method, _, arrival, _, (t, air) in runs:
            label = 'ramp' if method.startswith('ramp') else method  # (its own duration)
            line = ax.plot(t, air * 1e6, label=label)[0]
            if np.isfinite(arrival):
                i = min(int(round(arrival / SAMPLE_PERIOD)), t.size - 1)
                ax.plot(t[i], air[i] * 1e6, 'o', color=line.get_color())
        ax.axhline(b.least_air * 1e6, color='k', ls='--', lw=0.8, label='least-air bound')
        ax.axvline(b.quickest, color='k', ls=':', lw=0.8, label='quickest-move bound')
        ax.set(title=name, xlabel='time from the move [s]', xlim=(0, 2.0))
    np.atleast_1d(axes)[0].set_ylabel('supply air [mg]')
    np.atleast_1d(axes)[-1].legend(fontsize=7, loc='lower right')
    fig.suptitle('Air against time, closed loop on the simulated rig (dots: arrival)')
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


if __name__ == '__main__':
    main()
