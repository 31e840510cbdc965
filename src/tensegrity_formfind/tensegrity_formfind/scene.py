"""A structure's shape as a 3-D scene: segments per member kind, coloured by force.

What a viewer draws (RViz's MarkerArray, Foxglove's SceneUpdate, built by the view node),
as plain arrays: for each member kind (strut, cable, muscle) the segments' end points and
one RGBA colour per end, on the colour scale of :mod:`tensegrity_formfind.plotting`
(blue compression, white zero, red tension, symmetric to ``force_scale`` [N]; forces
beyond it take the end colour), and a drawn thickness per kind [m].
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_formfind.structure import MEMBER_KINDS

__all__ = ['KIND_THICKNESS', 'SceneLines', 'force_colours', 'scene_lines']

#: Drawn thickness per member kind [m]: a strut's tube, a cable, a 20 mm muscle.
KIND_THICKNESS = {'strut': 0.012, 'cable': 0.003, 'actuated': 0.020}


@lru_cache(maxsize=1)
def _colour_map():
    """The plots' colour map (looked up once: a view colours every shape with it)."""
    import matplotlib

    from tensegrity_formfind.plotting import CMAP

    return matplotlib.colormaps[CMAP]


def force_colours(forces: ArrayLike, force_scale: float) -> np.ndarray:
    """RGBA in [0, 1], (m, 4), of ``forces`` [N] on the scale +-``force_scale`` [N]."""
    if not force_scale > 0:
        raise ValueError(f'the force scale must be positive [N], got {force_scale}')
    f = np.asarray(forces, dtype=float)
    return np.asarray(_colour_map()(np.clip(0.5 + 0.5 * f / force_scale, 0.0, 1.0)))


@dataclass(frozen=True)
class SceneLines:
    """The segments of one member kind: ``points`` (2k, 3) [m], ``colours`` (2k, 4)."""

    kind: str
    points: np.ndarray
    colours: np.ndarray
    thickness: float


def scene_lines(
    positions: ArrayLike,
    starts: ArrayLike,
    ends: ArrayLike,
    kinds: ArrayLike,
    forces: ArrayLike,
    force_scale: float,
) -> list[SceneLines]:
    """Segments per member kind (those present, in :data:`MEMBER_KINDS`' order).

    Parameters
    ----------
    positions : (n, 3) node positions [m]
    starts, ends : (m,) each member's end node indices
    kinds : (m,) 'strut' | 'cable' | 'actuated'
    forces : (m,) tension positive [N]
    force_scale : the colour scale's end [N]
    """
    X = np.asarray(positions, dtype=float)
    a, b = np.asarray(starts, dtype=int), np.asarray(ends, dtype=int)
    k = np.asarray(kinds).astype(str)
    f = np.asarray(forces, dtype=float)
    m = a.size
    if X.ndim != 2 or X.shape[1] != 3 or b.size != m or k.size != m or f.size != m:
        raise ValueError(
            f'positions must be (n, 3) and ends, kinds, forces one per member: got '
            f'{X.shape}, {a.size}, {b.size}, {k.size}, {f.size}'
        )
    if m and (min(a.min(), b.min()) < 0 or max(a.max(), b.max()) >= X.shape[0]):
        raise ValueError(f'a member end is not one of the {X.shape[0]} nodes')
    unknown = set(k) - set(MEMBER_KINDS)
    if unknown:
        raise ValueError(f'unknown member kind(s) {sorted(unknown)}')
    colours = force_colours(f, force_scale)
    out = []
    for kind in MEMBER_KINDS:
        sel = np.flatnonzero(k == kind)
        if sel.size:
            points = np.stack([X[a[sel]], X[b[sel]]], axis=1).reshape(-1, 3)
            out.append(
                SceneLines(kind, points, np.repeat(colours[sel], 2, axis=0), KIND_THICKNESS[kind])
            )
    return out
