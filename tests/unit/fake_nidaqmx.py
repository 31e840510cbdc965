"""A fake NI-DAQmx driver at the one seam the NI backend uses.

The real ``nidaqmx`` package (pinned) supplies its constants, types and error classes;
only what calls NI's driver is replaced: ``nidaqmx.Task``, the AI stream reader,
``System.local()``, ``Device`` and ``WatchdogTask``. A :class:`FakeDriver` records every
call (``calls``), holds the analogue samples the board has queued (``queue``) and raises
a real ``DaqError`` at any step named in ``fail`` (for example ``{'read': -200279}``).
"""

from __future__ import annotations

from types import SimpleNamespace

import nidaqmx
import nidaqmx.errors
import nidaqmx.stream_readers
import nidaqmx.system
import nidaqmx.system.watchdog
import numpy as np

PCI_6251 = SimpleNamespace(
    name='Dev1',
    product_type='PCI-6251',
    ai=[f'Dev1/ai{i}' for i in range(16)],
    do=[f'Dev1/port0/line{i}' for i in range(8)] + [f'Dev1/port1/line{i}' for i in range(8)],
    watchdog=False,  # M series: no DO watchdog timer
)


class FakeDriver:
    """The board and the driver: devices, queued samples, injected errors, a call log."""

    def __init__(self, devices=(PCI_6251,)):
        self.devices = list(devices)
        self.calls: list[tuple] = []
        self.fail: dict[str, int] = {}
        self.queue: list[np.ndarray] = []  # samples the board has acquired, oldest first
        self.lines: dict[str, bool] = {}  # the DO lines as last written
        self.tasks: list[FakeTask] = []

    def step(self, name: str, *args) -> None:
        self.calls.append((name, *args))
        if name in self.fail:
            raise nidaqmx.errors.DaqError(f'fake {name} error', self.fail[name])

    def install(self, monkeypatch) -> 'FakeDriver':
        driver = self
        monkeypatch.setattr(nidaqmx, 'Task', lambda name='': FakeTask(driver, name))
        monkeypatch.setattr(
            nidaqmx.stream_readers, 'AnalogMultiChannelReader', lambda s: FakeReader(driver, s)
        )
        monkeypatch.setattr(
            nidaqmx.system.System, 'local', staticmethod(lambda: FakeSystem(driver))
        )
        monkeypatch.setattr(nidaqmx.system, 'Device', lambda name: FakeDevice(driver, name))
        monkeypatch.setattr(
            nidaqmx.system.watchdog,
            'WatchdogTask',
            lambda device, name='', timeout=10: FakeWatchdog(driver, device, name, timeout),
        )
        return self


class FakeSystem:
    def __init__(self, driver):
        driver.step('system')
        self.devices = [
            SimpleNamespace(
                name=d.name,
                product_type=d.product_type,
                ai_physical_chans=SimpleNamespace(channel_names=list(d.ai)),
                do_lines=SimpleNamespace(channel_names=list(d.do)),
            )
            for d in driver.devices
        ]
        self.driver_version = SimpleNamespace(
            major_version=2025, minor_version=3, update_version=0
        )
        self._driver = driver

    def set_digital_power_up_states(self, device_name, power_up_states):
        self._driver.step('power_up', device_name, list(power_up_states))


class FakeDevice:
    def __init__(self, driver, name):
        self.driver, self.name = driver, name

    def reset_device(self):
        self.driver.step('reset', self.name)
        for line in self.driver.lines:
            self.driver.lines[line] = False  # power-up states: low


class _Channels:
    def __init__(self, task, kind):
        self.task, self.kind = task, kind

    def add_do_chan(self, line, line_grouping=None):
        self.task.driver.step('add_do_chan', line, line_grouping)
        self.task.channels.append(line)

    def add_ai_voltage_chan(self, ch, terminal_config=None, min_val=-5.0, max_val=5.0):
        self.task.driver.step('add_ai_chan', ch, terminal_config, min_val, max_val)
        self.task.channels.append(ch)


class _InStream:
    def __init__(self, driver):
        self.driver = driver

    @property
    def avail_samp_per_chan(self) -> int:
        self.driver.step('avail')
        return len(self.driver.queue)


class FakeTask:
    def __init__(self, driver, name):
        driver.step('task', name)
        self.driver, self.name = driver, name
        self.channels: list[str] = []
        self.do_channels = _Channels(self, 'do')
        self.ai_channels = _Channels(self, 'ai')
        self.timing = SimpleNamespace(cfg_samp_clk_timing=self._timing)
        self.in_stream = _InStream(driver)
        self.running = self.closed = False
        driver.tasks.append(self)

    def _timing(self, rate, sample_mode=None, samps_per_chan=1000):
        self.driver.step('timing', rate, sample_mode, samps_per_chan)

    def start(self):
        self.driver.step(f'{self.name}.start')
        self.running = True

    def stop(self):
        self.driver.step(f'{self.name}.stop')
        self.running = False

    def write(self, values, auto_start=False):
        self.driver.step('write', list(values))
        self.driver.lines.update(zip(self.channels, values))

    def close(self):
        self.closed = True
        self.driver.step(f'{self.name}.close')


class FakeReader:
    def __init__(self, driver, stream):
        self.driver = driver

    def read_many_sample(self, data, number_of_samples_per_channel=-1, timeout=10.0):
        self.driver.step('read', number_of_samples_per_channel)
        n = number_of_samples_per_channel
        if len(self.driver.queue) < n:
            raise nidaqmx.errors.DaqReadError('fake timeout', -200284, 0)
        for k in range(n):
            data[:, k] = self.driver.queue.pop(0)
        return n


class FakeWatchdog:
    def __init__(self, driver, device, name, timeout):
        driver.step('watchdog', device, timeout)
        self.driver = driver
        if not next(d for d in driver.devices if d.name == device).watchdog:
            raise nidaqmx.errors.DaqError('fake: watchdog timer not supported', -200452)

    def cfg_watchdog_do_expir_states(self, states):
        self.driver.step('watchdog_states', list(states))

    def start(self):
        self.driver.step('watchdog.start')

    def reset_timer(self):
        self.driver.step('watchdog.reset')

    def close(self):
        self.driver.step('watchdog.close')
