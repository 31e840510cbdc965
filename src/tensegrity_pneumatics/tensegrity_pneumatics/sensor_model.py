"""The rig's sensors as the simulated plant reports them (thesis 5.2.4, Table 5.5).

Pressure transducer 1 V/bar gauge; draw-wire sensor 0.04 V/mm, 5 V at mid-stroke,
positive displacement (contraction) lowering the voltage; the NI board's 16-bit
quantisation over +-10 V; optional Gaussian voltage noise with a seed. The voltages are
converted back with the DAQ node's nominal calibration
(:meth:`tensegrity_tools.sensor_calibration.Calibration.nominal`), so the plant's MuscleSensors
carry the same quantities, units and status codes as the real rig's.
"""

from __future__ import annotations

import numpy as np

from tensegrity_tools.sensor_calibration import Calibration

__all__ = ['SensorModel', 'ADC_LSB']

#: One step of a 16-bit converter over +-10 V [V].
ADC_LSB = 20.0 / 65536


class SensorModel:
    """The rig's sensors and ADC (see the module docstring), with seeded noise [V]."""

    def __init__(self, num_muscles: int, noise_voltage: float = 0.0, seed: int = 0):
        if noise_voltage < 0:
            raise ValueError('noise_voltage must be >= 0')
        self.calibration = Calibration.nominal(num_muscles)
        self.noise = noise_voltage
        self.rng = np.random.default_rng(seed)

    def voltages(self, gauge_pressure: np.ndarray, displacement: np.ndarray) -> np.ndarray:
        """The 2a quantised voltages of one sample [V]."""
        c = self.calibration
        v = np.concatenate(
            (
                (gauge_pressure - c.pressure_offset) / c.pressure_gain,
                (displacement - c.displacement_offset) / c.displacement_gain,
            )
        )
        if self.noise:
            v = v + self.rng.normal(0.0, self.noise, v.size)
        # (minimum/maximum: np.clip costs several times more on 8 values.)
        return np.minimum(np.maximum(np.round(v / ADC_LSB) * ADC_LSB, -10.0), 10.0 - ADC_LSB)

    def measure(self, gauge_pressure, displacement):
        """(voltages, pressure [Pa], displacement [m], channel status) of one sample."""
        v = self.voltages(np.asarray(gauge_pressure, float), np.asarray(displacement, float))
        p, d, status = self.calibration.convert(v)
        return v, p, d, status
