import numpy as np
import pytest

from tensegrity_control.law.dead_band import dead_band, sign_detect


@pytest.mark.parametrize('error, expected', [(0.5, 1), (0.4, 0), (-0.4, 0), (-0.41, -1), (0.0, 0)])
def test_dead_band_matches_eq_4_2(error, expected):
    assert dead_band(error, 0.4) == expected


def test_dead_band_per_element_tolerance():
    np.testing.assert_array_equal(dead_band([1.0, 1.0], [0.5, 2.0]), [1, 0])


@pytest.mark.parametrize('bad', [-1.0, np.nan, np.inf])
def test_dead_band_rejects_bad_tolerance(bad):
    with pytest.raises(ValueError, match='tolerance'):
        dead_band(1.0, bad)


def test_dead_band_rejects_nan_error():
    with pytest.raises(ValueError, match='NaN'):
        dead_band([0.0, np.nan], 0.1)


def test_zero_tolerance_is_bang_bang_with_rest_at_zero():
    np.testing.assert_array_equal(dead_band([-1e-9, 0.0, 1e-9], 0.0), [-1, 0, 1])


def test_sign_detect():
    np.testing.assert_array_equal(sign_detect([-2, 0, 3, -0.0]), [-1, 0, 1, 0])
