"""Message array fields from numpy arrays and sequences (tensegrity_tools.fields)."""

import array

import numpy as np
import pytest

from tensegrity_tools.fields import field_buffer, float64_field, int8_field, uint8_field

CASES = (
    (float64_field, 'd', [0.5, -2.25, 1e300, np.nan]),
    (int8_field, 'b', [1, 0, -1, 127, -128]),
    (uint8_field, 'B', [0, 1, 4, 255]),
)


@pytest.mark.parametrize('convert, code, values', CASES)
def test_every_input_gives_the_fields_own_array(convert, code, values):
    """An ndarray of the field's type (whole, a strided view, a slice of a bigger buffer),
    one of another type, and a list: each gives an array.array of the field's type code
    holding the same values, in order."""
    want = array.array(code, values)
    native = np.array(values, dtype=np.dtype(code))
    spread = np.repeat(native, 2)[::2]  # a strided view: not contiguous
    inside = np.concatenate([native, native])[len(values) :]  # a view at an offset
    for given in (native, spread, inside, list(values), tuple(values)):
        got = convert(given)
        assert type(got) is array.array and got.typecode == code
        assert got.tobytes() == want.tobytes()  # bit for bit: a copy, no arithmetic
    if code != 'd':  # integers given as floats (exact); float64 has no wider type to try
        assert convert(native.astype(np.float64)).tobytes() == want.tobytes()


def test_a_field_is_a_copy():
    values = np.array([1.0, 2.0])
    field = float64_field(values)
    values[0] = 5.0
    assert field.tolist() == [1.0, 2.0]


def test_field_buffer_is_a_view_of_its_field():
    field, view = field_buffer('b', 3)
    view[:] = [1, -1, 0]
    assert field.typecode == 'b' and field.tolist() == [1, -1, 0]
