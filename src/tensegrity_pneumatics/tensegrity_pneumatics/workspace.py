"""The workspace of the actuated structure: every top-plate pose the muscles reach.

A grid of muscle pressures (``levels`` per muscle between ``low`` and the pressure limit),
each solved by forward kinematics (:mod:`tensegrity_pneumatics.kinematics`), warm-started
from its neighbour on the grid; kept are the equilibria that are stable, within every
muscle's stroke (+-36.25 mm) and between the least and the largest muscle force. For each
kept pose: its coordinates, the muscles' displacements, pressures and forces, and the top
plate's translational stiffness (a force spread equally over the plate's nodes, against
the plate's mean displacement: ``(G^T K^-1 G)^-1`` with ``K`` the tangent stiffness).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from tensegrity_pneumatics.kinematics import (
    MIN_MUSCLE_FORCE,
    POSE_NAMES,
    ActuatedStatics,
    StaticEquilibrium,
)

__all__ = ['WorkspaceMap', 'map_workspace', 'plate_stiffness']


@dataclass
class WorkspaceMap:
    """Reachable poses (one row each, SI) and how many grid points were tried."""

    poses: np.ndarray  # (k, 6) [m, rad]
    pressures: np.ndarray  # (k, a) gauge [Pa]
    displacements: np.ndarray  # (k, a) [m], contraction positive
    forces: np.ndarray  # (k, a) [N]
    stiffness: np.ndarray  # (k, 3) the plate's stiffness along x, y, z [N/m]
    tried: int
    failed: int  # grid points without an equilibrium (a muscle slack)

    @property
    def extents(self) -> dict[str, tuple[float, float]]:
        """Smallest and largest value of each pose coordinate reached."""
        lo, hi = self.poses.min(axis=0), self.poses.max(axis=0)
        return {n: (float(a), float(b)) for n, a, b in zip(POSE_NAMES, lo, hi)}


def plate_stiffness(statics: ActuatedStatics, eq: StaticEquilibrium) -> np.ndarray:
    """The top plate's translational stiffness along x, y, z [N/m] at ``eq``."""
    dofs = statics.free_dofs
    G = np.zeros((dofs.size, 3))
    for node in statics.top:
        for c in range(3):
            G[np.flatnonzero(dofs == 3 * node + c), c] = 1.0 / statics.top.size
    compliance = G.T @ np.linalg.solve(eq.stiffness, G)  # centroid motion per unit force
    return 1.0 / np.diag(compliance)


def map_workspace(
    statics: ActuatedStatics, levels: int = 7, low: float = 1e5, progress=None
) -> WorkspaceMap:
    """Map the reachable poses on a ``levels``-per-muscle grid of pressures in
    [``low``, ``statics.pressure_limit``] [Pa gauge]; ``progress`` (e.g. ``tqdm``) wraps
    the grid's iterator.
    """
    if levels < 2:
        raise ValueError(f'levels must be >= 2, got {levels}')
    if not 0 <= low < statics.pressure_limit:
        raise ValueError(f'low must be in [0, {statics.pressure_limit:g}) Pa, got {low}')
    a = statics.muscle_members.size
    grid = np.linspace(low, statics.pressure_limit, levels)
    points = itertools.product(grid, repeat=a)
    if progress is not None:
        points = progress(points, total=levels**a)
    rows, failed, previous = [], 0, None
    for p in points:
        try:
            eq = statics.forward(np.array(p), start=previous)
        except ValueError:
            failed, previous = failed + 1, None
            continue
        previous = eq
        if eq.stable and statics.within_limits(eq) and eq.muscle_forces.min() >= MIN_MUSCLE_FORCE:
            rows.append(
                (
                    eq.pose,
                    eq.pressures,
                    eq.displacement,
                    eq.muscle_forces,
                    plate_stiffness(statics, eq),
                )
            )
    if not rows:
        raise ValueError('no grid point is within the limits: widen the pressures')
    cols = [np.array(c) for c in zip(*rows)]
    return WorkspaceMap(*cols, tried=levels**a, failed=failed)
