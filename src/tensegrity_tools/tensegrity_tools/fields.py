"""Fast conversion of numpy arrays to message array fields.

rosidl's Python setters accept ``array.array`` of the field's own type code without
checking every element; a list is checked element by element, which costs more than
the control step itself. Use these when filling messages in a real-time callback.
"""

from __future__ import annotations

import array

import numpy as np
from numpy.typing import ArrayLike

__all__ = ['field_buffer', 'float64_field', 'int8_field', 'uint8_field', 'time_ns']


def time_ns(stamp) -> int:
    """A ``builtin_interfaces/Time`` (a header's stamp, a Clock's time) in nanoseconds."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _field(values: ArrayLike, dtype: np.dtype, code: str) -> array.array:
    if type(values) is np.ndarray and values.dtype is dtype:  # the usual case: one copy
        return array.array(code, values.tobytes())
    return array.array(code, np.ascontiguousarray(values, dtype=dtype).tobytes())


_FLOAT64, _INT8, _UINT8 = np.dtype(np.float64), np.dtype(np.int8), np.dtype(np.uint8)


def float64_field(values: ArrayLike) -> array.array:
    """``float64[]`` field value."""
    return _field(values, _FLOAT64, 'd')


def int8_field(values: ArrayLike) -> array.array:
    """``int8[]`` field value."""
    return _field(values, _INT8, 'b')


def uint8_field(values: ArrayLike) -> array.array:
    """``uint8[]`` field value."""
    return _field(values, _UINT8, 'B')


def field_buffer(code: str, size: int) -> tuple[array.array, np.ndarray]:
    """An ``array.array`` field value of type ``code`` (``'d'`` float64, ``'b'`` int8,
    ``'B'`` uint8) and a numpy view of its memory, for a message refilled every sample:
    the node (or a compiled kernel) writes into the view and sets the field, with no
    conversion on the sample's path. The buffer keeps its size (it is exported).

    Examples
    --------
    >>> field, view = field_buffer('d', 2)
    >>> view[:] = 1.5, -2.0
    >>> field
    array('d', [1.5, -2.0])
    """
    field = array.array(code, bytes(array.array(code).itemsize * size))
    return field, np.frombuffer(field, dtype=np.dtype(code))
