"""Time of one control step of the multi-axis controller (core only)."""

import time

import numpy as np

from tensegrity_control.multi_axis import ControllerConfig, control_step


def main(n: int = 20000) -> None:
    cfg = ControllerConfig()
    rng = np.random.default_rng(0)
    disp = rng.uniform(-0.02, 0.02, (n, 4))
    force = rng.uniform(150, 250, (n, 4))
    times = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter()
        control_step(cfg, [0.01, 0.0, 0.0], [200.0], disp[i], force[i])
        times[i] = time.perf_counter() - t0
    print(
        f'control_step: median {np.median(times) * 1e6:.1f} us, p99 '
        f'{np.percentile(times, 99) * 1e6:.1f} us over {n} steps '
        f'({100 * np.median(times) / 0.01:.3f} % of a 10 ms sample)'
    )


if __name__ == '__main__':
    main()
