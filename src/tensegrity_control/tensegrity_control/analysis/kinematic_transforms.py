"""P and C from the structure's kinematics (thesis 4.5: "P and the other signal
transformations could be based on full kinematic models").

The thesis's ``P`` (eq. 4.16) takes pair-mean differences of muscle displacements: a
"10 mm bend" is no motion of the structure a user can point at. Here the rows of ``P``
are the Jacobian of chosen top-plate pose coordinates with respect to the muscle lengths
at the neutral pose (:meth:`tensegrity_pneumatics.kinematics.ActuatedStatics.jacobian`),
so that ``P d`` is (to first order) the plate's displacement [m]; a rotation coordinate
is scaled by ``radius`` to the arc its nodes travel [m], so that the one dead band ``B``
of the controller means the same for every coordinate. ``C = P^+`` maps a pose error to
the muscle displacements that remove it; ``Q`` and ``D`` stay the thesis's (mean force).
"""

from __future__ import annotations

import numpy as np

from tensegrity_control.law.transforms import Transforms
from tensegrity_pneumatics.kinematics import OPERATING_PRESSURE, POSE_NAMES, ActuatedStatics

__all__ = ['kinematic_transforms', 'KINEMATIC_DOFS']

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
    Q = np.full((1, a), 1.0 / a)
    return Transforms(P, np.linalg.pinv(P), Q, a * Q.T), radius
