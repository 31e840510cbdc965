"""The adaptive dead band against fixed ones on plants it does not know (issue floors).

Draws ``--cases`` plants (seeded: force 100-400 N, node masses x0.5-2, joint friction
0-20 N, valve areas x0.7-1.3, damping x0.5-2, sensor noise 0-2 mV) and runs each with the
fixed bands 0.2-0.8 mm and with the adaptive bands, a 10 mm bend square wave, 36 s, judged
on the last 12 s (:mod:`tensegrity_control.offline.adaptive_study`). Prints, per
controller, the cases that end in a limit cycle and the mean steady-state error; for the
adaptive one, the cases within 0.05 mm of the oracle (the best fixed B that does not cycle
there) and the most changes of one band within one settle; the CPU time per simulated
sample of an adaptive run against a fixed one, and of one Supervisor step (what the
controller node runs a sample) with and without the adaptation (the same process: its
cost).
Writes ``adaptive_study.{csv,json,png}`` into ``--out``.

    python bench/adaptive_dead_band.py [--cases 120] [--seed 0] [--out adaptive_study]
        [--workers N] [--scheduler local|tcp://HOST:PORT] [--no-cost]
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path


def _cost_ratio() -> tuple[float, float]:
    """CPU seconds per simulated sample: the supervised loop fixed, and adaptive."""
    from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings
    from tensegrity_control.offline.scenario import SCENARIOS, run_scenario

    sc = replace(SCENARIOS['square10-b04'], duration=15.0)
    run_scenario(sc, compiled=False)  # (numba's kernels loaded)
    out = []
    for adaptive in (None, AdaptiveSettings()):
        t0 = time.process_time()
        r = run_scenario(sc, compiled=False, adaptive=adaptive)
        out.append((time.process_time() - t0) / r.t.size)
    return out[0], out[1]


def _step_cost(n: int = 20000) -> tuple[float, float]:
    """Median seconds of one Supervisor step (sensors then forces), fixed and adaptive."""
    import numpy as np

    from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings
    from tensegrity_control.law.supervisor import (
        ForceSample,
        SensorSample,
        Supervisor,
        SupervisorSettings,
    )

    rng = np.random.default_rng(0)
    disp = rng.uniform(-0.5e-3, 0.5e-3, (n, 4)).tolist()
    force = rng.uniform(195.0, 205.0, (n, 4)).tolist()
    out = []
    for adaptive in (None, AdaptiveSettings()):
        sup = Supervisor(SupervisorSettings(adaptive=adaptive))
        sup.on_demand([0.0, 0.0, 0.0], [200.0])
        times = np.empty(n)
        for i in range(n):
            stamp = i * 10_000_000
            t0 = time.perf_counter()
            sup.on_sensors(SensorSample(stamp, disp[i], [2e5] * 4, [0] * 8), stamp)
            sup.on_forces(ForceSample(stamp, force[i], [0] * 4), stamp)
            times[i] = time.perf_counter() - t0
        out.append(float(np.median(times[100:])))
    return out[0], out[1]


def main() -> None:
    from tensegrity_control.offline.adaptive_study import (
        draw_cases,
        run_study,
        study_summary,
        write_study,
    )

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--cases', type=int, default=120)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--workers', type=int, default=None)
    ap.add_argument('--out', type=Path, default=Path('adaptive_study'))
    ap.add_argument('--scheduler', help="Dask: 'local' or a scheduler's address")
    ap.add_argument('--no-cost', action='store_true', help='leave out the CPU cost figures')
    args = ap.parse_args()
    t0 = time.monotonic()
    cases = draw_cases(args.cases, args.seed)
    rows = run_study(cases, args.workers, args.seed, scheduler=args.scheduler)
    wall = time.monotonic() - t0
    paths = write_study(rows, args.out)
    print(json.dumps(study_summary(rows), indent=1))
    print(f'{len(rows)} cases in {wall:.0f} s; wrote {", ".join(map(str, paths))}')
    if args.no_cost:
        return
    fixed, adaptive = _cost_ratio()
    print(
        f'CPU per simulated sample (supervised loop): fixed {fixed * 1e3:.3f} ms, adaptive '
        f'{adaptive * 1e3:.3f} ms ({adaptive / fixed:.2f}x)'
    )
    print(
        f'{len(rows)} cases in {time.monotonic() - t0:.0f} s; wrote {", ".join(map(str, paths))}'
    )


if __name__ == '__main__':
    main()
