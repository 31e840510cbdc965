"""The design study's scaling from 1 to 2 workers: the winglet spec at 8 generations of 50
(about 400 designs), NSGA-II only, on the local process pool and on a Dask LocalCluster.

Prints the wall time of each engine and worker count, the ratio against 1 worker of the
same engine (the speed-up), and the CPU time per design judged (the workers' share: the
wall time times the workers over the designs), so that the figures carry to another PC.
Usage: ``python bench/design_scaling.py [--generations N]``.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

from tensegrity_control.design.design_spec import load_spec
from tensegrity_control.design.search import search_designs
from tensegrity_tools.case_runner import CaseEngine


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--generations', type=int, default=8)
    args = parser.parse_args()
    spec = load_spec('winglet.yaml')
    spec = replace(spec, search=replace(spec.search, generations=args.generations))
    for scheduler in (None, 'local'):
        base = None
        for workers in (1, 2):
            with CaseEngine(workers, scheduler) as engine:
                start = time.perf_counter()
                judged = len(search_designs(spec, engine))
                wall = time.perf_counter() - start
            base = base or wall
            share = wall * workers / judged * 1e3
            print(
                f'{scheduler or "pool":5s} {workers} worker(s): {judged} designs in '
                f'{wall:6.1f} s, speed-up {base / wall:4.2f}x, {share:5.0f} ms of a worker '
                'per design',
                flush=True,
            )


if __name__ == '__main__':
    main()
