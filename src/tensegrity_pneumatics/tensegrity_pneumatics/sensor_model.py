"""The rig's sensors as the simulated plant reports them (thesis 5.2.4, Table 5.5).

Pressure transducer 1 V/bar gauge; draw-wire sensor 0.04 V/mm, 5 V at mid-stroke,
positive displacement (contraction) lowering the voltage; the NI board's 16-bit
quantisation over +-10 V; optional Gaussian voltage noise with a seed. The voltages are
converted back with the DAQ node's nominal calibration
(:meth:`tensegrity_tools.rig.sensor_calibration.Calibration.nominal`), so the plant's MuscleSensors
carry the same quantities, units and status codes as the real rig's.
"""

from __future__ import annotations

import numba
import numpy as np

from tensegrity_tools.rig.sensor_calibration import Calibration

__all__ = ['SensorModel', 'ADC_LSB', 'sense']

#: One step of a 16-bit converter over +-10 V [V].
ADC_LSB = 20.0 / 65536


@numba.njit(cache=True)
def sense(gauge, disp, pg, po, dg, do, lo, hi, noise, v, p, d, status):
    """One sample of the sensor chain, compiled; outputs in place.

    Per channel: the voltage of the transducer (pressures first, then displacements:
    ``(x - offset) / gain``), plus ``noise`` [V], quantised to :data:`ADC_LSB` and
    limited to the board's range; its status as
    :meth:`tensegrity_tools.rig.sensor_calibration.Calibration.convert` gives it (0 ok,
    1 under ``lo``, 2 over ``hi``, 3 NaN; ``status`` has 2a entries) and the value
    converted back with the same calibration (``gain * v + offset``; tests check the two
    agree).
    """
    a = gauge.size
    for k in range(2 * a):
        j = k % a
        if k < a:
            x = (gauge[j] - po[j]) / pg[j]
        else:
            x = (disp[j] - do[j]) / dg[j]
        q = np.rint((x + noise[k]) / ADC_LSB) * ADC_LSB
        if q < -10.0:
            q = -10.0
        elif q > 10.0 - ADC_LSB:
            q = 10.0 - ADC_LSB
        v[k] = q
        status[k] = 3 if np.isnan(q) else (1 if q < lo else (2 if q > hi else 0))
        if k < a:
            p[j] = pg[j] * q + po[j]
        else:
            d[j] = dg[j] * q + do[j]


class SensorModel:
    """The rig's sensors and ADC (see the module docstring), with seeded noise [V]."""

    def __init__(self, num_muscles: int, noise_voltage: float = 0.0, seed: int = 0):
        if noise_voltage < 0:
            raise ValueError('noise_voltage must be >= 0')
        self.calibration = Calibration.nominal(num_muscles)
        self.noise = noise_voltage
        self.rng = np.random.default_rng(seed)
        self.channels = 2 * num_muscles  # pressures, then displacements

    def draw_noise(self, samples: int | None = None) -> np.ndarray:
        """The next noise voltages [V]: one sample's 2a (pressures, then displacements), or
        ``samples`` rows of them, in the order :meth:`measure` would draw them.
        """
        shape = self.channels if samples is None else (samples, self.channels)
        if not self.noise:
            return np.zeros(shape)
        return self.rng.normal(0.0, self.noise, shape)

    def measure(self, gauge_pressure, displacement):
        """(voltages [V], pressure [Pa], displacement [m], channel status) of one sample:
        2a voltages and statuses (pressures, then displacements), a pressures and
        displacements.
        """
        c = self.calibration
        a = c.num_muscles
        v, p, d = np.empty(2 * a), np.empty(a), np.empty(a)
        status = np.empty(2 * a, dtype=np.uint8)
        lo, hi = c.valid_voltage
        sense(
            np.asarray(gauge_pressure, float), np.asarray(displacement, float),
            c.pressure_gain, c.pressure_offset, c.displacement_gain, c.displacement_offset,
            lo, hi, self.draw_noise(), v, p, d, status,
        )  # fmt: skip
        return v, p, d, status
