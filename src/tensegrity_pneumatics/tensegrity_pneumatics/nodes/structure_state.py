"""StructureState messages: one builder for the shape node and the plant (ROS adapter)."""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point, Pose
from scipy.spatial.transform import Rotation

from tensegrity_formfind.structure import Structure
from tensegrity_msgs.msg import StructureState
from tensegrity_tools.fields import float64_field

__all__ = ['KIND_CODES', 'StructureStateBuilder', 'top_plate_pose_message']


def top_plate_pose_message(statics, positions: np.ndarray) -> Pose:
    """The top plate at node ``positions``: its nodes' centroid [m] and its rotation from
    the neutral shape (``statics``: an ActuatedStatics, whose ``pose`` defines it).
    """
    pose = statics.pose(positions)
    centroid = statics.neutral[statics.top].mean(axis=0) + pose[:3]
    out = Pose()
    out.position = Point(x=float(centroid[0]), y=float(centroid[1]), z=float(centroid[2]))
    q = Rotation.from_rotvec(pose[3:]).as_quat()  # x, y, z, w
    o = out.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in q)
    return out


#: Member kinds of the structure file -> StructureState's KIND_* codes.
KIND_CODES = {
    'strut': StructureState.KIND_STRUT,
    'cable': StructureState.KIND_CABLE,
    'actuated': StructureState.KIND_MUSCLE,
}


class StructureStateBuilder:
    """Fills one StructureState per call: the structure's labels, ends and kinds set once,
    the shape's arrays (SI) each time.
    """

    def __init__(self, structure: Structure, frame_id: str = 'world'):
        a, b = structure.connectivity.T
        m = self.msg = StructureState()
        m.header.frame_id = frame_id
        labels = list(structure.node_labels)
        m.node_labels = labels if labels else [str(i) for i in range(structure.num_nodes)]
        m.member_start = [int(i) for i in a]
        m.member_end = [int(i) for i in b]
        m.member_kind = [KIND_CODES[str(k)] for k in structure.kinds]

    def build(
        self,
        stamp,
        positions: np.ndarray,
        member_forces: np.ndarray,
        pressures: np.ndarray,
        muscle_forces: np.ndarray,
        displacement: np.ndarray,
        displacement_error: np.ndarray,
        stable: bool,
        top_pose: Pose,
    ) -> StructureState:
        """The message at ``stamp`` (builtin_interfaces/Time); arrays as in StructureState."""
        m = self.msg
        m.header.stamp = stamp
        m.node_positions = float64_field(np.asarray(positions).ravel())
        m.member_force = float64_field(member_forces)
        m.muscle_pressure = float64_field(pressures)
        m.muscle_force = float64_field(muscle_forces)
        m.muscle_displacement = float64_field(displacement)
        m.muscle_displacement_error = float64_field(displacement_error)
        m.stable = bool(stable)
        m.top_pose = top_pose
        return m
