"""Form-finding time and iterations against structure size: towers and plates of cells.

Towers of 1 to 3333 cells (6 to 10,002 finite nodes, 6 DOF each: up to 60,000 DOF) of the
thesis example's
cell, base layer fixed, cables 0.1 % short (pre-stress), solved from the lattice
geometry to a relative residual of 1e-9 with the sparse solver; at the largest size the
dense eigendecomposition method of the thesis (3.14) is timed in the same run.

    python bench/formfind_scaling.py [--dense-at CELLS] [--no-dense] [--figure PNG]

Then plates of n x n cells (``cell_structure(n, ..., floors=n)``, base edge fixed, the
same pre-stress) up to 40 x 40 (3,321 nodes, 19,440 DOF), each with its stability verdict
from the few smallest stiffness eigenvalues (sparse shift-invert) and that verdict's time.

``--figure`` also times the dense method on the towers up to 100 cells and draws both
methods' time against the number of DOF, log-log (docs/formfind_scaling.png, in docs/results.md).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from tensegrity_formfind.analysis import stiffness_eigenvalues
from tensegrity_formfind.lattice import cell_structure
from tensegrity_formfind.solver import form_find
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR


def tower(cells: int, floors: int = 1) -> Structure:
    """The thesis example's cell stacked ``cells`` long and ``floors`` across (a plate)."""
    s = cell_structure(
        cells, 0.1192, 0.005, 0.008 * np.sqrt(3), 2.3262e7, 8.7947e5, fix_layer0=True,
        floors=floors,
    )  # fmt: skip
    rest = s.rest_lengths.copy()
    rest[~s.compressive] *= 0.999
    return replace(s, rest_lengths=rest)


def timed(s: Structure, dense: bool = False, max_iterations: int = 200):
    t0 = time.perf_counter()
    r = form_find(s, dense=dense, max_iterations=max_iterations)
    return time.perf_counter() - t0, r


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--dense-at', type=int, default=333)
    ap.add_argument('--no-dense', action='store_true')
    ap.add_argument('--figure', help='write the log-log figure of time against DOF here')
    args = ap.parse_args()
    from tensegrity_formfind.structure import Structure as S

    example = S.load(STRUCTURES_DIR / 'thesis_example.yaml')
    form_find(example)
    t, r = min((timed(example) for _ in range(5)), key=lambda x: x[0])
    print(f'thesis example (12 nodes): {t * 1e3:.1f} ms, {r.iterations} iterations, {r.message}')
    print(
        f'{"cells":>6} {"nodes":>6} {"DOF":>6} {"iter":>5} {"time [s]":>9} {"rel. residual":>14}'
    )
    results = {}
    for cells in (1, 3, 10, 30, 100, 200, 300, 333, 1000, 3333):
        s = tower(cells)
        t, r = timed(s)
        rel = r.residual_force / np.sqrt(np.mean(r.forces**2))
        results[cells] = (t, r)
        print(
            f'{cells:6d} {s.num_nodes:6d} {int(r.free.sum()):6d} {r.iterations:5d} '
            f'{t:9.3f} {rel:14.2e}'
            f'  {"(round-off floor)" if "round-off" in r.message else ""}'
            f'{"" if r.converged else r.message}'
        )
    plates = {}
    head = f'{"plate":>7} {"nodes":>6} {"DOF":>6} {"iter":>5} {"time [s]":>9} {"slack":>6}'
    print(f'{head}  verdict')
    for n in (5, 10, 20, 30, 40):
        s = tower(n, floors=n)
        t, r = timed(s)
        t0 = time.perf_counter()
        verdict = stiffness_eigenvalues(r, 6).verdict
        t_eig = time.perf_counter() - t0
        plates[n] = (t, r)
        print(
            f'{n:3d}x{n:<3d} {s.num_nodes:6d} {int(r.free.sum()):6d} {r.iterations:5d} '
            f'{t:9.2f} {int(r.slack.sum()):6d}  {verdict} ({t_eig:.1f} s)'
            f'{"" if r.converged else "  " + r.message}'
        )
    dense = {}
    if args.figure:
        for cells in (c for c in results if c <= 100):
            t_sparse, r_sparse = results[cells]
            dense[cells] = timed(tower(cells), dense=True, max_iterations=r_sparse.iterations)
            print(f'dense at {cells} cells: {dense[cells][0]:.3f} s ({t_sparse:.3f} s sparse)')
    if not args.no_dense:
        cells = args.dense_at
        t_sparse, r_sparse = results.get(cells) or timed(tower(cells))
        t_dense, r_dense = timed(tower(cells), dense=True, max_iterations=r_sparse.iterations)
        diff = np.max(np.abs(r_dense.forces - r_sparse.forces))
        print(
            f'dense (thesis eigendecomposition) at {cells} cells: {t_dense:.1f} s for '
            f'{r_dense.iterations} iterations; sparse {t_sparse:.2f} s: '
            f'{t_dense / t_sparse:.0f}x; '
            f'force difference {diff:.2e} N'
        )
        dense[cells] = (t_dense, r_dense)
    if args.figure:
        _figure(results, dense, plates, args.figure)


def _figure(sparse: dict, dense: dict, plates: dict, path: str) -> None:
    """Time against DOF, log-log, for both methods (towers) and the plates."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for label, runs, style in (
        ('sparse (scipy.sparse, this toolkit)', sparse, 'o-'),
        ('dense eigendecomposition (thesis 3.14)', dense, 's--'),
        ('sparse, plates of 5 x 5 to 40 x 40 cells', plates, '^-'),
    ):
        cells = sorted(runs)
        dof = [int(runs[c][1].free.sum()) for c in cells]
        ax.loglog(dof, [runs[c][0] for c in cells], style, label=label)
    ax.set(xlabel='free DOF (6 per finite node)', ylabel='form-finding time [s]')
    ax.set_title('Towers of 1 to 3,333 cells (6 to 10,002 nodes) and plates', fontsize=10)
    ax.grid(alpha=0.3, which='both')
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    print(f'wrote {path}')


if __name__ == '__main__':
    main()
