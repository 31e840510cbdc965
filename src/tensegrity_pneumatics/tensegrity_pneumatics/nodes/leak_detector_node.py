"""``twin`` (the leak detector): a model-based fault detector beside the rig or the plant.

Subscribes ``muscle/sensors`` and ``valve/state`` (what the DAQ applied). For every muscle
whose valves have stayed closed, it predicts each next sample's pressure from the one
before and the measured lengths (:mod:`tensegrity_pneumatics.prediction`: the air in a
closed muscle stays there). It publishes the residual on ``twin/error`` (PredictionError,
NaN where nothing was predicted). A muscle whose pressure falls faster than that (a leak)
is flagged on ``/diagnostics`` as an error naming it. It only watches: it never commands a
valve.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
from rclpy.node import Node

from tensegrity_msgs.msg import MuscleSensors, PredictionError, ValveState
from tensegrity_pneumatics.parameters import load_parameters
from tensegrity_pneumatics.prediction import CLOSED_SAMPLES, ClosedValvePredictor, LeakDetector
from tensegrity_tools.fields import float64_field, time_ns
from tensegrity_tools.node_main import run_node
from tensegrity_tools.rig.limits import SAMPLE_PERIOD
from tensegrity_tools.ros_diagnostics import ERROR, OK, DiagnosticsReporter
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'pneumatics_file': ParameterSpec(
        '', "pneumatic parameters YAML ('' = Table 6.2)", read_only=True
    ),
    'num_muscles': ParameterSpec(4, 'muscles', '', (1, 64), read_only=True),
    'sample_period': ParameterSpec(
        SAMPLE_PERIOD, 'sensor sample period', 's', (1e-4, 1.0), read_only=True
    ),
    'leak_slack': ParameterSpec(10.0, 'CUSUM slack per sample', 'Pa', (0.0, 1e4), read_only=True),
    'leak_threshold': ParameterSpec(
        1000.0, 'CUSUM score that flags a leak', 'Pa', (1.0, 1e6), read_only=True
    ),
}

#: Applied valve states kept for pairing with the next sample.
STATES_KEPT = 20


class LeakDetectorNode(Node):
    """One-step prediction of the rig's pressures; a leak detector on the residual."""

    def __init__(self):
        super().__init__('twin')
        v = declare_parameters(self, PARAMETERS)
        a = v['num_muscles']
        self.period_ns = int(round(v['sample_period'] * 1e9))
        self.predictor = ClosedValvePredictor(load_parameters(v['pneumatics_file'] or None))
        self.detector = LeakDetector(a, v['leak_slack'], v['leak_threshold'])
        self.flagged = np.zeros(a, dtype=bool)
        self.last: MuscleSensors | None = None
        self.states: OrderedDict[int, np.ndarray] = OrderedDict()
        self.closed_for = np.zeros(a, dtype=int)  # samples each muscle's valves were closed
        self.diagnostics = DiagnosticsReporter(self)
        self.diagnostics.set('prediction', OK, 'waiting for samples')
        self.error_pub = loop_publisher(self, PredictionError, 'twin/error', 100)
        loop_subscription(self, ValveState, 'valve/state', self.state_callback, 100)
        loop_subscription(self, MuscleSensors, 'muscle/sensors', self.sensors_callback, 100)

    def state_callback(self, msg: ValveState) -> None:
        self.states[time_ns(msg.header.stamp)] = np.asarray(msg.applied, dtype=int)
        while len(self.states) > STATES_KEPT:
            self.states.popitem(last=False)

    def sensors_callback(self, msg: MuscleSensors) -> None:
        last, self.last = self.last, msg
        if last is None or any(last.channel_status) or any(msg.channel_status):
            return
        previous = time_ns(last.header.stamp)
        applied = self.states.get(previous)
        gap = time_ns(msg.header.stamp) - previous
        if applied is None or abs(gap - self.period_ns) > self.period_ns // 2:
            self.closed_for[:] = 0  # not the next sample, or its valve state unknown
            return
        self.closed_for = np.where(applied == 0, self.closed_for + 1, 0)
        predicted = self.predictor.predict(
            last.pressure, last.displacement, msg.displacement, self.closed_for >= CLOSED_SAMPLES
        )
        residual = np.asarray(msg.pressure) - predicted
        flagged = self.detector.update(residual)
        out = PredictionError()
        out.header = msg.header
        out.pressure_error = float64_field(residual)
        out.leak_score = float64_field(self.detector.score)
        out.flagged = [bool(f) for f in flagged]
        self.error_pub.publish(out)
        self.diagnostics.count('prediction', 'samples')
        if (flagged != self.flagged).any():
            self.flagged = flagged.copy()
            muscles = np.flatnonzero(flagged).tolist()
            if muscles:
                text = (
                    f'leak suspected on muscle(s) {muscles}: pressure falls faster than the model'
                )
                self.get_logger().error(text)
                self.diagnostics.set('prediction', ERROR, text)
            else:
                self.diagnostics.set('prediction', OK, 'ok')
        elif self.diagnostics.message('prediction') == 'waiting for samples':
            self.diagnostics.set('prediction', OK, 'ok')


def main(args=None) -> int:
    return run_node(LeakDetectorNode, args, PARAMETERS, __doc__)


if __name__ == '__main__':
    raise SystemExit(main())
