"""Compile the numba kernels into their on-disk cache.

``python -m tensegrity_pneumatics.precompile [STRUCTURE]``.

``scripts/setup.sh`` runs it, so that the first start of the force lookup node or the
simulated plant loads its kernels from the cache (about 0.5 s) instead of compiling them
(5 s on an idle core here, several times that with the graph's processes starting at
once). With the cache up to date it takes 0.4 s (2 s with the imports).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Callable

import numpy as np

from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR, resolve_structure
from tensegrity_pneumatics.force_estimation import ForceEstimator
from tensegrity_pneumatics.force_table import default_table
from tensegrity_pneumatics.plant import Plant
from tensegrity_tools.rig.limits import MID_STROKE_LENGTH

#: The rig's structure file (packaged).
RIG_FILE = STRUCTURES_DIR / 'rig.yaml'


def precompile(structure_file: Path = RIG_FILE) -> float:
    """Run every compiled kernel once; returns the seconds it took."""
    start = time.perf_counter()
    table = default_table()
    table.lookup([1e5, 2e5], [0.0, 0.1])
    ForceEstimator(table, [MID_STROKE_LENGTH] * 4).estimate([1e5] * 4, [0.0] * 4)
    plant = Plant(Structure.load(structure_file))
    plant.advance(np.zeros(plant.num_muscles, dtype=int), 0.01)
    return time.perf_counter() - start


def main(argv: list[str] | None = None, run: Callable[[Path], float] = precompile) -> int:
    """Command line: ``python -m tensegrity_pneumatics.precompile [STRUCTURE]`` (``run``:
    the kernels to compile; :mod:`tensegrity_control.offline.precompile` passes its own).
    """
    args = sys.argv[1:] if argv is None else argv
    try:
        path = resolve_structure(args[0]) if args else RIG_FILE
    except FileNotFoundError as exc:
        print(f'precompile: {exc}', file=sys.stderr)
        return 2
    print(f'numba kernels ready in {run(path):.1f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
