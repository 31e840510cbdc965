"""``daq``: the real rig's sensors and valves (thesis 5.2, 5.4, Table 5.5).

An acquisition thread blocks on the backend's hardware-timed sample (default 100 Hz),
converts the 8 voltages with the calibration, publishes ``muscle/sensors`` stamped with the
sample time, and writes the valves with the last ``valve/command`` after every interlock
(:mod:`tensegrity_daq.valve_safety`): command watchdog, over-pressure, sensor faults,
never both valves of a muscle, two commanding publishers, manual mode, shutdown.
Faults and counters go to ``/diagnostics``. In ``manual_mode`` the valves move only
through the ``set_valves`` service (the rig's momentary switches, thesis 5.4).
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import yaml
from rclpy.node import Node

from tensegrity_daq.backend import BackendError
from tensegrity_daq.backends import open_backend
from tensegrity_daq.valve_safety import ValveState, valve_outputs
from tensegrity_msgs.msg import MuscleSensors, ValveCommand
from tensegrity_msgs.srv import SetValves
from tensegrity_tools.fields import float64_field, uint8_field
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_diagnostics import ERROR, OK, WARN, DiagnosticsReporter
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters
from tensegrity_tools.sensor_calibration import Calibration
from tensegrity_tools.valve_command import parse_valve_command, valve_command_problem

#: How often the executor checks for a second publisher on valve/command [s].
PUBLISHER_CHECK_PERIOD = 0.1


PARAMETERS = {
    'backend': ParameterSpec(
        'fake', "board backend: 'nidaqmx' or 'fake' (tensegrity_daq.backends)", read_only=True
    ),
    'board_file': ParameterSpec('', 'device, AI channels, DO lines (YAML)', read_only=True),
    'calibration_file': ParameterSpec('', 'calibration YAML (required)', read_only=True),
    'sample_rate': ParameterSpec(100.0, 'sample rate', 'Hz', read_only=True),
    'watchdog_timeout': ParameterSpec(
        0.05, 'no command for this long -> all valves closed', 's', read_only=True
    ),
    'pressure_limit': ParameterSpec(
        6.0e5, 'gauge pressure above which supply closes', 'Pa', read_only=True
    ),
    'manual_mode': ParameterSpec(False, 'valves only through set_valves', read_only=True),
    'fake_state_file': ParameterSpec('', 'fake backend: voltages JSON', read_only=True),
    'fake_output_log': ParameterSpec('', 'fake backend: output log', read_only=True),
}


class DaqNode(Node):
    """Owns the board: samples in, valves out."""

    def __init__(self):
        super().__init__('daq')
        v = declare_parameters(self, PARAMETERS)
        self.backend_name, board_file, calibration_file = (
            v['backend'],
            v['board_file'],
            v['calibration_file'],
        )
        self.rate, self.watchdog, self.pressure_limit = (
            v['sample_rate'],
            v['watchdog_timeout'],
            v['pressure_limit'],
        )
        self.manual, fake_state, fake_log = (
            v['manual_mode'],
            v['fake_state_file'],
            v['fake_output_log'],
        )
        if not (self.rate > 0 and self.watchdog > 0 and self.pressure_limit > 0):
            raise ValueError('sample_rate, watchdog_timeout and pressure_limit must be > 0')
        self.calibration = Calibration.load(calibration_file)  # ValueError: refuse to start
        self.a = self.calibration.num_muscles
        board = yaml.safe_load(Path(board_file).read_text()) if board_file else {}
        board = dict(board or {}, fake_state_file=fake_state, fake_output_log=fake_log)
        try:
            self.backend = open_backend(self.backend_name, self.a, board)
        except BackendError as exc:
            raise ValueError(str(exc)) from exc

        self.lock = threading.Lock()
        self.command: np.ndarray | None = None
        self.command_time = 0.0
        self.manual_command = np.zeros(self.a, dtype=int)
        self.manual_until = 0.0
        self.conflict = ''
        self.stopping = threading.Event()
        self.state = ValveState.closed(self.a, 'start')

        self.diagnostics = DiagnosticsReporter(self)
        self.publisher = loop_publisher(self, MuscleSensors, 'muscle/sensors', 100)
        loop_subscription(self, ValveCommand, 'valve/command', self.command_callback, 10)
        self.create_service(SetValves, 'set_valves', self.set_valves_callback)
        self.create_timer(PUBLISHER_CHECK_PERIOD, self.publishers_callback)
        try:
            self.backend.start(self.rate)
        except BackendError as exc:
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
        with self.lock:
            self.command = u
            self.command_time = time.monotonic()

    def publishers_callback(self) -> None:
        """Two publishers on valve/command (two controllers): all closed, name both."""
        infos = self.get_publishers_info_by_topic(self.resolve_topic_name('valve/command'))
        names = sorted({f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos})
        conflict = ', '.join(names) if len(infos) > 1 else ''
        if conflict != self.conflict:
            if conflict:
                self.get_logger().error(
                    f'{len(infos)} publishers on valve/command ({conflict}): '
                    'all valves closed until one is gone'
                )
                self.diagnostics.set('valves', ERROR, f'two commanders: {conflict}')
            else:
                self.get_logger().info('one publisher on valve/command again')
        with self.lock:
            self.conflict = conflict

    def set_valves_callback(self, request: SetValves.Request, response: SetValves.Response):
        problem = valve_command_problem(request.command, self.a)
        u = np.asarray(request.command, dtype=int)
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
            with self.lock:
                self.manual_command = u
                self.manual_until = (
                    (time.monotonic() + request.duration) if request.duration > 0 else float('inf')
                )
            response.success, response.message = True, 'ok'
        return response

    # --- acquisition thread ---------------------------------------------------------------
    def acquire(self) -> None:
        timeout = max(10.0 / self.rate, 0.1)
        while not self.stopping.is_set():
            try:
                voltages, queued = self.backend.read(timeout)
            except BackendError as exc:
                self._fault(f'board: {exc}')
                continue
            stamp = self.get_clock().now().to_msg()
            if queued > 0:
                n = self.diagnostics.count('acquisition', 'overruns', queued)
                self.diagnostics.set('acquisition', WARN, f'{n} samples overrun (fell behind)')
            pressure, displacement, status = self.calibration.convert(voltages)
            msg = MuscleSensors(
                pressure=float64_field(pressure),
                displacement=float64_field(displacement),
                voltage=float64_field(voltages),
                channel_status=uint8_field(status),
            )
            msg.header.stamp = stamp
            self.publisher.publish(msg)
            channel_ok = (status[: self.a] == 0) & (status[self.a :] == 0)
            if not channel_ok.all():
                bad = np.flatnonzero(status).tolist()
                self.diagnostics.count('sensors', 'faulty_samples')
                self.diagnostics.set(
                    'sensors',
                    ERROR,
                    f'channel(s) {bad} out of range: '
                    f'{[round(float(voltages[i]), 3) for i in bad]} V',
                )
            elif self.diagnostics.level('sensors') != OK:
                self.diagnostics.set('sensors', OK, 'ok')
            self._apply(pressure, channel_ok)

    def _apply(self, pressure: np.ndarray, channel_ok: np.ndarray) -> None:
        now = time.monotonic()
        with self.lock:
            if self.manual:
                command = (
                    self.manual_command if now <= self.manual_until else np.zeros(self.a, int)
                )
                age = 0.0
            else:
                command, age = self.command, now - self.command_time
            hold = 'shutdown' if self.stopping.is_set() else ('conflict' if self.conflict else '')
        state = valve_outputs(
            command, age, self.watchdog, pressure, self.pressure_limit, channel_ok, hold
        )
        try:
            self.backend.write(state.supply, state.discharge)
        except BackendError as exc:
            self._fault(f'valve write: {exc}')
            return
        if state.reasons != self.state.reasons:
            if 'watchdog' in state.reasons and command is not None:
                self.diagnostics.count('valves', 'watchdog_trips')
            text = ', '.join(state.reasons) if state.reasons else 'ok'
            level = (
                OK
                if not state.reasons
                else (WARN if state.reasons == ('watchdog',) and command is None else ERROR)
            )
            self.diagnostics.set('valves', level, f'valves: {text}')
        self.state = state

    def _fault(self, text: str) -> None:
        n = self.diagnostics.count('acquisition', 'faults')
        self.diagnostics.set('acquisition', ERROR, text)
        self.get_logger().error(f'{text} [{n}]: valves closed', throttle_duration_sec=1.0)
        try:
            self.backend.write(np.zeros(self.a, bool), np.zeros(self.a, bool))
        except BackendError:
            pass

    def destroy_node(self) -> None:
        """Stop sampling and close every valve before going away."""
        self.stopping.set()
        if getattr(self, 'thread', None) is not None and self.thread.is_alive():
            self.thread.join(timeout=1.0)
        try:
            self.backend.close()
        except BackendError as exc:
            self.get_logger().error(f'closing the board: {exc}')
        super().destroy_node()


def main(args=None) -> int:
    return run_node(DaqNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
