"""The rig's interlocks in the order it applies them, for the DAQ and the simulated plant.

The DAQ node (the real rig) and the plant node (the simulated one) both run every sample
through one :class:`Interlocks`, so that a study that passes in simulation meets the
same rules on the rig (as ros2_control puts its mock hardware behind the real one's
interface). Per sample:

1. :meth:`Interlocks.sensor_status`: a displacement outside the plausible range, and a
   pressure channel latched as implausible
   (:class:`~tensegrity_tools.rig.plausibility.SupplyPlausibility`), mark their channels
   faulty;
2. :meth:`Interlocks.outputs`: :func:`~tensegrity_tools.rig.valve_safety.valve_outputs`
   (hold-all reasons, the watchdog, an invalid command, a faulty channel, over-pressure,
   never both valves of a muscle), then the valve dwell
   (:class:`~tensegrity_tools.rig.valve_safety.ValveDwell`);
3. :meth:`Interlocks.written`: the outputs as written feed the plausibility check.

No ROS: ``tests/unit/test_interlocks.py`` drives it directly, and
``tests/integration/test_interlocks_equivalence.py`` drives the DAQ node and the plant node
with the same commands and compares their valve outputs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_tools.rig.limits import (
    COMMAND_WATCHDOG,
    MUSCLE_RATED_PRESSURE,
    PLAUSIBLE_DISPLACEMENT,
    PRESSURE_LIMIT,
    STATUS_INVALID,
    STATUS_OK,
    SUPPLY_PRESSURE,
)
from tensegrity_tools.rig.plausibility import SupplyPlausibility, displacement_status
from tensegrity_tools.rig.valve_safety import ValveDwell, ValveState, valve_outputs

__all__ = ['InterlockSettings', 'Interlocks', 'channel_ok']

#: Default number of samples a supply valve stays open before the rise is checked (0.5 s).
PLAUSIBILITY_SAMPLES = 50


@dataclass(frozen=True)
class InterlockSettings:
    """The interlocks' parameters (the DAQ node's and the plant node's parameters).

    Parameters
    ----------
    watchdog : float
        A command older than this holds every valve [s].
    pressure_limit : float
        Gauge pressure [Pa] above which a supply valve stays closed; at most the muscle's
        rating.
    displacement_limits : (float, float)
        Plausible displacement (low < 0 < high) [m]; outside, the channel is faulty.
    plausibility_samples : int
        A supply valve open this many samples while the pressure rises less than 5 kPa
        (below the supply) flags the pressure channel; 0 turns it off.
    supply_pressure : float
        Supply pressure, gauge [Pa].
    min_valve_dwell : float
        A valve re-opens only after this long closed [s] (0: off; 0.05 keeps the valves at
        their rated 20 Hz, thesis Table 5.2).
    """

    watchdog: float = COMMAND_WATCHDOG
    pressure_limit: float = PRESSURE_LIMIT
    displacement_limits: tuple[float, float] = PLAUSIBLE_DISPLACEMENT
    plausibility_samples: int = PLAUSIBILITY_SAMPLES
    supply_pressure: float = SUPPLY_PRESSURE
    min_valve_dwell: float = 0.0

    def __post_init__(self) -> None:
        problem = self.problem()
        if problem:
            raise ValueError(problem)

    def problem(self) -> str:
        """What is wrong with these settings ('' if nothing)."""
        limits = tuple(self.displacement_limits)
        if len(limits) != 2 or not (limits[0] < 0 < limits[1]):
            return f'displacement_limits must be [low < 0, high > 0] [m], got {list(limits)}'
        if not (0 < self.watchdog <= 1.0):
            return f'watchdog must be in (0, 1] s, got {self.watchdog!r}'
        if not (0 < self.pressure_limit <= MUSCLE_RATED_PRESSURE):
            return (
                f'pressure_limit must be in (0, {MUSCLE_RATED_PRESSURE:g}] Pa (the muscle '
                f'rating), got {self.pressure_limit!r}'
            )
        if not (self.plausibility_samples >= 0 and self.supply_pressure > 0):
            return 'plausibility_samples must be >= 0 and supply_pressure > 0'
        if not (np.isfinite(self.min_valve_dwell) and self.min_valve_dwell >= 0):
            return f'min_valve_dwell must be >= 0 s, got {self.min_valve_dwell!r}'
        return ''


def channel_ok(status: ArrayLike) -> np.ndarray:
    """Per muscle: both of its channels (pressure i, displacement a + i) are ok."""
    s = np.asarray(status)
    a = s.size // 2
    return (s[:a] == STATUS_OK) & (s[a:] == STATUS_OK)


class Interlocks:
    """Every rule between a valve command and the valves, for ``num_muscles`` muscles."""

    def __init__(self, num_muscles: int, settings: InterlockSettings | None = None):
        self.settings = settings or InterlockSettings()
        s = self.settings
        self.num_muscles = int(num_muscles)
        self.plausibility = SupplyPlausibility(
            self.num_muscles, s.plausibility_samples, supply_pressure=s.supply_pressure
        )
        self.dwell = ValveDwell(self.num_muscles, s.min_valve_dwell)

    @property
    def implausible(self) -> list[int]:
        """The muscles whose pressure channel is latched as implausible."""
        return np.flatnonzero(self.plausibility.flagged).tolist()

    def sensor_status(self, displacement: ArrayLike, status: ArrayLike) -> np.ndarray:
        """The channel status (2a, pressure channels first) after the plausibility checks."""
        a = self.num_muscles
        out = np.array(status, dtype=np.uint8)
        wire = displacement_status(displacement, self.settings.displacement_limits)
        out[a:] = np.where(out[a:] == STATUS_OK, wire, out[a:])
        out[:a][self.plausibility.flagged] = STATUS_INVALID
        return out

    def outputs(
        self,
        command: ArrayLike | None,
        command_age: float,
        pressure: ArrayLike,
        status: ArrayLike,
        now: float,
        hold_all: str = '',
    ) -> ValveState:
        """The valves for this sample: ``command`` (``command_age`` [s] old, None if none)
        through every rule, given the gauge ``pressure`` [Pa] and the channel ``status``
        (from :meth:`sensor_status`); ``now`` [s] times the dwell; ``hold_all`` non-empty
        holds everything for that reason.
        """
        state = valve_outputs(
            command,
            command_age,
            self.settings.watchdog,
            pressure,
            self.settings.pressure_limit,
            channel_ok(status),
            hold_all,
        )
        return self.dwell.apply(state, now)

    def written(self, state: ValveState, pressure: ArrayLike) -> None:
        """The outputs as written reach the valves: the plausibility check takes them."""
        self.plausibility.update(state.supply, pressure)
