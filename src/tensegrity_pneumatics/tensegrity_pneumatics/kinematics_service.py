"""The ``kinematics`` service's request handling, without ROS (testable on its own).

:func:`solve_kinematics` validates a request, loads the structure (kept between requests:
a path of poses reuses the model and warm-starts from the previous answer), runs the
forward or the inverse kinematics (:mod:`tensegrity_pneumatics.kinematics`) and answers;
it never raises: a bad request gets ``success=False`` and the reason.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics, StaticEquilibrium

__all__ = ['KinematicsRequest', 'KinematicsReply', 'KinematicsSolver']

DEFAULT_STRUCTURE = 'rig.yaml'


@dataclass
class KinematicsRequest:
    """The fields of tensegrity_msgs/srv/Kinematics's request, as plain Python."""

    structure_path: str = ''
    inverse: bool = False
    pressures: list[float] = field(default_factory=list)
    pose: list[float] = field(default_factory=lambda: [math.nan] * 6)
    mean_force: float = 0.0


@dataclass
class KinematicsReply:
    """What the service answers (SI)."""

    success: bool
    message: str
    reachable: bool = False
    equilibrium: StaticEquilibrium | None = None
    pose_error: np.ndarray = field(default_factory=lambda: np.zeros(6))
    top_centroid: np.ndarray = field(default_factory=lambda: np.zeros(3))
    node_labels: list[str] = field(default_factory=list)


class KinematicsSolver:
    """Answers requests; keeps the model of the last structure and its last equilibrium."""

    def __init__(self, default_structure: str = DEFAULT_STRUCTURE):
        self.default_structure = default_structure
        self._path: str | None = None
        self._statics: ActuatedStatics | None = None
        self._last: StaticEquilibrium | None = None

    def solve(self, req: KinematicsRequest) -> KinematicsReply:
        """The answer to ``req``: never raises."""
        try:
            statics = self._model(req.structure_path or self.default_structure)
            if req.inverse:
                return self._inverse(statics, req)
            eq = statics.forward(req.pressures, start=self._last)
        except (OSError, ValueError, np.linalg.LinAlgError) as exc:
            return KinematicsReply(False, str(exc))
        self._last = eq
        exceeded = statics.limits_exceeded(eq)
        text = f'equilibrium in {eq.iterations} iterations' + _stability(eq)
        text += ''.join(f'; {x}' for x in exceeded)
        return self._reply(statics, eq, text, reachable=not exceeded and eq.stable)

    def _model(self, path: str) -> ActuatedStatics:
        if path != self._path:
            # not from the working directory: it is the node's, not the caller's
            structure = Structure.load(resolve_structure(path, from_cwd=False))
            self._statics, self._path, self._last = (
                ActuatedStatics.from_structure(structure),
                path,
                None,
            )
        return self._statics

    def _inverse(self, statics: ActuatedStatics, req: KinematicsRequest) -> KinematicsReply:
        if len(req.pose) != 6:
            raise ValueError(f'pose must have 6 entries (x y z rx ry rz), got {len(req.pose)}')
        if not (math.isfinite(req.mean_force) and req.mean_force >= 0):
            raise ValueError(f'mean_force must be >= 0 N (0 = free), got {req.mean_force}')
        force = req.mean_force or None
        r = statics.inverse(np.asarray(req.pose, dtype=float), mean_force=force, start=self._last)
        self._last = r.equilibrium
        reply = self._reply(
            statics, r.equilibrium, r.message + _stability(r.equilibrium), r.reachable
        )
        reply.pose_error = r.error
        return reply

    @staticmethod
    def _reply(statics, eq, message, reachable) -> KinematicsReply:
        """The reply for ``eq`` (the top plate's centroid in the structure's frame)."""
        centroid = statics.neutral[statics.top].mean(axis=0) + eq.pose[:3]
        labels = list(statics.structure.node_labels)
        return KinematicsReply(True, message, reachable, eq, np.zeros(6), centroid, labels)


def _stability(eq: StaticEquilibrium) -> str:
    """'' for a stable equilibrium, else what says it is not."""
    if eq.stable:
        return ''
    return f', UNSTABLE (smallest stiffness eigenvalue {eq.min_eigenvalue:.3g} N/m)'
