"""Offline real-time factor of the simulated rig (one core).

- plant alone: 60 s of the rig with valve commands changing every sample (pneumatics
  included), at dt = 0.1 ms (default) and 0.2 ms (the stability limit is 0.28 ms);
- the full closed loop of ``tensegrity-scenario`` (sensor model, force lookup, controller
  core, plant) for the 60 s bend square wave.
"""
import time

import numpy as np

from tensegrity_formfind.structure import Structure
from tensegrity_pneumatics.plant import Plant, PlantConfig
from tensegrity_pneumatics.scenario import SCENARIOS, Scenario, run_scenario


def plant_only(dt: float, seconds: float = 60.0) -> float:
    p = Plant(Structure.load('config/structures/rig.yaml'), PlantConfig(dt=dt))
    p.advance([0, 0, 0, 0], 0.01)   # compile
    rng = np.random.default_rng(0)
    cmds = rng.integers(-1, 2, (int(seconds / 0.01), 4))
    t0 = time.perf_counter()
    for u in cmds:
        p.advance(u, 0.01)
    return seconds / (time.perf_counter() - t0)


def main() -> None:
    for dt in (1e-4, 2e-4):
        print(f'plant alone, dt = {dt * 1e3:g} ms: real-time factor {plant_only(dt):.1f}')
    sc = SCENARIOS['square10-b04']
    long = Scenario('square10-b04-60s', sc.waves, sc.force, sc.tolerance, duration=60.0)
    run_scenario(long, duration=1.0)
    for dt in (1e-4, 2e-4):
        t0 = time.perf_counter()
        r = run_scenario(long, dt=dt)
        el = time.perf_counter() - t0
        print(f'closed loop (scenario runner), dt = {dt * 1e3:g} ms: 60 s in {el:.2f} s, '
              f'real-time factor {60 / el:.1f}; steady-state error {r.metrics["steady_state_error_mm"]}')


if __name__ == '__main__':
    main()
