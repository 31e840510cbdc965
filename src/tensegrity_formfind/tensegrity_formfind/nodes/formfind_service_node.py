"""``formfind_service``: the ``form_find`` service (tensegrity_msgs/srv/FormFind).

Parses the request, runs :func:`tensegrity_formfind.service.solve_request` and fills the
response. A bad request gets ``success=false`` with the reason; the node keeps serving.
The last result is published as ``form_find/markers`` (visualization_msgs/MarkerArray,
latched): members as lines coloured by force (blue compression, red tension), nodes as
cubes, for RViz (fixed frame ``world``).
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Point, Vector3
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from tensegrity_formfind.service import FormFindRequest, solve_request
from tensegrity_msgs.srv import FormFind
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'frame_id': ParameterSpec('world', 'frame of form_find/markers', read_only=True),
}


class FormFindServiceNode(Node):
    """Offers ``form_find``."""

    def __init__(self):
        super().__init__('formfind_service')
        self.frame_id = declare_parameters(self, PARAMETERS)['frame_id']
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.markers = self.create_publisher(MarkerArray, 'form_find/markers', latched)
        self.service = self.create_service(FormFind, 'form_find', self.form_find_callback)
        self.get_logger().info(f'serving {self.service.srv_name}')

    def form_find_callback(
        self, request: FormFind.Request, response: FormFind.Response
    ) -> FormFind.Response:
        req = FormFindRequest(
            structure_yaml=request.structure_yaml,
            structure_path=request.structure_path,
            actuate=dict(zip(request.actuate_members, request.actuate_fractions)),
            loads={n: (v.x, v.y, v.z) for n, v in zip(request.load_nodes, request.loads)},
            tolerance=request.tolerance,
            max_iterations=request.max_iterations,
            pin_jointed=request.pin_jointed,
            n_actuate=(len(request.actuate_members), len(request.actuate_fractions)),
            n_loads=(len(request.load_nodes), len(request.loads)),
        )
        result = solve_request(req)
        response.success = result.success
        response.message = result.message
        if not result.success and result.positions is None:
            self.get_logger().warn(f'form_find rejected: {result.message}')
            return response
        response.iterations = int(result.iterations)
        response.residual = float(result.residual)
        response.node_labels = list(result.node_labels)
        response.node_positions = [
            Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in result.positions
        ]
        response.node_angles = [
            Vector3(x=float(a[0]), y=float(a[1]), z=float(a[2])) for a in result.angles
        ]
        response.member_labels = list(result.member_labels)
        response.member_forces = [float(f) for f in result.forces]
        response.member_lengths = [float(v) for v in result.lengths]
        response.stiffness_eigenvalues = [float(v) for v in result.eigenvalues]
        response.stable = bool(result.stable)
        response.stability = result.stability
        self.get_logger().info(f'form_find: {result.message}')
        if result.result is not None:
            self.markers.publish(self.marker_array(result.result))
        return response

    def marker_array(self, r) -> MarkerArray:
        """Members as line lists coloured by force, nodes as cubes."""
        s = r.structure
        stamp = self.get_clock().now().to_msg()
        lines = Marker(type=Marker.LINE_LIST, action=Marker.ADD, ns='members', id=0)
        lines.header.frame_id, lines.header.stamp = self.frame_id, stamp
        lines.scale.x = 0.004
        lines.pose.orientation.w = 1.0
        lim = max(float(np.max(np.abs(r.forces))), 1e-9)
        a, b = s.connectivity.T
        pa = r.positions[a] + r.members.r_a
        pb = r.positions[b] + r.members.r_b
        for i in range(s.num_members):
            x = float(r.forces[i]) / lim
            color = ColorRGBA(r=max(x, 0.0), g=0.2, b=max(-x, 0.0), a=1.0)
            for p in (pa[i], pb[i]):
                lines.points.append(Point(x=float(p[0]), y=float(p[1]), z=float(p[2])))
                lines.colors.append(color)
        nodes = Marker(type=Marker.CUBE_LIST, action=Marker.ADD, ns='nodes', id=1)
        nodes.header = lines.header
        size = float(np.max(s.sizes)) if np.any(s.sizes) else 0.01
        nodes.scale.x = nodes.scale.y = nodes.scale.z = size
        nodes.pose.orientation.w = 1.0
        nodes.color = ColorRGBA(r=0.6, g=0.6, b=0.6, a=1.0)
        nodes.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in r.positions]
        return MarkerArray(markers=[lines, nodes])


def main(args=None) -> int:
    return run_node(FormFindServiceNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
