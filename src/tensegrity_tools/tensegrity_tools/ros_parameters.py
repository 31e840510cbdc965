"""ROS adapter: parameter descriptors shared by the nodes."""
from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor

__all__ = ['read_only']


def read_only(description: str) -> ParameterDescriptor:
    """A descriptor for a parameter that is set at start-up only."""
    return ParameterDescriptor(description=description, read_only=True)
