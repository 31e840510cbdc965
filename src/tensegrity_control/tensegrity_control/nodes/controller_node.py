"""``controller``: the multi-axis dead-band controller node (thesis section 4.5).

Subscribes ``demand`` (Demand), ``muscle/sensors`` (MuscleSensors) and ``muscle/forces``
(MuscleForces); publishes ``valve/command`` (ValveCommand) and ``controller/state``
(ControllerState), both stamped with the sensor sample they answer, and faults on
``/diagnostics``. One control step per sensor sample, as soon as the force for that sample
arrives. The maths is :func:`tensegrity_control.multi_axis.control_step`.

Safety: all valves hold before the first valid demand, when the feedback is older than
``stale_samples`` sample periods, when a sample's force does not arrive, when a sensor
channel or a force is flagged invalid, and on shutdown (a final all-hold command).
"""
from __future__ import annotations

import math

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.time import Time
from tensegrity_msgs.msg import ControllerState, Demand, MuscleForces, MuscleSensors, ValveCommand
from tensegrity_tools.ros_diagnostics import ERROR, OK, WARN, DiagnosticsReporter
from tensegrity_tools.fields import float64_field, int8_field
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription
from tensegrity_tools.node_main import run_node

from tensegrity_control.multi_axis import (RIG_FORCE_LIMIT, RIG_MAX_DISPLACEMENT, RIG_PRESSURE_LIMIT,
                                           ControllerConfig, ControlOutput, control_step)
from tensegrity_control.sample_pairing import SamplePairer
from tensegrity_control.transforms import Transforms, rig_transforms

_RIG = rig_transforms()
#: How a hold for stale feedback starts its reason (controller/state, /diagnostics).
_STALE_REASON = 'feedback older than'

# name: (default, description, (min, max) or None)
PARAMETERS = {
    'position_tolerance': (4.0e-4, 'dead band B of the position loops, actuator space [m]', (0.0, 0.1)),
    'force_tolerance': (3.0, 'dead band Bf of the force loops, actuator space [N]', (0.0, 1000.0)),
    'num_actuators': (4, 'number of muscles a', (2, 64)),
    'num_dofs': (3, 'number of position DOFs d (1 <= d < a)', (1, 63)),
    'P': (_RIG.P.ravel().tolist(), 'P (d x a), row-major: actuator -> workspace position', None),
    'C': ([], 'C (a x d), row-major; empty = P^T', None),
    'Q': (_RIG.Q.ravel().tolist(), 'Q ((a-d) x a), row-major: actuator -> virtual force', None),
    'D': ([], 'D (a x (a-d)), row-major; empty = a Q^T', None),
    'max_displacement': (RIG_MAX_DISPLACEMENT, 'largest muscle displacement a demand may need [m]',
                         (1e-4, 1.0)),
    'force_limit': (RIG_FORCE_LIMIT, 'above this tension a supply valve never opens [N]',
                    (1.0, 1e4)),
    'pressure_limit': (RIG_PRESSURE_LIMIT, 'above this gauge pressure a supply valve never opens [Pa]',
                       (1e3, 1e7)),
    'default_force_demand': (200.0, 'force demand used when a Demand has no force entries [N]',
                             (0.0, 1e4)),
    'sample_period': (0.01, 'sensor sample period [s]', (1e-4, 1.0)),
    'stale_samples': (3, 'hold when feedback is older than this many sample periods', (1, 1000)),
}


def _descriptor(name: str) -> ParameterDescriptor:
    default, text, limits = PARAMETERS[name]
    # C and D default to an empty array, whose type rclpy cannot infer: allow any.
    d = ParameterDescriptor(description=text, dynamic_typing=isinstance(default, list) and not default)
    if limits is not None and isinstance(default, float):
        d.floating_point_range = [FloatingPointRange(from_value=float(limits[0]),
                                                     to_value=float(limits[1]))]
    elif limits is not None and isinstance(default, int):
        d.integer_range = [IntegerRange(from_value=limits[0], to_value=limits[1], step=1)]
    return d


def config_from_parameters(values: dict) -> ControllerConfig:
    """Build (and so validate) the controller settings from parameter values."""
    a, d = int(values['num_actuators']), int(values['num_dofs'])
    spec = {'P': list(values['P']), 'Q': list(values['Q']), 'num_actuators': a, 'num_dofs': d}
    for key, shape in (('C', (a, d)), ('D', (a, a - d))):
        flat = np.asarray(values[key], dtype=float)
        if flat.size == 0:
            continue   # the default: P^T, a Q^T
        if flat.size != shape[0] * shape[1]:
            raise ValueError(f'{key} must have {shape[0]} x {shape[1]} entries, got {flat.size}')
        spec[key] = flat.reshape(shape)
    transforms = Transforms.from_config(spec)
    return ControllerConfig(transforms=transforms,
                            position_tolerance=float(values['position_tolerance']),
                            force_tolerance=float(values['force_tolerance']),
                            max_displacement=float(values['max_displacement']),
                            force_limit=float(values['force_limit']),
                            pressure_limit=float(values['pressure_limit']))


def _stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


class ControllerNode(Node):
    """Multi-axis dead-band controller."""

    def __init__(self):
        super().__init__('controller')
        for name, (default, _, _) in PARAMETERS.items():
            self.declare_parameter(name, default, _descriptor(name))
        self.values = {name: self.get_parameter(name).value for name in PARAMETERS}
        self.config = config_from_parameters(self.values)  # ValueError: refuse to start
        self.add_on_set_parameters_callback(self.parameters_callback)

        self.demand: tuple[np.ndarray, np.ndarray] | None = None
        self.pairer: SamplePairer[MuscleSensors, MuscleForces] = SamplePairer()
        self.last_feedback_time: Time | None = None   # arrival of the last sensor sample
        self.last_sensor_stamp = None
        self.hold_reason = 'no demand yet'
        self.steps = 0

        self.diagnostics = DiagnosticsReporter(self)
        self.diagnostics.set('control', WARN, 'holding: no demand yet')
        self.command_pub = loop_publisher(self, ValveCommand, 'valve/command', 100)
        self.state_pub = loop_publisher(self, ControllerState, 'controller/state', 10)
        self.create_subscription(Demand, 'demand', self.demand_callback, 10)
        # Deep queues: no sample may be dropped at 1 kHz while a callback runs.
        loop_subscription(self, MuscleSensors, 'muscle/sensors', self.sensors_callback, 100)
        loop_subscription(self, MuscleForces, 'muscle/forces', self.forces_callback, 100)
        self.watchdog = self.create_timer(self.values['sample_period'], self.watchdog_callback)
        self.get_logger().info(
            f'a={self.config.transforms.num_actuators}, d={self.config.transforms.num_dofs}, '
            f'B={self.config.position_tolerance:g} m, Bf={self.config.force_tolerance:g} N')

    # --- parameters -------------------------------------------------------------------
    def parameters_callback(self, params: list[Parameter]) -> SetParametersResult:
        """Validate a parameter change as a whole; apply it only if it is consistent."""
        values = dict(self.values)
        for p in params:
            if p.name in values:
                values[p.name] = p.value
        try:
            for p in params:
                if isinstance(p.value, float) and not math.isfinite(p.value):
                    raise ValueError(f'{p.name} must be finite, got {p.value}')
            config = config_from_parameters(values)
        except (ValueError, TypeError) as exc:
            self.get_logger().error(f'parameter change rejected: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        if values['num_actuators'] != self.values['num_actuators'] or \
                values['num_dofs'] != self.values['num_dofs']:
            self.demand = None   # a demand of the old size no longer fits
            self.hold_reason = 'no demand yet (a or d changed)'
        self.values, self.config = values, config
        self.get_logger().info('parameters updated: ' + ', '.join(p.name for p in params))
        return SetParametersResult(successful=True)

    # --- callbacks ----------------------------------------------------------------------
    def demand_callback(self, msg: Demand) -> None:
        t = self.config.transforms
        position = np.asarray(msg.position, dtype=float)
        force = np.asarray(msg.force, dtype=float) if len(msg.force) else \
            np.full(t.num_forces, self.values['default_force_demand'])
        problem = None
        if position.size != t.num_dofs:
            problem = f'position has {position.size} entries, expected {t.num_dofs}'
        elif force.size != t.num_forces:
            problem = f'force has {force.size} entries, expected {t.num_forces} (or none)'
        elif not (np.all(np.isfinite(position)) and np.all(np.isfinite(force))):
            problem = 'NaN or infinite entries'
        if problem:
            n = self.diagnostics.count('demand', 'rejected')
            self.diagnostics.set('demand', ERROR, f'demand rejected: {problem}')
            self.get_logger().error(f'demand rejected ({problem}); keeping the last valid one'
                                    f' [{n} rejected]')
            return
        self.demand = (position, force)
        self.diagnostics.set('demand', OK, 'ok')

    def sensors_callback(self, msg: MuscleSensors) -> None:
        stamp = _stamp_ns(msg)
        self.last_feedback_time = self.get_clock().now()
        self.last_sensor_stamp = msg.header.stamp
        pair = self.pairer.add_sensor(stamp, msg)
        if pair:
            self.step(*pair)
            return
        late = self.pairer.missing_force(self._stale_ns())
        if late is not None:
            # The hold answers the sample left without a force (this one may still get its own).
            self.diagnostics.count('control', 'missing_forces')
            self.hold(Time(nanoseconds=late).to_msg(), f'no force for the sample stamped {late * 1e-9:.3f} s')

    def forces_callback(self, msg: MuscleForces) -> None:
        pair = self.pairer.add_force(_stamp_ns(msg), msg)
        if pair:
            self.step(*pair)

    def watchdog_callback(self) -> None:
        if self.last_feedback_time is None:
            return
        # The age of the sensor stream, not of the last control step: a controller that
        # has only held (its forces never came) must still notice the plant going away.
        age = (self.get_clock().now() - self.last_feedback_time).nanoseconds
        # Stale feedback supersedes any other reason for holding (a missing force, say),
        # so that it is reported, and the all-hold re-sent, once it happens.
        if age > self._stale_ns() and not self.hold_reason.startswith(_STALE_REASON):
            self.diagnostics.count('control', 'stale_feedback')
            stamp = self.last_sensor_stamp
            self.hold(stamp, f'{_STALE_REASON} {self.values["stale_samples"]} samples '
                             f'({age * 1e-6:.0f} ms)')

    # --- control ------------------------------------------------------------------------
    def _stale_ns(self) -> int:
        return int(self.values['stale_samples'] * self.values['sample_period'] * 1e9)

    def _input_fault(self, sensors: MuscleSensors, forces: MuscleForces) -> str:
        a = self.config.transforms.num_actuators
        if len(sensors.displacement) != a or len(forces.force) != a or len(sensors.pressure) != a:
            return (f'feedback for {len(sensors.displacement)} muscles, expected {a}')
        bad = [i for i, s in enumerate(sensors.channel_status) if s != MuscleSensors.STATUS_OK]
        if bad:
            return f'sensor channel(s) {bad} faulty'
        bad = [i for i, f in enumerate(forces.flag) if f & MuscleForces.FLAG_INVALID_INPUT]
        if bad or not np.all(np.isfinite(forces.force)):
            return f'force of muscle(s) {bad} invalid'
        if not (np.all(np.isfinite(sensors.displacement)) and np.all(np.isfinite(sensors.pressure))):
            return 'NaN in the sensor sample'
        return ''

    def step(self, sensors: MuscleSensors, forces: MuscleForces) -> None:
        """One control step for a matched (sensor, force) pair."""
        fault = self._input_fault(sensors, forces)
        if fault:
            self.diagnostics.count('control', 'input_faults')
            self.hold(sensors.header.stamp, fault)
            return
        if self.demand is None:
            self.hold(sensors.header.stamp, 'no demand yet')
            return
        out = control_step(self.config, self.demand[0], self.demand[1], sensors.displacement,
                           forces.force, sensors.pressure)
        self.steps += 1
        if self.hold_reason:
            self.get_logger().info(f'control resumed (was holding: {self.hold_reason})')
            self.hold_reason = ''
        self.diagnostics.set('control', WARN if out.demand_clamped else OK,
                             'demand clamped to the muscle stroke' if out.demand_clamped else 'ok',
                             steps=self.steps)
        self.publish(sensors.header.stamp, out.u, out)

    def hold(self, stamp, reason: str) -> None:
        """All valves closed, with the reason on /diagnostics and in controller/state."""
        if reason != self.hold_reason:
            self.get_logger().warn(f'holding all valves: {reason}')
        self.hold_reason = reason
        self.diagnostics.set('control', ERROR if 'no demand' not in reason else WARN,
                             f'holding: {reason}')
        self.publish(stamp, np.zeros(self.config.transforms.num_actuators, dtype=np.int8), None)

    def publish(self, stamp, u: np.ndarray, out: ControlOutput | None) -> None:
        cmd = ValveCommand()
        if stamp is not None:
            cmd.header.stamp = stamp
        cmd.command = int8_field(u)
        self.command_pub.publish(cmd)
        state = ControllerState()
        state.header = cmd.header
        state.u = int8_field(u)
        state.holding = out is None
        state.hold_reason = self.hold_reason
        if out is not None:
            for name in ('position_demand', 'force_demand', 'position_feedback', 'force_feedback',
                         'position_error', 'force_error', 'actuator_position_error',
                         'actuator_force_error'):
                setattr(state, name, float64_field(getattr(out, name)))
            state.uc = int8_field(out.uc)
            state.ud = int8_field(out.ud)
        self.state_pub.publish(state)

    def destroy_node(self) -> None:
        """Send a final all-hold command before going away."""
        try:
            self.hold_reason = 'shutdown'
            cmd = ValveCommand(command=[0] * self.config.transforms.num_actuators)
            if self.last_sensor_stamp is not None:
                cmd.header.stamp = self.last_sensor_stamp
            self.command_pub.publish(cmd)
        finally:
            super().destroy_node()


def main(args=None) -> int:
    return run_node(ControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
