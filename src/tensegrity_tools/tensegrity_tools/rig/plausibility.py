"""Plausibility of the rig's sensors beyond their voltage range (no ROS).

A channel inside its voltage range can still be wrong: a draw-wire sensor that reads a
displacement the muscle cannot reach (a slipped or broken wire reads 0 V, i.e. 125 mm
of contraction), or a pressure transducer that reads a constant while its muscle is
filled (a dead transducer reads 0 V, i.e. 0 bar gauge, which is also a vented muscle).

- :func:`displacement_status`: outside the muscle's stroke plus a margin -> out of range;
- :class:`SupplyPlausibility`: a supply valve open for ``samples`` samples while the
  pressure rose by less than ``min_rise`` and stayed below ``supply_pressure - margin``
  -> that muscle's pressure channel is implausible, latched until the node restarts (a
  human must look at it).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_tools.rig.limits import STATUS_OVER_RANGE, STATUS_UNDER_RANGE, SUPPLY_PRESSURE

__all__ = ['displacement_status', 'SupplyPlausibility']


def displacement_status(displacement: ArrayLike, limits: tuple[float, float]) -> np.ndarray:
    """Per channel: 0 inside ``limits`` [m], else under or over range (NaN: over)."""
    d = np.asarray(displacement, dtype=float)
    low, high = limits
    status = np.zeros(d.size, dtype=np.uint8)
    status[d < low] = STATUS_UNDER_RANGE
    status[~(d <= high) & ~(d < low)] = STATUS_OVER_RANGE
    return status


class SupplyPlausibility:
    """Flags a muscle whose pressure does not rise while its supply valve is open.

    Parameters
    ----------
    num_muscles : int
    samples : int
        Consecutive samples with the supply valve open before the check applies (0: off).
    min_rise : float
        Smallest pressure rise expected over those samples [Pa].
    supply_pressure : float
        Supply pressure, gauge [Pa]; a muscle within ``margin`` of it cannot rise further.
    margin : float
        [Pa].
    """

    def __init__(
        self,
        num_muscles: int,
        samples: int = 50,
        min_rise: float = 5.0e3,
        supply_pressure: float = SUPPLY_PRESSURE,
        margin: float = 0.5e5,
    ):
        if samples < 0 or min_rise <= 0:
            raise ValueError('samples must be >= 0 and min_rise > 0')
        self.samples, self.min_rise = samples, min_rise
        self.ceiling = supply_pressure - margin
        self.open_for = np.zeros(num_muscles, dtype=int)
        self.start_pressure = np.zeros(num_muscles)
        self.flagged = np.zeros(num_muscles, dtype=bool)

    def update(self, supply_open: ArrayLike, pressure: ArrayLike) -> np.ndarray:
        """Take one sample (the supply valves as written, the pressures read); returns
        the muscles flagged so far (latched).
        """
        if self.samples == 0:
            return self.flagged
        is_open = np.asarray(supply_open, dtype=bool)
        p = np.asarray(pressure, dtype=float)
        starting = is_open & (self.open_for == 0)
        self.start_pressure[starting] = p[starting]
        self.open_for = np.where(is_open, self.open_for + 1, 0)
        due = is_open & (self.open_for >= self.samples)
        stuck = due & (p - self.start_pressure < self.min_rise) & (p < self.ceiling)
        self.flagged |= stuck
        return self.flagged
