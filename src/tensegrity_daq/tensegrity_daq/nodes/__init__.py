"""ROS 2 node adapters (the only modules that import rclpy).

Each node's console script is its ``*_main`` below: the signal handlers are installed
before the node module (numba, scipy, rclpy) is imported
(:mod:`tensegrity_tools.node_signals`).
"""

from tensegrity_tools.node_signals import lazy_main

daq_main = lazy_main('tensegrity_daq.nodes.daq_node')
