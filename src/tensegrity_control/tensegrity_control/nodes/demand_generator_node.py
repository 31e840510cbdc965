"""``demand_generator``: publishes ``demand`` (Demand) from per-DOF waveforms.

Parameters (SI; one entry per DOF in the array ones): ``kinds`` (constant | step | square |
sine | ramp), ``amplitudes`` [m], ``periods`` [s], ``offsets`` [m], ``delays`` [s],
``force`` [N] (virtual force demands), ``rate`` [Hz] (50). Time starts when the node does
(or, with use_sim_time, at the first /clock).
"""
from __future__ import annotations

from rclpy.node import Node
from tensegrity_msgs.msg import Demand
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_parameters import read_only

from tensegrity_control.demand_signal import DemandSignal, DofWave


class DemandGeneratorNode(Node):
    def __init__(self):
        super().__init__('demand_generator')
        kinds = self.declare_parameter('kinds', ['square', 'constant', 'constant'], read_only('per DOF')).value
        n = len(kinds)
        amps = self.declare_parameter('amplitudes', [0.01] + [0.0] * (n - 1), read_only('[m]')).value
        periods = self.declare_parameter('periods', [3.0] * n, read_only('[s]')).value
        offsets = self.declare_parameter('offsets', [0.0] * n, read_only('[m]')).value
        delays = self.declare_parameter('delays', [3.0] * n, read_only('[s]')).value
        force = self.declare_parameter('force', [200.0], read_only('[N]')).value
        rate = self.declare_parameter('rate', 50.0, read_only('[Hz]')).value
        if not all(len(x) == n for x in (amps, periods, offsets, delays)):
            raise ValueError('kinds, amplitudes, periods, offsets and delays need one entry per DOF')
        if not rate > 0:
            raise ValueError('rate must be > 0')
        self.signal = DemandSignal(tuple(DofWave(k, a, p, o, d) for k, a, p, o, d in
                                         zip(kinds, amps, periods, offsets, delays)), tuple(force))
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
