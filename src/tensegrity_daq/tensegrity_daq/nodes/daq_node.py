"""``daq``: the real rig's sensors and valves (thesis 5.2, 5.4, Table 5.5).

An acquisition thread blocks on the backend's hardware-timed sample (default 100 Hz),
converts the 8 voltages with the calibration, publishes ``muscle/sensors`` stamped with the
sample time, and writes the valves with the command in force after every interlock
(:mod:`tensegrity_tools.rig.interlocks`, the same as the simulated plant's): command
watchdog, over-pressure, sensor faults and implausible sensors, never both valves of a
muscle, two commanding publishers, manual mode, shutdown.

Valves are written on arrival (``write_on_arrival``, default on): a ``valve/command`` that
answers the newest sample is written the moment it arrives, through the same interlocks with
that sample's sensors, as the thesis's xPC target wrote its outputs in the sample it read
them; a command for an older sample (within the window) waits for the next sample's write.
Every sample also re-writes the command in force against its new sensors (an over-pressure
closes a supply valve at the sample that shows it). Every write is published on
``valve/state`` with the sample it answers and the time of the write; the per-sample rules
(the pressure-rise plausibility count) count at the sample's write only. The two writers
(the acquisition thread and the command callback) take one lock, and a command written on
arrival is dropped from that path if a newer sample was read meanwhile (that sample's write
has taken it). Only the sample's own write beats the board's heartbeat line or hardware
watchdog: a hung acquisition loop stops the dead-man even while commands still arrive.

Commands answer samples: a command whose stamp is not one of the last ``command_window``
sample stamps opens nothing (it is dropped and counted), so replayed, backlogged and
duplicated commands are harmless (:mod:`tensegrity_tools.rig.command_window`).

Any exception in the acquisition thread closes every valve, reports the reason on
``/diagnostics`` and in the log, and ends the node with exit code 3. In ``manual_mode``
the valves move only through the ``set_valves`` service (the rig's momentary switches,
thesis 5.4), in pulses of at most ``max_manual_pulse``.
"""

from __future__ import annotations

import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rclpy.node import Node
from rclpy.time import Time

from tensegrity_daq.backend import BackendError
from tensegrity_daq.backends import open_backend
from tensegrity_daq.sample_clock import task_start
from tensegrity_msgs.msg import MuscleSensors, ValveCommand
from tensegrity_msgs.msg import ValveState as ValveStateMsg
from tensegrity_msgs.srv import SetValves
from tensegrity_tools.fields import time_ns
from tensegrity_tools.node_main import request_exit, run_node
from tensegrity_tools.parameter_files import load_yaml
from tensegrity_tools.rig.command_window import DEFAULT_WINDOW, CommandWindow
from tensegrity_tools.rig.interlocks import Interlocks, channel_ok
from tensegrity_tools.rig.limits import SAMPLE_RATE, SUPPLY_PRESSURE
from tensegrity_tools.rig.sensor_calibration import Calibration
from tensegrity_tools.rig.valve_command import parse_valve_command, valve_command_problem
from tensegrity_tools.rig.valve_safety import ValveState
from tensegrity_tools.ros_commanders import CommanderWatch
from tensegrity_tools.ros_diagnostics import ERROR, OK, WARN, DiagnosticsReporter
from tensegrity_tools.ros_interlocks import INTERLOCK_PARAMETERS, interlock_settings
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters
from tensegrity_tools.ros_rig_messages import sensors_message, valve_state_message

#: Exit code of a node whose acquisition failed (0 signal, 1 callback, 2 configuration).
EXIT_ACQUISITION_FAULT = 3

PARAMETERS = {
    'backend': ParameterSpec(
        'fake', "board backend: 'nidaqmx' or 'fake' (tensegrity_daq.backends)", read_only=True
    ),
    'board_file': ParameterSpec('', 'device, AI channels, DO lines (YAML)', read_only=True),
    'calibration_file': ParameterSpec('', 'calibration YAML (required)', read_only=True),
    'sample_rate': ParameterSpec(SAMPLE_RATE, 'sample rate', 'Hz', (1.0, 5000.0), read_only=True),
    **INTERLOCK_PARAMETERS,
    'command_window': ParameterSpec(
        DEFAULT_WINDOW,
        'a command is applied only if it answers one of this many newest samples',
        '',
        (1, 100),
        read_only=True,
    ),
    'max_manual_pulse': ParameterSpec(
        2.0,
        'longest manual valve pulse (set_valves; duration 0 = this)',
        's',
        (0.01, 2.0),
        read_only=True,
    ),
    'supply_pressure': ParameterSpec(
        SUPPLY_PRESSURE, 'supply pressure, gauge (7 bar abs)', 'Pa', (1.0e4, 1.0e6), read_only=True
    ),
    'manual_mode': ParameterSpec(False, 'valves only through set_valves', read_only=True),
    'write_on_arrival': ParameterSpec(
        True,
        'write a command that answers the newest sample when it arrives (false: at the next '
        'sample, one period later)',
        read_only=True,
    ),
    'fake_state_file': ParameterSpec('', 'fake backend: voltages JSON', read_only=True),
    'fake_output_log': ParameterSpec('', 'fake backend: output log', read_only=True),
}


@dataclass(frozen=True)
class Sample:
    """The newest sample read: its stamp and what the interlocks check a command against."""

    stamp_ns: int
    stamp: object  # builtin_interfaces/Time
    pressure: np.ndarray  # gauge [Pa]
    status: np.ndarray  # channel status after the plausibility checks


class DaqNode(Node):
    """Owns the board: samples in, valves out."""

    def __init__(self):
        super().__init__('daq')
        v = declare_parameters(self, PARAMETERS)
        self.backend_name = v['backend']
        self.rate, self.manual = v['sample_rate'], v['manual_mode']
        self.write_on_arrival = v['write_on_arrival']
        self.max_pulse = v['max_manual_pulse']
        settings = interlock_settings(v, v['supply_pressure'])  # ValueError: refuse
        self.calibration = Calibration.load(v['calibration_file'])  # ValueError: refuse
        self.a = self.calibration.num_muscles
        self.interlocks = Interlocks(self.a, settings)
        board = load_yaml(Path(v['board_file']).read_text()) if v['board_file'] else {}
        board = dict(
            board or {}, fake_state_file=v['fake_state_file'], fake_output_log=v['fake_output_log']
        )
        try:
            self.backend = open_backend(self.backend_name, self.a, board)
        except BackendError as exc:
            raise ValueError(str(exc)) from exc

        self.lock = threading.Lock()  # the command in force, the window, the newest sample
        self.write_lock = threading.Lock()  # one writer at a time: a sample or a command
        self.newest: Sample | None = None
        self.window = CommandWindow(v['command_window'])
        self.command: np.ndarray | None = None
        self.command_time = 0.0
        self.command_stamp = Time().to_msg()
        self.manual_command = np.zeros(self.a, dtype=int)
        self.manual_until = 0.0
        self.stopping = threading.Event()
        self.state = ValveState.closed(self.a, 'start')

        self.diagnostics = DiagnosticsReporter(self)
        self.publisher = loop_publisher(self, MuscleSensors, 'muscle/sensors', 100)
        self.state_pub = loop_publisher(self, ValveStateMsg, 'valve/state', 100)
        loop_subscription(self, ValveCommand, 'valve/command', self.command_callback, 10)
        self.create_service(SetValves, 'set_valves', self.set_valves_callback)
        self.commanders = CommanderWatch(self, self.diagnostics)
        try:
            self.backend.start(self.rate)
        except BackendError as exc:
            self._close_backend()
            raise ValueError(f'cannot start the {self.backend_name} board: {exc}') from exc
        self.thread = threading.Thread(target=self.acquire, name='acquisition', daemon=True)
        self.thread.start()
        self.get_logger().info(
            f'{self.backend_name} backend at {self.rate:g} Hz, {self.a} muscles'
            f'{", MANUAL mode" if self.manual else ""}'
        )

    # --- ROS callbacks --------------------------------------------------------------------
    def command_callback(self, msg: ValveCommand) -> None:
        try:
            u = parse_valve_command(msg.command, self.a)
        except ValueError:
            self.diagnostics.count('valves', 'invalid_commands')
            self.get_logger().error(
                f'invalid valve command {list(msg.command)}: holding', throttle_duration_sec=1.0
            )
            u = None
        stamp_ns = time_ns(msg.header.stamp)
        with self.lock:
            if u is not None and not self.window.accepts(stamp_ns, u):
                dropped = self.window.dropped
            else:
                dropped = 0
                self.command = u
                self.command_time = time.monotonic()
                self.command_stamp = msg.header.stamp
            now_answered = self.newest is not None and self.newest.stamp_ns == stamp_ns
        if dropped:
            self.diagnostics.count('valves', 'dropped_commands')
            self.get_logger().warn(
                f'command stamped {stamp_ns * 1e-9:.3f} s answers none of the '
                f'last samples: dropped [{dropped}]',
                throttle_duration_sec=1.0,
            )
        elif now_answered and self.write_on_arrival and not self.manual:
            self._write_on_arrival(stamp_ns)

    def _write_on_arrival(self, stamp_ns: int) -> None:
        """Write the command that answers sample ``stamp_ns`` now, if that is still the
        newest sample (else the newer sample's write has taken it).
        """
        try:
            with self.write_lock:
                with self.lock:
                    sample = self.newest
                if sample is not None and sample.stamp_ns == stamp_ns:
                    self._write(sample, per_sample=False)
        except Exception as exc:  # noqa: BLE001 (every fault must close the valves)
            self._fatal(exc)

    def set_valves_callback(self, request: SetValves.Request, response: SetValves.Response):
        problem = valve_command_problem(request.command, self.a)
        if not self.manual:
            response.success, response.message = (
                False,
                'not in manual mode (parameter manual_mode)',
            )
        elif problem:
            response.success, response.message = False, problem
        elif not (np.isfinite(request.duration) and request.duration >= 0):
            response.success, response.message = False, 'duration must be >= 0 [s]'
        else:
            duration = min(request.duration or self.max_pulse, self.max_pulse)
            with self.lock:
                self.manual_command = np.asarray(request.command, dtype=int)
                self.manual_until = time.monotonic() + duration
            capped = duration < request.duration or request.duration == 0
            response.success = True
            response.message = f'ok, capped at {duration:g} s' if capped else 'ok'
        return response

    # --- acquisition thread ---------------------------------------------------------------
    def acquire(self) -> None:
        """The acquisition loop; any exception closes the valves and ends the node."""
        try:
            self._acquire_loop()
        except Exception as exc:  # noqa: BLE001 (every fault must close the valves)
            self._fatal(exc)

    def _acquire_loop(self) -> None:
        timeout = max(10.0 / self.rate, 0.1)
        period_ns = int(round(1e9 / self.rate))
        start_ns = None
        while not self.stopping.is_set():
            try:
                voltages, queued, index = self.backend.read(timeout)
            except BackendError as exc:
                self._fault(f'board: {exc}')
                self._restart(1.0 / self.rate)
                start_ns = None  # a restarted task counts from 0 again
                continue
            now_ns = self.get_clock().now().nanoseconds
            if index is None:
                stamp_ns = now_ns
            else:  # the sample's own time: the task start plus its index
                start_ns = task_start(start_ns, now_ns - index * period_ns, period_ns)
                stamp_ns = start_ns + index * period_ns
            if queued > 0:
                n = self.diagnostics.count('acquisition', 'overruns', queued)
                self.diagnostics.set('acquisition', WARN, f'{n} samples overrun (fell behind)')
            self._sample(voltages, stamp_ns)

    def _sample(self, voltages: np.ndarray, stamp_ns: int) -> None:
        pressure, displacement, status = self.calibration.convert(voltages)
        status = self.interlocks.sensor_status(displacement, status)
        sample = Sample(stamp_ns, Time(nanoseconds=stamp_ns).to_msg(), pressure, status)
        with self.lock:  # first: an answer may arrive as soon as the sample is out
            self.window.sampled(stamp_ns)
            self.newest = sample
        self.publisher.publish(
            sensors_message(sample.stamp, pressure, displacement, voltages, status)
        )
        self._report_sensors(status, voltages, channel_ok(status))
        with self.write_lock:
            self._write(sample, per_sample=True)

    def _report_sensors(self, status: np.ndarray, voltages: np.ndarray, ok: np.ndarray) -> None:
        if not ok.all():
            bad = np.flatnonzero(status).tolist()
            self.diagnostics.count('sensors', 'faulty_samples')
            implausible = self.interlocks.implausible
            extra = f'; pressure of muscle(s) {implausible} not rising' if implausible else ''
            self.diagnostics.set(
                'sensors',
                ERROR,
                f'channel(s) {bad} out of range: '
                f'{[round(float(voltages[i]), 3) for i in bad]} V{extra}',
            )
        elif self.diagnostics.level('sensors') != OK:
            self.diagnostics.set('sensors', OK, 'ok')

    def _write(self, sample: Sample, per_sample: bool) -> None:
        """Write the command in force through the interlocks, with ``sample``'s sensors
        (the caller holds ``write_lock``); ``per_sample``: this is the sample's own write,
        at which the per-sample rules count.
        """
        now = time.monotonic()
        with self.lock:
            if self.manual:
                manual_on = now <= self.manual_until
                command = self.manual_command if manual_on else np.zeros(self.a, int)
                age = 0.0
            else:
                command, age = self.command, now - self.command_time
            conflict = self.commanders.conflict
            hold = 'shutdown' if self.stopping.is_set() else ('conflict' if conflict else '')
            command_stamp, dropped = self.command_stamp, self.window.dropped
        state = self.interlocks.outputs(command, age, sample.pressure, sample.status, now, hold)
        try:
            self.backend.write(state.supply, state.discharge, beat=per_sample)
        except BackendError as exc:
            self._fault(f'valve write: {exc}')
            return
        written = Time(nanoseconds=self.get_clock().now().nanoseconds).to_msg()
        if per_sample:
            self.interlocks.written(state, sample.pressure)
        self._publish_state(state, command, command_stamp, dropped, sample.stamp, written)
        if state.reasons != self.state.reasons:
            self._report_valves(state, command)
        self.state = state

    def _publish_state(
        self, state: ValveState, command, command_stamp, dropped, stamp, written
    ) -> None:
        applied = state.supply.astype(np.int8) - state.discharge.astype(np.int8)
        requested = np.zeros(self.a) if command is None else command
        self.state_pub.publish(
            valve_state_message(
                stamp, applied, requested, command_stamp, state.reasons, dropped, written
            )
        )

    def _report_valves(self, state: ValveState, command) -> None:
        if 'watchdog' in state.reasons and command is not None:
            self.diagnostics.count('valves', 'watchdog_trips')
        if 'dwell' in state.reasons:
            self.diagnostics.count('valves', 'openings_delayed')
        faults = tuple(r for r in state.reasons if r != 'dwell')  # a dwell is no fault
        text = ', '.join(state.reasons) if state.reasons else 'ok'
        idle = faults == ('watchdog',) and command is None
        level = OK if not faults else (WARN if idle else ERROR)
        self.diagnostics.set('valves', level, f'valves: {text}')

    def _fault(self, text: str) -> None:
        """A board fault: the valves closed first, then the fault reported."""
        try:
            self.backend.write(np.zeros(self.a, bool), np.zeros(self.a, bool))
        except BackendError as exc:
            text += f'; closing the valves failed too: {exc}'
        n = self.diagnostics.count('acquisition', 'faults')
        self.diagnostics.set('acquisition', ERROR, text)
        self.get_logger().error(f'{text} [{n}]: valves closed', throttle_duration_sec=1.0)

    def _restart(self, pause: float) -> None:
        """Restart the board's sampling after a read error (valves already closed)."""
        self.stopping.wait(pause)  # a board failing at once must not spin the loop
        try:
            self.backend.restart()
        except BackendError as exc:
            self._fault(f'board restart: {exc}')
        else:
            self.diagnostics.count('acquisition', 'restarts')

    def _fatal(self, exc: Exception) -> None:
        """An unexpected fault in acquisition: valves closed, reported, the node ends."""
        text = f'acquisition stopped by {type(exc).__name__}: {exc}'
        try:
            self.backend.write(np.zeros(self.a, bool), np.zeros(self.a, bool))
        except Exception as again:  # noqa: BLE001 (report both)
            text += f'; closing the valves failed too: {again}'
        self.state = ValveState.closed(self.a, 'fault')
        self.stopping.set()  # from the command path too: the acquisition writes no more
        self.diagnostics.set('acquisition', ERROR, text)
        self.get_logger().fatal(f'{text}: all valves closed, stopping\n{traceback.format_exc()}')
        request_exit(EXIT_ACQUISITION_FAULT)

    def _close_backend(self) -> None:
        try:
            self.backend.close()
        except BackendError as exc:
            self.get_logger().error(f'closing the board: {exc}')

    def destroy_node(self) -> None:
        """Stop sampling and close every valve before going away."""
        self.stopping.set()
        if getattr(self, 'thread', None) is not None and self.thread.is_alive():
            self.thread.join(timeout=1.0)
        self._close_backend()
        super().destroy_node()


def main(args=None) -> int:
    return run_node(DaqNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
