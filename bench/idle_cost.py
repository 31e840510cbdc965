"""What a sample costs after the CPU sat idle: the force lookup's and the controller's work
on one sample, against a bare relay's, run back to back and after idle gaps.

A node waits for its next sample, 10 ms at 100 Hz. On a shared or power-saving CPU the
code and data of its sample path are no longer in the caches when the sample comes, and
the first instructions run slower; the work a node adds over a bare relay is paid at that
cold rate. This bench times, with no ROS transport (so no scheduling in the figures):

- ``relay``: the baseline, what a bare rclpy relay does with a sample in this process:
  deserialise a MuscleSensors and serialise a message of the same size;
- ``force lookup``: deserialise the MuscleSensors, ``ForceEstimator.estimate_into``, fill and
  serialise the MuscleForces;
- ``controller``: deserialise the lookup's MuscleForces, ``Supervisor.on_sensors`` (the
  sample, as its own callback hands it over) and ``Supervisor.on_forces`` (the checks, the
  compiled control law), fill and serialise the ValveCommand.

For each idle gap (a sleep before each sample) it prints p50 and p99 in us and the ratio of
each p50 to the same path back to back (warm) and to the relay's at the same gap. The
three paths take turns, sample by sample, so that a drift of the machine's speed falls on
all three alike (one after the other, the relay's p50 at 10 ms ranged over 105-283 us in
four runs on a VM). The ratios are what carries to another PC; the microseconds are this
one's.

    python bench/idle_cost.py [--samples 400] [--gaps 0,0.5,1,2,5,10]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message

from tensegrity_control.law.supervisor import (
    ForceSample,
    SensorSample,
    Supervisor,
    SupervisorSettings,
)
from tensegrity_msgs.msg import MuscleForces, MuscleSensors, ValveCommand
from tensegrity_pneumatics.force_estimation import ForceEstimator
from tensegrity_pneumatics.force_table import default_table
from tensegrity_tools.fields import field_buffer, float64_field, int8_field, uint8_field
from tensegrity_tools.rig.limits import MID_STROKE_LENGTH, MUSCLE_NOMINAL_LENGTH

PERIOD_NS = 10_000_000
MUSCLES = 4


def _sensors(k: int) -> MuscleSensors:
    m = MuscleSensors()
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(k * PERIOD_NS, 1_000_000_000)
    m.pressure = float64_field([3.0e5 + 1e3 * (k % 7)] * MUSCLES)
    m.displacement = float64_field([0.001, 0.0, -0.002, 1e-4 * (k % 5)])
    m.voltage = float64_field([2.0] * (2 * MUSCLES))
    m.channel_status = uint8_field([0] * (2 * MUSCLES))
    return m


class Paths:
    """The three sample paths, each a callable of the sample number."""

    def __init__(self) -> None:
        self.estimator = ForceEstimator(
            default_table(), [MID_STROKE_LENGTH] * MUSCLES, MUSCLE_NOMINAL_LENGTH
        )
        self.supervisor = Supervisor(SupervisorSettings())
        self.supervisor.on_demand([0.01, 0.0, 0.0], [200.0])
        # The force lookup node's output fields, which its kernel fills in place.
        self.force_field, self.forces = field_buffer('d', MUSCLES)
        self.flag_field, self.flags = field_buffer('B', MUSCLES)
        self.faulty = np.zeros(MUSCLES, dtype=np.bool_)
        self.out = MuscleForces()
        self.command = ValveCommand()
        self.sensors = [_sensors(k) for k in range(64)]
        self.sensor_bytes = [serialize_message(m) for m in self.sensors]
        self.force_bytes = [self._forces(k) for k in range(64)]

    def _forces(self, k: int) -> bytes:
        self.lookup(k)
        return serialize_message(self.out)

    def relay(self, k: int) -> None:
        serialize_message(deserialize_message(self.sensor_bytes[k % 64], MuscleSensors))

    def lookup(self, k: int) -> None:
        m = deserialize_message(self.sensor_bytes[k % 64], MuscleSensors)
        self.estimator.estimate_into(
            m.pressure, m.displacement, self.faulty, self.forces, self.flags
        )
        self.out.header = m.header
        self.out.force, self.out.flag = self.force_field, self.flag_field
        serialize_message(self.out)

    def controller(self, k: int) -> None:
        s = self.sensors[k % 64]
        now = k * PERIOD_NS  # each sample newer than the last, as the stream's are
        self.supervisor.on_sensors(
            SensorSample(now, s.displacement, s.pressure, s.channel_status), now
        )
        f = deserialize_message(self.force_bytes[k % 64], MuscleForces)
        cmd = self.supervisor.on_forces(ForceSample(now, f.force, f.flag), now)
        self.command.header = f.header
        self.command.command = int8_field(cmd.u)
        serialize_message(self.command)


def _times(paths: list[Callable[[int], object]], start: int, n: int, gap_s: float) -> np.ndarray:
    """Each path's time [us] for each of ``n`` samples, the paths taking turns, each
    after a ``gap_s`` sleep (none: back to back); shape (paths, n)."""
    times = np.empty((len(paths), n))
    for i in range(n):
        for j, path in enumerate(paths):
            if gap_s:
                time.sleep(gap_s)
            t0 = time.perf_counter_ns()
            path(start + i)
            times[j, i] = (time.perf_counter_ns() - t0) / 1e3
    return times


def main(samples: int, gaps_ms: list[float]) -> None:
    paths = Paths()
    named = {'relay': paths.relay, 'force lookup': paths.lookup, 'controller': paths.controller}
    _times(list(named.values()), 0, 2000, 0.0)  # warm up: the law loaded, the tables touched
    k = 2000
    warm: dict[str, float] = {}
    print(f'{samples} samples a path and gap, the paths in turn; p50 / p99 in us; ratios of p50s')
    for gap in gaps_ms:
        times = _times(list(named.values()), k, samples, gap * 1e-3)
        k += samples
        p50 = {name: float(np.median(t)) for name, t in zip(named, times)}
        for name, t in zip(named, times):
            warm.setdefault(name, p50[name])
            extra = f', {p50[name] / p50["relay"]:.2f}x the relay' if name != 'relay' else ''
            print(
                f'gap {gap:5.1f} ms  {name:12s} {p50[name]:7.1f} / '
                f'{np.percentile(t, 99):7.1f}  {p50[name] / warm[name]:5.2f}x warm{extra}'
            )


def _gaps(text: str) -> list[float]:
    gaps = [float(x) for x in text.split(',')]
    if not gaps or gaps[0] != 0.0 or any(g < 0 for g in gaps):
        raise argparse.ArgumentTypeError('gaps in ms, >= 0, the first 0 (the warm baseline)')
    return gaps


if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--samples', type=int, default=400, help='samples a path and gap')
    ap.add_argument('--gaps', type=_gaps, default=_gaps('0,0.5,1,2,5,10'), help='idle gaps [ms]')
    a = ap.parse_args()
    main(a.samples, a.gaps)
