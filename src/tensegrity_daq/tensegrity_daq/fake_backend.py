"""A fake board for tests and dry runs: software-timed samples, outputs logged to a file.

Voltages come from a JSON state file that a test (or a person) may rewrite at any time:
``{"voltages": [...], "stall": false, "fail": false}``; ``stall`` makes ``read`` block
past its timeout (a hung board), ``fail`` raises a BackendError. Every change of the
digital outputs is appended to ``output_log`` as a JSON line
``{"t": monotonic time, "supply": [...], "discharge": [...]}``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from tensegrity_daq.backend import BackendError, DaqBackend

__all__ = ['FakeBackend']

#: Voltages of a resting rig: 2 bar gauge (2 V), wires at 5 V (mid-stroke).
_DEFAULT_PRESSURE_V = 2.0
_DEFAULT_WIRE_V = 5.0


class FakeBackend(DaqBackend):
    """A board in software: voltages from a JSON state file, outputs to a log."""

    @classmethod
    def from_config(cls, num_muscles: int, config: Mapping[str, Any]) -> 'FakeBackend':
        """The fake board with the board file's ``fake_state_file`` and ``fake_output_log``."""
        return cls(
            num_muscles,
            state_file=config.get('fake_state_file', ''),
            output_log=config.get('fake_output_log', ''),
        )

    def __init__(self, num_muscles: int, state_file: str = '', output_log: str = ''):
        self.num_muscles = num_muscles
        self.state_file = Path(state_file) if state_file else None
        self.output_log = Path(output_log) if output_log else None
        self._state_mtime = None
        self.voltages = np.r_[
            np.full(num_muscles, _DEFAULT_PRESSURE_V), np.full(num_muscles, _DEFAULT_WIRE_V)
        ]
        self.stall = False
        self.fail = False
        self.crash = ''
        self.index = -1
        self.period = 0.01
        self._next = None
        self.outputs = (np.zeros(num_muscles, bool), np.zeros(num_muscles, bool))
        self.writes = 0
        self.beats = 0  # writes that kept the heartbeat alive (the samples' own)

    def start(self, sample_rate: float) -> None:
        """Start the sample clock at ``sample_rate`` [Hz], outputs off."""
        self.period = 1.0 / sample_rate
        self.index = -1
        self._next = time.monotonic() + self.period
        self.write(np.zeros(self.num_muscles, bool), np.zeros(self.num_muscles, bool))

    def restart(self) -> None:
        """Restart the sample clock (index from 0 again), as a real task restart does."""
        self.index = -1
        self._next = time.monotonic() + self.period

    def _poll_state(self) -> None:
        if self.state_file is None or not self.state_file.exists():
            return
        mtime = os.stat(self.state_file).st_mtime_ns
        if mtime == self._state_mtime:
            return
        self._state_mtime = mtime
        try:
            state = json.loads(self.state_file.read_text())
        except (OSError, json.JSONDecodeError):
            return  # being rewritten: keep the last state
        if 'voltages' in state:
            self.voltages = np.asarray(state['voltages'], dtype=float)
        self.stall = bool(state.get('stall', False))
        self.fail = bool(state.get('fail', False))
        self.crash = str(state.get('crash', ''))

    def read(self, timeout: float) -> tuple[np.ndarray, int, int | None]:
        """The next sample on the software clock (see :meth:`DaqBackend.read`).

        State-file keys that inject faults: ``fail`` (a BackendError), ``stall`` (no
        sample), ``crash`` (a RuntimeError: a fault the node does not expect) and
        ``voltages`` of the wrong length (a malformed sample).
        """
        self._poll_state()
        if self.fail:
            raise BackendError('fake board failure (state file)')
        if self.crash:
            raise RuntimeError(f'fake board crash (state file): {self.crash}')
        now = time.monotonic()
        if self.stall:
            time.sleep(timeout)
            raise BackendError(f'no sample within {timeout:g} s (board stalled)')
        behind = 0
        if now > self._next + self.period:  # fell behind: samples queued up
            behind = int((now - self._next) / self.period)
            self._next += behind * self.period
        time.sleep(max(0.0, self._next - now))
        self._next += self.period
        self.index += behind + 1
        return self.voltages.copy(), behind, self.index

    def write(self, supply: np.ndarray, discharge: np.ndarray, beat: bool = True) -> None:
        """Set the outputs; refuses both valves of a muscle open; counts the beats."""
        supply = np.asarray(supply, bool)
        discharge = np.asarray(discharge, bool)
        if np.any(supply & discharge):
            raise BackendError('refusing to open both valves of a muscle')
        changed = not (
            np.array_equal(supply, self.outputs[0]) and np.array_equal(discharge, self.outputs[1])
        )
        self.outputs = (supply.copy(), discharge.copy())
        self.writes += 1
        self.beats += bool(beat)
        if changed or self.writes == 1:
            self._log()

    def _log(self) -> None:
        if self.output_log is None:
            return
        line = json.dumps(
            {
                't': time.monotonic(),
                'supply': self.outputs[0].tolist(),
                'discharge': self.outputs[1].tolist(),
            }
        )
        with open(self.output_log, 'a') as f:
            f.write(line + '\n')
            f.flush()
            os.fsync(f.fileno())

    def close(self) -> None:
        """Write every output off."""
        self.write(np.zeros(self.num_muscles, bool), np.zeros(self.num_muscles, bool))
        self._log()
