"""``demand_generator``: publishes ``demand`` (Demand) from per-DOF waveforms.

Parameters (SI; one entry per DOF in the array ones): ``kinds`` (constant | step | square |
sine | ramp), ``amplitudes`` [m], ``periods`` [s], ``offsets`` [m], ``delays`` [s],
``force`` [N] (virtual force demands), ``rate`` [Hz] (50). Time starts when the node does
(or, with use_sim_time, at the first /clock).
"""

from __future__ import annotations

from rclpy.node import Node

from tensegrity_control.demand_signal import DemandSignal, DofWave
from tensegrity_msgs.msg import Demand
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_parameters import ParameterSpec, declare_parameters

PARAMETERS = {
    'kinds': ParameterSpec(
        ['square', 'constant', 'constant'],
        'waveform per DOF: constant | step | square | sine | ramp',
        read_only=True,
    ),
    'amplitudes': ParameterSpec([0.01, 0.0, 0.0], 'amplitude per DOF', 'm', read_only=True),
    'periods': ParameterSpec([3.0, 3.0, 3.0], 'period per DOF', 's', read_only=True),
    'offsets': ParameterSpec([0.0, 0.0, 0.0], 'offset per DOF', 'm', read_only=True),
    'delays': ParameterSpec([3.0, 3.0, 3.0], "start of each DOF's wave", 's', read_only=True),
    'force': ParameterSpec([200.0], 'virtual force demands', 'N', read_only=True),
    'rate': ParameterSpec(50.0, 'publishing rate', 'Hz', (0.1, 10000.0), read_only=True),
}


class DemandGeneratorNode(Node):
    """Publishes a demand computed from per-DOF waveforms."""

    def __init__(self):
        super().__init__('demand_generator')
        v = declare_parameters(self, PARAMETERS)
        kinds, amps, periods, offsets, delays, force, rate = (
            v['kinds'],
            v['amplitudes'],
            v['periods'],
            v['offsets'],
            v['delays'],
            v['force'],
            v['rate'],
        )
        n = len(kinds)
        if not all(len(x) == n for x in (amps, periods, offsets, delays)):
            raise ValueError(
                'kinds, amplitudes, periods, offsets and delays need one entry per DOF'
            )
        if not rate > 0:
            raise ValueError('rate must be > 0')
        self.signal = DemandSignal(
            tuple(
                DofWave(k, a, p, o, d)
                for k, a, p, o, d in zip(kinds, amps, periods, offsets, delays)
            ),
            tuple(force),
        )
        self.publisher = self.create_publisher(Demand, 'demand', 10)
        self.start = None
        self.create_timer(1.0 / rate, self.timer_callback)

    def timer_callback(self) -> None:
        now = self.get_clock().now()
        if self.start is None:
            self.start = now
        t = (now - self.start).nanoseconds * 1e-9
        position, force = self.signal.at(t)
        msg = Demand(position=position, force=force)
        msg.header.stamp = now.to_msg()
        self.publisher.publish(msg)


def main(args=None) -> int:
    return run_node(DemandGeneratorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
