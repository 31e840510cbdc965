"""The frame a form-finding result's positions are in, and moving it to another.

A structure with supports is solved in its file's frame, the supported nodes held. One
without supports is solved with an automatic statically determinate 3-2-1 support
(:func:`tensegrity_formfind.solver.free_dofs`): one node held in x, y and z, a second in
two directions and a third in one. Its equilibrium is then only defined up to a rigid
motion, and "the far end moved 110 mm" depends on which nodes one holds:
:func:`describe_frame` says which nodes the result holds, and :func:`hold` moves the result
rigidly so that chosen nodes sit where they started (a least-squares fit of their
positions, Kabsch), as a user who clamps those nodes would see it. Forces, lengths and
stability do not change under a rigid motion.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Sequence

import numpy as np

from tensegrity_formfind.assembly import member_state
from tensegrity_formfind.solver import FormFindResult

__all__ = ['describe_frame', 'hold']

_AXES = 'xyz'


def describe_frame(r: FormFindResult) -> str:
    """Which nodes ``r``'s positions hold where they started, in words."""
    s = r.structure
    if s.fixed[:, :3].any():
        held = [s.node_labels[k] for k in np.flatnonzero(s.fixed[:, :3].any(axis=1))]
        return f"the structure file's: its supported nodes held ({', '.join(held[:6])})"
    nd = r.free.size // s.num_nodes
    fixed = ~r.free.reshape(-1, nd)[:, :3]
    parts = [
        f'{s.node_labels[k]} in {" ".join(a for a, f in zip(_AXES, fixed[k]) if f)}'
        for k in np.flatnonzero(fixed.any(axis=1))
    ]
    return 'no supports: an automatic 3-2-1 support holds ' + ', '.join(parts)


def _kabsch(moved: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation Rm and translation t with ``Rm x + t`` closest to ``target``."""
    pc, qc = moved.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((target - qc).T @ (moved - pc))
    d = np.sign(np.linalg.det(u @ vt))
    Rm = (u * [1.0, 1.0, d]) @ vt
    return Rm, qc - Rm @ pc


def hold(r: FormFindResult, nodes: Sequence[str]) -> FormFindResult:
    """``r`` moved rigidly so that ``nodes`` sit (in the least-squares sense) where they
    are in the structure file.

    Raises
    ------
    ValueError
        An unknown node, or fewer than 3 nodes not in a line (one or two nodes leave a
        rotation free).
    """
    s = r.structure
    idx = np.array([s.node_index(n) for n in nodes], dtype=int)
    start = s.positions[idx]
    if idx.size < 3 or np.linalg.matrix_rank(start - start.mean(axis=0), tol=1e-9) < 2:
        raise ValueError(f'--hold needs at least 3 nodes not in a line, got {list(nodes)}')
    Rm, t = _kabsch(r.positions[idx], start)
    X = r.positions @ Rm.T + t
    R = np.einsum('ij,njk->nik', Rm, r.rotations)
    return replace(r, positions=X, rotations=R, members=member_state(s, X, R))
