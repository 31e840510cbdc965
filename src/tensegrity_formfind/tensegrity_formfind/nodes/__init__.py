"""ROS 2 node adapters (the only modules that import rclpy).

Each node's console script is its ``*_main`` below: the signal handlers are installed
before the node module (numba, scipy, rclpy) is imported
(:mod:`tensegrity_tools.node_signals`).
"""

from tensegrity_tools.node_signals import lazy_main

formfind_service_main = lazy_main('tensegrity_formfind.nodes.formfind_service_node')
