"""ROS adapter: the interlocks' parameters, declared alike by the DAQ node and the plant node.

Both nodes put :data:`INTERLOCK_PARAMETERS` in their ``PARAMETERS`` table and build their
:class:`~tensegrity_tools.rig.interlocks.Interlocks` with :func:`interlock_settings`, so
that the real rig and the simulated one apply the same rules with the same defaults.
"""

from __future__ import annotations

from typing import Any, Mapping

from tensegrity_tools.rig.interlocks import PLAUSIBILITY_SAMPLES, InterlockSettings
from tensegrity_tools.rig.limits import (
    COMMAND_WATCHDOG,
    MUSCLE_RATED_PRESSURE,
    PLAUSIBLE_DISPLACEMENT,
    PRESSURE_LIMIT,
)
from tensegrity_tools.ros_parameters import ParameterSpec

__all__ = ['INTERLOCK_PARAMETERS', 'interlock_settings']

INTERLOCK_PARAMETERS = {
    'watchdog_timeout': ParameterSpec(
        COMMAND_WATCHDOG,
        'no command for this long -> all valves closed',
        's',
        (0.001, 1.0),
        read_only=True,
    ),
    'pressure_limit': ParameterSpec(
        PRESSURE_LIMIT,
        'gauge pressure above which the supply valve closes (never above the muscle rating)',
        'Pa',
        (1.0e4, MUSCLE_RATED_PRESSURE),
        read_only=True,
    ),
    'min_valve_dwell': ParameterSpec(
        0.0,
        'a valve re-opens only after this long closed (0: off; 0.05 keeps the valves at or '
        'below their rated 20 Hz, thesis Table 5.2); closing is never delayed',
        's',
        (0.0, 0.2),
        read_only=True,
    ),
    'displacement_limits': ParameterSpec(
        list(PLAUSIBLE_DISPLACEMENT),
        'plausible displacement: low, high (the stroke is +-36.25 mm); outside -> channel fault',
        'm',
        read_only=True,
    ),
    'plausibility_samples': ParameterSpec(
        PLAUSIBILITY_SAMPLES,
        'supply open this many samples with the pressure rising less than 5 kPa (below the '
        'supply) flags the pressure channel (0: off)',
        '',
        (0, 100000),
        read_only=True,
    ),
}


def interlock_settings(values: Mapping[str, Any], supply_pressure: float) -> InterlockSettings:
    """The settings from a node's declared parameter ``values`` and its supply, gauge [Pa].

    Raises ``ValueError`` (the node refuses to start) for a setting out of range.
    """
    return InterlockSettings(
        watchdog=float(values['watchdog_timeout']),
        pressure_limit=float(values['pressure_limit']),
        displacement_limits=tuple(float(x) for x in values['displacement_limits']),
        plausibility_samples=int(values['plausibility_samples']),
        supply_pressure=float(supply_pressure),
        min_valve_dwell=float(values['min_valve_dwell']),
    )
