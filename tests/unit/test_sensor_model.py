"""The simulated sensor chain: its compiled kernel against the DAQ's calibration."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tensegrity_pneumatics.sensor_model import ADC_LSB, SensorModel
from tensegrity_tools.rig.sensor_calibration import Calibration


def _by_the_calibration(gauge, displacement, noise):
    """The chain written out in numpy with the DAQ node's own conversion."""
    c = Calibration.nominal(4)
    v = np.concatenate(
        (
            (gauge - c.pressure_offset) / c.pressure_gain,
            (displacement - c.displacement_offset) / c.displacement_gain,
        )
    )
    v = np.clip(np.round((v + noise) / ADC_LSB) * ADC_LSB, -10.0, 10.0 - ADC_LSB)
    return (v, *c.convert(v))


@settings(max_examples=300, deadline=None)
@given(
    gauge=st.lists(st.floats(-2e5, 12e5), min_size=4, max_size=4),
    displacement=st.lists(st.floats(-0.2, 0.2), min_size=4, max_size=4),
)
def test_the_compiled_chain_equals_the_calibrations_conversion(gauge, displacement):
    # Inside and outside the valid range (statuses 1 and 2), quantised and clipped.
    got = SensorModel(4).measure(gauge, displacement)
    want = _by_the_calibration(np.array(gauge), np.array(displacement), np.zeros(8))
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g, w)


def test_noise_is_drawn_per_sample_in_the_order_draw_noise_gives_it():
    # The compiled scenario loop draws a run's noise at once: the same stream.
    ahead = SensorModel(4, noise_voltage=0.002, seed=7).draw_noise(50)
    model = SensorModel(4, noise_voltage=0.002, seed=7)
    rng = np.random.default_rng(0)
    for row in ahead:
        gauge, disp = rng.uniform(0, 6e5, 4), rng.uniform(-0.03, 0.03, 4)
        got = model.measure(gauge, disp)
        for g, w in zip(got, _by_the_calibration(gauge, disp, row)):
            np.testing.assert_array_equal(g, w)
    assert 0.0015 < ahead.std() < 0.0025  # [V]


def test_a_nan_reading_has_status_3():
    _, p, _, status = SensorModel(4).measure([np.nan, 1e5, 1e5, 1e5], [0.0] * 4)
    assert np.isnan(p[0]) and status.tolist() == [3, 0, 0, 0, 0, 0, 0, 0]
