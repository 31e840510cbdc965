"""Fast conversion of numpy arrays to message array fields.

rosidl's Python setters accept ``array.array`` of the field's own type code without
checking every element; a list is checked element by element, which costs more than
the control step itself. Use these when filling messages in a real-time callback.
"""

from __future__ import annotations

import array

import numpy as np
from numpy.typing import ArrayLike

__all__ = ['float64_field', 'int8_field', 'uint8_field', 'time_ns']


def time_ns(stamp) -> int:
    """A ``builtin_interfaces/Time`` (a header's stamp, a Clock's time) in nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _field(values: ArrayLike, dtype: str, code: str) -> array.array:
    out = array.array(code)
    out.frombytes(np.ascontiguousarray(values, dtype=dtype).tobytes())
    return out


def float64_field(values: ArrayLike) -> array.array:
    """``float64[]`` field value."""
    return _field(values, '<f8', 'd')


def int8_field(values: ArrayLike) -> array.array:
    """``int8[]`` field value."""
    return _field(values, 'i1', 'b')


def uint8_field(values: ArrayLike) -> array.array:
    """``uint8[]`` field value."""
    return _field(values, 'u1', 'B')
