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


#: The largest full grid :func:`map_workspace` walks (levels^a points); beyond it, sample.
MAX_GRID_POINTS = 200_000


def map_workspace(
    statics: ActuatedStatics,
    levels: int = 7,
    low: float = 1e5,
    progress=None,
    samples: int | None = None,
    seed: int = 0,
) -> WorkspaceMap:
    """Map the reachable poses on a ``levels``-per-muscle grid of pressures in
    [``low``, ``statics.pressure_limit``] [Pa gauge], or, with ``samples``, at that many
    uniformly drawn pressure sets (seeded by ``seed``; the way for many muscles: a grid has
    levels^a points); ``progress`` (e.g. ``tqdm``) wraps the points' iterator.

    Raises
    ------
    ValueError
        Bad levels or pressures, or a grid of more than :data:`MAX_GRID_POINTS` points
        (the message gives its size and says to sample instead).
    """
    if levels < 2:
        raise ValueError(f'levels must be >= 2, got {levels}')
    if not 0 <= low < statics.pressure_limit:
        raise ValueError(f'low must be in [0, {statics.pressure_limit:g}) Pa, got {low}')
    if samples is not None and samples < 1:
        raise ValueError(f'samples must be >= 1, got {samples}')
    a = statics.muscle_members.size
    if samples is None and levels**a > MAX_GRID_POINTS:
        raise ValueError(
            f'a grid of {levels} pressures for each of {a} muscles is {levels**a:.3g} points '
            f'(more than {MAX_GRID_POINTS:,}): give fewer levels or draw samples '
            '(tensegrity-workspace --samples N)'
        )
    total = levels**a if samples is None else samples
    points = _points(statics, a, levels, low, samples, seed)
    if progress is not None:
        points = progress(points, total=total)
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
    return WorkspaceMap(*cols, tried=total, failed=failed)


def _points(statics, a: int, levels: int, low: float, samples: int | None, seed: int):
    """The pressure sets to solve: the grid, or ``samples`` drawn ones in lexicographic
    order (neighbours close: each solve starts from the last).
    """
    if samples is None:
        grid = np.linspace(low, statics.pressure_limit, levels)
        return itertools.product(grid, repeat=a)
    drawn = np.random.default_rng(seed).uniform(low, statics.pressure_limit, (samples, a))
    return iter(drawn[np.lexsort(drawn.T[::-1])])
