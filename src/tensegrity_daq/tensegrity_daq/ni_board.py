"""The NI board file (``config/daq_board.yaml``), checked before any task is opened.

Plain Python (no ``nidaqmx``): :func:`board_config` turns the YAML mapping into a
:class:`BoardConfig` or says what is wrong; :func:`device_problems` checks it against the
channels a device reports (``tensegrity-daq-setup --check`` and the backend's start).

Keys (channel names as NI-DAQmx spells them, relative to ``device``)::

    device: Dev1
    ai_channels: [ai0, ..., ai7]        # pressures 0..a-1, then draw-wires 0..a-1
    do_lines: [port0/line0, ..., port0/line7]   # supply valves 0..a-1, then discharge
    ai_terminal: RSE                    # RSE | NRSE | DIFF (thesis Table 5.5: RSE)
    ai_range: 10.0                      # +- volts, 0 < range <= 10
    heartbeat_line: ''                  # optional spare DO line, toggled every sample
    hardware_watchdog: 0.0              # s; > 0: a DAQmx watchdog task (X series, cDAQ)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Mapping

__all__ = ['BoardConfig', 'board_config', 'device_problems', 'TERMINALS', 'MAX_AI_RANGE']

#: Terminal configurations of the AI channels (nidaqmx TerminalConfiguration names).
TERMINALS = ('RSE', 'NRSE', 'DIFF')
#: The PCI-6251's widest input range [V].
MAX_AI_RANGE = 10.0
_KEYS = {
    'device',
    'ai_channels',
    'do_lines',
    'ai_terminal',
    'ai_range',
    'heartbeat_line',
    'hardware_watchdog',
}


@dataclass(frozen=True)
class BoardConfig:
    """A checked board file: full physical channel names (``Dev1/ai0``)."""

    device: str
    ai: tuple[str, ...]
    do: tuple[str, ...]
    terminal: str
    ai_range: float
    heartbeat: str
    watchdog_timeout: float

    @property
    def outputs(self) -> tuple[str, ...]:
        """Every DO line the backend drives: the valves, then the heartbeat if any."""
        return self.do + ((self.heartbeat,) if self.heartbeat else ())


def _names(value: Any, key: str, count: int) -> list[str]:
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise ValueError(f'{key} must be a list of channel names, got {value!r}')
    if len(value) != count:
        raise ValueError(f'{key}: need {count} channels (2 per muscle), got {len(value)}')
    return list(value)


def board_config(num_muscles: int, config: Mapping[str, Any]) -> BoardConfig:
    """The checked board file for ``num_muscles`` muscles (defaults: the rig's wiring).

    Raises
    ------
    ValueError
        Naming the key and what is wrong (unknown keys too: a typo must not pass).
    """
    extra = sorted(set(config) - _KEYS - {'fake_state_file', 'fake_output_log'})
    if extra:
        raise ValueError(f'unknown board file key(s) {extra}: known are {sorted(_KEYS)}')
    n = 2 * num_muscles
    device = str(config.get('device', 'Dev1'))
    if not device or '/' in device:
        raise ValueError(f'device must be a device name such as Dev1, got {device!r}')
    ai = _names(config.get('ai_channels', [f'ai{i}' for i in range(n)]), 'ai_channels', n)
    do = _names(config.get('do_lines', [f'port0/line{i}' for i in range(n)]), 'do_lines', n)
    heartbeat = str(config.get('heartbeat_line', '') or '')
    for key, names in (('ai_channels', ai), ('do_lines', do + [heartbeat] * bool(heartbeat))):
        dupes = sorted({c for c in names if names.count(c) > 1})
        if dupes:
            raise ValueError(f'{key}: channel(s) {dupes} used twice')
    terminal = str(config.get('ai_terminal', 'RSE')).upper()
    if terminal not in TERMINALS:
        raise ValueError(f'ai_terminal must be one of {TERMINALS}, got {terminal!r}')
    ai_range = float(config.get('ai_range', MAX_AI_RANGE))
    if not 0 < ai_range <= MAX_AI_RANGE:
        raise ValueError(f'ai_range must be in (0, {MAX_AI_RANGE:g}] V, got {ai_range:g}')
    watchdog = float(config.get('hardware_watchdog', 0.0) or 0.0)
    if not 0 <= watchdog <= 1.0:
        raise ValueError(f'hardware_watchdog must be 0 (off) or in (0, 1] s, got {watchdog:g}')

    def full(c: str) -> str:
        return f'{device}/{c}'

    return BoardConfig(
        device=device,
        ai=tuple(map(full, ai)),
        do=tuple(map(full, do)),
        terminal=terminal,
        ai_range=ai_range,
        heartbeat=full(heartbeat) if heartbeat else '',
        watchdog_timeout=watchdog,
    )


def device_problems(
    cfg: BoardConfig, devices: Iterable[str], ai_names: Iterable[str], do_names: Iterable[str]
) -> list[str]:
    """What the board file asks for that the device does not have ('' list: none)."""
    devices = list(devices)
    if cfg.device not in devices:
        return [f'no device {cfg.device!r}: found {devices or "none"}']
    ai_known, do_known = {a.lower() for a in ai_names}, {d.lower() for d in do_names}
    problems = [f'{c}: no such AI channel' for c in cfg.ai if c.lower() not in ai_known]
    problems += [f'{c}: no such DO line' for c in cfg.outputs if c.lower() not in do_known]
    return problems
