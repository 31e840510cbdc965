"""Compile every numba kernel of the toolkit into its on-disk cache.

``python -m tensegrity_control.offline.precompile [STRUCTURE]``: the force lookup's and the plant's
kernels (:mod:`tensegrity_pneumatics.precompile`), the control law
(:func:`tensegrity_control.law.multi_axis.control_law`) and the compiled offline loop
(:mod:`tensegrity_control.offline.compiled_loop`). ``scripts/setup.sh`` runs it, so that a node's
first start, and a user's first ``tensegrity-scenario``, load them instead of compiling.
"""

from __future__ import annotations

import time

from tensegrity_control.law.multi_axis import ControllerConfig, load_control_law
from tensegrity_control.offline.scenario import SCENARIOS, run_scenario
from tensegrity_pneumatics import precompile as pneumatics_precompile


def precompile(structure_file=pneumatics_precompile.RIG_FILE) -> float:
    """Run every compiled kernel once; returns the seconds it took."""
    start = time.perf_counter()
    pneumatics_precompile.precompile(structure_file)
    load_control_law(ControllerConfig())
    run_scenario(SCENARIOS['square10-b04'], duration=0.05)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m tensegrity_control.offline.precompile [STRUCTURE]``."""
    return pneumatics_precompile.main(argv, run=precompile)


if __name__ == '__main__':
    raise SystemExit(main())
