"""``view``: the structure moving, live, in RViz and Foxglove: a view that commands nothing.

Subscribes ``structure/state`` (the shape node's: from the rig, the plant or a bag) and
``controller/state``. For each shape it publishes ``structure/markers``
(visualization_msgs/MarkerArray: one line list per member kind, struts 12 mm, muscles 20
mm, cables 3 mm thick, each member coloured by its force from blue, -``force_scale``,
through white, 0, to red, +``force_scale`` N; the nodes as spheres), and, with
``foxglove`` (true), serves a Foxglove WebSocket on ``foxglove_port`` (the foxglove-sdk
server, on ``foxglove_host``) with the same scene on ``/structure/scene``
(foxglove.SceneUpdate), the muscles' pressures, forces and solved-less-measured
displacements on ``/structure/muscles`` and the controller's demands, feedbacks and hold
on ``/controller/state`` (JSON, plottable).
With ``ghost`` (true), the shape the controller's demands ask for (the equilibrium where
``P d`` and ``Q f`` meet its position and force demands: :mod:`tensegrity_control.demand.
demand_shape`, on ``structure_file``, with the transforms of ``controller_config``) is drawn
beside the live one as a translucent green ghost with its top plate's frame (markers ns
``target`` and ``target_plate``, Foxglove entity ``target``), solved again whenever a
demand changes.
The server offers no client publishing, no services and no parameters; the node publishes
no ROS topic but the markers and ``/diagnostics``: nothing in it can move a valve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Point
from rclpy.node import Node
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from tensegrity_control.analysis.kinematic_transforms import structure_transforms
from tensegrity_control.demand.demand_shape import DemandShape, DemandTarget
from tensegrity_control.law.transforms import transforms_from_files
from tensegrity_formfind.scene import SceneLines, force_colours, scene_lines
from tensegrity_msgs.msg import ControllerState, StructureState
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.nodes.structure_state import KIND_CODES, top_plate_pose_message
from tensegrity_tools.fields import time_ns
from tensegrity_tools.node_main import run_node
from tensegrity_tools.rig.limits import FORCE_LIMIT
from tensegrity_tools.ros_diagnostics import ERROR, OK, WARN, DiagnosticsReporter
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'force_scale': ParameterSpec(
        FORCE_LIMIT, "the colour scale's end, +- (the controller's force limit)", 'N', (1.0, 1e5)
    ),
    'foxglove': ParameterSpec(True, 'serve the scene over a Foxglove WebSocket', read_only=True),
    'foxglove_port': ParameterSpec(
        8765, 'Foxglove WebSocket port (0: any free one, logged)', '', (0, 65535), read_only=True
    ),
    'foxglove_host': ParameterSpec(
        '127.0.0.1', 'address the Foxglove server listens on', read_only=True
    ),
    'node_size': ParameterSpec(0.03, 'drawn diameter of a node', 'm', (1e-4, 1.0)),
    'ghost': ParameterSpec(
        True, "draw the shape the controller's demands ask for (a ghost)", read_only=True
    ),
    'structure_file': ParameterSpec(
        'rig.yaml', 'ghost: the structure (a path or a packaged structure)', read_only=True
    ),
    'plant_file': ParameterSpec(
        '', "ghost: plant parameter file, as the plant's ('' = Table 6.2, 6.3)", read_only=True
    ),
    'table_file': ParameterSpec(
        '', "ghost: force table CSV ('' = the packaged one)", read_only=True
    ),
    'controller_config': ParameterSpec(
        [],
        "ghost: the controller's parameter files, in its --params-file order, for its "
        "transforms ([]: the structure's own, as a controller with structure_file derives "
        "them; the rig's files state the thesis's P and Q)",
        read_only=True,
    ),
}

NODE_COLOUR = (0.3, 0.3, 0.3, 1.0)
#: The demand's target shape: translucent green (off the blue-white-red force scale),
#: every member one line of this thickness [m].
GHOST_COLOUR = (0.1, 0.75, 0.3, 0.4)
GHOST_THICKNESS = 0.006
#: The top plate's frame: x, y, z arrows [m long], red, green, blue.
AXIS_LENGTH = 0.1
AXIS_COLOURS = ((0.9, 0.1, 0.1, 1.0), (0.1, 0.8, 0.1, 1.0), (0.1, 0.2, 0.9, 1.0))
#: The markers' topic (config/rviz/tensegrity.rviz shows it under /tensegrity).
MARKERS_TOPIC = 'structure/markers'
#: The Foxglove channels (config/foxglove/tensegrity_layout.json plots them).
SCENE_CHANNEL, MUSCLES_CHANNEL, CONTROLLER_CHANNEL = (
    '/structure/scene',
    '/structure/muscles',
    '/controller/state',
)

#: StructureState's KIND_* codes -> the structure file's member kinds.
KIND_NAMES = {code: kind for kind, code in KIND_CODES.items()}


class ViewNode(Node):
    """Markers and a Foxglove scene of every structure state."""

    def __init__(self):
        super().__init__('view')
        v = declare_parameters(self, PARAMETERS)
        self.diagnostics = DiagnosticsReporter(self)
        self.diagnostics.set('view', OK, 'waiting for structure/state')
        self.markers = self.create_publisher(MarkerArray, MARKERS_TOPIC, 10)
        self.foxglove = None
        where = 'no Foxglove server'
        if v['foxglove']:
            self.foxglove = FoxgloveScene(v['foxglove_host'], v['foxglove_port'])
            where = f'Foxglove on ws://{v["foxglove_host"]}:{self.foxglove.port}'
        self.ghost = demand_shape(v) if v['ghost'] else None
        self.target: Target | None = None
        force_colours([0.0], 1.0)  # load the colour map now, not in the first shape's time
        self.create_subscription(StructureState, 'structure/state', self.state_callback, 10)
        self.create_subscription(ControllerState, 'controller/state', self.controller_callback, 10)
        ghost = f"; the demands' ghost on {v['structure_file']}" if self.ghost else ''
        self.get_logger().info(f'{where}; markers on {self.markers.topic_name}{ghost}')

    def state_callback(self, msg: StructureState) -> None:
        try:
            lines = self._lines(msg)
        except ValueError as exc:
            self.diagnostics.count('view', 'invalid_states')
            self.diagnostics.set('view', ERROR, f'invalid structure/state: {exc}')
            return
        size = self.get_parameter('node_size').value
        positions = np.asarray(msg.node_positions, dtype=float).reshape(-1, 3)
        target = self.target if self._fits(self.target, positions) else None
        markers = marker_array(msg.header, lines, positions, size, msg.top_pose)
        if target is not None:
            markers.markers.extend(target_markers(msg.header, target, len(markers.markers)))
        self.markers.publish(markers)
        if self.foxglove:
            self.foxglove.log_shape(msg, lines, positions, size, target)
        self.diagnostics.set('view', OK, 'ok')

    @staticmethod
    def _fits(target: Target | None, positions: np.ndarray) -> bool:
        """A ghost of this structure (not of another one's shapes on the topic)."""
        return target is not None and target.node_count == positions.shape[0]

    def _lines(self, msg: StructureState) -> list[SceneLines]:
        positions = np.asarray(msg.node_positions, dtype=float)
        if positions.size % 3 or not np.all(np.isfinite(positions)):
            raise ValueError(f'{positions.size} node coordinates: not finite triples')
        unknown = set(msg.member_kind) - set(KIND_NAMES)
        if unknown:
            raise ValueError(f'unknown member kind code(s) {sorted(unknown)}')
        return scene_lines(
            positions.reshape(-1, 3),
            msg.member_start,
            msg.member_end,
            [KIND_NAMES[k] for k in msg.member_kind],
            np.nan_to_num(np.asarray(msg.member_force, dtype=float)),
            self.get_parameter('force_scale').value,
        )

    def controller_callback(self, msg: ControllerState) -> None:
        if self.foxglove:
            self.foxglove.log_controller(msg)
        if self.ghost is not None:
            self._update_target(msg)

    def _update_target(self, msg: ControllerState) -> None:
        """The ghost of this state's demands (solved again only when they change)."""
        try:
            target = self.ghost.update(msg.position_demand, msg.force_demand)
        except ValueError as exc:  # demands of the wrong size, not finite, no equilibrium
            self.diagnostics.count('ghost', 'invalid_demands')
            self.diagnostics.set('ghost', WARN, f'no ghost for these demands: {exc}')
            return
        if self.target is None or self.target.source is not target:
            self.target = Target.of(target, self.ghost.statics)
        if target.reachable:
            self.diagnostics.set('ghost', OK, 'the demands\' target shape')
        else:
            self.diagnostics.set('ghost', WARN, f'demands not reachable: {target.result.message}')

    def destroy_node(self) -> None:
        if self.foxglove:
            self.foxglove.stop()
        super().destroy_node()


def demand_shape(values: dict) -> DemandShape:
    """The ghost's solver from the view node's parameters (ValueError, OSError: a file
    that is missing or not valid, transforms that do not fit the structure).
    """
    statics = ActuatedStatics.from_files(
        values['structure_file'], values['plant_file'], values['table_file']
    )
    files = values['controller_config']
    files = [f for f in ([files] if isinstance(files, str) else files) if f]
    # Without the controller's files: the structure's own (its file's control, or derived;
    # the rig's files state the thesis's, the controller node's defaults).
    transforms = transforms_from_files(files) if files else structure_transforms(statics)[0]
    shape = DemandShape(statics, transforms)
    shape.update(np.zeros(transforms.num_dofs), transforms.force_demand(200.0))
    shape.target = None  # solved once now (scipy loaded), not in the first demand's time
    return shape


@dataclass(frozen=True)
class Target:
    """The ghost as drawn: its member segments (2m, 3) and its top plate's frame [m]."""

    source: DemandTarget
    points: np.ndarray  # (2m, 3): each member's two ends
    origin: np.ndarray  # (3,) the top plate's centroid
    axes: np.ndarray  # (3, 3) its x, y, z axes, rows
    node_count: int

    @classmethod
    def of(cls, target: DemandTarget, statics) -> 'Target':
        """The drawing of ``target`` on ``statics`` (its members and top plate: the frame
        the shape node publishes for a shape, :func:`top_plate_pose_message`).
        """
        X = target.positions
        origin, axes = plate_axes(top_plate_pose_message(statics, X))
        points = X[statics.model.conn].reshape(-1, 3)
        return cls(target, points, origin, axes, X.shape[0])


def plate_axes(pose) -> tuple[np.ndarray, np.ndarray]:
    """The top plate's frame: its origin (3,) [m] and its x, y, z axes (3, 3), rows, from
    a geometry_msgs/Pose.
    """
    from scipy.spatial.transform import Rotation

    o = pose.orientation
    origin = np.array([pose.position.x, pose.position.y, pose.position.z])
    return origin, Rotation.from_quat([o.x, o.y, o.z, o.w]).as_matrix().T


def _json(values) -> list:
    """Floats for JSON: NaN and infinities (not JSON) as null."""
    return [float(x) if np.isfinite(x) else None for x in values]


def muscles_record(msg: StructureState) -> dict:
    """What ``/structure/muscles`` carries per shape (SI; JSON)."""
    return {
        'pressure_pa': _json(msg.muscle_pressure),
        'force_n': _json(msg.muscle_force),
        'displacement_m': _json(msg.muscle_displacement),
        'displacement_error_m': _json(msg.muscle_displacement_error),
        'stable': bool(msg.stable),
    }


def controller_record(msg: ControllerState) -> dict:
    """What ``/controller/state`` carries per controller state (SI; JSON)."""
    return {
        'position_demand_m': _json(msg.position_demand),
        'position_feedback_m': _json(msg.position_feedback),
        'force_demand_n': _json(msg.force_demand),
        'force_feedback_n': _json(msg.force_feedback),
        'u': [int(x) for x in msg.u],
        'holding': bool(msg.holding),
        'hold_reason': msg.hold_reason,
    }


def _quaternion_x_to(axis: np.ndarray, quaternion):
    """The rotation taking +x onto ``axis`` (Foxglove's arrows point along their +x)."""
    from scipy.spatial.transform import Rotation

    rot, _ = Rotation.align_vectors([axis], [[1.0, 0.0, 0.0]])
    x, y, z, w = rot.as_quat()
    return quaternion(x=float(x), y=float(y), z=float(z), w=float(w))


def _point(p) -> Point:
    return Point(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _colour(c) -> ColorRGBA:
    return ColorRGBA(r=float(c[0]), g=float(c[1]), b=float(c[2]), a=float(c[3]))


def marker_array(header, lines: list[SceneLines], positions: np.ndarray, size: float, top_pose):
    """One LINE_LIST marker per member kind (ns = the kind), the nodes a SPHERE_LIST, the
    top plate's frame three ARROWs (ns ``top_plate``: x red, y green, z blue).
    """
    out = MarkerArray()
    for k, line in enumerate(lines):
        m = Marker(type=Marker.LINE_LIST, action=Marker.ADD, ns=line.kind, id=k)
        m.header = header
        m.scale.x = line.thickness
        m.pose.orientation.w = 1.0
        m.points = [_point(p) for p in line.points]
        m.colors = [_colour(c) for c in line.colours]
        out.markers.append(m)
    nodes = Marker(type=Marker.SPHERE_LIST, action=Marker.ADD, ns='nodes', id=len(lines))
    nodes.header = header
    nodes.scale.x = nodes.scale.y = nodes.scale.z = size
    nodes.pose.orientation.w = 1.0
    nodes.color = _colour(NODE_COLOUR)
    nodes.points = [_point(p) for p in positions]
    out.markers.append(nodes)
    out.markers.extend(plate_markers(header, *plate_axes(top_pose), 'top_plate', 1.0))
    return out


def plate_markers(header, origin, axes, ns: str, alpha: float) -> list[Marker]:
    """A top plate's frame: three ARROWs from ``origin`` along ``axes`` (rows), x red,
    y green, z blue, of opacity ``alpha``.
    """
    out = []
    for k, (axis, colour) in enumerate(zip(axes, AXIS_COLOURS)):
        arrow = Marker(type=Marker.ARROW, action=Marker.ADD, ns=ns, id=k)
        arrow.header = header
        arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.008, 0.016, 0.02  # shaft, head [m]
        arrow.pose.orientation.w = 1.0
        arrow.points = [_point(origin), _point(origin + AXIS_LENGTH * axis)]
        arrow.color = _colour((*colour[:3], alpha))
        out.append(arrow)
    return out


def target_markers(header, target: Target, first_id: int) -> list[Marker]:
    """The ghost: one translucent LINE_LIST of every member (ns ``target``) and its top
    plate's frame as three translucent ARROWs (ns ``target_plate``).
    """
    lines = Marker(type=Marker.LINE_LIST, action=Marker.ADD, ns='target', id=first_id)
    lines.header = header
    lines.scale.x = GHOST_THICKNESS
    lines.pose.orientation.w = 1.0
    lines.color = _colour(GHOST_COLOUR)
    lines.points = [_point(p) for p in target.points]
    alpha = GHOST_COLOUR[3]
    return [lines, *plate_markers(header, target.origin, target.axes, 'target_plate', alpha)]


class FoxgloveScene:
    """The Foxglove WebSocket server and its channels (foxglove-sdk)."""

    def __init__(self, host: str, port: int):
        import foxglove
        import foxglove.messages  # noqa: F401 (loaded now, not in the first shape's time)
        from foxglove.channels import SceneUpdateChannel

        # No capabilities: a client can neither publish, nor call services, nor set
        # parameters through it.
        try:
            self.server = foxglove.start_server(
                name='tensegrity', host=host, port=port, capabilities=[]
            )
        except Exception as exc:  # noqa: BLE001 (the SDK's own error types)
            raise OSError(f'cannot serve Foxglove on {host}:{port}: {exc}') from exc
        self.port = self.server.port
        self.scene = SceneUpdateChannel(SCENE_CHANNEL)
        self.muscles = foxglove.Channel(MUSCLES_CHANNEL, message_encoding='json')
        self.controller = foxglove.Channel(CONTROLLER_CHANNEL, message_encoding='json')

    def log_shape(
        self, msg: StructureState, lines, positions, size: float, target: Target | None = None
    ) -> None:
        """The scene of one shape (entity ``structure``; with the ghost, ``target``) and
        its muscles' record, at the shape's stamp.
        """
        from foxglove.messages import SceneEntity, SceneUpdate, Timestamp

        stamp = time_ns(msg.header.stamp)
        sec, nsec = divmod(stamp, 1_000_000_000)
        when = Timestamp(sec=int(sec), nsec=int(nsec))
        frame = msg.header.frame_id or 'world'
        entities = [
            SceneEntity(
                timestamp=when,
                frame_id=frame,
                id='structure',
                lines=[
                    _fox_lines(line.points, line.thickness, colours=line.colours) for line in lines
                ],
                spheres=[_fox_sphere(p, size, NODE_COLOUR) for p in positions],
                arrows=_fox_arrows(*plate_axes(msg.top_pose), 1.0),
            )
        ]
        if target is not None:
            entities.append(
                SceneEntity(
                    timestamp=when,
                    frame_id=frame,
                    id='target',
                    lines=[_fox_lines(target.points, GHOST_THICKNESS, colour=GHOST_COLOUR)],
                    arrows=_fox_arrows(target.origin, target.axes, GHOST_COLOUR[3]),
                )
            )
        self.scene.log(SceneUpdate(entities=entities), log_time=stamp)
        self.muscles.log(muscles_record(msg), log_time=stamp)

    def log_controller(self, msg: ControllerState) -> None:
        self.controller.log(controller_record(msg), log_time=time_ns(msg.header.stamp))

    def stop(self) -> None:
        self.server.stop()


def _fox_colour(c):
    from foxglove.messages import Color

    return Color(r=float(c[0]), g=float(c[1]), b=float(c[2]), a=float(c[3]))


def _fox_vector(p):
    from foxglove.messages import Vector3

    return Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def _fox_lines(points, thickness: float, colours=None, colour=None):
    """A Foxglove line list: one colour per point, or one for all."""
    from foxglove.messages import LinePrimitive, LinePrimitiveLineType, Point3

    return LinePrimitive(
        type=LinePrimitiveLineType.LineList,
        thickness=thickness,
        scale_invariant=False,
        points=[Point3(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points],
        colors=[_fox_colour(c) for c in colours] if colours is not None else [],
        color=_fox_colour(colour) if colour is not None else None,
    )


def _fox_sphere(p, size: float, colour):
    from foxglove.messages import Pose, Quaternion, SpherePrimitive, Vector3

    return SpherePrimitive(
        pose=Pose(position=_fox_vector(p), orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
        size=Vector3(x=size, y=size, z=size),
        color=_fox_colour(colour),
    )


def _fox_arrows(origin, axes, alpha: float) -> list:
    """A top plate's frame as Foxglove arrows (x red, y green, z blue; opacity ``alpha``)."""
    from foxglove.messages import ArrowPrimitive, Pose, Quaternion

    return [
        ArrowPrimitive(
            pose=Pose(
                position=_fox_vector(origin), orientation=_quaternion_x_to(axis, Quaternion)
            ),
            shaft_length=0.8 * AXIS_LENGTH,
            shaft_diameter=0.008,
            head_length=0.2 * AXIS_LENGTH,
            head_diameter=0.016,
            color=_fox_colour((*c[:3], alpha)),
        )
        for axis, c in zip(axes, AXIS_COLOURS)
    ]


def main(args=None) -> int:
    return run_node(ViewNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
