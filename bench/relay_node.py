"""A bare rclpy relay standing in for a node of the graph: the latency baseline.

    python bench/relay_node.py lookup NS       # MuscleSensors -> MuscleForces, same stamp
    python bench/relay_node.py controller NS   # (sensors, forces) of one stamp -> ValveCommand
    python bench/relay_node.py echo NS         # MuscleSensors -> ValveCommand, same stamp

No computation and no checks: what is left of a hop is rclpy, the executor and Fast DDS.
Entities are made as the real nodes make theirs (``tensegrity_tools.ros_loop_entities``).
"""

from __future__ import annotations

import sys

from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from tensegrity_msgs.msg import MuscleForces, MuscleSensors, ValveCommand
from tensegrity_tools.node_main import run_node
from tensegrity_tools.ros_loop_entities import loop_publisher, loop_subscription


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


class LookupRelay(Node):
    def __init__(self):
        super().__init__('relay_lookup')
        qos = QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL
        )
        self.pub = loop_publisher(self, MuscleForces, 'muscle/forces', qos)
        loop_subscription(self, MuscleSensors, 'muscle/sensors', self.relay, qos)

    def relay(self, msg: MuscleSensors) -> None:
        self.pub.publish(MuscleForces(header=msg.header, force=[0.0] * 4, flag=[0] * 4))


class ControllerRelay(Node):
    def __init__(self):
        super().__init__('relay_controller')
        self.pub = loop_publisher(self, ValveCommand, 'valve/command', 100)
        self.seen: dict[int, int] = {}
        loop_subscription(self, MuscleSensors, 'muscle/sensors', self.arrived, 100)
        loop_subscription(self, MuscleForces, 'muscle/forces', self.arrived, 100)

    def arrived(self, msg) -> None:
        key = _stamp(msg)
        if self.seen.pop(key, None) is None:
            self.seen[key] = 1
            return
        self.pub.publish(ValveCommand(header=msg.header, command=[0] * 4))


class EchoRelay(Node):
    def __init__(self):
        super().__init__('relay_echo')
        self.pub = loop_publisher(self, ValveCommand, 'valve/command', 100)
        loop_subscription(self, MuscleSensors, 'muscle/sensors', self.relay, 100)

    def relay(self, msg: MuscleSensors) -> None:
        self.pub.publish(ValveCommand(header=msg.header, command=[0] * 4))


def main() -> int:
    role, ns = sys.argv[1], sys.argv[2]
    cls = {'lookup': LookupRelay, 'controller': ControllerRelay, 'echo': EchoRelay}[role]
    return run_node(cls, [sys.argv[0], '--ros-args', '-r', f'__ns:={ns}'])


if __name__ == '__main__':
    raise SystemExit(main())
