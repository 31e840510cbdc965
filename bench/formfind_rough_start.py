"""Form-finding from rough starts: the share of perturbed starts that converge, before
(Newton's method with step control alone, ``relax=False``) and after (the default: a
relaxation of the start when Newton's method does not converge quickly), in one run.

For every packaged structure, ``--seeds`` starts (seeds 0..N-1) at each noise level: every
free node moved by normal noise of 2 %, 5 % and 10 % of the structure's size (the largest
side of its bounding box), ``max_iterations=500``; each outcome classed against the
reference equilibrium (from the file's own positions, member forces to 1e-6 relative
after polishing both to round-off): ``tensegrity_formfind.rough_start``.

    python bench/formfind_rough_start.py [--seeds 40] [--structures rig,prism3] [--markdown]

Prints per structure and noise level: converged / reference / other / failed and the
median Newton iterations of the converged starts, for both methods, and the seconds each
method took in all.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

from tensegrity_formfind.rough_start import convergence_study
from tensegrity_formfind.solver import form_find
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import packaged_structures, resolve_structure

FRACTIONS = (0.02, 0.05, 0.10)
METHODS = {
    'before': lambda s: form_find(s, max_iterations=500, relax=False),
    'after': lambda s: form_find(s, max_iterations=500),
}


@dataclass
class Cell:
    converged: int
    reference: int
    other: int
    failed: int
    iterations: float

    def __str__(self) -> str:
        counts = f'{self.reference:2d}/{self.other:2d}/{self.failed:2d}'
        return f'{self.converged:2d} ({counts}) {self.iterations:5.1f}'


def study(name: str, seeds: int) -> tuple[dict, dict]:
    s = Structure.load(resolve_structure(name))
    cells, seconds = {}, {}
    for method, solve in METHODS.items():
        t0 = time.process_time()
        rows = convergence_study(s, FRACTIONS, range(seeds), solve=solve, name=name)
        seconds[method] = time.process_time() - t0
        for r in rows:
            cells[method, r.fraction] = Cell(
                r.converged, r.count('reference'), r.count('other'), r.count('failed'),
                r.median_iterations,
            )  # fmt: skip
    return cells, seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seeds', type=int, default=40)
    ap.add_argument('--structures', help='comma-separated names (default: every packaged one)')
    ap.add_argument('--markdown', action='store_true', help='also print the README table')
    args = ap.parse_args()
    names = args.structures.split(',') if args.structures else [
        n.removesuffix('.yaml') for n in packaged_structures()
    ]  # fmt: skip
    print(
        f'{args.seeds} starts per cell: converged (reference / other / failed), median '
        'iterations; CPU seconds per method'
    )
    head = ' '.join(f'{m} {f:.0%}'.rjust(22) for m in METHODS for f in FRACTIONS)
    print(f'{"structure":22s} {head}  seconds before / after')
    table = {}
    for name in names:
        cells, seconds = study(name + '.yaml', args.seeds)
        table[name] = cells
        line = ' '.join(str(cells[m, f]).rjust(22) for m in METHODS for f in FRACTIONS)
        print(f'{name:22s} {line}  {seconds["before"]:.1f} / {seconds["after"]:.1f}', flush=True)
    if args.markdown:
        n = args.seeds
        print('\n| structure | ' + ' | '.join(f'{f:.0%}' for f in FRACTIONS) + ' |')
        print('|---|' + '---|' * len(FRACTIONS))
        for name, cells in table.items():
            row = ' | '.join(
                f'{cells["before", f].converged} -> **{cells["after", f].converged}**/{n}'
                + (f' ({cells["after", f].other} other)' if cells['after', f].other else '')
                for f in FRACTIONS
            )
            print(f'| {name} | {row} |')


if __name__ == '__main__':
    main()
