"""A 50-case sweep of a 15 s scenario on every core, against the same cases one by one.

    python bench/scenario_sweep.py [--cases-serial 6]

Runs ``square10-b04`` over B = 0.1 ... 1.0 mm x force demand 100 ... 200 N (50 cases) in a
process pool (``tensegrity_control.offline.sweep``), and a few of the same cases in this process,
serially, as the baseline; prints the wall time of each and the ratio per case.
"""

from __future__ import annotations

import argparse
import os
import time

from tensegrity_control.offline.sweep import _case, parse_sweep, run_sweep


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--cases-serial', type=int, default=6)
    args = ap.parse_args()
    grid = parse_sweep(['B_mm=0.1:1.0:0.1', 'force_N=100:200:25'])
    t0 = time.perf_counter()
    rows = run_sweep('square10-b04', grid, progress=False)
    pool = time.perf_counter() - t0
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
