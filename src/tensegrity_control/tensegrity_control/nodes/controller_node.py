"""``controller``: the multi-axis dead-band controller node (thesis section 4.5).

Subscribes ``demand`` (Demand), ``muscle/sensors`` (MuscleSensors) and ``muscle/forces``
(MuscleForces); publishes ``valve/command`` (ValveCommand) and ``controller/state``
(ControllerState), both stamped with the sensor sample they answer, and faults on
``/diagnostics``. One control step per sensor sample, as soon as the force for that sample
arrives. With ``force_lookup`` the node computes the forces itself (the force lookup
node's core, :class:`tensegrity_pneumatics.force_estimation.ForceEstimator`, its packaged
table) and does not subscribe ``muscle/forces``: one DDS hop less, the 1 kHz mode.

This node is message conversion, timing and publishing only: the supervision (pairing,
demand checks, every hold and its reason) is :class:`tensegrity_control.law.supervisor.
Supervisor`, the control law :func:`tensegrity_control.law.multi_axis.control_step`.
"""

from __future__ import annotations

import time
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.timer import Timer
from std_msgs.msg import Header

from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings
from tensegrity_control.law.multi_axis import load_control_law
from tensegrity_control.law.supervisor import (
    FORCE_DEMAND_MIN,
    Command,
    ForceSample,
    SensorSample,
    Supervisor,
    SupervisorSettings,
    settings_from_parameters,
)
from tensegrity_control.law.transforms import rig_transforms
from tensegrity_msgs.msg import ControllerState, Demand, MuscleForces, MuscleSensors, ValveCommand
from tensegrity_pneumatics.force_estimation import (
    FLAG_INVALID_INPUT,
    FLAG_SUPERSEDED,
    ForceEstimator,
)
from tensegrity_pneumatics.force_table import DEFAULT_TABLE_FILE, ForceTable
from tensegrity_tools.fields import float64_field, int8_field, time_ns
from tensegrity_tools.node_main import run_node
from tensegrity_tools.rig.limits import (
    FORCE_LIMIT,
    FORCE_LIMIT_MAX,
    MAX_DISPLACEMENT,
    MID_STROKE_LENGTH,
    MUSCLE_NOMINAL_LENGTH,
    NODE_FAILURE_FORCE,
    PRESSURE_LIMIT,
    SAMPLE_PERIOD,
    STALE_SAMPLES,
)
from tensegrity_tools.ros_clock import NodeClock
from tensegrity_tools.ros_delivery import wait_acknowledged
from tensegrity_tools.ros_diagnostics import DiagnosticsReporter
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription, take_backlog
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters
from tensegrity_tools.status import ERROR, WARN

#: While holding with no sample to answer, controller/state repeats the hold this often [s].
HOLD_STATE_PERIOD = 0.5
FINAL_HOLD_ACK_TIMEOUT = 0.5  # [s] bounded wait for the final all-hold to be acknowledged

_RIG = rig_transforms()

# Ranges are the rig's limits (README "Safety"): a value outside is refused with the reason.
PARAMETERS = {
    'position_tolerance': ParameterSpec(
        4.0e-4,
        'dead band B of the position loops, actuator space (> 0, at most the stroke)',
        'm',
        (1e-5, MAX_DISPLACEMENT),
    ),
    'force_tolerance': ParameterSpec(
        3.0, 'dead band Bf of the force loops, actuator space (> 0)', 'N', (0.1, 100.0)
    ),
    'adaptive_dead_band': ParameterSpec(
        False,
        'adapt each relay\'s dead band from position_tolerance / force_tolerance: widen it '
        'when a limit cycle is detected, narrow it once settled (law/adaptive_dead_band.py)',
    ),
    'adaptive_position_low': ParameterSpec(
        AdaptiveSettings.low,
        'adaptive: the narrowest position dead band (the sensors\' noise: README)',
        'm',
        (1e-5, MAX_DISPLACEMENT),
    ),
    'adaptive_position_high': ParameterSpec(
        AdaptiveSettings.high,
        'adaptive: the widest position dead band',
        'm',
        (1e-5, MAX_DISPLACEMENT),
    ),
    'adaptive_force_low': ParameterSpec(
        AdaptiveSettings.force_low, 'adaptive: the narrowest force dead band', 'N', (0.1, 100.0)
    ),
    'adaptive_force_high': ParameterSpec(
        AdaptiveSettings.force_high, 'adaptive: the widest force dead band', 'N', (0.1, 100.0)
    ),
    'structure_file': ParameterSpec(
        '',
        "derive num_actuators, num_dofs, P, C, Q, D from this structure (a path or a "
        "packaged name): the control its file states, or the coordinates its muscles move "
        "best; '' = the parameters below",
        read_only=True,
    ),
    'num_actuators': ParameterSpec(4, 'number of muscles a', '', (2, 64)),
    'num_dofs': ParameterSpec(3, 'number of position DOFs d (1 <= d < a)', '', (1, 63)),
    'P': ParameterSpec(
        _RIG.P.ravel().tolist(), 'P (d x a), row-major: actuator -> workspace position'
    ),
    'C': ParameterSpec([], 'C (a x d), row-major; empty = P^T; P C must be positive definite'),
    'Q': ParameterSpec(
        _RIG.Q.ravel().tolist(), 'Q ((a-d) x a), row-major: actuator -> virtual force'
    ),
    'D': ParameterSpec(
        [], 'D (a x (a-d)), row-major; empty = a Q^T; Q D must be positive definite'
    ),
    'max_displacement': ParameterSpec(
        MAX_DISPLACEMENT,
        'largest muscle displacement a demand may need (at most the stroke, 36.25 mm)',
        'm',
        (1e-4, MAX_DISPLACEMENT),
    ),
    'force_limit': ParameterSpec(
        FORCE_LIMIT,
        f'above this tension a supply valve never opens (at most {FORCE_LIMIT_MAX:g} N, 90 % of '
        f'the {NODE_FAILURE_FORCE:g} N at which the node failed)',
        'N',
        (1.0, FORCE_LIMIT_MAX),
    ),
    'pressure_limit': ParameterSpec(
        PRESSURE_LIMIT,
        'above this gauge pressure a supply valve never opens (at most the muscle rating)',
        'Pa',
        (1e3, PRESSURE_LIMIT),
    ),
    'default_force_demand': ParameterSpec(
        200.0,
        'mean force demand used when a Demand has no force entries (any further force '
        'coordinates at 0)',
        'N',
        (FORCE_DEMAND_MIN, FORCE_LIMIT_MAX),
    ),
    'demand_coverage': ParameterSpec(
        False,
        'answer a sample only once a demand stamped at or after it has arrived (lockstep, '
        'with a demand_generator lead: deterministic runs)',
        read_only=True,
    ),
    'force_lookup': ParameterSpec(
        False,
        'compute the muscle forces here (packaged table, mid-stroke zero lengths) instead of '
        'subscribing muscle/forces: one hop less (the 1 kHz mode)',
        read_only=True,
    ),
    'table_file': ParameterSpec(
        '', 'force_lookup: force table CSV (empty: the packaged one)', read_only=True
    ),
    'state_every': ParameterSpec(
        1,
        'publish controller/state for every n-th control step (holds always): less work a '
        'sample at high rates',
        '',
        (1, 1000),
        read_only=True,
    ),
    'sample_period': ParameterSpec(SAMPLE_PERIOD, 'sensor sample period', 's', (1e-4, 1.0)),
    'stale_samples': ParameterSpec(
        STALE_SAMPLES, 'hold when feedback is older than this many sample periods', '', (1, 1000)
    ),
}


class ControllerNode(Node):
    """Multi-axis dead-band controller."""

    def __init__(self):
        super().__init__('controller')
        self.clock = NodeClock(self)
        self.values = declare_parameters(self, PARAMETERS)
        if self.values['structure_file']:
            self._take_structure_transforms()  # ValueError, OSError: refuse to start
        settings = settings_from_parameters(self.values)  # ValueError: refuse to start
        self.diagnostics = DiagnosticsReporter(self)
        self.supervisor = Supervisor(settings, self.diagnostics, self._log)
        load_control_law(settings.config)  # compiled: load it now, not at the first sample
        self.add_on_set_parameters_callback(self.validate_parameters)
        self.add_post_set_parameters_callback(self.apply_parameters)

        self.command_pub = loop_publisher(self, ValveCommand, 'valve/command', 100)
        self._command_msg, self._state_msg = ValveCommand(), ControllerState()
        self._header = Header()  # a command's header when it answers no sample handled now
        # depth 100 (1 s): a subscriber that falls behind briefly loses nothing
        self.state_pub = loop_publisher(self, ControllerState, 'controller/state', 100)
        self.create_subscription(Demand, 'demand', self.demand_callback, 10)
        # Deep queues: no sample may be dropped at 1 kHz while a callback runs.
        self.sensors_sub = loop_subscription(
            self, MuscleSensors, 'muscle/sensors', self.sensors_callback, 100
        )
        self.estimator = self._estimator() if self.values['force_lookup'] else None
        if self.estimator is None:
            self.forces_sub = loop_subscription(
                self, MuscleForces, 'muscle/forces', self.forces_callback, 100
            )
        self.state_every, self.steps = self.values['state_every'], 0
        self.watchdog = self._watchdog(settings)
        self.last_state_time = -float('inf')
        self.create_timer(
            HOLD_STATE_PERIOD / 5,
            self.hold_state_callback,
            clock=RosClock(clock_type=ClockType.STEADY_TIME),
        )
        cfg = settings.config
        self.get_logger().info(
            f'a={cfg.transforms.num_actuators}, d={cfg.transforms.num_dofs}, '
            f'B={cfg.position_tolerance:g} m, Bf={cfg.force_tolerance:g} N'
            + (' (adaptive: each relay adapts from these)' if settings.adaptive else '')
        )

    # --- parameters -------------------------------------------------------------------
    def _take_structure_transforms(self) -> None:
        """Set a, d, P, C, Q, D from ``structure_file`` (so that ``ros2 param get`` shows
        the transforms in force).
        """
        from tensegrity_control.analysis.kinematic_transforms import structure_transforms
        from tensegrity_pneumatics.kinematics import ActuatedStatics

        name = self.values['structure_file']
        statics = ActuatedStatics.from_files(name, '', self.values['table_file'])
        t, names = structure_transforms(statics)
        derived = {
            'num_actuators': t.num_actuators,
            'num_dofs': t.num_dofs,
            **{m: getattr(t, m).ravel().tolist() for m in 'PCQD'},
        }
        self.set_parameters([Parameter(k, value=v) for k, v in derived.items()])
        self.values.update(derived)
        self.get_logger().info(
            f'transforms of {name}: {t.num_actuators} muscles, coordinates {", ".join(names)}'
        )

    def _merged(self, params: list[Parameter]) -> dict[str, Any]:
        values = dict(self.values)
        values.update({p.name: p.value for p in params if p.name in values})
        return values

    def validate_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """On-set: accept a change only if the whole new set is consistent."""
        if any(p.name == 'use_sim_time' for p in params):
            reason = 'use_sim_time is set at start-up only (a switch would stop the watchdog)'
            self.get_logger().error(f'parameter change rejected: {reason}')
            return SetParametersResult(successful=False, reason=reason)
        try:
            settings_from_parameters(self._merged(params))
        except (ValueError, TypeError) as exc:
            self.get_logger().error(f'parameter change rejected: {exc}')
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def apply_parameters(self, params: list[Parameter]) -> None:
        """Post-set: apply an accepted change."""
        old_limit = self.supervisor.settings.stale_ns
        self.values = self._merged(params)
        settings = settings_from_parameters(self.values)
        self.supervisor.configure(settings)
        if settings.stale_ns != old_limit:  # the watchdog follows the stale limit
            self.watchdog.cancel()
            self.destroy_timer(self.watchdog)
            self.watchdog = self._watchdog(settings)
        self.get_logger().info('parameters updated: ' + ', '.join(p.name for p in params))

    # --- callbacks ----------------------------------------------------------------------
    def demand_callback(self, msg: Demand) -> None:
        self.supervisor.on_demand(msg.position, msg.force, time_ns(msg.header.stamp))
        self.publish(self.supervisor.resume(self.clock()))

    def sensors_callback(self, msg: MuscleSensors) -> None:
        now = self.clock()
        self._sensors(*self._newest(msg, self.sensors_sub, now), now)

    def _sensors(self, msg: MuscleSensors, stamp: int, now: int) -> None:
        sample = SensorSample(stamp, msg.displacement, msg.pressure, msg.channel_status)
        handled = (stamp, msg.header)
        self.publish(self.supervisor.on_sensors(sample, now), handled)
        if self.estimator is not None:
            self.publish(self.supervisor.on_forces(self._forces(sample), now), handled)

    def _estimator(self) -> ForceEstimator:
        """The force lookup's core, as the force_lookup node builds it by default."""
        a = self.values['num_actuators']
        table = ForceTable.from_csv(self.values['table_file'] or DEFAULT_TABLE_FILE)
        estimator = ForceEstimator(table, [MID_STROKE_LENGTH] * a, MUSCLE_NOMINAL_LENGTH)
        estimator.load()  # the compiled kernel, now
        return estimator

    def _forces(self, sample: SensorSample) -> ForceSample:
        """The sample's forces (invalid, so held, if the sample has the wrong size)."""
        try:
            force, flags, _ = self.estimator.estimate(sample.pressure, sample.displacement)
        except ValueError:
            a = self.estimator.num_muscles
            force, flags = [float('nan')] * a, [FLAG_INVALID_INPUT] * a
        return ForceSample(sample.stamp, force, flags)

    def _newest(self, msg, subscription, now: int) -> tuple[Any, int]:
        """The sample to handle and its stamp: ``msg``; but when ``msg`` is more than the
        stale limit late (:meth:`Supervisor.behind`, asked before the queue is looked at,
        so that an on-time sample costs no more) the newest queued behind it, the older
        ones answered with holds at once (:meth:`Supervisor.supersede`): overload degrades
        to holds, not to a backlog worked through sample by sample.
        """
        stamp = time_ns(msg.header.stamp)
        if not self.supervisor.behind(stamp, now):
            return msg, stamp
        superseded, newest = take_backlog(
            subscription, msg, lambda m: self.supervisor.behind(time_ns(m.header.stamp), now)
        )
        for old in superseded:
            self._supersede(time_ns(old.header.stamp))
        return newest, time_ns(newest.header.stamp)

    def _supersede(self, stamp: int) -> None:
        """A hold for sample ``stamp`` (a valve command, no controller/state: cheap)."""
        command = self.supervisor.supersede(stamp)
        if command is not None:
            self.command_pub.publish(self._command(command))

    def forces_callback(self, msg: MuscleForces) -> None:
        now = self.clock()
        self._forces_message(*self._newest(msg, self.forces_sub, now), now)

    def _forces_message(self, msg: MuscleForces, stamp: int, now: int) -> None:
        flags = msg.flag  # all superseded: the lookup fell behind (first one: a quick no)
        if flags and flags[0] & FLAG_SUPERSEDED and all(f & FLAG_SUPERSEDED for f in flags):
            self._supersede(stamp)
            return
        forces = ForceSample(stamp, msg.force, flags)
        self.publish(self.supervisor.on_forces(forces, now), (stamp, msg.header))

    def _watchdog(self, settings: SupervisorSettings) -> Timer:
        """The stale-feedback timer: half the stale limit, restarted by every answer
        (:meth:`publish`, after the command is out: off the sample's path), so it fires
        only once the answers stop (not at every sample: each wake-up of a Python timer
        costs about as much as a message); a hold then comes between 1 and 1.5 stale
        limits after the last answered sample. :meth:`Supervisor.on_tick` judges the
        sensor stream's own age, so the hold does not depend on when the timer was reset.
        """
        return self.create_timer(settings.stale_ns * 0.5e-9, self.watchdog_callback)

    def watchdog_callback(self) -> None:
        self.publish(self.supervisor.on_tick(self.clock()))

    # --- output -------------------------------------------------------------------------
    def _log(self, level: int, text: str) -> None:
        logger = self.get_logger()
        (logger.error if level >= ERROR else logger.warn if level >= WARN else logger.info)(text)

    def _command(self, command: Command, answered: Header | None = None) -> ValveCommand:
        """The command as a message: one message object, refilled (publishing copies it).
        Its header is ``answered`` when that is the header of the sample it answers (the
        sample's own stamp, no conversion), else one of the node's own with its stamp.
        """
        msg = self._command_msg
        if answered is None:
            answered = self._header
            _set_stamp(answered.stamp, command.stamp)
        msg.header = answered
        msg.command = int8_field(command.u)  # (cheaper than a slice into a field buffer)
        return msg

    def publish(self, command: Command | None, sample: tuple[int, Header] | None = None) -> None:
        """Publish a command and the controller's state (nothing for None); ``sample``, the
        stamp and header of the sample just handled, gives the header if it is the one the
        command answers.
        """
        if command is None:
            return
        answered = sample[1] if sample is not None and sample[0] == command.stamp else None
        cmd = self._command(command, answered)
        self.command_pub.publish(cmd)
        self.steps += 1
        if command.holding or self.steps >= self.state_every:
            self.steps = 0
            self._publish_state(command, cmd)
        self.watchdog.reset()  # answered: the stale timer starts again (see _watchdog)

    def hold_state_callback(self) -> None:
        """While holding with nothing to answer, the state again, so that it shows why."""
        hold = self.supervisor.current_hold()
        if hold is not None and time.monotonic() - self.last_state_time >= HOLD_STATE_PERIOD:
            self._publish_state(hold)

    def _publish_state(self, command: Command, cmd: ValveCommand | None = None) -> None:
        cmd = cmd or self._command(command)
        self.last_state_time = time.monotonic()
        state = self._state_msg  # one message object, refilled (publishing copies it)
        state.header = cmd.header  # (the command's: the same stamp)
        state.u = cmd.command
        state.holding = command.holding
        state.hold_reason = command.hold_reason
        out = command.output
        for name in _STATE_VECTORS:
            setattr(state, name, _NO_VALUES if out is None else float64_field(getattr(out, name)))
        state.uc = _NO_COMMANDS if out is None else int8_field(out.uc)
        state.ud = _NO_COMMANDS if out is None else int8_field(out.ud)
        self.state_pub.publish(state)

    def destroy_node(self) -> None:
        """Send a final all-hold command, and let it arrive, before going away.

        The wait for acknowledgements is bounded (``FINAL_HOLD_ACK_TIMEOUT``): the DAQ
        closes the valves on its own watchdog anyway, this only makes the hold explicit.
        """
        try:
            self.command_pub.publish(self._command(self.supervisor.shutdown()))
            wait_acknowledged([self.command_pub], FINAL_HOLD_ACK_TIMEOUT)
        finally:
            super().destroy_node()


#: The ControllerState fields filled from the step's output (empty on a hold).
_STATE_VECTORS = (
    'position_demand',
    'force_demand',
    'position_feedback',
    'force_feedback',
    'position_error',
    'force_error',
    'actuator_position_error',
    'actuator_force_error',
    'position_tolerance',
    'force_tolerance',
)
_NO_VALUES = float64_field([])
_NO_COMMANDS = int8_field([])


def _set_stamp(stamp, nanoseconds: int | None) -> None:
    """Set a header's ``builtin_interfaces/Time`` to ``nanoseconds`` (None: zero)."""
    stamp.sec, stamp.nanosec = divmod(nanoseconds or 0, 1_000_000_000)


def main(args=None) -> int:
    return run_node(ControllerNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
