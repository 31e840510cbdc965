"""The command-line tools (``tensegrity-*``); only those that talk to a running graph
import ROS (``demand_cli``).
"""
