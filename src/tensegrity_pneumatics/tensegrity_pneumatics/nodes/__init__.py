"""ROS 2 node adapters (the only modules that import rclpy).

Each node's console script is its ``*_main`` below: the signal handlers are installed
before the node module (numba, scipy, rclpy) is imported
(:mod:`tensegrity_tools.node_signals`).
"""

from tensegrity_tools.node_signals import lazy_main

force_lookup_main = lazy_main('tensegrity_pneumatics.nodes.force_lookup_node')
plant_main = lazy_main('tensegrity_pneumatics.nodes.plant_node')
leak_detector_main = lazy_main('tensegrity_pneumatics.nodes.leak_detector_node')
kinematics_main = lazy_main('tensegrity_pneumatics.nodes.kinematics_node')
shape_main = lazy_main('tensegrity_pneumatics.nodes.shape_node')
