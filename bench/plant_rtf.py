"""Offline real-time factor of the simulated rig (one core).

- plant alone: 60 s of the rig with valve commands changing every sample (pneumatics
  included), at dt = 0.2 ms (the default; the rig's leapfrog limit is 0.279 ms) and 0.1 ms;
- the full closed loop of ``tensegrity-scenario`` (sensor model, force lookup, controller
  core, plant) for the 60 s bend square wave, plant construction and metrics included:
  the compiled loop (the default) against the supervised loop (``compiled=False``, the
  baseline, same run), and their ratio.

Each figure is the best and the median of ``--repeats`` runs (this machine's timing
varies by tens of percent from run to run; the best run is the one least disturbed).

    python bench/plant_rtf.py [--repeats 5]
"""

import argparse
import time

import numpy as np

from tensegrity_control.offline.scenario import SCENARIOS, Scenario, run_scenario
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig

SECONDS = 60.0


def plant_only(dt: float) -> float:
    """Wall time of 60 s of the plant alone [s]."""
    p = Plant(Structure.load(STRUCTURES_DIR / 'rig.yaml'), PlantConfig(dt=dt))
    p.advance([0, 0, 0, 0], 0.01)  # compile
    rng = np.random.default_rng(0)
    cmds = rng.integers(-1, 2, (int(SECONDS / 0.01), 4))
    t0 = time.perf_counter()
    for u in cmds:
        p.advance(u, 0.01)
    return time.perf_counter() - t0


def closed_loop(compiled: bool) -> tuple[float, dict]:
    """Wall time of the 60 s closed-loop scenario [s] (plant construction included)."""
    sc = SCENARIOS['square10-b04']
    long = Scenario('square10-b04-60s', sc.waves, sc.force, sc.tolerance, duration=SECONDS)
    t0 = time.perf_counter()
    r = run_scenario(long, compiled=compiled)
    return time.perf_counter() - t0, r.metrics


def _report(label: str, times: list[float]) -> float:
    best, median = min(times), float(np.median(times))
    print(
        f'{label}: 60 s in {best:.3f} s best / {median:.3f} s median: '
        f'real-time factor {SECONDS / best:.0f} best, {SECONDS / median:.0f} median'
    )
    return median


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--repeats', type=int, default=5)
    args = ap.parse_args()
    run_scenario(SCENARIOS['square10-b04'], duration=1.0)  # compile
    run_scenario(SCENARIOS['square10-b04'], duration=1.0, compiled=False)
    for dt in (PlantConfig.dt, PlantConfig.dt / 2):
        _report(
            f'plant alone, dt = {dt * 1e3:g} ms', [plant_only(dt) for _ in range(args.repeats)]
        )
    medians = {}
    for compiled in (False, True):
        runs = [closed_loop(compiled) for _ in range(args.repeats)]
        label = 'compiled' if compiled else 'supervised (baseline)'
        medians[compiled] = _report(
            f'closed loop, {label}, dt = {PlantConfig.dt * 1e3:g} ms', [t for t, _ in runs]
        )
        print(f'  steady-state error [mm]: {runs[0][1]["steady_state_error_mm"]}')
    print(f'compiled / supervised speed (medians): {medians[False] / medians[True]:.1f}x')


if __name__ == '__main__':
    main()
