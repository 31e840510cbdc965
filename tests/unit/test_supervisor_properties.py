"""The supervisor's safety rules as properties of random event streams.

Samples and their forces (late, missing, out of order, faulty, NaN, the wrong size, over
the force and pressure limits), stamps that jump on or back, demands (valid, invalid,
scheduled ahead), ticks, supersedes and new settings, in any order. Whatever comes, every
answer is either a hold of every valve, with its reason, or a step that only valid
feedback could have produced: for a sample and forces both sent and both valid, after a
valid demand, newer than every sample stepped before it, not far behind the newest
sample, and no supply valve opened at a muscle over the force or the pressure limit.
"""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from supervisor_streams import A, Driver, events

from tensegrity_control.law.supervisor import Supervisor, SupervisorSettings


@settings(max_examples=300, deadline=None)
@given(st.lists(events(), min_size=20, max_size=80), st.booleans(), st.booleans(), st.booleans())
def test_every_answer_is_a_whole_hold_or_a_step_on_valid_feedback(
    script, coverage, demand, arrays
):
    """(About 1.6 steps a stream besides the holds: 6,461 and 6,584 in two runs of 4,000
    streams of up to 120 events. Each rule broken on purpose in the supervisor made this
    fail: the fault check, the age check, the newest-only rule, the force and pressure
    limits, a step without a demand.) The fields are lists or, as a node's, a message's
    arrays, which take the supervisor's usual step (one compiled call) where they can.
    """
    sup = Supervisor(SupervisorSettings(demand_coverage=coverage))
    start = [('demand', ([0.01, 0.0, 0.0], [200.0], None))] if demand else []
    Driver(sup, message_fields=arrays).run(start + script)


def test_a_usual_stream_steps_every_sample_and_the_checks_pass_it():
    """The checks above accept real steps: a demand, then 20 usual samples, each followed
    by its forces, all stepped.
    """
    sample = ((1, [0.001, 0.0, -0.002, 0.0], [2e5] * A, [0] * 2 * A), ([200.0] * A, [0] * A))
    script = [('demand', ([0.01, 0.0, 0.0], [200.0], None))]
    script += [('sample', ('sensors first', *sample))] * 20
    assert Driver(Supervisor(SupervisorSettings())).run(script) == 20
