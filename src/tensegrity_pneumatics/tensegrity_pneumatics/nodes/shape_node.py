"""``shape``: the whole structure's shape, solved from the measured pressures, as a topic.

Subscribes ``muscle/sensors`` (the rig's DAQ, the plant, or a replayed bag) and, for one
sample in every ``1 / publish_rate`` s of sample stamps, solves the structure's statics at
the measured pressures (:class:`tensegrity_pneumatics.shape.ShapeTracker`, warm-started
from the last shape) and publishes ``structure/state`` (StructureState: every node, every
member's force, the muscles; stamp = the sample's). The solved muscle lengths are compared
with the measured ones: a difference beyond ``mismatch_limit`` is a warning on
``/diagnostics`` (the model and the rig disagree: friction, a load the model lacks, a
sensor off its calibration). It only watches: it publishes nothing that moves a valve.
"""

from __future__ import annotations

import numpy as np
from rclpy.node import Node

from tensegrity_msgs.msg import MuscleSensors, StructureState
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.nodes.structure_state import (
    StructureStateBuilder,
    top_plate_pose_message,
)
from tensegrity_pneumatics.shape import ShapeSample, ShapeTracker
from tensegrity_tools.fields import time_ns
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_diagnostics import ERROR, OK, WARN, DiagnosticsReporter
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'structure_file': ParameterSpec(
        'rig.yaml', 'the structure (a path or a packaged structure)', read_only=True
    ),
    'plant_file': ParameterSpec(
        '', "plant parameter file, as the plant's ('' = Table 6.2, 6.3)", read_only=True
    ),
    'table_file': ParameterSpec('', "force table CSV ('' = the packaged one)", read_only=True),
    'publish_rate': ParameterSpec(
        25.0, 'shapes solved and published per second of sample stamps', 'Hz', (0.1, 200.0)
    ),
    'mismatch_limit': ParameterSpec(
        0.005,
        'solved less measured muscle displacement beyond which /diagnostics warns',
        'm',
        (1e-6, 0.1),
    ),
}


class ShapeNode(Node):
    """Forward kinematics of the measured pressures, published as the structure's state."""

    def __init__(self):
        super().__init__('shape')
        v = declare_parameters(self, PARAMETERS)
        statics = ActuatedStatics.from_files(v['structure_file'], v['plant_file'], v['table_file'])
        structure = statics.structure
        self.tracker = ShapeTracker(statics)
        # One solve now (the force table's compiled lookup loads), not in the first sample's.
        self.tracker.solve(np.zeros(self.tracker.num_muscles))
        self.tracker.reset()
        self.builder = StructureStateBuilder(structure)
        self.last_stamp: int | None = None  # of the last sample solved [ns]
        self.previous_stamp: int | None = None  # of the last sample received [ns]
        self.diagnostics = DiagnosticsReporter(self)
        self.diagnostics.set('shape', OK, 'waiting for samples')
        self.publisher = loop_publisher(self, StructureState, 'structure/state', 10)
        loop_subscription(self, MuscleSensors, 'muscle/sensors', self.sensors_callback, 100)
        self.get_logger().info(
            f'{structure.num_nodes} nodes, {structure.num_members} members, '
            f"{self.tracker.num_muscles} muscles; shapes at {v['publish_rate']:g} Hz"
        )

    def sensors_callback(self, msg: MuscleSensors) -> None:
        stamp = time_ns(msg.header.stamp)
        if not self._due(stamp):
            return
        try:
            shape = self.tracker.solve(*self._inputs(msg), stamp=stamp * 1e-9)
        except ValueError as exc:
            self.diagnostics.count('shape', 'unsolved_samples')
            self.diagnostics.set('shape', ERROR, f'no shape for this sample: {exc}')
            self.get_logger().warn(f'no shape: {exc}', throttle_duration_sec=2.0)
            return
        self.publisher.publish(self._message(msg, shape))
        self._report(shape)

    def _due(self, stamp: int) -> bool:
        """Whether the sample stamped ``stamp`` [ns] is the next to solve: the first one at
        least a publish period (less half a sample interval, for the stamps' jitter)
        after the last one solved. Stamps going backwards start afresh.
        """
        previous, self.previous_stamp = self.previous_stamp, stamp
        if self.last_stamp is not None and stamp < self.last_stamp:
            self.last_stamp = None  # a restarted plant or a looped bag
            self.tracker.reset()
        if self.last_stamp is not None:
            interval = stamp - previous if previous is not None and stamp > previous else 0
            period = 1e9 / self.get_parameter('publish_rate').value
            if stamp - self.last_stamp < period - interval / 2:
                return False
        self.last_stamp = stamp
        return True

    def _inputs(self, msg: MuscleSensors) -> tuple[np.ndarray, np.ndarray]:
        """Pressures [Pa] and measured displacements [m] (NaN where a channel is bad)."""
        a = self.tracker.num_muscles
        status = list(msg.channel_status)
        pressure = np.asarray(msg.pressure, dtype=float)
        displacement = np.asarray(msg.displacement, dtype=float)
        if len(status) == 2 * a:
            if any(status[:a]):
                bad = [i for i in range(a) if status[i]]
                raise ValueError(f'pressure channel fault on muscle(s) {bad}')
            displacement = np.where(np.asarray(status[a:]) == 0, displacement, np.nan)
        return pressure, displacement

    def _message(self, msg: MuscleSensors, s: ShapeSample) -> StructureState:
        return self.builder.build(
            msg.header.stamp,
            s.positions,
            s.member_forces,
            s.pressures,
            s.muscle_forces,
            s.displacement,
            s.mismatch,
            s.stable,
            top_plate_pose_message(self.tracker.statics, s.positions),
        )

    def _report(self, s: ShapeSample) -> None:
        limit = self.get_parameter('mismatch_limit').value
        worst = s.largest_mismatch
        if np.isfinite(worst) and worst > limit:
            self.diagnostics.count('shape', 'mismatched_samples')
            self.diagnostics.set(
                'shape',
                WARN,
                f'solved muscle lengths {worst * 1e3:.1f} mm from the measured ones '
                f'(limit {limit * 1e3:g} mm): the model and the structure disagree',
            )
        elif not s.stable:
            self.diagnostics.set('shape', WARN, 'the solved shape is not stable')
        else:
            self.diagnostics.set('shape', OK, 'ok')


def main(args=None) -> int:
    return run_node(ShapeNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
