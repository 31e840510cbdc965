"""Random event streams for the supervisor's tests, and a driver that checks each answer.

Samples and their forces (late, missing, out of order, faulty, NaN, the wrong size, over
the force and pressure limits), stamps that jump on or back, demands (valid, invalid,
scheduled ahead), ticks, supersedes and new settings, in any order (:func:`events`).
:class:`Driver` sends them to a supervisor and checks every answer against what was sent
(:func:`check`): a hold of every valve with its reason, or a step that only valid feedback
could have produced. Its fields are lists, or a message's arrays (``array.array``, as rclpy
gives them) with ``message_fields=True``.
"""

from __future__ import annotations

import array
import math
from dataclasses import dataclass, field

import numpy as np
from hypothesis import strategies as st

from tensegrity_control.law.adaptive_dead_band import AdaptiveSettings
from tensegrity_control.law.multi_axis import ControllerConfig
from tensegrity_control.law.supervisor import (
    SUPERSEDED_REASON,
    ForceSample,
    SensorSample,
    Supervisor,
    SupervisorSettings,
)
from tensegrity_pneumatics.force_estimation import FLAG_CLAMPED, FLAG_INVALID_INPUT
from tensegrity_tools.rig.limits import FORCE_LIMIT, PRESSURE_LIMIT

MS = 1_000_000  # ns
PERIOD = 10 * MS
A = 4  # muscles


@st.composite
def _mostly_finite(draw, values, size=A):
    """``size`` values, one of them NaN or infinite in one draw of eight."""
    out = draw(st.lists(values, min_size=size, max_size=size))
    bad = draw(st.sampled_from([None] * 7 + list(range(size))))
    if bad is not None:
        out[bad] = draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    return out


displacement = st.floats(-0.04, 0.04)
force = st.floats(0.0, FORCE_LIMIT * 1.5)  # a third of them over the limit
pressure = st.floats(0.0, PRESSURE_LIMIT * 1.2)


@st.composite
def events(draw):
    """One event: a sample, its forces, a demand, a tick, a supersede, new settings, or
    the clock moving on.
    """
    kind = draw(
        st.sampled_from(
            ['sample'] * 6 + ['forces'] * 2
            + ['demand', 'tick', 'supersede', 'configure', 'wait']
        )
    )  # fmt: skip
    if kind == 'demand':
        position = draw(st.lists(st.floats(-0.06, 0.06), min_size=3, max_size=3))
        force_demand = draw(st.sampled_from([[], [200.0], [150.0], [5.0], [math.nan]]))
        lead = draw(st.sampled_from([None, 0, 1, 3]))  # samples ahead (None: unstamped)
        return kind, (position, force_demand, lead)
    if kind == 'sample':
        order = draw(st.sampled_from(['sensors first'] * 3 + ['forces first', 'no forces']))
        return kind, (order, draw(_sensor_sample()), draw(_forces()))
    if kind == 'forces':
        back = draw(st.sampled_from([0, 1, 2, 4]))  # the newest sample, or older
        return kind, (back, draw(_forces()))
    if kind == 'configure':
        return kind, (draw(st.sampled_from(['band', 'adaptive', 'same'])),)
    if kind == 'wait':
        return kind, (draw(st.sampled_from([1, 1, 5, 40])),)  # ms
    if kind == 'supersede':
        return kind, (draw(st.sampled_from([0, 1, 1, 2])),)  # samples back
    return kind, ()  # tick


@st.composite
def _sensor_sample(draw):
    """(sample periods on or back, displacement, pressure, channel status)."""
    sizes = st.sampled_from([A] * 9 + [A - 1])  # of each, independently
    d = draw(_mostly_finite(displacement, draw(sizes)))
    p = draw(st.lists(pressure, min_size=(n := draw(sizes)), max_size=n))
    status = draw(st.sampled_from([[0] * 2 * A] * 7 + [[0, 0, 1] + [0] * (2 * A - 3)]))
    jump = draw(st.sampled_from([1] * 8 + [2, -20]))  # sample periods on (or back)
    return jump, d, p, status


@st.composite
def _forces(draw):
    """(force, flag) of one sample."""
    flags = [[0] * A] * 5 + [[FLAG_CLAMPED, 0, 0, 0], [0, FLAG_INVALID_INPUT | FLAG_CLAMPED, 0, 0]]
    return draw(_mostly_finite(force)), draw(st.sampled_from(flags))


def _settings(change: str, old: SupervisorSettings) -> SupervisorSettings:
    c = old.config
    if change == 'band':
        config = ControllerConfig(c.transforms, c.position_tolerance * 1.5, c.force_tolerance)
        return SupervisorSettings(config, adaptive=old.adaptive)
    if change == 'adaptive':
        return SupervisorSettings(c, adaptive=None if old.adaptive else AdaptiveSettings())
    return SupervisorSettings(c, adaptive=old.adaptive)


def usual(sensors: SensorSample, forces: ForceSample) -> bool:
    """Feedback a step may use: the right sizes, no faulty channel, no invalid force,
    every value finite.
    """
    values = [*sensors.displacement, *sensors.pressure, *forces.force]
    return (
        len(sensors.displacement) == len(sensors.pressure) == len(forces.force) == A
        and not any(sensors.channel_status)
        and not any(f & FLAG_INVALID_INPUT for f in forces.flag)
        and all(map(math.isfinite, values))
    )


@dataclass
class Stream:
    """What the test has sent, to judge each answer by."""

    sensors: dict[int, SensorSample] = field(default_factory=dict)
    forces: dict[int, ForceSample] = field(default_factory=dict)
    newest: int | None = None  # the newest sensor stamp since the stamps last jumped back
    demand: bool = False  # a valid demand was accepted
    stepped: int | None = None  # the newest stamp stepped since the stamps last jumped back
    baseline: float = math.inf  # the least arrival - stamp since the stamps jumped back [ns]

    def restart(self) -> None:
        """The stamps jumped back: a new stream, which may repeat the old one's stamps."""
        self.sensors.clear()
        self.forces.clear()
        self.newest = self.stepped = None
        self.baseline = math.inf


def check(command, stream: Stream, stale_ns: int, now: int, superseding: bool) -> None:
    """The properties of one answer (see the module docstring)."""
    if command is None:
        return
    u = command.u
    assert u.dtype == np.int8 and u.shape == (A,) and set(u.tolist()) <= {-1, 0, 1}
    if command.holding:
        assert not u.any() and command.hold_reason  # a hold: every valve, with its reason
        assert not superseding or command.hold_reason == SUPERSEDED_REASON
        return
    assert not superseding and command.hold_reason == '' and command.output.u is u
    stamp = command.stamp
    sensors, forces = stream.sensors.get(stamp), stream.forces.get(stamp)
    assert sensors is not None and forces is not None, 'a step for feedback never sent'
    assert usual(sensors, forces), 'a step on faulty feedback'
    assert stream.demand, 'a step before any valid demand'
    assert stream.stepped is None or stamp > stream.stepped, 'an older sample stepped'
    assert stamp >= stream.newest - stale_ns, 'a step for a sample far behind the newest'
    # its age: how much later than the best-delivered sample (FeedbackAge, which lets its
    # baseline creep by at most 1e-4 of the time sampled: well under the 1 ms allowed)
    assert now - stamp - stream.baseline <= stale_ns + MS, 'a step on old feedback'
    stream.stepped = stamp
    for i in np.flatnonzero(u > 0):  # a supply valve opens only below both limits
        assert forces.force[i] <= FORCE_LIMIT and sensors.pressure[i] <= PRESSURE_LIMIT


class Driver:
    """Sends a script's events to a supervisor and checks every answer (:func:`check`)."""

    def __init__(self, sup: Supervisor, message_fields: bool = False) -> None:
        self.sup, self.stream, self.steps = sup, Stream(), 0
        self.floats = (lambda v: array.array('d', v)) if message_fields else list
        self.ints = (lambda v: array.array('B', v)) if message_fields else list
        self.k, self.now = 100, 100 * PERIOD  # the newest sample's index, the clock [ns]

    def run(self, script) -> int:
        """Apply ``script``; the number of steps taken."""
        for kind, args in script:
            getattr(self, kind)(*args)
            self.answer(self.sup.resume(self.now))
        return self.steps

    def answer(self, command, superseding: bool = False) -> None:
        check(command, self.stream, self.sup.settings.stale_ns, self.now, superseding)
        self.steps += command is not None and not command.holding

    def demand(self, position, force_demand, lead) -> None:
        stamp = 0 if lead is None else (self.k + lead) * PERIOD
        self.stream.demand |= self.sup.on_demand(position, force_demand, stamp) == ''

    def sample(self, order: str, sensors, forces) -> None:
        jump, d, p, status = sensors
        self.k += jump
        self.now += max(jump, 0) * PERIOD
        if order == 'forces first':
            self.forces(0, forces)
        self.sensors(
            SensorSample(self.k * PERIOD, self.floats(d), self.floats(p), self.ints(status))
        )
        if order == 'sensors first':
            self.forces(0, forces)

    def sensors(self, sample: SensorSample) -> None:
        stream = self.stream
        if stream.newest is not None and sample.stamp < stream.newest - self.sup.settings.stale_ns:
            stream.restart()  # as the supervisor does: the stamps jumped back
        stream.newest = max(stream.newest or sample.stamp, sample.stamp)
        stream.sensors[sample.stamp] = sample
        stream.baseline = min(stream.baseline, self.now - sample.stamp)
        self.answer(self.sup.on_sensors(sample, self.now))

    def forces(self, back: int, forces) -> None:
        stamp = (self.k - back) * PERIOD
        sample = ForceSample(stamp, self.floats(forces[0]), self.ints(forces[1]))
        if sample.stamp not in self.stream.forces:  # one output per input, as the lookup
            self.stream.forces[sample.stamp] = sample
            self.answer(self.sup.on_forces(sample, self.now))

    def tick(self) -> None:
        self.answer(self.sup.on_tick(self.now))

    def supersede(self, back: int) -> None:
        self.answer(self.sup.supersede((self.k - back) * PERIOD), superseding=True)

    def configure(self, change: str) -> None:
        self.sup.configure(_settings(change, self.sup.settings))

    def wait(self, ms: int) -> None:
        self.now += ms * MS
