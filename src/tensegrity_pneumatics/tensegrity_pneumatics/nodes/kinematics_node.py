"""``kinematics``: the ``kinematics`` service (tensegrity_msgs/srv/Kinematics).

Forward kinematics (the structure at rest at given muscle pressures) and inverse
kinematics (pressures for a top-plate pose), by
:class:`tensegrity_pneumatics.kinematics_service.KinematicsSolver`. A bad request gets
``success=false`` with the reason; the node keeps serving. It is its own node, not the
form-finding node's: the model is the simulated rig's (force table, fittings, gravity),
which the form-finding package must not import (README, Architecture).
"""

from __future__ import annotations

from geometry_msgs.msg import Point
from rclpy.node import Node
from scipy.spatial.transform import Rotation

from tensegrity_msgs.srv import Kinematics
from tensegrity_pneumatics.kinematics_service import KinematicsRequest, KinematicsSolver
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'structure_file': ParameterSpec(
        'rig.yaml', 'the structure of a request whose structure_path is empty', read_only=True
    ),
}


class KinematicsNode(Node):
    """Offers ``kinematics``."""

    def __init__(self):
        super().__init__('kinematics')
        values = declare_parameters(self, PARAMETERS)
        self.solver = KinematicsSolver(default_structure=values['structure_file'])
        self.service = self.create_service(Kinematics, 'kinematics', self.callback)
        self.get_logger().info(f'serving {self.service.srv_name}')

    def callback(self, request, response):
        reply = self.solver.solve(
            KinematicsRequest(
                structure_path=request.structure_path,
                inverse=request.inverse,
                pressures=list(request.pressures),
                pose=list(request.pose),
                mean_force=request.mean_force,
            )
        )
        response.success, response.message = reply.success, reply.message
        if not reply.success:
            self.get_logger().warn(f'kinematics rejected: {reply.message}')
            return response
        eq = reply.equilibrium
        response.reachable = reply.reachable
        response.pressures = [float(v) for v in eq.pressures]
        response.displacements = [float(v) for v in eq.displacement]
        response.muscle_forces = [float(v) for v in eq.muscle_forces]
        response.pose = [float(v) for v in eq.pose]
        response.pose_error = [float(v) for v in reply.pose_error]
        c = reply.top_centroid
        response.top_pose.position = Point(x=float(c[0]), y=float(c[1]), z=float(c[2]))
        q = Rotation.from_rotvec(eq.pose[3:]).as_quat()
        o = response.top_pose.orientation
        o.x, o.y, o.z, o.w = (float(v) for v in q)
        response.stable, response.min_eigenvalue = bool(eq.stable), float(eq.min_eigenvalue)
        response.node_labels = reply.node_labels
        response.node_positions = [
            Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in eq.positions
        ]
        return response


def main(args=None) -> int:
    return run_node(KinematicsNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
