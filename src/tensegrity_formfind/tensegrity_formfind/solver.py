"""Form-finding: the iterative stiffness method with step control. Thesis 3.2-3.4.

Guest's iterative stiffness method updates the node positions by the tangent stiffness's
(pseudo-)inverse applied to the out-of-balance forces, ``n(i+1) = n(i) + Kn^+ f(i)``
(3.14): Newton's method on the residual. Here:

- supports remove their DOFs; a structure without supports gets a statically
  determinate 3-2-1 support on three nodes, which removes the six rigid-body modes (the
  thesis zeroes the six smallest eigenvalues instead) without changing any equilibrium of
  a self-equilibrated load (the reactions are reported and are zero at convergence);
- the step is limited (a fraction of the shortest member, a rotation limit) and a
  backtracking line search on the residual norm makes it converge from poor starts where
  the plain update diverges (``step_control=False`` gives the plain update);
- from a rough start (a hand-entered geometry a few per cent off) Newton's method alone
  often fails: when it has not converged quickly, the start is relaxed first
  (:mod:`tensegrity_formfind.relaxation`: the pin-jointed potential energy minimised by
  a trust-region method, the role dynamic relaxation plays in form-finding tools) and
  Newton's method runs from there. ``bench/formfind_rough_start.py`` measures the share
  of rough starts that converge with and without it;
- the linear solve is sparse (SuperLU) by default; ``dense=True`` gives the thesis's dense
  eigendecomposition pseudo-inverse (the benchmark's baseline).

Termination: RMS residual force <= ``tolerance`` [N] and RMS residual moment divided by the
mean member length <= ``tolerance``, or ``max_iterations``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial.transform import Rotation

from tensegrity_formfind.assembly import (
    MemberState,
    dofs_per_node,
    member_state,
    residual,
    tangent_stiffness,
)
from tensegrity_formfind.structure import Structure

__all__ = [
    'FormFindResult',
    'form_find',
    'free_dofs',
    'DEFAULT_RELATIVE_TOLERANCE',
    'QUICK_NEWTON_ITERATIONS',
    'check_loads',
    'round_off_floor',
]

#: Default convergence: RMS residual force relative to the RMS member force.
DEFAULT_RELATIVE_TOLERANCE = 1e-9
#: Largest translation step as a fraction of the shortest member, largest rotation [rad].
MAX_STEP_FRACTION = 0.25
MAX_ROTATION_STEP = 0.3
#: Armijo constant and largest number of halvings of the line search.
_ARMIJO = 1e-4
_MAX_HALVINGS = 30


@dataclass
class FormFindResult:
    """An equilibrium (or the last iterate) and its properties. SI units.

    ``positions`` (n, 3) node centres; ``rotations`` (n, 3, 3); ``angles`` (n, 3) as
    (phi, theta, psi) with ``R = Rz(psi) Ry(theta) Rx(phi)`` (3.23); member ``lengths``
    (joint to joint), ``forces`` (tension +), ``force_densities`` (f / l), ``slack``
    (cables with no tension) and ``wrong_sense`` (a strut in tension or a slack cable);
    ``history`` holds the RMS residual force of every iteration.
    """

    structure: Structure
    finite: bool
    positions: np.ndarray
    rotations: np.ndarray
    members: MemberState
    converged: bool
    iterations: int
    residual_force: float
    residual_moment: float
    history: list[float]
    reactions: np.ndarray
    free: np.ndarray = field(repr=False)
    message: str = ''

    @property
    def angles(self) -> np.ndarray:
        """Node rotations (phi, theta, psi) [rad], n x 3 (zeros pin-jointed)."""
        zyx = Rotation.from_matrix(self.rotations).as_euler('ZYX')
        return zyx[:, ::-1].copy()

    @property
    def lengths(self) -> np.ndarray:
        """Member lengths between the joints [m]."""
        return self.members.length

    @property
    def forces(self) -> np.ndarray:
        """Member forces, tension positive [N]."""
        return self.members.force

    @property
    def force_densities(self) -> np.ndarray:
        """Force densities, force / length [N/m]."""
        return self.members.force / self.members.length

    @property
    def slack(self) -> np.ndarray:
        """Per member: a cable at zero tension."""
        return self.members.slack

    @property
    def wrong_sense(self) -> np.ndarray:
        """Per member: a cable in compression or a strut in tension."""
        s = self.structure
        return (s.compressive & (self.forces > 0)) | self.slack

    def stiffness_matrix(self, sparse: bool = True):
        """Tangent stiffness at this state, on all DOFs."""
        return tangent_stiffness(self.structure, self.members, self.finite, sparse=sparse)

    def plot(self, **kwargs):
        """3-D picture with members coloured by force (see :mod:`tensegrity_formfind.plotting`)."""
        from tensegrity_formfind.plotting import plot_result

        return plot_result(self, **kwargs)


#: Loads on a structure without supports balance when their resultant force is below
#: this fraction of the largest load.
LOAD_BALANCE_TOLERANCE = 1e-9


def check_loads(s: Structure) -> None:
    """Raise ValueError if ``s`` has no supports and its loads have a resultant force.

    Without supports the solver removes the rigid-body modes with a statically determinate
    3-2-1 support. A resultant force would be carried by that invented support: an
    "equilibrium" the structure cannot have. (A resultant moment of loads that balance in
    force is carried by it too, and reported as its ``reactions``: the thesis's end-plate
    load cases, 3.6.1, are such.)
    """
    if s.fixed[:, :3].any():
        return
    force = s.forces.sum(axis=0)
    scale = float(np.max(np.linalg.norm(s.forces, axis=1), initial=0.0))
    if np.linalg.norm(force) > LOAD_BALANCE_TOLERANCE * max(scale, 1e-300):
        raise ValueError(
            f'the loads have a resultant force {np.round(force, 6).tolist()} N and the '
            'structure has no supports: add supports, or loads that balance'
        )


def free_dofs(s: Structure, finite: bool) -> np.ndarray:
    """Boolean mask of the unconstrained DOFs (supports, or an automatic 3-2-1 support)."""
    nd = dofs_per_node(finite)
    fixed = s.fixed[:, :nd].copy()
    if not fixed[:, :3].any():
        fixed |= _three_two_one(s.positions, nd)
    if finite:
        # A node at which every joint sits at its centre has no rotational stiffness:
        # its rotation is not a DOF (a point node).
        arm = np.zeros(s.num_nodes)
        np.maximum.at(arm, s.connectivity[:, 0], np.linalg.norm(s.offsets[:, 0], axis=1))
        np.maximum.at(arm, s.connectivity[:, 1], np.linalg.norm(s.offsets[:, 1], axis=1))
        fixed[arm == 0, 3:] = True
    return ~fixed.ravel()


def _three_two_one(X: np.ndarray, nd: int) -> np.ndarray:
    """Fix x, y, z of node i, two translations of node j, one of node k (no rigid modes)."""
    n = X.shape[0]
    fixed = np.zeros((n, nd), dtype=bool)
    i = 0
    j = int(np.argmax(np.linalg.norm(X - X[i], axis=1)))
    u = (X[j] - X[i]) / np.linalg.norm(X[j] - X[i])
    dist = np.linalg.norm(np.cross(X - X[i], u), axis=1)
    k = int(np.argmax(dist))
    if dist[k] <= 1e-12:
        raise ValueError('all nodes are collinear: cannot remove the rigid-body modes')
    fixed[i, :3] = True
    # At node j fix the two translations most perpendicular to i-j; at k the one most
    # normal to the plane i-j-k.
    axes = np.argsort(np.abs(u))
    fixed[j, axes[:2]] = True
    normal = np.cross(u, X[k] - X[i])
    fixed[k, int(np.argmax(np.abs(normal)))] = True
    return fixed


def _rms(v: np.ndarray) -> float:
    return float(np.sqrt(np.mean(v**2))) if v.size else 0.0


def _split(R_free: np.ndarray, free: np.ndarray, nd: int) -> tuple[np.ndarray, np.ndarray]:
    full = np.zeros(free.size)
    full[free] = R_free
    per_node = full.reshape(-1, nd)
    return per_node[:, :3].ravel(), per_node[:, 3:].ravel()


def _solve(K: sp.csr_matrix, rhs: np.ndarray, dense: bool) -> np.ndarray:
    if dense:
        # Thesis (3.14): the pseudo-inverse through the eigendecomposition, O(N^3).
        Kd = K.toarray()
        w, V = np.linalg.eigh(0.5 * (Kd + Kd.T))
        keep = np.abs(w) > 1e-12 * np.max(np.abs(w))
        return V[:, keep] @ ((V[:, keep].T @ rhs) / w[keep])
    try:
        with warnings.catch_warnings():
            # A singular K is reported by the NaNs of the solution (then least squares).
            warnings.simplefilter('ignore', spla.MatrixRankWarning)
            out = spla.spsolve(K.tocsc(), rhs)
    except RuntimeError:
        out = np.full(rhs.size, np.nan)
    if not np.all(np.isfinite(out)):
        out = spla.lsqr(K, rhs, atol=1e-14, btol=1e-14)[0]
    return out


def _apply(
    X: np.ndarray,
    R: np.ndarray,
    step: np.ndarray,
    free: np.ndarray,
    nd: int,
    finite: bool,
    alpha: float,
) -> tuple[np.ndarray, np.ndarray]:
    full = np.zeros(free.size)
    full[free] = alpha * step
    per = full.reshape(-1, nd)
    X2 = X + per[:, :3]
    if not finite:
        return X2, R
    R2 = Rotation.from_rotvec(per[:, 3:]).as_matrix() @ R
    return X2, R2


#: A residual below this many float64 ulps of the member forces is zero to the machine.
ROUND_OFF_ULPS = 10.0


def round_off_floor(s: Structure, positions: np.ndarray) -> float:
    """The smallest RMS residual force [N] float64 can resolve for this structure.

    That is a length error of one ulp of the largest coordinate, times the stiffest member
    (EA / L), times ``ROUND_OFF_ULPS``. A 1,000-cell tower (100 m tall, struts of
    2.3e7 N/m) cannot get below about 1e-7 N, whatever the relative tolerance asks.
    """
    extent = float(np.max(np.abs(positions))) if positions.size else 0.0
    stiff = float(np.max(np.abs(s.stiffness))) if s.num_members else 0.0
    return ROUND_OFF_ULPS * np.finfo(float).eps * extent * stiff


#: With ``relax=None`` (automatic): Newton's iterations from the start before the solver
#: gives up on them and relaxes the start instead (a good start converges in fewer:
#: the 10,002-node tower in 9, the rig from its file in 3).
QUICK_NEWTON_ITERATIONS = 20


def form_find(
    structure: Structure,
    finite: bool = True,
    tolerance: float | None = None,
    max_iterations: int = 200,
    step_control: bool = True,
    dense: bool = False,
    progress: Callable[[int, float], None] | None = None,
    start: FormFindResult | None = None,
    relax: bool | None = None,
) -> FormFindResult:
    """Find an equilibrium of ``structure`` from its initial node positions.

    The solver, in the manner of SciPy's:

    1. Newton's method on the residual (the iterative stiffness method, (3.14)), with a
       step limit and a backtracking line search (``step_control``), from the start;
    2. if that has not converged in :data:`QUICK_NEWTON_ITERATIONS` iterations, or its
       line search found no step, or the stiffness was singular (``relax=None``), the
       start is relaxed instead (:func:`tensegrity_formfind.relaxation.relax`: the
       pin-jointed potential energy minimised by a trust-region method, which converges
       from a rough start) and Newton's method runs again from the relaxed positions
       (node rotations from zero), for the remaining iterations;
    3. the result says which equilibrium it is only by its properties (stability,
       slack cables); ``message`` says how it ended, and when it did not converge, the
       best residual reached and what to change.

    Parameters
    ----------
    structure : Structure
    finite : bool
        True: finite nodes (6 DOF per node, joints rotate with the nodes); False:
        pin-jointed (3 DOF per node).
    tolerance : float, optional
        RMS residual force [N] (and moment / mean length) to reach; default
        ``1e-9 x`` the RMS member force at the start (relative 1e-9).
    max_iterations : int
        Newton iterations in all (the relaxation's own are counted apart).
    step_control : bool
        Step limit and line search (default); False: the plain update (3.14), never
        relaxed.
    dense : bool
        The thesis's dense eigendecomposition pseudo-inverse instead of a sparse solve.
    progress : callable, optional
        Called as ``progress(iteration, rms_residual_force)`` after each iteration.
    start : FormFindResult, optional
        Start from this state (positions and node rotations) instead of the structure's
        initial positions: continuation in load or rest length.
    relax : bool or None
        None (default): relax only when Newton's method does not converge quickly (step
        2); True: relax first; False: Newton's method only (the thesis's method).

    Returns
    -------
    FormFindResult
        Also when not converged (``converged`` False, ``message`` says why).

    Raises
    ------
    ValueError
        On bad arguments.
    """
    if max_iterations < 1:
        raise ValueError('max_iterations must be >= 1')
    if tolerance is not None and not (np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f'tolerance must be > 0, got {tolerance!r}')
    if relax not in (None, True, False):
        raise ValueError(f'relax must be None, True or False, got {relax!r}')
    check_loads(structure)
    # Pin-jointed: members meet at the node centres (offsets folded into the rest lengths);
    # with offsets but no node rotation the member forces would not balance in moment.
    s = structure if finite else structure.as_pin_jointed()
    X0 = s.positions.copy() if start is None else start.positions.copy()
    R0 = (
        np.broadcast_to(np.eye(3), (s.num_nodes, 3, 3)).copy()
        if start is None or not finite
        else start.rotations.copy()
    )
    problem = _Problem(s, finite, free_dofs(s, finite), dense, step_control, progress)
    if tolerance is None:
        tolerance = problem.default_tolerance(X0, R0)
    relax = relax if step_control else False
    relaxation = None
    if relax:
        relaxation, X0, R0 = _relaxed_start(structure, X0, R0)
        budget = max_iterations
    else:
        budget = max_iterations if relax is False else min(max_iterations, QUICK_NEWTON_ITERATIONS)
    run = problem.newton(X0, R0, tolerance, budget)
    if not run.converged and relax is None and run.iterations < max_iterations:
        relaxation, X1, R1 = _relaxed_start(structure, X0, R0)
        second = problem.newton(X1, R1, tolerance, max_iterations - run.iterations)
        second.iterations += run.iterations
        second.history = run.history + second.history[1:]
        run = second if second.converged or second.rf <= run.rf else run
    return problem.result(run, tolerance, relaxation)


def _relaxed_start(structure: Structure, X: np.ndarray, R: np.ndarray):
    """The relaxation of ``X`` (pin-jointed) and the start it gives: its positions and
    identity rotations, or ``X`` and ``R`` unchanged when it failed.
    """
    from tensegrity_formfind.relaxation import relax

    p = structure.as_pin_jointed()
    r = relax(p, free_dofs(p, False), positions=X)
    if not r.success and not np.all(np.isfinite(r.positions)):
        return r, X, R
    return r, r.positions, np.broadcast_to(np.eye(3), R.shape).copy()


@dataclass
class _Run:
    """The state of one Newton phase."""

    X: np.ndarray
    R: np.ndarray
    ms: MemberState
    res: np.ndarray
    rf: float
    rm: float
    converged: bool
    iterations: int
    history: list[float]
    message: str
    floor: float
    reach: float


@dataclass
class _Problem:
    """A structure's form-finding problem: its free DOFs and how each step is taken."""

    s: Structure
    finite: bool
    free: np.ndarray
    dense: bool
    step_control: bool
    progress: Callable[[int, float], None] | None

    @property
    def nd(self) -> int:
        return dofs_per_node(self.finite)

    def default_tolerance(self, X: np.ndarray, R: np.ndarray) -> float:
        """``DEFAULT_RELATIVE_TOLERANCE`` times the RMS member force at the start."""
        s = self.s
        ms = member_state(s, X, R)
        scale = _rms(ms.force) if np.any(ms.force) else _rms(s.stiffness * s.rest_lengths) * 1e-6
        return DEFAULT_RELATIVE_TOLERANCE * max(scale, _rms(s.forces.ravel()), 1e-300)

    def evaluate(self, X: np.ndarray, R: np.ndarray):
        ms = member_state(self.s, X, R)
        return ms, residual(self.s, ms, self.finite)

    def merit(self, res: np.ndarray) -> tuple[float, float, float]:
        """Squared residual norm (moments over the mean length), RMS force and moment."""
        free, nd = self.free, self.nd
        L = float(np.mean(self.s.rest_lengths))
        f, mo = _split(res[free], free, nd)
        return (
            float(np.sum(f**2) + np.sum((mo / L) ** 2)),
            _rms(f[_mask(free, nd, 0)]),
            _rms(mo[_mask(free, nd, 1)] / L) if self.finite else 0.0,
        )

    def newton(self, X: np.ndarray, R: np.ndarray, tolerance: float, budget: int) -> _Run:
        """Newton's method (3.14) with step control from ``(X, R)``, ``budget`` iterations."""
        s, free, nd, finite = self.s, self.free, self.nd, self.finite
        min_len = float(np.min(s.rest_lengths))
        ms, res = self.evaluate(X, R)
        phi, rf, rm = self.merit(res)
        floor = round_off_floor(s, X)
        reach = max(tolerance, floor)  # a residual below the floor cannot be told from zero
        converged = rf <= reach and rm <= reach
        history, iteration, message = [rf], 0, ''
        while not converged and iteration < budget:
            iteration += 1
            K = tangent_stiffness(s, ms, finite)
            step = _solve(K[free][:, free], res[free], self.dense)
            if not np.all(np.isfinite(step)):
                message = 'the tangent stiffness is singular: no step'
                break
            alpha = 1.0
            if self.step_control:
                alpha = _step_limit(step, free, nd, finite, min_len)
                for _ in range(_MAX_HALVINGS):
                    try:
                        X2, R2 = _apply(X, R, step, free, nd, finite, alpha)
                        ms2, res2 = self.evaluate(X2, R2)
                        phi2, rf2, rm2 = self.merit(res2)
                    except ValueError:
                        phi2 = np.inf
                    if phi2 <= (1 - _ARMIJO * alpha) * phi:
                        break
                    alpha *= 0.5
                else:
                    message = 'line search failed: no step reduces the residual'
                    break
            else:
                X2, R2 = _apply(X, R, step, free, nd, finite, alpha)
                ms2, res2 = self.evaluate(X2, R2)
                phi2, rf2, rm2 = self.merit(res2)
            X, R, ms, res, phi, rf, rm = X2, R2, ms2, res2, phi2, rf2, rm2
            history.append(rf)
            if self.progress is not None:
                self.progress(iteration, rf)
            if not np.isfinite(phi):
                message = 'diverged'
                break
            converged = rf <= reach and rm <= reach
        return _Run(X, R, ms, res, rf, rm, converged, iteration, history, message, floor, reach)

    def result(self, run: _Run, tolerance: float, relaxation) -> FormFindResult:
        """The result of ``run``, with the message of how it ended."""
        it, rf = run.iterations, run.rf
        relaxed = (
            f' after relaxing the start ({relaxation.iterations} iterations)'
            if (relaxation is not None and relaxation.success)
            else ''
        )
        if run.converged and run.reach > tolerance and rf > tolerance:
            message = (
                f'converged to round-off in {it} iterations{relaxed}: RMS residual {rf:.3g} N, '
                f'below the round-off floor {run.floor:.3g} N of this structure (the '
                f'tolerance {tolerance:.3g} N asks for less than float64 can resolve at its '
                'size and stiffness)'
            )
        elif run.converged:
            message = f'converged in {it} iterations{relaxed}'
        else:
            why = run.message or f'not converged after {it} iterations'
            if relaxation is not None and not relaxation.success:
                why += f'; the relaxation of the start failed too ({relaxation.message})'
            message = (
                f'{why}: best RMS residual {rf:.3g} N (tolerance {tolerance:.3g} N) after '
                f'{it} iterations{relaxed}. There may be no equilibrium near this start: '
                'check that the rest lengths can be prestressed (cables shorter than the '
                'distances they span), that the supports remove every rigid-body motion '
                'under the loads, or start from a geometry closer to the equilibrium'
            )
        reactions = np.where(self.free, 0.0, -run.res)  # what the supports must provide
        return FormFindResult(
            self.s,
            self.finite,
            run.X,
            run.R,
            run.ms,
            bool(run.converged),
            it,
            rf,
            run.rm,
            run.history,
            reactions.reshape(-1, self.nd),
            self.free,
            message,
        )


def _mask(free: np.ndarray, nd: int, part: int) -> np.ndarray:
    per = free.reshape(-1, nd)
    sel = per[:, :3] if part == 0 else per[:, 3:]
    return sel.ravel()


def _step_limit(
    step: np.ndarray, free: np.ndarray, nd: int, finite: bool, min_len: float
) -> float:
    full = np.zeros(free.size)
    full[free] = step
    per = full.reshape(-1, nd)
    biggest = float(np.max(np.linalg.norm(per[:, :3], axis=1)))
    alpha = 1.0
    if biggest > MAX_STEP_FRACTION * min_len:
        alpha = MAX_STEP_FRACTION * min_len / biggest
    if finite:
        rot = float(np.max(np.linalg.norm(per[:, 3:], axis=1)))
        if rot > MAX_ROTATION_STEP:
            alpha = min(alpha, MAX_ROTATION_STEP / rot)
    return alpha
