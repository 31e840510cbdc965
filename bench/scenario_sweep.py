"""A 50-case sweep of a 15 s scenario on every core, against the same cases one by one,
and on a Dask LocalCluster against the process pool.

    python bench/scenario_sweep.py [--cases-serial 6] [--no-dask]

Runs ``square10-b04`` over B = 0.1 ... 1.0 mm x force demand 100 ... 200 N (50 cases) in a
process pool (``tensegrity_control.offline.sweep``), then the same 50 on a Dask LocalCluster
of as many workers (``scheduler='local'``, cluster start and stop included: what a user
waits for), and a few of the same cases in this process, serially, as the baseline; prints
the wall time of each and the ratios (the engines' results compared case by case too).
"""

from __future__ import annotations

import argparse
import os
import time

from tensegrity_control.offline.sweep import _case, parse_sweep, run_sweep


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--cases-serial', type=int, default=6)
    ap.add_argument('--no-dask', action='store_true', help='leave out the LocalCluster')
    args = ap.parse_args()
    grid = parse_sweep(['B_mm=0.1:1.0:0.1', 'force_N=100:200:25'])
    t0 = time.perf_counter()
    rows = run_sweep('square10-b04', grid, progress=False)
    pool = time.perf_counter() - t0
    if not args.no_dask:
        t0 = time.perf_counter()
        on_dask = run_sweep('square10-b04', grid, progress=False, scheduler='local')
        dask = time.perf_counter() - t0
        same = sum(a == b for a, b in zip(rows, on_dask))
        print(
            f'Dask LocalCluster ({os.cpu_count()} workers): {dask:.1f} s against the pool\'s '
            f'{pool:.1f} s ({dask / pool:.2f}x); {same} of {len(rows)} rows identical'
        )
    _case(('square10-b04', {'B_mm': 0.4}, 1.0))  # load the compiled kernels here too
    t0 = time.perf_counter()
    for b in [0.1 * (k + 1) for k in range(args.cases_serial)]:
        _case(('square10-b04', {'B_mm': b, 'force_N': 200.0}, None))
    serial = (time.perf_counter() - t0) / args.cases_serial
    print(
        f'{len(rows)} cases of 15 s on {os.cpu_count()} cores: {pool:.1f} s '
        f'({pool / len(rows) * 1e3:.0f} ms a case); serially here {serial * 1e3:.0f} ms a case: '
        f'{serial * len(rows) / pool:.2f}x'
    )


if __name__ == '__main__':
    main()
