"""tensegrity_tools.ros_clock.NodeClock: the node's ROS time, system or simulated."""

from __future__ import annotations

import time

from tensegrity_tools.ros_clock import NodeClock


def test_without_sim_time_it_reads_the_system_clock_as_the_node_clock_does(ros):
    clock = NodeClock(ros.node)
    before = ros.node.get_clock().now().nanoseconds
    ours = clock()
    after = ros.node.get_clock().now().nanoseconds
    assert before <= ours <= after  # the same clock (CLOCK_REALTIME), read in between
    assert abs(ours - time.time_ns()) < 50_000_000  # (a loaded CI machine: 50 ms)


def test_with_sim_time_it_follows_the_clock_topic(ros):
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    node = ros.rclpy.create_node(
        'sim_clock_probe', parameter_overrides=[Parameter('use_sim_time', value=True)]
    )
    ros.executor.add_node(node)
    try:
        clock = NodeClock(node)
        assert clock() == node.get_clock().now().nanoseconds == 0  # no /clock yet
        pub = ros.node.create_publisher(Clock, '/clock', 10)
        sim = Clock()
        sim.clock.sec, sim.clock.nanosec = 1234, 5678
        ros.send_until(lambda: pub.publish(sim), lambda: clock() != 0, 10.0, 'the sim time')
        assert clock() == node.get_clock().now().nanoseconds == 1234 * 10**9 + 5678
    finally:
        ros.executor.remove_node(node)
        node.destroy_node()


def test_it_follows_use_sim_time_set_while_running(ros):
    from rclpy.parameter import Parameter

    node = ros.rclpy.create_node('sim_switch_probe')
    try:
        clock = NodeClock(node)
        assert abs(clock() - time.time_ns()) < 50_000_000  # the system clock
        assert node.set_parameters([Parameter('use_sim_time', value=True)])[0].successful
        assert clock() == node.get_clock().now().nanoseconds == 0  # sim time, no /clock yet
        assert node.set_parameters([Parameter('use_sim_time', value=False)])[0].successful
        assert abs(clock() - time.time_ns()) < 50_000_000
    finally:
        node.destroy_node()
