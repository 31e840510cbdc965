"""What a structure file says about driving it: gravity, the top plate, the controlled
coordinates (the optional keys ``gravity``, ``top`` and ``control``).

Every key is optional: what is left out is derived from the structure by the tools that
need it (gravity against the axis the structure stands on its supports along; the top
plate as the free nodes highest against gravity; the controlled coordinates from the top
plate's kinematics). A file states them where the derivation is not what its user wants,
as the rig's does (its thesis P and Q, eqs. 4.15-4.17)::

    gravity: [0.0, -9.81, 0.0]        # [m/s^2]; default: -9.81 along the up axis
    top: [A2, B2, C2]                 # the top plate's nodes (the pose's), >= 3
    control:                          # what a multi-axis controller of the muscles holds
      names: [bend, shear, twist]     # optional: one per position coordinate
      coordinates: [x, z, ry]         # top-plate pose coordinates (a kinematic P), or
      P: [[0.5, 0.5, -0.5, -0.5], ...]  # explicit, d x a, columns the actuated members
      Q: [[0.25, 0.25, 0.25, 0.25]]   #   in file order; optional C, D (default pinv)

``coordinates`` and ``P`` exclude each other; ``Q`` (virtual forces, (a - d) x a) may go
with either (default: the mean force, and for a - d > 1 the rest of P's null space).
No ROS and no pneumatics here: the formats only; the kinematics that use them are
:mod:`tensegrity_pneumatics.kinematics` and
:mod:`tensegrity_control.analysis.kinematic_transforms`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

__all__ = ['POSE_COORDINATES', 'Actuation', 'ControlSpec', 'actuation_from_dict']

#: A top plate's pose coordinates: its centroid's displacement [m] and its rotation
#: vector [rad] (:func:`tensegrity_pneumatics.kinematics.top_plate_pose`).
POSE_COORDINATES = ('x', 'y', 'z', 'rx', 'ry', 'rz')
#: The keys of ``control``.
CONTROL_KEYS = ('names', 'coordinates', 'P', 'Q', 'C', 'D')
#: Gravity's magnitude where the file gives only the up axis (none: derived) [m/s^2].
STANDARD_GRAVITY = 9.81


@dataclass(frozen=True)
class ControlSpec:
    """The controlled coordinates a structure file states (empty: derive them)."""

    names: tuple[str, ...] = ()
    coordinates: tuple[str, ...] = ()
    P: np.ndarray | None = None  # (d, a)
    Q: np.ndarray | None = None  # (a - d, a)
    C: np.ndarray | None = None  # (a, d)
    D: np.ndarray | None = None  # (a, a - d)

    @property
    def given(self) -> bool:
        """Whether the file states coordinates or transforms."""
        return bool(self.coordinates) or self.P is not None

    def to_dict(self) -> dict:
        """The file format's mapping (only what is stated)."""
        out: dict[str, Any] = {}
        if self.names:
            out['names'] = list(self.names)
        if self.coordinates:
            out['coordinates'] = list(self.coordinates)
        for key in ('P', 'Q', 'C', 'D'):
            value = getattr(self, key)
            if value is not None:
                out[key] = [[float(x) for x in row] for row in value]
        return out


@dataclass(frozen=True)
class Actuation:
    """Gravity, the top plate and the controlled coordinates, as a file states them."""

    gravity: tuple[float, float, float] | None = None  # [m/s^2]
    top: tuple[str, ...] = ()  # node labels
    control: ControlSpec = ControlSpec()

    def to_dict(self) -> dict:
        """The file format's keys (only those stated)."""
        out: dict[str, Any] = {}
        if self.gravity is not None:
            out['gravity'] = [float(g) for g in self.gravity]
        if self.top:
            out['top'] = list(self.top)
        control = self.control.to_dict()
        if control:
            out['control'] = control
        return out


def actuation_from_dict(
    data: Mapping[str, Any], node_labels: Sequence[str], num_muscles: int
) -> Actuation:
    """The ``gravity``, ``top`` and ``control`` keys of a structure file, checked.

    Raises
    ------
    ValueError
        Naming the key and what is wrong: not 3 finite numbers, a zero gravity, an
        unknown or repeated node, fewer than 3 top nodes, an unknown coordinate,
        matrices of the wrong size for ``num_muscles`` actuated members.
    """
    return Actuation(
        gravity=_gravity(data.get('gravity')),
        top=_top(data.get('top'), node_labels),
        control=_control(data.get('control'), num_muscles),
    )


def _gravity(value) -> tuple[float, float, float] | None:
    if value is None:
        return None
    try:
        g = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'gravity: expected 3 numbers [m/s^2], got {value!r}') from None
    if g.shape != (3,) or not np.all(np.isfinite(g)) or not np.any(g):
        raise ValueError(
            f'gravity: expected 3 finite numbers, not all zero [m/s^2], got {value!r}'
        )
    return (float(g[0]), float(g[1]), float(g[2]))


def _top(value, node_labels: Sequence[str]) -> tuple[str, ...]:
    if value is None:
        return ()
    if not isinstance(value, list) or len(value) < 3:
        raise ValueError(f'top: expected a list of at least 3 node labels, got {value!r}')
    labels = [str(v) for v in value]
    unknown = [lab for lab in labels if lab not in node_labels]
    if unknown:
        raise ValueError(f'top: unknown node(s) {unknown}')
    if len(set(labels)) != len(labels):
        raise ValueError(f'top: a node is named twice in {labels}')
    return tuple(labels)


def _control(value, a: int) -> ControlSpec:
    if value is None:
        return ControlSpec()
    if not isinstance(value, Mapping):
        raise ValueError('control: expected a mapping (names, coordinates or P, Q, C, D)')
    unknown = set(value) - set(CONTROL_KEYS)
    if unknown:
        raise ValueError(f'control: unknown key(s) {sorted(unknown)}; known: {CONTROL_KEYS}')
    if a < 2:
        raise ValueError(f'control: a controller needs at least 2 muscles, the file has {a}')
    if 'coordinates' in value and 'P' in value:
        raise ValueError('control: give coordinates or P, not both')
    coordinates = _coordinates(value.get('coordinates'), a)
    P = _matrix('control.P', value.get('P'), cols=a)
    d = len(coordinates) if coordinates else (P.shape[0] if P is not None else None)
    if P is not None and not 1 <= P.shape[0] < a:
        raise ValueError(f'control.P: needs 1 to {a - 1} rows for {a} muscles, got {P.shape[0]}')
    Q = _matrix('control.Q', value.get('Q'), cols=a, rows=None if d is None else a - d)
    if Q is not None and d is None:
        raise ValueError('control.Q: give it with coordinates or P')
    C = _matrix('control.C', value.get('C'), rows=a, cols=d) if P is not None else None
    D = _matrix('control.D', value.get('D'), rows=a, cols=None if Q is None else Q.shape[0])
    if value.get('C') is not None and P is None:
        raise ValueError('control.C: give it with P')
    if value.get('D') is not None and Q is None:
        raise ValueError('control.D: give it with Q')
    names = _names(value.get('names'), d)
    return ControlSpec(names, coordinates, P, Q, C, D)


def _coordinates(value, a: int) -> tuple[str, ...]:
    if value is None:
        return ()
    if not isinstance(value, list) or not value:
        raise ValueError(f'control.coordinates: expected a list of {POSE_COORDINATES}')
    coords = tuple(str(v) for v in value)
    unknown = [c for c in coords if c not in POSE_COORDINATES]
    if unknown:
        raise ValueError(
            f'control.coordinates: unknown {unknown}; a top plate has {POSE_COORDINATES}'
        )
    if len(set(coords)) != len(coords):
        raise ValueError(f'control.coordinates: a coordinate is named twice in {list(coords)}')
    if not 1 <= len(coords) < a:
        raise ValueError(
            f'control.coordinates: {a} muscles hold 1 to {a - 1} coordinates (one force is '
            f'left for the prestress), got {len(coords)}'
        )
    return coords


def _matrix(path: str, value, rows: int | None = None, cols: int | None = None):
    if value is None:
        return None
    try:
        M = np.atleast_2d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f'{path}: expected a list of rows of numbers') from None
    if M.ndim != 2 or not np.all(np.isfinite(M)):
        raise ValueError(f'{path}: expected a list of rows of finite numbers')
    if (rows is not None and M.shape[0] != rows) or (cols is not None and M.shape[1] != cols):
        want = f'{rows if rows is not None else "any"} x {cols if cols is not None else "any"}'
        raise ValueError(f'{path}: expected {want}, got {M.shape[0]} x {M.shape[1]}')
    return M


def _names(value, d: int | None) -> tuple[str, ...]:
    if value is None:
        return ()
    if d is None:
        raise ValueError('control.names: give them with coordinates or P')
    if not isinstance(value, list) or len(value) != d or not all(str(v) for v in value):
        raise ValueError(f'control.names: expected {d} names, one per coordinate, got {value!r}')
    names = tuple(str(v) for v in value)
    if len(set(names)) != d:
        raise ValueError(f'control.names: a name is given twice in {list(names)}')
    return names
