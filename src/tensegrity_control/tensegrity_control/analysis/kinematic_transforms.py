"""P and C from the structure's kinematics (thesis 4.5: "P and the other signal
transformations could be based on full kinematic models").

The thesis's ``P`` (eq. 4.16) takes pair-mean differences of muscle displacements: a
"10 mm bend" is no motion of the structure a user can point at. Here the rows of ``P``
are the Jacobian of chosen top-plate pose coordinates with respect to the muscle lengths
at the neutral pose (:meth:`tensegrity_pneumatics.kinematics.ActuatedStatics.jacobian`),
so that ``P d`` is (to first order) the plate's displacement [m]; a rotation coordinate
is scaled by ``radius`` to the arc its nodes travel [m], so that the one dead band ``B``
of the controller means the same for every coordinate. ``C = P^+`` maps a pose error to
the muscle displacements that remove it; ``Q`` is the thesis's mean force (eq. 4.17) and,
with fewer coordinates than a - 1, the rest of P's null space; ``D = Q^+``.

:func:`structure_transforms` gives a structure's own: the ``control`` its file states
(:mod:`tensegrity_formfind.actuation`), or the coordinates its muscles move best
(:func:`automatic_coordinates`).
"""

from __future__ import annotations

import numpy as np

from tensegrity_control.law.transforms import Transforms
from tensegrity_pneumatics.kinematics import OPERATING_PRESSURE, POSE_NAMES, ActuatedStatics

__all__ = [
    'kinematic_transforms',
    'KINEMATIC_DOFS',
    'force_coordinates',
    'automatic_coordinates',
    'structure_transforms',
    'controller_names',
]

#: The rig's default coordinates: the plate's lateral displacements and its twist about
#: the long (y) axis.
KINEMATIC_DOFS = ('x', 'z', 'ry')


def kinematic_transforms(
    statics: ActuatedStatics,
    dofs: tuple[str, ...] = KINEMATIC_DOFS,
    pressure: float = OPERATING_PRESSURE,
) -> tuple[Transforms, float]:
    """Transforms with a kinematic ``P`` (rows: ``dofs`` of :data:`POSE_NAMES`), at the
    equilibrium with every muscle at gauge ``pressure`` [Pa]; and the plate radius [m]
    that turns a rotation [rad] into the coordinate's arc [m].

    Raises
    ------
    ValueError
        An unknown coordinate, or not fewer coordinates than muscles.
    """
    unknown = [d for d in dofs if d not in POSE_NAMES]
    if unknown:
        raise ValueError(f'unknown pose coordinate(s) {unknown}: known are {POSE_NAMES}')
    a = statics.muscle_members.size
    if not 1 <= len(dofs) < a:
        raise ValueError(f'need 1 to {a - 1} coordinates for {a} muscles, got {len(dofs)}')
    eq = statics.forward(np.full(a, pressure))
    _, J_L = statics.jacobian(eq)
    radius = statics.plate_radius()
    rows = [POSE_NAMES.index(d) for d in dofs]
    scale = np.array([1.0 if r < 3 else radius for r in rows])
    # The sensors' displacement is contraction positive: d = zero length - L, dL = -dd.
    P = -scale[:, None] * J_L[rows]
    _check_moved(P, dofs)
    Q = force_coordinates(P)
    return Transforms(P, np.linalg.pinv(P), Q, np.linalg.pinv(Q)), radius


def _check_moved(P: np.ndarray, names) -> None:
    """ValueError naming the coordinates the muscles (barely) move: a singular P."""
    s = np.linalg.svd(P, compute_uv=False)
    if s[-1] < MIN_CONDITION * s[0]:
        weak = [n for n, row in zip(names, P) if np.linalg.norm(row) < MIN_CONDITION * s[0]]
        which = f' ({", ".join(weak)} not at all)' if weak else ''
        raise ValueError(
            f'the muscles cannot move the coordinates {list(names)} independently{which}: '
            f'P is singular (singular values {s[0]:.3g} ... {s[-1]:.3g}); choose fewer or '
            'other ones'
        )


#: A coordinate whose best-conditioned choice has a smallest singular value below this
#: fraction of the first's is one the muscles barely move: it is not chosen.
MIN_CONDITION = 1e-3


def force_coordinates(P: np.ndarray) -> np.ndarray:
    """Q for transforms with position rows ``P`` (d x a): the mean force first (the
    thesis's, eq. 4.17), then, where a - d > 1, the rest of P's null space (orthonormal).

    Raises
    ------
    ValueError
        If the mean force is (within :data:`MIN_CONDITION`) a combination of the position
        rows: no force is left to hold the prestress.
    """
    d, a = P.shape
    _, s, vt = np.linalg.svd(P)
    rank = int(np.sum(s > 1e-9 * s[0]))
    if rank < d:
        raise ValueError(f'the {d} position coordinates are not independent (rank {rank})')
    null = vt[d:]  # (a - d, a), orthonormal
    mean = np.full(a, 1.0 / a)
    along = null.T @ (null @ mean)  # the mean force's part in P's null space
    if np.linalg.norm(along) < MIN_CONDITION * np.linalg.norm(mean):
        raise ValueError(
            'the mean muscle force moves the controlled coordinates: no force is left to '
            'hold the prestress (choose other coordinates)'
        )
    unit = along / np.linalg.norm(along)
    rest = null - np.outer(null @ unit, unit)
    u, _, _ = np.linalg.svd(rest.T, full_matrices=False)
    others = u[:, : a - d - 1].T  # orthonormal, orthogonal to the mean's projection
    return np.vstack([mean, others]) if a - d > 1 else mean[None, :]


def automatic_coordinates(statics: ActuatedStatics, pressure: float = OPERATING_PRESSURE):
    """The top plate's pose coordinates the muscles move best, up to a - 1 of them.

    Greedy on the Jacobian of the pose with respect to the muscle lengths at the
    operating point (rotations scaled by the plate radius to their arcs), on the length
    changes that keep the mean force (which the force loop holds): each step adds
    the coordinate that keeps the chosen rows' smallest singular value largest, and stops
    before one the muscles barely move (:data:`MIN_CONDITION`).
    """
    a = statics.muscle_members.size
    eq = statics.forward(np.full(a, pressure))
    _, J_L = statics.jacobian(eq)
    radius = statics.plate_radius()
    J = J_L * np.array([1.0, 1.0, 1.0, radius, radius, radius])[:, None]
    # What the muscles move at a constant mean force (the force loop holds it): the
    # Jacobian on zero-mean length changes.
    J = J @ (np.eye(a) - np.full((a, a), 1.0 / a))
    chosen: list[int] = []
    first = None
    while len(chosen) < min(a - 1, len(POSE_NAMES)):
        best, best_s = None, -1.0
        for r in range(len(POSE_NAMES)):
            if r in chosen:
                continue
            s_min = np.linalg.svd(J[chosen + [r]], compute_uv=False)[-1]
            if s_min > best_s:
                best, best_s = r, s_min
        first = best_s if first is None else first
        if best_s < MIN_CONDITION * first:
            break
        chosen.append(best)
    return tuple(POSE_NAMES[r] for r in sorted(chosen))


def controller_names(structure_file: str) -> tuple[str, ...]:
    """The coordinates' names of the controller of a structure file (a path or a packaged
    name): those its ``control`` states, without solving anything; else derived
    (:func:`structure_transforms`).
    """
    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure

    structure = Structure.load(resolve_structure(structure_file))
    spec = structure.actuation.control
    if spec.names:
        return spec.names
    if spec.coordinates:
        return spec.coordinates
    if spec.P is not None:
        return tuple(f'dof{i}' for i in range(spec.P.shape[0]))
    return structure_transforms(ActuatedStatics.from_structure(structure))[1]


def structure_transforms(statics: ActuatedStatics) -> tuple[Transforms, tuple[str, ...]]:
    """The transforms of the structure's file (``control``), and its coordinates' names.

    Stated P (and Q, C, D): those; stated ``coordinates``: the kinematic P of them; none:
    the kinematic P of :func:`automatic_coordinates`. Q defaults to
    :func:`force_coordinates`, C and D to the pseudo-inverses of P and Q.

    Raises
    ------
    ValueError
        One line: coordinates the muscles cannot move, a singular P, no force left.
    """
    spec = statics.structure.actuation.control
    if spec.P is not None:
        P = spec.P
        names = spec.names or tuple(f'dof{i}' for i in range(P.shape[0]))
    else:
        coords = spec.coordinates or automatic_coordinates(statics)
        P = kinematic_transforms(statics, coords)[0].P
        names = spec.names or coords
    Q = spec.Q if spec.Q is not None else force_coordinates(P)
    C = spec.C if spec.C is not None else np.linalg.pinv(P)
    D = spec.D if spec.D is not None else np.linalg.pinv(Q)
    return Transforms(P, C, Q, D), tuple(names)
