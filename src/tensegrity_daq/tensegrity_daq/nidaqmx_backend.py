"""The NI PCI-6251 through the official ``nidaqmx`` package (thesis 5.4, Table 5.5).

One analogue-input task, hardware-timed and continuous at the sample rate, on 2a
channels (range +-10 V, referenced single-ended unless configured), read one sample per
channel per call; one digital-output task of 2a lines (one channel per line) written
each sample. Channel names come from the DAQ configuration file (config/daq.yaml)::

    device: Dev1
    ai_channels: [ai0, ai1, ai2, ai3, ai4, ai5, ai6, ai7]   # pressures 0..3, wires 0..3
    do_lines: [port0/line0, ..., port0/line7]              # supply 0..3, discharge 0..3
    ai_terminal: RSE                                        # RSE | NRSE | DIFF
    ai_range: 10.0                                          # +- volts

``nidaqmx`` is imported only here (an optional dependency); it needs NI's driver at run
time, which this module reports clearly when missing.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from tensegrity_daq.backend import BackendError, DaqBackend

__all__ = ['NidaqmxBackend']


class NidaqmxBackend(DaqBackend):
    """The rig's NI board (PCI-6251) through NI-DAQmx: AI task and DO task."""

    def __init__(self, num_muscles: int, config: Mapping[str, Any]):
        try:
            import nidaqmx
            from nidaqmx.constants import AcquisitionType, LineGrouping, TerminalConfiguration
        except ImportError as exc:
            raise BackendError(
                "the 'nidaqmx' package is not installed "
                "(pip install nidaqmx; NI-DAQmx driver needed)"
            ) from exc
        self._nidaqmx = nidaqmx
        self._acq = AcquisitionType
        self._lines = LineGrouping
        self._terminals = TerminalConfiguration
        self.num_muscles = num_muscles
        self.device = str(config.get('device', 'Dev1'))
        self.ai = [
            f'{self.device}/{c}'
            for c in config.get('ai_channels', [f'ai{i}' for i in range(2 * num_muscles)])
        ]
        self.do = [
            f'{self.device}/{c}'
            for c in config.get('do_lines', [f'port0/line{i}' for i in range(2 * num_muscles)])
        ]
        if len(self.ai) != 2 * num_muscles or len(self.do) != 2 * num_muscles:
            raise BackendError(
                f'need {2 * num_muscles} AI channels and DO lines, got '
                f'{len(self.ai)} and {len(self.do)}'
            )
        self.terminal = str(config.get('ai_terminal', 'RSE'))
        self.ai_range = float(config.get('ai_range', 10.0))
        self._ai_task = None
        self._do_task = None

    def start(self, sample_rate: float) -> None:
        """Create and start the hardware-timed AI task and the DO task."""
        nidaqmx = self._nidaqmx
        try:
            self._do_task = nidaqmx.Task('tensegrity_valves')
            for line in self.do:
                self._do_task.do_channels.add_do_chan(
                    line, line_grouping=self._lines.CHAN_PER_LINE
                )
            self._do_task.start()
            self.write(np.zeros(self.num_muscles, bool), np.zeros(self.num_muscles, bool))
            self._ai_task = nidaqmx.Task('tensegrity_sensors')
            terminal = getattr(self._terminals, self.terminal)
            for ch in self.ai:
                self._ai_task.ai_channels.add_ai_voltage_chan(
                    ch, terminal_config=terminal, min_val=-self.ai_range, max_val=self.ai_range
                )
            self._ai_task.timing.cfg_samp_clk_timing(
                sample_rate, sample_mode=self._acq.CONTINUOUS, samps_per_chan=int(10 * sample_rate)
            )
            self._ai_task.start()
        except nidaqmx.errors.DaqNotFoundError as exc:
            self.close()
            raise BackendError(f'NI-DAQmx driver not available: {exc}') from exc
        except nidaqmx.errors.Error as exc:  # the package's base class of its errors
            self.close()
            raise BackendError(f'NI-DAQmx: {exc}') from exc

    def read(self, timeout: float) -> tuple[np.ndarray, int]:
        """The next hardware-timed sample (see :meth:`DaqBackend.read`)."""
        try:
            data = self._ai_task.read(number_of_samples_per_channel=1, timeout=timeout)
            queued = int(self._ai_task.in_stream.avail_samp_per_chan)
        except self._nidaqmx.errors.DaqError as exc:
            raise BackendError(f'NI-DAQmx read: {exc}') from exc
        return np.asarray(data, dtype=float).reshape(-1), queued

    def write(self, supply: np.ndarray, discharge: np.ndarray) -> None:
        """Write the 2a digital lines (supply valves, then discharge valves)."""
        values = [bool(x) for x in np.r_[np.asarray(supply, bool), np.asarray(discharge, bool)]]
        try:
            self._do_task.write(values, auto_start=True)
        except self._nidaqmx.errors.DaqError as exc:
            raise BackendError(f'NI-DAQmx write: {exc}') from exc

    def close(self) -> None:
        """Write every line low and close the tasks."""
        if self._do_task is not None:
            try:
                self._do_task.write([False] * (2 * self.num_muscles), auto_start=True)
            finally:
                self._do_task.close()
                self._do_task = None
        # (the valve drive board closes the valves when the DO lines float low)
        if self._ai_task is not None:
            self._ai_task.close()
            self._ai_task = None
