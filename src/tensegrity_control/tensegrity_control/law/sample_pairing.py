"""Pairing of sensor samples with the forces computed from them, by stamp.

The controller steps once per sensor sample, as soon as the force for that sample has
arrived. Both streams carry the sensor sample's stamp (integer nanoseconds here); either
may arrive first. A sample whose partner has not come within a few samples is reported
as missing.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any, Generic, TypeVar

S = TypeVar('S')
F = TypeVar('F')

__all__ = ['SamplePairer']


class SamplePairer(Generic[S, F]):
    """Match sensor and force messages with equal stamps.

    Parameters
    ----------
    capacity : int
        How many unmatched messages of each kind to keep (oldest dropped first).
    """

    def __init__(self, capacity: int = 32):
        if capacity < 1:
            raise ValueError('capacity must be >= 1')
        self.capacity = capacity
        self._sensors: OrderedDict[int, S] = OrderedDict()
        self._forces: OrderedDict[int, F] = OrderedDict()
        self.newest_sensor_stamp: int | None = None
        self.dropped = 0

    def _keep(self, store: OrderedDict[int, Any], stamp: int, item: Any) -> None:
        store[stamp] = item
        while len(store) > self.capacity:
            store.popitem(last=False)
            self.dropped += 1

    def add_sensor(self, stamp: int, sensor: S) -> tuple[S, F] | None:
        """Add a sensor sample; returns (sensor, force) if its force is already here."""
        if self.newest_sensor_stamp is None or stamp > self.newest_sensor_stamp:
            self.newest_sensor_stamp = stamp
        if stamp in self._forces:
            return sensor, self._forces.pop(stamp)
        self._keep(self._sensors, stamp, sensor)
        return None

    def add_force(self, stamp: int, force: F) -> tuple[S, F] | None:
        """Add a force message; returns (sensor, force) if its sensor sample is here."""
        if stamp in self._sensors:
            return self._sensors.pop(stamp), force
        self._keep(self._forces, stamp, force)
        return None

    def waiting_sensor(self, stamp: int) -> S | None:
        """The sensor sample ``stamp`` if it waits for its force (it stays waiting)."""
        return self._sensors.get(stamp)

    def missing_force(self, age: int) -> int | None:
        """Stamp of the oldest sensor sample still unmatched ``age`` ns after the newest one.

        Such samples are forgotten once reported.
        """
        if self.newest_sensor_stamp is None:
            return None
        limit = self.newest_sensor_stamp - age
        if not self._sensors or min(self._sensors) > limit:  # (the usual sample: none late)
            return None
        late = [s for s in self._sensors if s <= limit]
        for s in late:
            del self._sensors[s]
        return late[0] if late else None

    def forget(self, stamp: int) -> None:
        """Forget the unmatched sensors and forces of sample ``stamp``, if any."""
        self._sensors.pop(stamp, None)
        self._forces.pop(stamp, None)

    def clear(self) -> None:
        """Forget every unmatched message."""
        self._sensors.clear()
        self._forces.clear()

    def restart(self, stamp: int) -> None:
        """Forget everything: the sensor stream restarted at ``stamp`` (its newest now)."""
        self.clear()
        self.newest_sensor_stamp = stamp
