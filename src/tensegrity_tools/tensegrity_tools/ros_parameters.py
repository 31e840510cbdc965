"""ROS adapter: every node declares its parameters from one table of :class:`ParameterSpec`.

Each entry gives the default, a description, the unit (SI, shown in the description as
``[unit]``, as ``ros2 param describe`` prints it), an optional range that rclpy enforces,
and whether the parameter is read-only (set at start-up only)::

    PARAMETERS = {
        'sample_rate': ParameterSpec(100.0, 'sample rate', 'Hz', (1.0, 10000.0), read_only=True),
    }
    values = declare_parameters(node, PARAMETERS)   # {'sample_rate': 100.0}

A node that allows run-time changes validates a change in its on-set callback (accept or
refuse, changing nothing) and applies it in its post-set callback.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

__all__ = ['ParameterSpec', 'declare_parameters', 'fetch_parameters']


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter of a node.

    Parameters
    ----------
    default : bool, int, float, str or list
        The default value (its type is the parameter's type; an empty list allows any
        array type).
    description : str
        What the parameter sets.
    unit : str
        SI unit ('' for none), appended to the description as ``[unit]``.
    limits : (low, high), optional
        Inclusive range for an int or float parameter, enforced by rclpy.
    read_only : bool
        Set at start-up only.
    """

    default: Any
    description: str
    unit: str = ''
    limits: tuple[float, float] | None = None
    read_only: bool = False

    def descriptor(self) -> ParameterDescriptor:
        """The rcl_interfaces descriptor of this parameter."""
        text = f'{self.description} [{self.unit}]' if self.unit else self.description
        d = ParameterDescriptor(
            description=text,
            read_only=self.read_only,
            dynamic_typing=isinstance(self.default, list) and not self.default,
        )
        if self.limits is not None and isinstance(self.default, bool):
            raise ValueError('a bool parameter has no range')
        if self.limits is not None and isinstance(self.default, float):
            d.floating_point_range = [
                FloatingPointRange(
                    from_value=float(self.limits[0]), to_value=float(self.limits[1])
                )
            ]
        elif self.limits is not None and isinstance(self.default, int):
            d.integer_range = [
                IntegerRange(from_value=int(self.limits[0]), to_value=int(self.limits[1]), step=1)
            ]
        return d


def declare_parameters(node: Any, specs: Mapping[str, ParameterSpec]) -> dict[str, Any]:
    """Declare every parameter of ``specs`` on ``node``; returns name -> value."""
    return {
        name: node.declare_parameter(name, spec.default, spec.descriptor()).value
        for name, spec in specs.items()
    }


def fetch_parameters(
    node: Any, target: str, names: list[str], timeout: float = 5.0
) -> dict[str, Any]:
    """The values of parameters ``names`` of the running node ``target`` (its fully
    qualified name), asked over its ``get_parameters`` service from ``node``.

    Raises
    ------
    TimeoutError
        If no such node answers within ``timeout`` [s].
    """
    import time

    import rclpy
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python

    client = node.create_client(GetParameters, f'{target.rstrip("/")}/get_parameters')
    try:
        deadline = time.monotonic() + timeout
        while not client.service_is_ready():
            if time.monotonic() > deadline:
                raise TimeoutError(f'no node {target} answered within {timeout:g} s')
            rclpy.spin_once(node, timeout_sec=0.05)
        future = client.call_async(GetParameters.Request(names=names))
        while not future.done():
            if time.monotonic() > deadline:
                raise TimeoutError(f'{target} did not answer get_parameters in {timeout:g} s')
            rclpy.spin_once(node, timeout_sec=0.05)
        values = [parameter_value_to_python(v) for v in future.result().values]
    finally:
        node.destroy_client(client)
    return {n: v for n, v in zip(names, values) if v is not None}
