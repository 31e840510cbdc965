"""The NI PCI-6251 through the official ``nidaqmx`` package (thesis 5.4, Table 5.5).

- **Sensors**: one analogue-input task, hardware-timed and continuous at the sample rate
  (a 10 s buffer), on 2a channels. :meth:`~NidaqmxBackend.read` takes everything queued,
  returns the newest sample with its index since the task start (the node stamps it with
  the task's start time plus index / rate, not with the time it was read) and counts the
  older ones as overrun. A read error (-200279: the buffer overflowed; a timeout) closes
  the valves in the node, which then calls :meth:`~NidaqmxBackend.restart`.
- **Valves**: one on-demand digital-output task, one channel per line, written every
  sample and when a command arrives (the node's write on arrival); never both valves of a
  muscle (refused here too, below the node's interlock). An optional ``heartbeat_line`` is
  toggled by every sample's write (not by a write on arrival: only the acquisition loop
  keeps it alive), for an external dead-man circuit that cuts the valve supply when the
  toggling stops (a hung or killed process). An optional
  ``hardware_watchdog`` [s] starts a DAQmx watchdog task that drives every valve line low
  if no write resets it in time: X-series boards and some cDAQ chassis have one, the
  M-series PCI-6251 does not (the board then refuses to start, it does not run unguarded
  against the user's wish).
- **Closing** writes every line low and closes each task even if one of those steps
  fails; if the lines cannot be written, the device is reset (its lines go to their
  power-up states: set them low once with ``tensegrity-daq-setup --power-up-low``).

The board file is checked (:mod:`tensegrity_daq.ni_board`) before any task is opened,
and against the channels the device reports. ``nidaqmx`` is imported only here (an
optional dependency, pinned in requirements/python.txt); it needs NI's driver at run time,
which this module reports clearly when missing.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any, Callable, Mapping

import numpy as np

from tensegrity_daq.backend import BackendError, DaqBackend
from tensegrity_daq.ni_board import BoardConfig, board_config, device_problems

__all__ = ['NidaqmxBackend', 'import_nidaqmx', 'list_devices']

#: Seconds of samples the AI buffer holds before -200279.
BUFFER_SECONDS = 10.0


def import_nidaqmx() -> ModuleType:
    """The ``nidaqmx`` package with the submodules used here, or a BackendError."""
    try:
        import nidaqmx
        import nidaqmx.constants
        import nidaqmx.errors
        import nidaqmx.stream_readers
        import nidaqmx.system
        import nidaqmx.system.watchdog
        import nidaqmx.types
    except ImportError as exc:
        raise BackendError(
            "the 'nidaqmx' package is not installed (pip install nidaqmx==1.7.0; "
            "NI-DAQmx driver needed)"
        ) from exc
    return nidaqmx


def list_devices() -> list[str]:
    """The driver's version, then one line per device: name, product, AI channels, DO lines."""
    ni = import_nidaqmx()
    try:
        system = ni.system.System.local()
        v = system.driver_version
        lines = [f'NI-DAQmx {v.major_version}.{v.minor_version}.{v.update_version}']
        for dev in system.devices:
            ai = dev.ai_physical_chans.channel_names
            do = dev.do_lines.channel_names
            lines.append(f'{dev.name}: {dev.product_type}, {len(ai)} AI, {len(do)} DO lines')
    except ni.errors.Error as exc:
        raise BackendError(f'NI-DAQmx: {exc}') from exc
    return lines if len(lines) > 1 else lines + ['no devices found']


class NidaqmxBackend(DaqBackend):
    """The rig's NI board (PCI-6251) through NI-DAQmx: AI task, DO task, optional watchdog."""

    def __init__(self, num_muscles: int, config: Mapping[str, Any]):
        try:
            self.cfg: BoardConfig = board_config(num_muscles, config)
        except ValueError as exc:
            raise BackendError(f'board file: {exc}') from exc
        self.num_muscles = num_muscles
        self._ni = import_nidaqmx()
        self._ai_task = self._do_task = self._watchdog = self._reader = None
        self._buffer = np.empty((len(self.cfg.ai), 1))
        self._read = 0  # samples per channel read since the AI task started
        self._beat = False

    # --- set-up -------------------------------------------------------------------------
    def _call(self, what: str, fn: Callable[[], Any]) -> Any:
        """``fn()``, with any NI-DAQmx error turned into a BackendError naming ``what``."""
        try:
            return fn()
        except self._ni.errors.DaqNotFoundError as exc:
            raise BackendError(f'NI-DAQmx driver not available: {exc}') from exc
        except self._ni.errors.Error as exc:  # the package's base (its text has the code)
            raise BackendError(f'NI-DAQmx {what}: {exc}') from exc

    def check_device(self) -> None:
        """Refuse a board file that names a device or channel the driver does not report."""
        system = self._call('system', self._ni.system.System.local)
        devices = {d.name: d for d in self._call('devices', lambda: list(system.devices))}
        dev = devices.get(self.cfg.device)
        ai = self._call('AI channels', lambda: dev.ai_physical_chans.channel_names) if dev else []
        do = self._call('DO lines', lambda: dev.do_lines.channel_names) if dev else []
        problems = device_problems(self.cfg, devices, ai, do)
        if problems:
            raise BackendError('board file does not match the device: ' + '; '.join(problems))

    def store_power_up_low(self) -> list[str]:
        """Store in the device a low power-up state for every output line; the lines."""
        self.check_device()
        ni = self._ni
        low = ni.constants.PowerUpStates.LOW
        states = [ni.types.DOPowerUpState(line, low) for line in self.cfg.outputs]
        system = self._call('system', ni.system.System.local)
        self._call(
            'power-up states',
            lambda: system.set_digital_power_up_states(self.cfg.device, states),
        )
        return list(self.cfg.outputs)

    def start(self, sample_rate: float) -> None:
        """Check the board file, then open the DO task (all low), the watchdog and the AI task."""
        self.check_device()
        try:
            self._open_outputs()
            self._open_inputs(sample_rate)
        except BackendError:
            self._close_quietly()
            raise

    def _open_outputs(self) -> None:
        ni = self._ni
        self._do_task = self._call('DO task', lambda: ni.Task('tensegrity_valves'))
        for line in self.cfg.outputs:
            self._call(
                f'DO line {line}',
                lambda line=line: self._do_task.do_channels.add_do_chan(
                    line, line_grouping=ni.constants.LineGrouping.CHAN_PER_LINE
                ),
            )
        self._call('DO start', self._do_task.start)
        self._write_lines([False] * len(self.cfg.outputs))
        if self.cfg.watchdog_timeout > 0:
            self._open_watchdog()

    def _open_watchdog(self) -> None:
        ni = self._ni
        self._watchdog = self._call(
            'watchdog task (not on M-series boards such as the PCI-6251; '
            'set hardware_watchdog: 0 there)',
            lambda: ni.system.watchdog.WatchdogTask(
                self.cfg.device, 'tensegrity_watchdog', self.cfg.watchdog_timeout
            ),
        )
        low = ni.constants.Level.LOW
        states = [ni.types.DOExpirationState(line, low) for line in self.cfg.do]
        self._call('watchdog states', lambda: self._watchdog.cfg_watchdog_do_expir_states(states))
        self._call('watchdog start', self._watchdog.start)

    def _open_inputs(self, sample_rate: float) -> None:
        ni = self._ni
        self._ai_task = self._call('AI task', lambda: ni.Task('tensegrity_sensors'))
        terminal = getattr(ni.constants.TerminalConfiguration, self.cfg.terminal)
        for ch in self.cfg.ai:
            self._call(
                f'AI channel {ch}',
                lambda ch=ch: self._ai_task.ai_channels.add_ai_voltage_chan(
                    ch,
                    terminal_config=terminal,
                    min_val=-self.cfg.ai_range,
                    max_val=self.cfg.ai_range,
                ),
            )
        self._call(
            'sample clock',
            lambda: self._ai_task.timing.cfg_samp_clk_timing(
                sample_rate,
                sample_mode=ni.constants.AcquisitionType.CONTINUOUS,
                samps_per_chan=int(BUFFER_SECONDS * sample_rate),
            ),
        )
        self._reader = ni.stream_readers.AnalogMultiChannelReader(self._ai_task.in_stream)
        self._read = 0
        self._call('AI start', self._ai_task.start)

    # --- the loop -----------------------------------------------------------------------
    def read(self, timeout: float) -> tuple[np.ndarray, int, int | None]:
        """Everything queued; the newest sample, the skipped count, its index."""
        if self._ai_task is None:
            raise BackendError('read before start')
        queued = self._call('AI queue', lambda: self._ai_task.in_stream.avail_samp_per_chan)
        n = max(1, int(queued))
        if self._buffer.shape[1] != n:
            self._buffer = np.empty((len(self.cfg.ai), n))
        buf = self._buffer
        self._call(
            'read',
            lambda: self._reader.read_many_sample(
                buf, number_of_samples_per_channel=n, timeout=timeout
            ),
        )
        self._read += n
        return buf[:, -1].copy(), n - 1, self._read - 1

    def restart(self) -> None:
        """Stop and restart the AI task after a read error (the valves are closed)."""
        if self._ai_task is None:
            raise BackendError('restart before start')
        self._call('AI stop', self._ai_task.stop)
        self._read = 0
        self._call('AI restart', self._ai_task.start)

    def write(self, supply: np.ndarray, discharge: np.ndarray, beat: bool = True) -> None:
        """Write the 2a valve lines (supply, then discharge) through the on-demand DO task;
        with ``beat`` (the sample's own write) also toggle the heartbeat and reset the
        hardware watchdog, without (a command written on its arrival) hold the heartbeat
        line where it is: only the acquisition loop keeps the dead-man alive.
        """
        supply, discharge = np.asarray(supply, bool), np.asarray(discharge, bool)
        if np.any(supply & discharge):
            raise BackendError('refusing to open both valves of a muscle')
        values = [bool(x) for x in np.r_[supply, discharge]]
        if self.cfg.heartbeat:
            self._beat = self._beat != beat  # toggled by a beat only
            values.append(self._beat)
        self._write_lines(values)
        if beat and self._watchdog is not None:
            self._call('watchdog reset', self._watchdog.reset_timer)

    def _write_lines(self, values: list[bool]) -> None:
        if self._do_task is None:
            raise BackendError('write before start')
        self._call('write', lambda: self._do_task.write(values, auto_start=True))

    # --- closing ------------------------------------------------------------------------
    def close(self) -> None:
        """Every line low, each task closed even if a step fails; reset as a last resort.

        Raises
        ------
        BackendError
            Naming every step that failed (after all of them were tried).
        """
        errors = []
        if self._do_task is not None:
            try:
                self._write_lines([False] * len(self.cfg.outputs))
            except BackendError as exc:
                errors.append(str(exc))
                errors += self._reset_device()
        for name in ('_watchdog', '_ai_task', '_do_task'):
            task = getattr(self, name)
            setattr(self, name, None)
            if task is not None:
                try:
                    self._call(f'closing {name.strip("_")}', task.close)
                except BackendError as exc:
                    errors.append(str(exc))
        if errors:
            raise BackendError('; '.join(errors))

    def _reset_device(self) -> list[str]:
        """Reset the device (lines to their power-up states); the errors, if any."""
        try:
            self._call('reset', lambda: self._ni.system.Device(self.cfg.device).reset_device())
        except BackendError as exc:
            return [f'{exc} (the lines may still be as last written: cut the valve supply)']
        return ['lines reset to their power-up states instead']

    def _close_quietly(self) -> None:
        try:
            self.close()
        except BackendError:
            pass  # the set-up error is the one reported
