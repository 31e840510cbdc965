"""Member forces, nodal residuals and the tangent stiffness, vectorised over members.

One code path for both models (thesis 3.2-3.4):

- **finite nodes** (6 DOF per node, section 3.4): each member end is a ball joint at
  ``x_k + R_k j0`` (3.23), the offset ``j0`` rotating with the node; the residual has a
  force and a moment per node (3.27)-(3.28);
- **pin-jointed** (3 DOF per node, sections 3.2-3.3): no rotation DOFs and no moment
  balance; the solver uses it on the node-centre model (``Structure.as_pin_jointed``:
  offsets folded into the rest lengths), which is Guest's (2006) method exactly.

For member i from joint a to joint b, ``d = p_b - p_a``, ``l = |d|``, ``e = d / l`` and the
tension ``f = k (l - l0)`` (a cable shorter than l0 is slack: f = 0). The member pulls its
'-1' joint with ``g = f e`` and its '+1' joint with ``-g`` (thesis (3.8)), so with
``r = R j0`` the internal generalized forces are ``[g, r_a x g, -g, -r_b x g] = -B^T g``,

    B = [-I, [r_a]x, I, -[r_b]x]      (so that delta d = B delta u)

and the residual is ``R = F_ext - sum_i B_i^T g_i``. Its tangent (stiffness) is

    K = -dR/du = sum_i B^T K_m B + G,   K_m = k_t e e^T + (f / l)(I - e e^T),
    G_(theta_a, theta_a) = -[g]x [r_a]x,  G_(theta_b, theta_b) = [g]x [r_b]x,

the elastic part ``k_t e e^T`` and the geometric part ``f/l (I - e e^T)`` of (3.17)-(3.21)
plus the finite-node blocks of (3.31)-(3.38) (the rotation of the joint offsets). The
rotation DOFs are spatial increments: ``R <- exp([dtheta]x) R``. The tests check K
against a finite-difference Jacobian of R.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from tensegrity_formfind.structure import Structure

__all__ = ['MemberState', 'member_state', 'residual', 'tangent_stiffness', 'skew', 'dofs_per_node']


def dofs_per_node(finite: bool) -> int:
    """Degrees of freedom per node: 6 for finite nodes, 3 pin-jointed."""
    return 6 if finite else 3


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices [v]x for an array of vectors (..., 3) -> (..., 3, 3)."""
    z = np.zeros(v.shape[:-1])
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], -2
    )


@dataclass(frozen=True)
class MemberState:
    """Geometry and forces of every member in one configuration."""

    r_a: np.ndarray  # (m, 3) world joint offsets at the '-1' end
    r_b: np.ndarray  # (m, 3) ... at the '+1' end
    vector: np.ndarray  # (m, 3) joint-to-joint vector d
    length: np.ndarray  # (m,) l
    unit: np.ndarray  # (m, 3) e
    force: np.ndarray  # (m,) tension f (negative: compression)
    slack: np.ndarray  # (m,) cables with l < l0
    tangent_k: np.ndarray  # (m,) k_t (0 for slack cables)


def member_state(s: Structure, X: np.ndarray, R: np.ndarray) -> MemberState:
    """Member geometry and forces at node positions X (n, 3) and rotations R (n, 3, 3)."""
    a, b = s.connectivity[:, 0], s.connectivity[:, 1]
    r_a = np.einsum('mij,mj->mi', R[a], s.offsets[:, 0])
    r_b = np.einsum('mij,mj->mi', R[b], s.offsets[:, 1])
    d = (X[b] + r_b) - (X[a] + r_a)
    length = np.linalg.norm(d, axis=1)
    if np.any(length <= 0):
        raise ValueError('a member has zero length (its two joints coincide)')
    e = d / length[:, None]
    f = s.stiffness * (length - s.rest_lengths)
    slack = (~s.compressive) & (f < 0)
    f = np.where(slack, 0.0, f)
    kt = np.where(slack, 0.0, s.stiffness)
    return MemberState(r_a, r_b, d, length, e, f, slack, kt)


def _b_matrix(ms: MemberState, finite: bool) -> np.ndarray:
    m = ms.length.size
    eye = np.broadcast_to(np.eye(3), (m, 3, 3))
    if not finite:
        return np.concatenate([-eye, eye], axis=2)  # (m, 3, 6)
    return np.concatenate([-eye, skew(ms.r_a), eye, -skew(ms.r_b)], axis=2)  # (m, 3, 12)


def _member_dofs(s: Structure, finite: bool) -> np.ndarray:
    nd = dofs_per_node(finite)
    a, b = s.connectivity[:, 0], s.connectivity[:, 1]
    local = np.arange(nd)
    return np.concatenate([a[:, None] * nd + local, b[:, None] * nd + local], axis=1)


def residual(s: Structure, ms: MemberState, finite: bool) -> np.ndarray:
    """Out-of-balance generalized forces (n * dofs_per_node,): F_ext - sum B^T g. Eq. (3.8)."""
    nd = dofs_per_node(finite)
    g = ms.force[:, None] * ms.unit
    Bt_g = np.einsum('mji,mj->mi', _b_matrix(ms, finite), g)
    out = np.zeros(s.num_nodes * nd)
    np.add.at(out, _member_dofs(s, finite).ravel(), -Bt_g.ravel())
    ext = np.concatenate([s.forces, s.moments], axis=1) if finite else s.forces
    return out + ext.ravel()


def _member_blocks(ms: MemberState, finite: bool) -> np.ndarray:
    B = _b_matrix(ms, finite)
    e = ms.unit
    eet = e[:, :, None] * e[:, None, :]
    Km = ms.tangent_k[:, None, None] * eet + (ms.force / ms.length)[:, None, None] * (
        np.eye(3) - eet
    )
    K = np.einsum('mki,mkl,mlj->mij', B, Km, B)
    if finite:
        g = ms.force[:, None] * e
        Sg = skew(g)
        K[:, 3:6, 3:6] -= Sg @ skew(ms.r_a)
        K[:, 9:12, 9:12] += Sg @ skew(ms.r_b)
    return K


def tangent_stiffness(
    s: Structure, ms: MemberState, finite: bool, sparse: bool = True
) -> sp.csr_matrix | np.ndarray:
    """Tangent stiffness K = -dR/du (n * dofs_per_node square), sparse CSR or dense."""
    blocks = _member_blocks(ms, finite)
    dofs = _member_dofs(s, finite)
    size = dofs.shape[1]
    rows = np.repeat(dofs, size, axis=1).ravel()
    cols = np.tile(dofs, (1, size)).ravel()
    n = s.num_nodes * dofs_per_node(finite)
    K = sp.coo_matrix((blocks.ravel(), (rows, cols)), shape=(n, n)).tocsr()
    return K if sparse else K.toarray()
