"""StructureState messages: one builder for the shape node and the plant (ROS adapter)."""

from __future__ import annotations

import numpy as np

from tensegrity_formfind.structure import Structure
from tensegrity_msgs.msg import StructureState
from tensegrity_tools.fields import float64_field

__all__ = ['KIND_CODES', 'StructureStateBuilder']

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
        return m
