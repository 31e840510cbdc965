"""Force table lookups per second: vectorised against a per-point loop (the baseline)."""

import time

import numpy as np

from tensegrity_pneumatics.force_table import default_table


def main() -> None:
    table = default_table()
    rng = np.random.default_rng(0)
    n = 1_000_000
    p = rng.uniform(0, 6e5, n)
    c = rng.uniform(0, 0.25, n)
    t0 = time.perf_counter()
    table.lookup(p, c)
    vec = n / (time.perf_counter() - t0)
    m = 2000
    t0 = time.perf_counter()
    for i in range(m):
        table.lookup(p[i], c[i])
    loop = m / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    for i in range(m):
        table.lookup(p[4 * i : 4 * i + 4], c[4 * i : 4 * i + 4])
    sample = m / (time.perf_counter() - t0)
    print(
        f'vectorised: {vec:,.0f} lookups/s; per point: {loop:,.0f} lookups/s '
        f'(ratio {vec / loop:.0f}x); one 4-muscle sample: {sample:,.0f} samples/s '
        f'({1e6 / sample:.0f} us each)'
    )


if __name__ == '__main__':
    main()
