"""ROS 2 node adapters (the only modules that import rclpy).

Each node's console script is its ``*_main`` below: the signal handlers are installed
before the node module (numba, scipy, rclpy) is imported
(:mod:`tensegrity_tools.node_signals`).
"""

from tensegrity_tools.node_signals import lazy_main

controller_main = lazy_main('tensegrity_control.nodes.controller_node')
demand_generator_main = lazy_main('tensegrity_control.nodes.demand_generator_node')
view_main = lazy_main('tensegrity_control.nodes.view_node')
