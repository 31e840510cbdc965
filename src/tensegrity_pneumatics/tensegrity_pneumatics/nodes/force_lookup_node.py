"""``force_lookup``: muscle forces from pressure and displacement (thesis 5.5.2).

Subscribes ``muscle/sensors`` (MuscleSensors) and publishes ``muscle/forces``
(MuscleForces) with the sensor sample's stamp: one output for every input. Invalid input
is flagged in the output and on ``/diagnostics`` and never turned into a force.

A lookup that falls behind (samples queued behind the one it handles, which came more
than ``stale_samples`` periods later than the best-delivered sample:
:class:`~tensegrity_tools.feedback_age.FeedbackAge`, the controller's rule) looks up the
newest only; the older ones get NaN forces flagged ``FLAG_SUPERSEDED`` at once, which the
controller answers with holds: the latency stays bounded on a machine too slow for the
rate, instead of growing with a backlog. Queued samples that are not that late (a bag
replayed faster than real time) are looked up one by one.
"""

from __future__ import annotations

import numpy as np
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from tensegrity_msgs.msg import MuscleForces, MuscleSensors
from tensegrity_pneumatics.force_estimation import (
    FLAG_INVALID_INPUT,
    FLAG_SUPERSEDED,
    ForceEstimator,
)
from tensegrity_pneumatics.force_table import DEFAULT_TABLE_FILE, ForceTable
from tensegrity_tools.feedback_age import FeedbackAge
from tensegrity_tools.fields import field_buffer, time_ns
from tensegrity_tools.node_main import run_node
from tensegrity_tools.rig.limits import (
    MID_STROKE_LENGTH,
    MUSCLE_NOMINAL_LENGTH,
    SAMPLE_PERIOD,
    STALE_SAMPLES,
)
from tensegrity_tools.ros_clock import NodeClock
from tensegrity_tools.ros_diagnostics import ERROR, OK, WARN, DiagnosticsReporter
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription, take_backlog
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'table_file': ParameterSpec(
        '', 'force table CSV (empty: the packaged DMSP-20-290 table)', read_only=True
    ),
    'structure_file': ParameterSpec(
        '',
        "take num_muscles from this structure's actuated members (a path or a packaged "
        "name; '' = num_muscles)",
        read_only=True,
    ),
    'num_muscles': ParameterSpec(4, 'number of muscles', read_only=True),
    'zero_lengths': ParameterSpec(
        [],
        f'length of each muscle at zero displacement (empty: mid-stroke, {MID_STROKE_LENGTH} m)',
        'm',
        read_only=True,
    ),
    'nominal_length': ParameterSpec(
        MUSCLE_NOMINAL_LENGTH, 'unpressurised muscle length', 'm', read_only=True
    ),
    'pressure_range': ParameterSpec(
        [-0.1e5, 10.1e5], 'valid gauge pressure: low, high', 'Pa', read_only=True
    ),
    'displacement_range': ParameterSpec(
        [-0.0625, 0.0625], 'valid displacement: low, high', 'm', read_only=True
    ),
    'sample_period': ParameterSpec(SAMPLE_PERIOD, 'sensor sample period', 's', (1e-4, 1.0)),
    'stale_samples': ParameterSpec(
        STALE_SAMPLES,
        'supersede queued samples when the one handled is this many periods late',
        '',
        (1, 1000),
    ),
}


def muscle_count(structure_file: str) -> int:
    """The number of actuated members (muscles) of a structure file (ValueError, OSError)."""
    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure

    structure = Structure.load(resolve_structure(structure_file))
    num = int((structure.kinds == 'actuated').sum())
    if num == 0:
        raise ValueError(f'{structure_file} has no actuated members (muscles)')
    return num


class ForceLookupNode(Node):
    """Force lookup table as a node."""

    def __init__(self):
        super().__init__('force_lookup')
        v = declare_parameters(self, PARAMETERS)
        table_file, num, zero, nominal = (
            v['table_file'],
            v['num_muscles'],
            v['zero_lengths'],
            v['nominal_length'],
        )
        p_range, d_range = v['pressure_range'], v['displacement_range']
        if v['structure_file']:
            num = muscle_count(v['structure_file'])
        zero = list(zero or []) or [MID_STROKE_LENGTH] * num  # [] in a YAML file: None
        table = ForceTable.from_csv(table_file or DEFAULT_TABLE_FILE)
        if len(zero) != num:
            raise ValueError(
                f'zero_lengths has {len(zero)} entries for {num} muscles: give {num} or none'
            )
        self.estimator = ForceEstimator(table, zero, nominal, tuple(p_range), tuple(d_range))
        self.stale_ns = int(v['stale_samples'] * v['sample_period'] * 1e9)
        self.feedback_age = FeedbackAge()
        # Load (or compile) the lookup kernel before subscribing: 0.5 s from numba's cache,
        # seconds when it compiles. On the first sample instead, the controller would hold
        # for the missing forces of every sample meanwhile.
        self.estimator.load()
        self._out = MuscleForces()
        self._faulty = np.zeros(num, dtype=np.bool_)
        self._faulty_marked = False  # some entry of _faulty is True
        # The output's fields and views of them, which the lookup kernel fills in place.
        self._force_field, self._force = field_buffer('d', num)
        self._flag_field, self._flags = field_buffer('B', num)
        self.clock = NodeClock(self)
        self.diagnostics = DiagnosticsReporter(self)
        self.diagnostics.set('lookup', OK, 'ok')
        self._status_ok = True  # the status is OK: the usual sample leaves it as it is
        # Keep every sample: reliable KEEP_ALL, so that a busy moment applies back-pressure
        # to the writer instead of dropping samples (one output per input at 1 kHz).
        qos = QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL
        )
        self.publisher = loop_publisher(self, MuscleForces, 'muscle/forces', qos)
        self.sensors_sub = loop_subscription(
            self, MuscleSensors, 'muscle/sensors', self.sensors_callback, qos
        )
        self.get_logger().info(f'{num} muscles, table {table_file or DEFAULT_TABLE_FILE}')

    def sensors_callback(self, msg: MuscleSensors) -> None:
        """Answer ``msg`` (or, when fallen behind, the newest queued sample), then the
        bookkeeping: the answer first, since the controller waits for it.
        """
        now = self.clock()
        superseded, newest = (), msg
        if self._behind(msg, now):  # asked first: an on-time sample costs no more
            superseded, newest = take_backlog(
                self.sensors_sub, msg, lambda m: self._behind(m, now)
            )
        for old in superseded:
            self._superseded(old)
        problem = self._look_up(newest)
        self.diagnostics.count('lookup', 'samples', len(superseded) + 1)
        for one in (*superseded, newest):
            self.feedback_age.observe(time_ns(one.header.stamp), now, self.stale_ns)
        self._report(newest, problem)

    def _behind(self, msg: MuscleSensors, now: int) -> bool:
        """Whether ``msg``, handled at ``now`` [ns], came later than the stale limit after
        the best-delivered sample: the lookup has fallen behind (:func:`take_backlog`).
        """
        return self.feedback_age.age(time_ns(msg.header.stamp), now) > self.stale_ns

    def _look_up(self, msg: MuscleSensors) -> str | int:
        """Publish the sample's forces; returns what was wrong with it: the error's text,
        or the OR of the flags set (0: nothing).

        The sample's path only: the faults in words and the diagnostics come after
        (:meth:`_report`). One output message and its arrays, refilled (publishing copies).
        """
        out, faulty = self._out, self._faulty
        out.header = msg.header
        a = faulty.size
        status = msg.channel_status
        if len(status) == 2 * a and any(status):  # a faulty channel (the usual sample: none)
            for i in range(a):
                faulty[i] = status[i] != 0 or status[a + i] != 0
            self._faulty_marked = True
        elif self._faulty_marked:
            faulty[:] = False
            self._faulty_marked = False
        try:
            flags = self.estimator.estimate_into(
                msg.pressure, msg.displacement, faulty, self._force, self._flags
            )
        except ValueError as exc:
            out.force = [float('nan')] * a
            out.flag = [MuscleForces.FLAG_INVALID_INPUT] * a
            self.publisher.publish(out)
            return str(exc)
        out.force, out.flag = self._force_field, self._flag_field
        self.publisher.publish(out)
        return flags

    def _report(self, msg: MuscleSensors, problem: str | int) -> None:
        """The diagnostics of one answered sample (``problem`` from :meth:`_look_up`)."""
        if problem == 0:  # the usual sample: the status set only when it changes
            if self._status_ok:
                return
            self.diagnostics.set('lookup', OK, 'ok')
            self._status_ok = True
            return
        self._status_ok = False
        if isinstance(problem, int) and problem & FLAG_INVALID_INPUT:  # say which
            problem = (
                '; '.join(self.estimator.problems(msg.pressure, msg.displacement, self._faulty))
                or 'invalid input'
            )
        if isinstance(problem, str):
            self._report_invalid(problem)
        else:
            self.diagnostics.count('lookup', 'clamped')
            self.diagnostics.set('lookup', WARN, 'point outside the force table: clamped')

    def _superseded(self, msg: MuscleSensors) -> None:
        """One output per input still: NaN forces flagged superseded (the controller holds)."""
        a = self.estimator.num_muscles
        out = MuscleForces(force=[float('nan')] * a, flag=[FLAG_SUPERSEDED] * a)
        out.header = msg.header
        self.publisher.publish(out)
        self.diagnostics.count('lookup', 'superseded_samples')

    def _report_invalid(self, text: str) -> None:
        self.diagnostics.count('lookup', 'invalid_samples')
        self.diagnostics.set('lookup', ERROR, f'invalid input: {text}')
        self.get_logger().error(f'invalid sensor sample: {text}', throttle_duration_sec=1.0)


def main(args=None) -> int:
    return run_node(ForceLookupNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
