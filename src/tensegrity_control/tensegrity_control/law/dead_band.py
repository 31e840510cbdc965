"""Dead-band (relay with dead zone) controller and sign detection.

Thesis section 4.2.1 and eq. (4.2).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ['dead_band', 'relay', 'sign_detect']


def dead_band(error: ArrayLike, tolerance: float | ArrayLike) -> np.ndarray:
    """Dead-band controller output for each error. Thesis eq. (4.2).

    ``G(e) = +1 if e > B; 0 if |e| <= B; -1 if e < -B``.

    Parameters
    ----------
    error : array_like
        Errors e (any unit, the same as ``tolerance``).
    tolerance : float or array_like
        Half-width B of the dead zone, >= 0 (scalar or one per error).

    Returns
    -------
    ndarray of int8
        -1, 0 or +1 for each error, same shape as ``error``.

    Raises
    ------
    ValueError
        If a tolerance is negative or not finite, or an error is NaN.

    Examples
    --------
    >>> dead_band([0.5e-3, -0.1e-3, -2e-3], 0.4e-3).tolist()
    [1, 0, -1]
    """
    e = np.asarray(error, dtype=float)
    b = np.asarray(tolerance, dtype=float)
    if not (np.isfinite(b).all() and (b >= 0).all()):
        raise ValueError(f'tolerance must be finite and >= 0, got {tolerance!r}')
    if np.isnan(e).any():
        raise ValueError('error contains NaN')
    return relay(e, b)


def relay(error: np.ndarray, tolerance: float | np.ndarray) -> np.ndarray:
    """:func:`dead_band` without the checks, for callers that have made them (any shape,
    a tolerance per error or one for all). The control step's compiled law applies the
    same rule (``tensegrity_control.law.multi_axis._relay``; ``tests/unit/test_multi_axis.py``
    checks the law against this written out in numpy).
    """
    return (error > tolerance).astype(np.int8) - (error < -tolerance).astype(np.int8)


def sign_detect(x: ArrayLike) -> np.ndarray:
    """Sign detection block: +1 for a positive input, -1 for a negative one, 0 otherwise.

    Thesis section 4.2.1 (the block after the sum of the position and force loops).

    Examples
    --------
    >>> sign_detect([2, 0, -1]).tolist()
    [1, 0, -1]
    """
    return np.sign(np.asarray(x)).astype(np.int8)
