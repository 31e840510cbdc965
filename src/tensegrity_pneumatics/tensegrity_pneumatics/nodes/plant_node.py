"""``plant``: the simulated rig, in the DAQ node's place (thesis 6.5-6.6).

Subscribes ``valve/command`` and publishes ``muscle/sensors`` exactly as the DAQ node does
(type, rate, units, stamps): the sensor voltages of Table 5.5 (1 V/bar, 0.04 V/mm),
quantised to 16 bits over +-10 V, optional Gaussian noise with a seed, converted back with
the DAQ's nominal calibration. Also ``plant/markers`` (visualization_msgs/MarkerArray of
the nodes and members) for RViz, and ``plant/structure_state`` (StructureState: the
simulated structure itself, every node and member force and the top plate's pose, at
``structure_state_rate`` of the samples, stamped as they are; the shape node's
``structure/state`` is the same solved from the sensors at rest, so the two side by side
show what the statics leave out in motion), and ``plant/air`` (AirUse: the air drawn
from the supply and let out through each muscle's valves since the start, with each
sample: a move's air is the difference of two).

Modes (parameter ``mode``):

- ``realtime``: one sample per ``1 / sample_rate`` of wall time; a command is held for at
  most ``watchdog_timeout``, then all valves hold, as on the rig;
- ``lockstep``: publishes ``/clock``; after each sample it waits for the command that
  answers it (same stamp), then advances one sample: deterministic and as fast as the
  graph allows. Run the other nodes with ``use_sim_time:=true``. The first sample waits
  until ``muscle/sensors`` has ``start_subscribers`` subscribers (e.g. the force lookup,
  the controller and a recorder) and ``valve/command`` a publisher, so that none of them
  misses the start; with ``start_on_trigger`` also for a call of the ``plant/start`` service
  (std_srvs/Trigger: e.g. once a recorder records every topic of the run, as
  ``scripts/demo.sh`` does). With ``stop_at`` the run ends after the sample at that simulated time
  (3 s + two 3 s periods: 9.0 s, 901 samples): the run's length no longer depends on what
  else the graph does.

The valves switch when the real rig's would: at each sample the command in force is
written again against the new sensors, and the command that answers the sample is written
when it reaches the valves, as the DAQ writes on arrival: in real time at its own arrival,
in lockstep ``command_latency`` after the sample (default: the default graph's measured
latency, :data:`tensegrity_tools.rig.limits.COMMAND_LATENCY`). Each write is published on
``valve/state`` with its time (``write_time``, the plant's clock), so a bag holds every
switch and the twin replays each at its time.

As on the rig: a command is applied only if it answers one of the last ``command_window``
samples; two publishers on ``valve/command`` hold every valve and name both
(:mod:`tensegrity_tools.ros_commanders`, the DAQ's rule); and every sample passes the
DAQ's own interlocks (:class:`tensegrity_tools.rig.interlocks.Interlocks`, with the same
parameters and defaults: watchdog, pressure limit, implausible sensors, valve dwell), so a
study meets in simulation the rules the rig applies. A watchdog trip is logged and counted
on ``/diagnostics``. Diagnostics are stamped with the plant's own time (simulated
in lockstep), so a lockstep graph has one clock.
"""

from __future__ import annotations

import threading
import time
from dataclasses import replace

import numpy as np
from geometry_msgs.msg import Point, PoseStamped
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_msgs.msg import AirUse, MuscleSensors, StructureState, ValveCommand
from tensegrity_msgs.msg import ValveState as ValveStateMsg
from tensegrity_pneumatics.force_table import DEFAULT_TABLE_FILE, ForceTable
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.nodes.structure_state import (
    StructureStateBuilder,
    top_plate_pose_message,
)
from tensegrity_pneumatics.parameters import load_parameters
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig, plant_config_from_file
from tensegrity_pneumatics.sensor_model import SensorModel
from tensegrity_tools.fields import time_ns
from tensegrity_tools.node_main import run_node
from tensegrity_tools.rig.command_window import DEFAULT_WINDOW, CommandWindow
from tensegrity_tools.rig.interlocks import Interlocks
from tensegrity_tools.rig.limits import COMMAND_LATENCY, SAMPLE_RATE
from tensegrity_tools.rig.valve_command import parse_valve_command
from tensegrity_tools.rig.valve_safety import ValveState
from tensegrity_tools.ros_commanders import CommanderWatch
from tensegrity_tools.ros_diagnostics import OK, WARN, DiagnosticsReporter
from tensegrity_tools.ros_interlocks import INTERLOCK_PARAMETERS, interlock_settings
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters
from tensegrity_tools.ros_rig_messages import sensors_message, valve_state_message

#: Wall time after which lockstep republishes the pending sample if a subscriber joined [s].
LOCKSTEP_REPUBLISH_S = 1.0
#: ... and after which it republishes it anyway (a subscriber replaced by a restart) [s].
LOCKSTEP_RESEND_S = 5.0
#: Wall time after which lockstep republishes /clock while a sample is unanswered [s].
LOCKSTEP_CLOCK_REPUBLISH_S = 0.1
#: Wall time lockstep waits once start_subscribers are seen, before the first sample [s].
LOCKSTEP_START_SETTLE_S = 0.5
#: Lockstep timer: the start, and re-sending an unanswered sample (an answer advances at once) [s].
LOCKSTEP_TICK_S = 0.01
MARKER_PERIOD_S = 0.1


PARAMETERS = {
    'structure_file': ParameterSpec(
        'rig.yaml',
        'rig structure (form-finding YAML): a path or a packaged structure',
        read_only=True,
    ),
    'pneumatics_file': ParameterSpec(
        '', "pneumatic parameters YAML ('' = Table 6.2)", read_only=True
    ),
    'plant_file': ParameterSpec(
        '',
        "plant parameter file, e.g. fitted by tensegrity-twin --fit ('' = Table 6.2, 6.3)",
        read_only=True,
    ),
    'table_file': ParameterSpec('', "force table CSV ('' = the packaged one)", read_only=True),
    'sample_rate': ParameterSpec(SAMPLE_RATE, 'sample rate', 'Hz', read_only=True),
    'mode': ParameterSpec('realtime', 'realtime | lockstep', read_only=True),
    'command_latency': ParameterSpec(
        COMMAND_LATENCY,
        'lockstep: a command reaches the valves this long after the sample it answers (the '
        "default graph's, measured; realtime uses each command's own arrival)",
        's',
        (0.0, 1.0),
        read_only=True,
    ),
    **INTERLOCK_PARAMETERS,  # realtime: the watchdog in wall time; lockstep: in simulated time
    'noise_voltage': ParameterSpec(0.0, 'sensor noise, standard deviation', 'V', read_only=True),
    'seed': ParameterSpec(0, 'noise seed', read_only=True),
    'dt': ParameterSpec(PlantConfig.dt, 'integration step', 's', read_only=True),
    'friction_coulomb': ParameterSpec(
        0.0,
        "joint friction along each muscle's travel, Coulomb (0: off; plant.py)",
        'N',
        (0.0, 200.0),
        read_only=True,
    ),
    'friction_viscous': ParameterSpec(
        0.0, 'its viscous part (0: off)', 'N s/m', (0.0, 1.0e4), read_only=True
    ),
    'command_window': ParameterSpec(
        DEFAULT_WINDOW,
        'a command is applied only if it answers one of this many newest samples',
        '',
        (1, 100),
        read_only=True,
    ),
    'start_subscribers': ParameterSpec(
        0, 'lockstep: first sample once muscle/sensors has this many subscribers', read_only=True
    ),
    'start_on_trigger': ParameterSpec(
        False,
        'lockstep: the first sample also waits for a call of plant/start (std_srvs/Trigger), '
        'e.g. once a recorder records every topic of the run',
        read_only=True,
    ),
    'clock_offset': ParameterSpec(
        0.0,
        'realtime: stamp the samples this far from the node clock, as a rig PC whose clock '
        'is off would (tests of the rules that must not need one clock)',
        's',
        (-10.0, 10.0),
        read_only=True,
    ),
    'structure_state_rate': ParameterSpec(
        25.0,
        'plant/structure_state messages per second of samples (0: none)',
        'Hz',
        (0.0, 1000.0),
        read_only=True,
    ),
    'leak_after': ParameterSpec(
        0.0,
        "the plant file's leak_areas open this long after the first sample (a fault that "
        'starts mid-run, for the twin node)',
        's',
        (0.0, 1.0e6),
        read_only=True,
    ),
    'friction_step_time': ParameterSpec(
        0.0,
        'friction_coulomb steps to friction_step_value at this simulated time (0: never): a '
        'rig that changes mid-run, for the adaptive dead band',
        's',
        (0.0, 1.0e6),
        read_only=True,
    ),
    'friction_step_value': ParameterSpec(
        0.0, 'the joint friction from friction_step_time on', 'N', (0.0, 200.0), read_only=True
    ),
    'stop_at': ParameterSpec(
        0.0,
        'lockstep: the last sample is the one at this simulated time (0: run on)',
        's',
        (0.0, 1.0e6),
        read_only=True,
    ),
    'max_speed': ParameterSpec(
        0.0,
        'lockstep: at most this many times real time (0: as fast as the answers come), so '
        'that a recorder keeps up',
        '',
        (0.0, 1.0e3),
        read_only=True,
    ),
}


class PlantNode(Node):
    """The simulated rig."""

    def __init__(self):
        super().__init__('plant')
        v = declare_parameters(self, PARAMETERS)
        self._take_run_options(v)
        self.plant = self._build_plant(v)
        self.leak = self.plant.leak.copy()  # the fault, opened at leak_after
        self.leak_after = v['leak_after']
        self.friction_step = (v['friction_step_time'], v['friction_step_value'])
        if self.leak_after > 0:
            self.plant.leak[:] = 0.0
        # Load (or compile) the integrator now, not in the first sample period.
        self.plant.advance(np.zeros(self.plant.num_muscles, dtype=int), 0.0)
        self.plant.reset()
        self.sensors = SensorModel(self.plant.num_muscles, v['noise_voltage'], v['seed'])
        pp = self.plant.cfg.pneumatics
        self.interlocks = Interlocks(
            self.plant.num_muscles,
            interlock_settings(v, pp.supply_pressure - pp.atmospheric_pressure),
        )
        self.window = CommandWindow(v['command_window'])
        self._reset_loop_state()
        self._create_entities()
        self.diagnostics.set('plant', OK, f'{self.mode}, {self.plant.num_muscles} muscles')
        self.get_logger().info(
            f"simulated rig ({v['structure_file']}), {self.mode} at {self.rate:g} Hz"
        )

    def _take_run_options(self, v: dict) -> None:
        """The run's mode and pacing options, each checked against the mode it needs."""
        self.rate, self.mode = v['sample_rate'], v['mode']
        self.start_subscribers = v['start_subscribers']
        if self.mode not in ('realtime', 'lockstep'):
            raise ValueError(f"mode must be 'realtime' or 'lockstep', got {self.mode!r}")
        if not (self.rate > 0 and 0 < v['dt'] < 1.0 / self.rate):
            raise ValueError('need sample_rate > 0 and 0 < dt < sample period')
        if self.start_subscribers < 0:
            raise ValueError(f'start_subscribers must be >= 0, got {self.start_subscribers}')
        self.stop_ns = int(round(v['stop_at'] * 1e9))
        self.clock_offset_ns = int(round(v['clock_offset'] * 1e9))
        self.start_on_trigger = v['start_on_trigger']
        self.max_speed = v['max_speed']
        rate = v['structure_state_rate']
        # Every n-th sample (0: none): at most one a sample.
        self.structure_every = max(1, round(self.rate / rate)) if rate > 0 else 0
        lockstep_only = {
            'stop_at': (self.stop_ns, 'a real-time run ends when stopped'),
            'start_on_trigger': (self.start_on_trigger, 'a real-time run runs at once'),
            'max_speed': (self.max_speed, 'a real-time run runs at 1'),
        }
        for name, (value, why) in lockstep_only.items():
            if value and self.mode != 'lockstep':
                raise ValueError(f'{name} needs mode lockstep ({why})')
        if self.clock_offset_ns and self.mode != 'realtime':
            raise ValueError('clock_offset needs mode realtime (lockstep has its own clock)')
        self.period = 1.0 / self.rate
        self.command_latency = v['command_latency']
        if self.command_latency > self.period:
            raise ValueError(
                f'command_latency must be at most the sample period ({self.period:g} s), got '
                f'{self.command_latency:g}'
            )

    @staticmethod
    def _build_plant(v: dict) -> Plant:
        """The simulated rig from the structure, pneumatics (or fitted plant) and table files."""
        table = ForceTable.from_csv(v['table_file'] or DEFAULT_TABLE_FILE)
        if v['plant_file']:  # a fitted model (tensegrity-twin --fit)
            if v['pneumatics_file']:
                raise ValueError('give plant_file or pneumatics_file, not both')
            cfg = plant_config_from_file(v['plant_file'], dt=v['dt'], table=table)
        else:
            pneumatics = load_parameters(v['pneumatics_file'] or None)
            cfg = PlantConfig(dt=v['dt'], pneumatics=pneumatics, table=table)
        if v['friction_coulomb'] or v['friction_viscous']:
            cfg = replace(
                cfg,
                friction_coulomb=v['friction_coulomb'],
                friction_viscous=v['friction_viscous'],
            )
        return Plant(Structure.load(resolve_structure(v['structure_file'])), cfg)

    def _reset_loop_state(self) -> None:
        """The loop's state before the first sample: no command yet (the watchdog holds)."""
        self.stopped = False
        self.tripped = False
        # wall time and simulated time of the first sample (max_speed paces from them)
        self.run_wall0, self.run_sim0 = None, 0
        self.triggered = False
        self.started = self.mode != 'lockstep' or (
            self.start_subscribers == 0 and not self.start_on_trigger
        )
        n = self.plant.num_muscles
        self.sample_pressure = np.zeros(n)  # of the last sample published
        self.sample_status = np.zeros(2 * n, dtype=np.uint8)
        self.lock = threading.Lock()
        self.command: np.ndarray | None = None  # none yet: the watchdog holds
        self.command_time = -np.inf
        self.answered: int | None = None
        self.sample_wall = 0.0  # when the newest sample went out (monotonic) [s]
        self.held = ValveState.closed(n, 'start')  # its own write: the command in force
        self.written_late: tuple[ValveState, float] | None = None  # its answer, and when
        self.command_stamp = Time().to_msg()
        self.last_stamp = Time().to_msg()
        self.pending: MuscleSensors | None = None
        self.samples_published = 0
        self.sim_ns = 0
        self.pending_wall, self.clock_repeats = 0.0, 0
        self.pending_subscribers = 0
        self.subscribed_at: float | None = None

    def _create_entities(self) -> None:
        """Publishers, the command subscription, the services and the mode's timers."""
        self.diagnostics = DiagnosticsReporter(self, now=self._now)
        self.commanders = CommanderWatch(self, self.diagnostics)
        self.sensor_pub = loop_publisher(self, MuscleSensors, 'muscle/sensors', 100)
        self.state_pub = loop_publisher(self, ValveStateMsg, 'valve/state', 100)
        self.marker_pub = self.create_publisher(MarkerArray, 'plant/markers', 1)
        self.statics = ActuatedStatics(self.plant)  # the top plate (kinematics' definition)
        self.pose_pub = loop_publisher(self, PoseStamped, 'plant/top_pose', 10)
        self.structure_pub = loop_publisher(self, StructureState, 'plant/structure_state', 10)
        self.air_pub = loop_publisher(self, AirUse, 'plant/air', 10)
        self.structure_builder = StructureStateBuilder(self.plant.structure)
        self.command_sub = loop_subscription(
            self, ValveCommand, 'valve/command', self.command_callback, 100
        )
        if self.mode == 'lockstep':
            self.clock_pub = loop_publisher(self, Clock, '/clock', 10)
            self.create_service(Trigger, 'plant/start', self.start_callback)
            self.create_timer(LOCKSTEP_TICK_S, self.lockstep_callback)
        else:
            self.create_timer(self.period, self.realtime_callback)
        self.create_timer(MARKER_PERIOD_S, self.markers_callback)

    # --- commands -------------------------------------------------------------------------
    def command_callback(self, msg: ValveCommand) -> None:
        try:
            u = parse_valve_command(msg.command, self.plant.num_muscles)
        except ValueError:
            self.diagnostics.count('plant', 'invalid_commands')
            self.diagnostics.set('plant', WARN, f'invalid command {list(msg.command)} rejected')
            self.get_logger().error(
                f'invalid valve command {list(msg.command)}: rejected', throttle_duration_sec=1.0
            )
            return
        stamp = time_ns(msg.header.stamp)
        with self.lock:
            if not self.window.accepts(stamp, u):  # answers none of the last samples
                self.diagnostics.count('plant', 'dropped_commands')
                self.get_logger().warn(
                    f'command stamped {stamp * 1e-9:.3f} s answers none of the last samples: '
                    'dropped',
                    throttle_duration_sec=1.0,
                )
                return
            self.command = u
            self.command_time = time.monotonic()
            self.command_stamp = msg.header.stamp
            self.answered = stamp
        if self.mode == 'lockstep':
            if self.pending is not None and stamp == self.pending_stamp:
                self.lockstep_callback()  # the answer: advance now, not at the next tick
        elif stamp == time_ns(self.last_stamp) and self.written_late is None:
            # the answer to the newest sample: written now, as the DAQ writes on arrival
            offset = self.command_time - self.sample_wall
            state = self._write(u, 0.0, self.command_time, per_sample=False, offset=offset)
            self.written_late = (state, offset)

    def start_callback(
        self, request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        """plant/start: the lockstep run may start (once its subscribers are there too)."""
        if self.stopped:  # the run is over: a call starts nothing
            response.success = False
            response.message = f'the run is over (stopped at stop_at = {self.stop_ns * 1e-9:g} s)'
        else:
            self.triggered = True
            response.success = True
            response.message = 'running' if self.started else 'starting once the subscribers match'
        self.get_logger().info(f'plant/start called: {response.message}')
        return response

    # --- sampling ---------------------------------------------------------------------------
    def _sample(self, stamp) -> MuscleSensors:
        """The sensors now, after the rig's plausibility interlocks (as the DAQ does)."""
        volts, pressure, displacement, status = self.sensors.measure(
            self.plant.gauge_pressure(), self.plant.displacement()
        )
        status = self.interlocks.sensor_status(displacement, status)
        self.sample_pressure, self.sample_status = pressure, status
        return sensors_message(stamp, pressure, displacement, volts, status)

    def _now(self):
        """The plant's time: simulated in lockstep, else the node's clock (+ clock_offset)."""
        if self.mode == 'lockstep':
            return Time(nanoseconds=self.sim_ns).to_msg()
        return Time(nanoseconds=self.get_clock().now().nanoseconds + self.clock_offset_ns).to_msg()

    def _write(
        self,
        command: np.ndarray | None,
        age: float,
        now: float,
        per_sample: bool,
        offset: float = 0.0,
    ) -> ValveState:
        """The valves ``command`` (``age`` [s] old) gets through the DAQ's interlocks, with
        the newest sample's pressures and channel status, written ``offset`` [s] after that
        sample (``now`` [s] times the dwell) and published on valve/state; ``per_sample``:
        the sample's own write, at which the plausibility check counts. A watchdog trip is
        reported once.
        """
        hold = 'conflict' if self.commanders.conflict else ''
        state = self.interlocks.outputs(
            command, age, self.sample_pressure, self.sample_status, now, hold
        )
        if per_sample:
            self.interlocks.written(state, self.sample_pressure)
        self._report_watchdog(state, command)
        with self.lock:
            command_stamp = self.command_stamp
        requested = np.zeros(self.plant.num_muscles, dtype=int) if command is None else command
        written = Time(nanoseconds=time_ns(self.last_stamp) + int(round(offset * 1e9))).to_msg()
        self.state_pub.publish(
            valve_state_message(
                self.last_stamp, _valves(state), requested, command_stamp, state.reasons,
                self.window.dropped, written,
            )
        )  # fmt: skip
        return state

    def _report_watchdog(self, state: ValveState, command: np.ndarray | None) -> None:
        stale = 'watchdog' in state.reasons
        if stale and command is not None and command.any() and not self.tripped:
            self.tripped = True
            n = self.diagnostics.count('plant', 'watchdog_trips')
            self.diagnostics.set('plant', WARN, 'watchdog: no fresh command, valves held')
            self.get_logger().warn(
                f'no command for {self.interlocks.settings.watchdog:g} s: all valves held [{n}]',
                throttle_duration_sec=1.0,
            )
        elif self.tripped and not stale:
            self.tripped = False
            self.diagnostics.set('plant', OK, f'{self.mode}: commands again')

    def _step_friction(self) -> None:
        at, value = self.friction_step
        if 0 < at <= self.plant.time:
            self.friction_step = (0.0, value)
            self.plant.change(friction_coulomb=value)
            text = f'rig changed: joint friction {value:g} N from {self.plant.time:.2f} s'
            self.get_logger().warn(text)
            self.diagnostics.set('plant', WARN, text)

    def _open_leak(self) -> None:
        if self.leak_after > 0 and self.plant.time >= self.leak_after and self.leak.any():
            self.plant.leak[:] = self.leak
            self.leak_after = 0.0
            text = f'fault injected: leak opened at {self.plant.time:.2f} s: {self.leak.tolist()}'
            self.get_logger().warn(text)
            self.diagnostics.set('plant', WARN, text)

    def realtime_callback(self) -> None:
        """The period that ends now (the newest sample's own write, then its answer from
        its arrival on), then the next sample and its own write: the command in force,
        checked against the new sensors.
        """
        self._open_leak()
        self._step_friction()
        self._advance_sample()
        now = self.get_clock().now().nanoseconds + self.clock_offset_ns
        self._publish_sample(Time(nanoseconds=now).to_msg())
        self.sample_wall = time.monotonic()
        with self.lock:
            command, age = self.command, self.sample_wall - self.command_time
        self.held = self._write(command, age, self.sample_wall, per_sample=True)
        self.written_late = None

    def _publish_sample(self, stamp) -> MuscleSensors:
        msg = self._sample(stamp)
        with self.lock:
            self.window.sampled(time_ns(stamp))
        self.sensor_pub.publish(msg)
        self.pose_pub.publish(self._top_pose(stamp))
        self.air_pub.publish(self._air(stamp))
        self.samples_published += 1
        if self.structure_every and self.samples_published % self.structure_every == 0:
            self.structure_pub.publish(self._structure_state(stamp))
        self.last_stamp = stamp
        return msg

    def _structure_state(self, stamp) -> StructureState:
        """The simulated structure at this sample: its nodes, every member's force at its
        lengths and pressures, its muscles (nothing measured: no displacement error).
        """
        p = self.plant
        gauge = p.gauge_pressure()
        _, _, tension, _, _ = p.model.members(p.X, gauge)
        return self.structure_builder.build(
            stamp,
            p.X,
            tension,
            gauge,
            tension[p.muscle_members],
            p.displacement(),
            np.full(p.num_muscles, np.nan),
            True,  # not judged: a moving structure has no static stability verdict
            top_plate_pose_message(self.statics, p.X),
        )

    def _air(self, stamp) -> AirUse:
        """The air through the valves since the start, as this sample finds it."""
        p = self.plant
        msg = AirUse(supplied=p.air_io[:, 0].tolist(), discharged=p.air_io[:, 1].tolist())
        msg.header.stamp = stamp
        msg.supplied_total, msg.discharged_total = p.supplied_air, p.discharged_air
        return msg

    def _top_pose(self, stamp) -> PoseStamped:
        """The top plate at this sample (:func:`top_plate_pose_message`), frame ``world``."""
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = stamp, 'world'
        msg.pose = top_plate_pose_message(self.statics, self.plant.X)
        return msg

    def _advance_sample(self) -> None:
        """One sample period: the sample's own write until its answer was written (if it
        was), then the answer.
        """
        late, switch = self.written_late or (self.held, 0.0)
        self.plant.advance_switching(_valves(self.held), _valves(late), switch, self.period)

    def lockstep_callback(self) -> None:
        if self.stopped:
            return
        if not self.started:
            if not self._start_matched():
                self.subscribed_at = None
                return
            # Seen from here is not yet matched over there (DDS matches each end on its
            # own): a little longer, so that the first sample reaches every subscriber.
            if self.subscribed_at is None:
                self.subscribed_at = time.monotonic()
            if time.monotonic() - self.subscribed_at < LOCKSTEP_START_SETTLE_S:
                return
            self.started = True
            trigger = ', plant/start called' if self.start_on_trigger else ''
            self.get_logger().info(
                f'{self.start_subscribers} subscriber(s) and a commander{trigger}: starting'
            )
        if self.pending is None:
            if self._ahead_of_max_speed():
                return  # the next tick publishes it
            self._publish_clock()  # first: a demand generator sends ahead of the clock
            self.pending_stamp = self.sim_ns
            self.pending_wall, self.clock_repeats = time.monotonic(), 0
            self.pending_subscribers = self.sensor_pub.get_subscription_count()
            self.pending = self._publish_sample(Time(nanoseconds=self.sim_ns).to_msg())
            with self.lock:
                command = self.command
            self.held = self._write(command, 0.0, self.sim_ns * 1e-9, per_sample=True)
            return
        with self.lock:
            answered = self.answered == self.pending_stamp
            command = self.command
        if not answered:
            waited = time.monotonic() - self.pending_wall
            if waited > LOCKSTEP_CLOCK_REPUBLISH_S * (self.clock_repeats + 1):
                self.clock_repeats += 1
                self._publish_clock()  # a demand generator that joined late missed it
            joined = self.sensor_pub.get_subscription_count() != self.pending_subscribers
            if (joined and waited > LOCKSTEP_REPUBLISH_S) or waited > LOCKSTEP_RESEND_S:
                # someone joined late (or a subscriber restarted): a sample again, the same
                self.sensor_pub.publish(self.pending)
                self.pending_wall, self.clock_repeats = time.monotonic(), 0
                self.pending_subscribers = self.sensor_pub.get_subscription_count()
            return
        late = self.command_latency  # the answer: fresh, written this long after the sample
        state = self._write(command, 0.0, self.sim_ns * 1e-9 + late, per_sample=False, offset=late)
        self.written_late = (state, late)
        self._open_leak()
        self._step_friction()
        self._advance_sample()
        self.written_late = None
        if self.stop_ns and self.pending_stamp >= self.stop_ns:
            self._stop()
            return
        self.sim_ns += int(round(self.period * 1e9))
        self.pending = None
        self.lockstep_callback()

    def _ahead_of_max_speed(self) -> bool:
        """Lockstep with ``max_speed``: the next sample is due later in wall time."""
        now = time.monotonic()
        if self.run_wall0 is None:
            self.run_wall0, self.run_sim0 = now, self.sim_ns
        if not self.max_speed:
            return False
        due = self.run_wall0 + (self.sim_ns - self.run_sim0) * 1e-9 / self.max_speed
        return now < due

    def _start_matched(self) -> bool:
        """Lockstep may start: ``start_subscribers`` on the samples, a commander to answer,
        and plant/start called if ``start_on_trigger``.
        """
        if self.start_on_trigger and not self.triggered:
            return False
        subscribers = self.sensor_pub.get_subscription_count()
        return subscribers >= self.start_subscribers and self.command_sub.get_publisher_count() > 0

    def _stop(self) -> None:
        """The run's end (``stop_at``): no more samples; the node stays up, valves held."""
        self.stopped = True
        n = self.pending_stamp // int(round(self.period * 1e9)) + 1
        text = f'stopped at {self.pending_stamp * 1e-9:.3f} s (stop_at) after {n} samples'
        self.get_logger().info(text)
        self.diagnostics.set('plant', OK, text)

    def _publish_clock(self) -> None:
        self.clock_pub.publish(Clock(clock=Time(nanoseconds=self.sim_ns).to_msg()))

    def markers_callback(self) -> None:
        p = self.plant
        m = Marker(type=Marker.LINE_LIST, action=Marker.ADD, ns='plant', id=0)
        m.header.frame_id = 'world'
        m.header.stamp = self.get_clock().now().to_msg()
        m.scale.x = 0.006
        m.pose.orientation.w = 1.0
        m.color.g, m.color.a = 0.8, 1.0
        for a, b in p.conn:
            for q in (a, b):
                m.points.append(Point(x=float(p.X[q, 0]), y=float(p.X[q, 1]), z=float(p.X[q, 2])))
        self.marker_pub.publish(MarkerArray(markers=[m]))


def _valves(state: ValveState) -> np.ndarray:
    """-1 / 0 / +1 per muscle: what ``state`` opens."""
    return state.supply.astype(np.int8) - state.discharge.astype(np.int8)


def main(args=None) -> int:
    return run_node(PlantNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
