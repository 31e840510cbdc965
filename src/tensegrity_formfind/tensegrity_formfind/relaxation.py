"""Relaxation: the pin-jointed structure's potential energy minimised from a rough start.

Newton's method (:mod:`tensegrity_formfind.solver`, thesis (3.14)) converges fast near an
equilibrium but not from far: a node entered a few centimetres off strains a stiff strut
by tens of kilonewtons, and the Newton step then leads into the mechanisms of the
structure (on finite nodes, into node rotations of 180 degrees). Form-finding tools
therefore start with a globally convergent phase, classically Barnes's dynamic relaxation
with kinetic damping; its fixed point is a minimum of the potential energy. Here that
minimum is found directly, by a trust-region Newton-Krylov method
(:func:`scipy.optimize.minimize`, ``method='trust-krylov'``), whose Hessian is the
tangent stiffness (thesis 3.3) and whose steps are never longer than its trust radius, so
it converges from any start to a stable equilibrium (or says it cannot):

- the model is the node-centre one (``Structure.as_pin_jointed``: joint offsets folded
  into the rest lengths, 3 translations per node), close to the finite-node equilibrium,
  so that the solver's Newton phase then converges in a few iterations from there, also
  to an unstable finite-node equilibrium (the rig with Table 5.4's offsets, thesis 3.7);
- the energy of member i is ``k_i (l_i - l0_i)^2 / 2``, zero for a slack cable (shorter
  than its rest length); external forces add ``-F . x``; moments have no pin-jointed part;
- the gradient is minus the residual (:func:`tensegrity_formfind.assembly.residual`), the
  Hessian the tangent stiffness (:func:`tensegrity_formfind.assembly.tangent_stiffness`),
  exact wherever no cable changes between taut and slack.

The relaxation is a predictor: it stops at a loose gradient tolerance and the Newton
phase finishes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from tensegrity_formfind.assembly import member_state, residual, tangent_stiffness
from tensegrity_formfind.structure import Structure

__all__ = ['RelaxResult', 'relax', 'potential_energy', 'RELAX_TOLERANCE', 'RELAX_ITERATIONS']

#: The relaxation stops when the RMS residual force is below this fraction of the RMS
#: member force there: close enough that the Newton phase needs a step or two, also
#: along a structure's soft modes (a prism's), where Newton's method is slow.
RELAX_TOLERANCE = 1e-8
#: A relaxation that stops short of ``RELAX_TOLERANCE`` (the energy's round-off: its
#: changes fall below float64's resolution first) still counts within this fraction.
RELAX_ACCEPT = 1e-5
#: Most trust-region iterations of the relaxation.
RELAX_ITERATIONS = 2000
#: A node that moves further than this many structure sizes: the energy has no minimum.
RUNAWAY_SIZES = 10.0


@dataclass(frozen=True)
class RelaxResult:
    """The relaxed node positions [m] and how the relaxation ended."""

    positions: np.ndarray
    iterations: int
    residual_force: float  # RMS over the free DOFs [N]
    success: bool
    message: str


def potential_energy(s: Structure, positions: np.ndarray) -> float:
    """Strain energy of the pin-jointed members minus the work of the external forces [J]."""
    ms = member_state(s, positions, _identity(s.num_nodes))
    stretch = np.where(ms.slack, 0.0, ms.length - s.rest_lengths)
    return float(0.5 * np.sum(s.stiffness * stretch**2) - np.sum(s.forces * positions))


def _identity(n: int) -> np.ndarray:
    return np.broadcast_to(np.eye(3), (n, 3, 3))


class _Energy:
    """Energy, gradient and Hessian products of the free translations, one state cached."""

    def __init__(self, s: Structure, positions: np.ndarray, free: np.ndarray):
        self.s, self.free = s, free
        self.base = positions.ravel().copy()
        self.R = _identity(s.num_nodes)
        self._key: bytes | None = None

    def positions(self, u: np.ndarray) -> np.ndarray:
        x = self.base.copy()
        x[self.free] = u
        return x.reshape(-1, 3)

    def state(self, u: np.ndarray):
        """The members' state at the free coordinates ``u`` (cached for the last ``u``)."""
        key = u.tobytes()
        if key != self._key:
            X = self.positions(u)
            ms = member_state(self.s, X, self.R)
            self._ms, self._X, self._K, self._key = ms, X, None, key
        return self._ms

    def energy(self, u: np.ndarray) -> float:
        ms = self.state(u)
        stretch = np.where(ms.slack, 0.0, ms.length - self.s.rest_lengths)
        return float(0.5 * np.sum(self.s.stiffness * stretch**2) - np.sum(self.s.forces * self._X))

    def gradient(self, u: np.ndarray) -> np.ndarray:
        return -residual(self.s, self.state(u), False)[self.free]

    def hessp(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        ms = self.state(u)
        if self._K is None:
            self._K = tangent_stiffness(self.s, ms, False)[self.free][:, self.free]
        return self._K @ v


def relax(
    structure: Structure,
    free: np.ndarray,
    positions: np.ndarray | None = None,
    max_iterations: int = RELAX_ITERATIONS,
) -> RelaxResult:
    """Minimise the potential energy of ``structure``'s pin-jointed model.

    Parameters
    ----------
    structure : Structure
        Taken as pin-jointed (``as_pin_jointed``); offsets are folded into rest lengths.
    free : numpy.ndarray of bool, shape (3 n,)
        The free translations (:func:`tensegrity_formfind.solver.free_dofs` with
        ``finite=False``).
    positions : numpy.ndarray, shape (n, 3), optional
        The start [m]; default the structure's positions.
    max_iterations : int

    Returns
    -------
    RelaxResult
        Relaxed when the RMS residual force is at most ``RELAX_TOLERANCE`` times the RMS
        member force there; ``success`` False when the iterations ran out, a node ran
        away (no minimum: a mechanism under load) or a member collapsed to zero length.
    """
    s = structure.as_pin_jointed()
    X0 = s.positions if positions is None else np.asarray(positions, dtype=float)
    f = _Energy(s, X0, free)
    u0 = X0.ravel()[free]
    size = float(np.max(np.ptp(X0, axis=0)))
    watch = _Watch(f, u0, RUNAWAY_SIZES * size)
    try:
        opt = minimize(
            f.energy,
            u0,
            jac=f.gradient,
            hessp=f.hessp,
            method='trust-krylov',
            callback=watch,
            options={'gtol': 0.0, 'maxiter': max_iterations},
        )
        u, nit = opt.x, int(opt.nit)
        message = f'relaxation stopped after {nit} iterations: {opt.message}'
    except _Relaxed:
        u, nit = watch.u, watch.count
        message = ''
    except _RunAway as exc:
        return RelaxResult(f.positions(exc.u), exc.iterations, np.nan, False, str(exc))
    except ValueError as exc:  # a member of zero length
        return RelaxResult(X0.copy(), 0, np.nan, False, f'relaxation failed: {exc}')
    ok, rms = watch.relaxed(u, RELAX_ACCEPT)
    if ok:
        message = f'relaxed in {nit} iterations (RMS residual {rms:.3g} N)'
    return RelaxResult(f.positions(u), nit, rms, ok, message)


class _Relaxed(Exception):
    """Raised by the callback when the relaxation has reached its tolerance."""


class _RunAway(RuntimeError):
    def __init__(self, u: np.ndarray, iterations: int, distance: float):
        super().__init__(
            f'relaxation diverged: a node moved {distance:.3g} m in {iterations} iterations '
            '(the potential energy has no minimum: a mechanism that the loads drive, or '
            'too few supports)'
        )
        self.u, self.iterations = u.copy(), iterations


class _Watch:
    """The relaxation's callback: its stopping test and the runaway guard."""

    def __init__(self, f: _Energy, u0: np.ndarray, limit: float):
        self.f, self.u0, self.limit = f, u0, limit
        self.u, self.count = u0, 0

    def relaxed(self, u: np.ndarray, within: float = RELAX_TOLERANCE) -> tuple[bool, float]:
        """Whether ``u`` is relaxed ``within`` a fraction of the RMS member force, and its
        RMS residual force [N].
        """
        g = self.f.gradient(u)
        rms = float(np.sqrt(np.mean(g**2))) if g.size else 0.0
        forces = self.f.state(u).force
        return rms <= within * float(np.sqrt(np.mean(forces**2))), rms

    def __call__(self, u: np.ndarray) -> None:
        self.count += 1
        self.u = u.copy()
        moved = float(np.max(np.abs(u - self.u0))) if u.size else 0.0
        if moved > self.limit:
            raise _RunAway(u, self.count, moved)
        if self.relaxed(u)[0]:
            raise _Relaxed
