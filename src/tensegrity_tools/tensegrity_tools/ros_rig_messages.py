"""ROS adapter: the two messages a rig publishes, built in one place for the DAQ and the plant.

The simulated plant stands in for the DAQ node, so its ``muscle/sensors`` and
``valve/state`` must be the DAQ's field by field; both nodes build them here.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from builtin_interfaces.msg import Time

from tensegrity_msgs.msg import MuscleSensors, ValveState
from tensegrity_tools.fields import float64_field, int8_field, uint8_field

__all__ = ['sensors_message', 'valve_state_message']


def sensors_message(
    stamp: Time,
    pressure: np.ndarray,
    displacement: np.ndarray,
    voltage: np.ndarray,
    status: np.ndarray,
) -> MuscleSensors:
    """MuscleSensors of one sample: gauge pressure [Pa], displacement [m], voltages [V]."""
    msg = MuscleSensors(
        pressure=float64_field(pressure),
        displacement=float64_field(displacement),
        voltage=float64_field(voltage),
        channel_status=uint8_field(status),
    )
    msg.header.stamp = stamp
    return msg


def valve_state_message(
    stamp: Time,
    applied: np.ndarray,
    requested: np.ndarray,
    command_stamp: Time,
    overrides: Sequence[str],
    dropped: int,
    write_time: Time | None = None,
) -> ValveState:
    """ValveState of one write: the outputs (-1/0/+1) answering the sample ``stamp``, the
    command in force, and when they were written (``write_time``; the sample's own time if
    None).
    """
    msg = ValveState(
        applied=int8_field(applied),
        requested=int8_field(requested),
        command_stamp=command_stamp,
        overrides=list(overrides),
        dropped_commands=int(dropped),
    )
    msg.header.stamp = stamp
    msg.write_time = stamp if write_time is None else write_time
    return msg
