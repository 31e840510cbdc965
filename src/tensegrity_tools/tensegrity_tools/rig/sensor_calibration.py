"""Sensor calibration of the rig: voltages to gauge pressure and muscle displacement.

Thesis 5.2.4 and Table 5.5: pressure transducers 0-10 V for 0-10 bar gauge (1 V/bar, so
1e5 Pa/V); draw-wire sensors 0-10 V over 0-250 mm (0.04 V/mm, so 0.025 m/V). Per channel:

    pressure     [Pa] = pressure_gain * V + pressure_offset
    displacement [m]  = displacement_gain * V + displacement_offset

with displacement POSITIVE for CONTRACTION (MuscleSensors): the wire runs along the muscle,
so a contracting muscle pulls less wire out and the gain is negative (-0.025 m/V). The
displacement offset puts the zero at each muscle's mid-stroke length (12.5 % contraction,
thesis 5.3); ``tensegrity-daq-calibrate`` measures it with all valves closed.

File (YAML)::

    num_muscles: 4
    valid_voltage: [-0.1, 10.1]          # outside: a broken wire or a dead sensor
    pressure_gain: [1.0e+5, ...]         # Pa/V, one per muscle
    pressure_offset: [0.0, ...]          # Pa
    displacement_gain: [-0.025, ...]     # m/V
    displacement_offset: [0.125, ...]    # m
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from tensegrity_tools.parameter_files import load_yaml

__all__ = ['Calibration', 'PRESSURE_GAIN', 'DISPLACEMENT_GAIN']

#: Table 5.5: 1 V/bar -> Pa/V; 0.04 V/mm -> m/V (negative: contraction positive).
PRESSURE_GAIN = 1.0e5
DISPLACEMENT_GAIN = -1.0 / 40.0
_FIELDS = ('pressure_gain', 'pressure_offset', 'displacement_gain', 'displacement_offset')


@dataclass(frozen=True)
class Calibration:
    """Per-channel linear calibration (see the module docstring)."""

    pressure_gain: np.ndarray
    pressure_offset: np.ndarray
    displacement_gain: np.ndarray
    displacement_offset: np.ndarray
    valid_voltage: tuple[float, float] = (-0.1, 10.1)

    @property
    def num_muscles(self) -> int:
        """Number of muscles."""
        return self.pressure_gain.size

    @classmethod
    def nominal(cls, num_muscles: int = 4, zero_voltage: float = 5.0) -> 'Calibration':
        """Table 5.5 gains, zero displacement at ``zero_voltage`` on every wire sensor."""
        a = num_muscles
        return cls(
            np.full(a, PRESSURE_GAIN),
            np.zeros(a),
            np.full(a, DISPLACEMENT_GAIN),
            np.full(a, -DISPLACEMENT_GAIN * zero_voltage),
        )

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> 'Calibration':
        """The calibration from a mapping (a YAML file's content), checked."""
        if not isinstance(data, Mapping):
            raise ValueError('calibration: expected a mapping')
        unknown = set(data) - set(_FIELDS) - {'num_muscles', 'valid_voltage', 'notes', 'recorded'}
        if unknown:
            raise ValueError(f'calibration: unknown key(s) {sorted(unknown)}')
        a = data.get('num_muscles')
        if not isinstance(a, int) or isinstance(a, bool) or a < 1:
            raise ValueError('calibration.num_muscles: expected a positive integer')
        arrays = {}
        for name in _FIELDS:
            if name not in data:
                raise ValueError(f'calibration.{name}: missing')
            try:
                v = np.asarray(data[name], dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f'calibration.{name}: expected {a} numbers') from None
            if v.shape != (a,) or not np.all(np.isfinite(v)):
                raise ValueError(
                    f'calibration.{name}: expected {a} finite numbers, got {data[name]!r}'
                )
            if name.endswith('gain') and np.any(v == 0):
                raise ValueError(f'calibration.{name}: a gain of zero')
            arrays[name] = v
        valid = data.get('valid_voltage', [-0.1, 10.1])
        if not (isinstance(valid, list) and len(valid) == 2 and valid[0] < valid[1]):
            raise ValueError('calibration.valid_voltage: expected [low, high] with low < high')
        return cls(**arrays, valid_voltage=(float(valid[0]), float(valid[1])))

    @classmethod
    def load(cls, path: str | Path) -> 'Calibration':
        """Read a calibration file; a missing or malformed file raises ValueError."""
        path = Path(path)
        if not str(path) or not path.is_file():
            raise ValueError(
                f'calibration file {str(path)!r} not found: record one with '
                'tensegrity-daq-calibrate'
            )
        try:
            data = load_yaml(path.read_text())
        except yaml.YAMLError as exc:
            raise ValueError(f'calibration file {path}: not valid YAML: {exc}') from exc
        try:
            return cls.from_dict(data)
        except ValueError as exc:
            raise ValueError(f'calibration file {path}: {exc}') from None

    def to_dict(self) -> dict:
        """The calibration as a mapping (for YAML)."""
        out = {'num_muscles': self.num_muscles, 'valid_voltage': list(self.valid_voltage)}
        for name in _FIELDS:
            out[name] = [float(x) for x in getattr(self, name)]
        return out

    def convert(self, voltages: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pressure [Pa], displacement [m], channel status) from 2a voltages.

        Status per channel (MuscleSensors): 0 ok, 1 under range, 2 over range, 3 NaN.
        """
        v = np.asarray(voltages, dtype=float)
        a = self.num_muscles
        if v.shape != (2 * a,):
            raise ValueError(f'expected {2 * a} voltages, got {v.shape}')
        lo, hi = self.valid_voltage
        status = np.where(np.isnan(v), 3, np.where(v < lo, 1, np.where(v > hi, 2, 0))).astype(
            np.uint8
        )
        pressure = self.pressure_gain * v[:a] + self.pressure_offset
        displacement = self.displacement_gain * v[a:] + self.displacement_offset
        return pressure, displacement, status

    def with_zero(self, displacement_voltages: np.ndarray) -> 'Calibration':
        """A copy whose displacement is zero at these (mid-stroke) voltages."""
        v = np.asarray(displacement_voltages, dtype=float)
        if v.shape != (self.num_muscles,) or not np.all(np.isfinite(v)):
            raise ValueError('need one finite voltage per muscle')
        lo, hi = self.valid_voltage
        if np.any((v < lo) | (v > hi)):
            raise ValueError(f'zero voltages {v.tolist()} outside the sensor range {lo}..{hi} V')
        return Calibration(
            self.pressure_gain,
            self.pressure_offset,
            self.displacement_gain,
            -self.displacement_gain * v,
            self.valid_voltage,
        )
