"""Time of one control step of the multi-axis controller (core only).

:func:`~tensegrity_control.law.multi_axis.control_step` (checks, demand limit, the compiled
control law; the demand's limit computed once per demand) against a baseline in the same
run: the same step written in numpy, as it was before (``tests/unit/test_multi_axis.py``
checks that the two agree).

    python bench/control_step.py
"""

import time

import numpy as np

from tensegrity_control.law.dead_band import relay, sign_detect
from tensegrity_control.law.multi_axis import ControllerConfig, _checked, control_step


def numpy_step(cfg: ControllerConfig, demand, force_demand, disp, force) -> np.ndarray:
    """The baseline: control_step's checks and arithmetic in numpy."""
    t = cfg.transforms
    a, d = t.num_actuators, t.num_dofs
    dr = _checked('position_demand', demand, d)
    needed = np.abs(t.actuator_displacements(dr)).max()  # limit_demand, uncached
    dr = dr if needed <= cfg.max_displacement else dr * (cfg.max_displacement / needed)
    fr = _checked('force_demand', force_demand, a - d)
    da, fa = _checked('displacement', disp, a), _checked('force', force, a)
    u = sign_detect(
        relay(t.C @ (dr - t.P @ da), cfg.position_tolerance)
        + relay(t.D @ (fr - t.Q @ fa), cfg.force_tolerance)
    )
    u[(fa > cfg.force_limit) & (u > 0)] = 0
    return u


def _time(step, n: int) -> np.ndarray:
    cfg = ControllerConfig()
    rng = np.random.default_rng(0)
    disp = rng.uniform(-0.02, 0.02, (n, 4))
    force = rng.uniform(150, 250, (n, 4))
    times = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        step(cfg, [0.01, 0.0, 0.0], [200.0], disp[i], force[i])
        times[i] = time.perf_counter() - t0
    return times


def main(n: int = 20000) -> None:
    medians = {}
    for label, step in (('numpy baseline', numpy_step), ('control_step', control_step)):
        _time(step, 100)  # warm up (and load the compiled law)
        times = _time(step, n)
        medians[label] = np.median(times)
        print(
            f'{label}: median {np.median(times) * 1e6:.1f} us, p99 '
            f'{np.percentile(times, 99) * 1e6:.1f} us over {n} steps '
            f'({100 * np.median(times) / 0.01:.3f} % of a 10 ms sample)'
        )
    ratio = medians['numpy baseline'] / medians['control_step']
    print(f'baseline / control_step (medians): {ratio:.2f}x')


if __name__ == '__main__':
    main()
