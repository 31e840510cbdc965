"""Stiffness, stability and the equilibrium matrix of a form-found structure. Thesis 3.3, 3.7.

- :func:`equilibrium_counts`: rank of the (pin-jointed, joint-geometry) equilibrium matrix,
  number of mechanisms and of states of self-stress (Pellegrino and Calladine):
  ``m = dofs - r`` (less the six rigid-body motions of a free structure), ``s = members - r``;
- :func:`stiffness_eigenvalues`: eigenvalues of the constrained tangent stiffness (its
  symmetric part; the stiffness is symmetric at an equilibrium with no external moments),
  or for a free structure of the stiffness on the complement of its rigid-body motions;
  the verdict is stable when every one is positive;
- :func:`equivalent_stiffness`: the load over the mean displacement along a direction
  when a unit total force is spread over some nodes (as the axial stiffness of Table 3.4).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.sparse.linalg as spla

from tensegrity_formfind.assembly import dofs_per_node
from tensegrity_formfind.solver import FormFindResult
from tensegrity_formfind.structure import Structure

__all__ = [
    'EquilibriumCounts',
    'equilibrium_counts',
    'Stability',
    'stiffness_eigenvalues',
    'equivalent_stiffness',
    'rigid_body_modes',
]

#: Relative tolerance on singular values / eigenvalues (times the largest).
RANK_TOLERANCE = 1e-9
STABILITY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class EquilibriumCounts:
    """Counts of the equilibrium matrix (Pellegrino): rank, mechanisms, self-stresses."""

    rank: int
    mechanisms: int
    self_stress: int
    self_stress_modes: np.ndarray  # (members, s) basis of member-force self-stress states


def equilibrium_counts(
    structure: Structure, positions: np.ndarray | None = None
) -> EquilibriumCounts:
    """Mechanisms and self-stress states from the pin-jointed equilibrium matrix.

    ``A t = f``: column i holds member i's unit vector (+e at its '-1' node, -e at its
    '+1' node, e from the '-1' node centre to the '+1' one: the pin-jointed model, in which
    a finite node's offsets are folded into its members); rows of supported translations
    are removed. Supports: a structure without any is free (six rigid-body motions).
    """
    s = structure
    X = s.positions if positions is None else positions
    a, b = s.connectivity.T
    d = X[b] - X[a]
    e = d / np.linalg.norm(d, axis=1)[:, None]
    A = np.zeros((s.num_nodes * 3, s.num_members))
    cols = np.arange(s.num_members)
    for c in range(3):
        A[a * 3 + c, cols] += e[:, c]
        A[b * 3 + c, cols] -= e[:, c]
    free = ~s.fixed[:, :3].ravel()
    A = A[free]
    U, sv, Vt = np.linalg.svd(A)
    rank = int(np.sum(sv > RANK_TOLERANCE * sv[0]))
    rigid = 0 if s.has_supports else 6
    mechanisms = int(free.sum()) - rank - rigid
    return EquilibriumCounts(rank, mechanisms, s.num_members - rank, Vt[rank:].T)


def rigid_body_modes(positions: np.ndarray, finite: bool) -> np.ndarray:
    """Orthonormal basis (dofs, 6) of rigid translations and rotations about the centroid."""
    n = positions.shape[0]
    nd = dofs_per_node(finite)
    c = positions - positions.mean(axis=0)
    modes = np.zeros((n, nd, 6))
    for i in range(3):
        modes[:, i, i] = 1.0
        w = np.zeros(3)
        w[i] = 1.0
        modes[:, :3, 3 + i] = np.cross(w, c)
        if finite:
            modes[:, 3 + i, 3 + i] = 1.0
    Q, _ = np.linalg.qr(modes.reshape(n * nd, 6))
    return Q


@dataclass(frozen=True)
class Stability:
    """The stiffness eigenvalues of an equilibrium and the stability verdict."""

    eigenvalues: np.ndarray  # ascending [N/m or N m/rad mixed, as the DOFs]
    stable: bool
    verdict: str
    rigid_body_modes_removed: int


def stiffness_eigenvalues(result: FormFindResult, count: int | None = None) -> Stability:
    """Eigenvalues of the constrained tangent stiffness and a stability verdict.

    For more than 3000 DOFs only the ``count`` (default 12) smallest are computed (sparse
    shift-invert); otherwise all of them.
    """
    s = result.structure
    K = result.stiffness_matrix(sparse=True)
    K = 0.5 * (K + K.T)
    removed = 0
    if s.has_supports:
        free = result.free
        Kf = K[free][:, free]
    else:
        # Free structure: the DOFs the solver kept (point-node rotations dropped) and
        # the 3-2-1 support released, less the six rigid-body motions.
        nd = dofs_per_node(result.finite)
        keep = result.free.copy().reshape(-1, nd)
        keep[:, :3] = True
        keep = keep.ravel()
        Kk = K[keep][:, keep].toarray()
        Q = rigid_body_modes(result.positions, result.finite)[keep]
        Q, _ = np.linalg.qr(Q)
        U, _, _ = np.linalg.svd(np.eye(Kk.shape[0]) - Q @ Q.T)
        basis = U[:, : Kk.shape[0] - 6]
        Kf = basis.T @ (Kk @ basis)
        removed = 6
    n = Kf.shape[0]
    if n > 3000:
        k = count or 12
        w = spla.eigsh(
            Kf.tocsc() if hasattr(Kf, 'tocsc') else Kf,
            k=k,
            sigma=0,
            which='LM',
            return_eigenvectors=False,
        )
        w = np.sort(w)
        # (the scale of the tolerance: 1e-3 relative is plenty, and 400 times faster than
        # to machine precision on a 40 x 40 plate's 19,440 DOF)
        scale = abs(spla.eigsh(Kf, k=1, which='LM', tol=1e-3, return_eigenvectors=False)[0])
    else:
        dense = Kf.toarray() if hasattr(Kf, 'toarray') else np.asarray(Kf)
        w = np.linalg.eigvalsh(dense)
        scale = float(np.max(np.abs(w)))
        if count:
            w = w[:count]
    tol = STABILITY_TOLERANCE * scale
    negative = int(np.sum(w < -tol))
    zero = int(np.sum(np.abs(w) <= tol))
    if negative:
        verdict = f'unstable: {negative} negative eigenvalue(s), smallest {w[0]:.4g}'
    elif zero:
        verdict = f'not stable: {zero} zero-stiffness mode(s) (mechanisms)'
    else:
        verdict = f'stable: smallest eigenvalue {w[0]:.4g}'
    return Stability(w, negative == 0 and zero == 0, verdict, removed)


def equivalent_stiffness(
    result: FormFindResult, nodes: Sequence[str], direction: Sequence[float]
) -> float:
    """Stiffness [N/m] along ``direction`` of a unit total force spread over ``nodes``.

    Solves ``K u = p`` with the constrained tangent stiffness (small-displacement
    response about this equilibrium); returns ``1 / mean(u_k . n)`` over the loaded nodes.
    """
    s = result.structure
    nvec = np.asarray(direction, dtype=float)
    if nvec.shape != (3,) or not np.linalg.norm(nvec) > 0:
        raise ValueError('direction must be a nonzero 3-vector')
    nvec = nvec / np.linalg.norm(nvec)
    idx = [s.node_index(lab) for lab in nodes]
    if not idx:
        raise ValueError('give at least one node')
    nd = dofs_per_node(result.finite)
    p = np.zeros((s.num_nodes, nd))
    for k in idx:
        p[k, :3] += nvec / len(idx)
    K = result.stiffness_matrix(sparse=True)
    free = result.free
    u = np.zeros(free.size)
    u[free] = spla.spsolve(K[free][:, free].tocsc(), p.ravel()[free])
    u = u.reshape(-1, nd)
    mean_disp = float(np.mean(u[idx, :3] @ nvec))
    if mean_disp <= 0:
        raise ValueError('the structure does not resist a load along this direction')
    return 1.0 / mean_disp
