"""The supervisor's usual step (one compiled call) against its full rules.

:meth:`Supervisor._usual_step` answers a usual sample in one compiled call instead of the
twenty-odd Python steps of :meth:`Supervisor._step`, and leaves everything else to them.
Two supervisors take the same random event streams (``supervisor_streams``, with a
message's arrays for fields, as a node gets them): one as it is, one with the usual step
turned off. After every event their answers (stamp, valve command, reason, every signal of
the step), their statuses and counters, and their logs must be equal.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from supervisor_streams import A, Driver, displacement, events, force, pressure

from tensegrity_control.law.multi_axis import ControlOutput
from tensegrity_control.law.supervisor import Command, Supervisor, SupervisorSettings
from tensegrity_pneumatics.force_estimation import FLAG_CLAMPED


class FullRules(Supervisor):
    """The supervisor with its usual step turned off: every step through :meth:`_step`."""

    def _usual_step(self, forces, now):
        return None


class Counted(Supervisor):
    """The supervisor as it is, counting the steps its usual step answers."""

    usual_steps = 0

    def _usual_step(self, forces, now):
        command = super()._usual_step(forces, now)
        self.usual_steps += command is not None
        return command


def _same_answer(a: Command | None, b: Command | None) -> None:
    """Equal answers: both none, or the same stamp, valves, reason and signals."""
    assert (a is None) == (b is None)
    if a is None:
        return
    assert (a.stamp, a.hold_reason, a.holding) == (b.stamp, b.hold_reason, b.holding)
    assert a.u.dtype == b.u.dtype and np.array_equal(a.u, b.u)
    if a.output is None:
        return
    for name in ControlOutput._fields:
        x, y = getattr(a.output, name), getattr(b.output, name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True), name
        else:
            assert x == y, name
    assert a.output.u is a.u  # the command's valves are the step's


class Twins:
    """Two supervisors behind one face: each call goes to both, and the answers, the
    statuses and the logs must agree (:func:`_same_answer`); the first one's answer is
    returned. Attributes are the first one's.
    """

    def __init__(self, settings: SupervisorSettings) -> None:
        self.logs: tuple[list, list] = ([], [])
        self.usual = Counted(settings, log=lambda *entry: self.logs[0].append(entry))
        self.full = FullRules(settings, log=lambda *entry: self.logs[1].append(entry))

    def __getattr__(self, name: str):
        mine = getattr(self.usual, name)
        if not callable(mine):
            return mine

        def both(*args):
            answer = mine(*args)
            other = getattr(self.full, name)(*args)
            if isinstance(answer, Command) or isinstance(other, Command) or answer is None:
                _same_answer(answer, other)
            else:
                assert answer == other
            assert self.usual.status.snapshot() == self.full.status.snapshot()
            assert self.logs[0] == self.logs[1]
            assert self.usual.last_answered == self.full.last_answered
            return answer

        return both


@st.composite
def usual_sample(draw):
    """A sample the usual step may answer: on time, the right size, nothing faulty, every
    value finite (its forces or pressures may still be over the limits, its demand clamped).
    """
    sensors = (1, draw(_four(displacement)), draw(_four(pressure)), [0] * 2 * A)
    flags = draw(st.sampled_from([[0] * A, [FLAG_CLAMPED, 0, 0, 0]]))
    return 'sample', ('sensors first', sensors, (draw(_four(force)), flags))


def _four(values):
    return st.lists(values, min_size=A, max_size=A)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.one_of(events(), usual_sample(), usual_sample()), min_size=20, max_size=80),
    st.booleans(),
    st.booleans(),
)
def test_the_usual_step_answers_as_the_full_rules(script, coverage, demand):
    """(1,632 of the 2,685 steps in the 300 streams of one run were the usual step's.
    Each of its guards removed on purpose made this fail: the hold in force, the scheduled
    demands, the adaptive bands, demand coverage, the feedback's age, the demand and the
    settings it was prepared for, the step's count and its status. The newest-only rule
    needs a stream these seldom make: its own test, of the forces of an older sample.)
    """
    twins = Twins(SupervisorSettings(demand_coverage=coverage))
    start = [('demand', ([0.01, 0.0, 0.0], [200.0], None))] if demand else []
    Driver(twins, message_fields=True).run(start + script)


def test_a_usual_stream_takes_the_usual_step_after_its_first():
    """20 usual samples: the first is stepped by the full rules (it ends the hold for no
    demand), the other 19 by the usual step, with the full rules' answers; lists for
    fields take the full rules throughout.
    """
    sample = ((1, [0.001, 0.0, -0.002, 0.0], [2e5] * A, [0] * 2 * A), ([200.0] * A, [0] * A))
    script = [('demand', ([0.01, 0.0, 0.0], [200.0], None))]
    script += [('sample', ('sensors first', *sample))] * 20
    twins = Twins(SupervisorSettings())
    assert Driver(twins, message_fields=True).run(script) == 20
    assert twins.usual.usual_steps == 19
    lists = Counted(SupervisorSettings())
    assert Driver(lists).run(script) == 20
    assert lists.usual_steps == 0


@pytest.mark.parametrize('unusual', ['forces first', 'adaptive', 'scheduled'])
def test_an_unusual_stream_takes_the_full_rules(unusual):
    """Forces before their sensors, adaptive bands, or a demand scheduled ahead: every
    step is the full rules'.
    """
    order = 'forces first' if unusual == 'forces first' else 'sensors first'
    sample = ((1, [0.001, 0.0, -0.002, 0.0], [2e5] * A, [0] * 2 * A), ([200.0] * A, [0] * A))
    lead = 200 if unusual == 'scheduled' else None  # samples ahead: never due in this run
    script = [('demand', ([0.01, 0.0, 0.0], [200.0], None))]
    script += [('demand', ([0.02, 0.0, 0.0], [200.0], lead))] if lead else []
    script += [('sample', (order, *sample))] * 20
    if unusual == 'adaptive':
        script.insert(1, ('configure', ('adaptive',)))
    twins = Twins(SupervisorSettings())
    steps = Driver(twins, message_fields=True).run(script)
    assert steps == 20 and twins.usual.usual_steps == 0
    assert Counter(twins.usual.status.snapshot()['control'].counters)['steps'] == 20


def test_the_forces_of_an_older_sample_after_a_newer_step_get_no_answer():
    """A sample whose forces come only after a newer sample was stepped: its sensors still
    wait, on time, but only the newest sample is answered (the random streams seldom
    make this one: without its guard the usual step would step it).
    """
    sample = ((1, [0.001, 0.0, -0.002, 0.0], [2e5] * A, [0] * 2 * A), ([200.0] * A, [0] * A))
    script = [('demand', ([0.01, 0.0, 0.0], [200.0], None))]
    script += [('sample', ('sensors first', *sample))] * 2
    script += [('sample', ('no forces', *sample)), ('sample', ('sensors first', *sample))]
    script += [('forces', (1, sample[1]))]  # the forces of the sample before the newest
    twins = Twins(SupervisorSettings())
    assert Driver(twins, message_fields=True).run(script) == 3
    assert twins.usual.usual_steps == 2
    assert twins.usual.status.counter('control', 'unanswered_old_samples') == 1
