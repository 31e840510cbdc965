"""Build a force table from scattered (pressure, contraction, force) samples.

For a user's own calibration, e.g. an Instron test as thesis section 5.5.2: the muscle is
held at a pressure and pulled, giving many samples that lie on no grid. The table's node
values are the least-squares solution of "bilinear interpolation of the nodes reproduces
each sample", with a small smoothness penalty (discrete Laplacian) so that nodes without
nearby samples are filled in; the solve is sparse (``scipy.sparse.linalg.lsqr``). Forces
are clipped at 0 (a muscle only pulls) and the fit residual is reported.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike
from scipy.sparse.linalg import lsqr

from tensegrity_pneumatics.force_table import ForceTable

__all__ = ['TableFit', 'fit_force_table', 'read_samples']


@dataclass(frozen=True)
class TableFit:
    """A fitted table and how well it reproduces the samples."""

    table: ForceTable
    rms_residual: float  # [N]
    max_residual: float  # [N]
    samples: int


def _bilinear_weights(x: np.ndarray, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    i = np.clip(np.searchsorted(grid, x, side='right') - 1, 0, grid.size - 2)
    w = (x - grid[i]) / (grid[i + 1] - grid[i])
    return i, np.clip(w, 0.0, 1.0)


def _laplacian(n: int, m: int) -> sp.csr_matrix:
    def second_difference(k):
        return (
            sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(k - 2, k))
            if k > 2
            else sp.csr_matrix((0, k))
        )

    return sp.vstack(
        [sp.kron(second_difference(n), sp.eye(m)), sp.kron(sp.eye(n), second_difference(m))]
    ).tocsr()


def fit_force_table(
    pressure: ArrayLike,
    contraction: ArrayLike,
    force: ArrayLike,
    pressures: ArrayLike,
    contractions: ArrayLike,
    smoothing: float = 1e-3,
) -> TableFit:
    """Least-squares bilinear table through scattered samples.

    Parameters
    ----------
    pressure, contraction, force : array_like, shape (k,)
        Samples: gauge pressure [Pa], relative contraction [-], tension [N].
    pressures, contractions : array_like
        The table's grid (strictly increasing).
    smoothing : float
        Weight of the Laplacian penalty relative to the data (>= 0).

    Raises
    ------
    ValueError
        On mismatched or non-finite samples, or too few of them.
    """
    p = np.asarray(pressure, dtype=float).ravel()
    c = np.asarray(contraction, dtype=float).ravel()
    f = np.asarray(force, dtype=float).ravel()
    if not (p.size == c.size == f.size):
        raise ValueError('pressure, contraction and force need the same number of samples')
    if p.size < 4:
        raise ValueError('need at least 4 samples')
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(c)) and np.all(np.isfinite(f))):
        raise ValueError('samples contain NaN or infinite values')
    if smoothing < 0:
        raise ValueError('smoothing must be >= 0')
    gp = np.asarray(pressures, dtype=float)
    gc = np.asarray(contractions, dtype=float)
    n, m = gp.size, gc.size
    ip, wp = _bilinear_weights(p, gp)
    ic, wc = _bilinear_weights(c, gc)
    rows = np.repeat(np.arange(p.size), 4)
    cols = np.stack(
        [ip * m + ic, ip * m + ic + 1, (ip + 1) * m + ic, (ip + 1) * m + ic + 1], 1
    ).ravel()
    vals = np.stack([(1 - wp) * (1 - wc), (1 - wp) * wc, wp * (1 - wc), wp * wc], 1).ravel()
    A = sp.csr_matrix((vals, (rows, cols)), shape=(p.size, n * m))
    scale = np.sqrt(smoothing * p.size / max(n * m, 1))
    L = _laplacian(n, m) * scale
    system = sp.vstack([A, L]).tocsr()
    rhs = np.concatenate([f, np.zeros(L.shape[0])])
    nodes = lsqr(system, rhs, atol=1e-12, btol=1e-12, iter_lim=20 * n * m)[0]
    table = ForceTable(
        gp,
        gc,
        np.maximum(nodes.reshape(n, m), 0.0),
        source=f'fitted to {p.size} samples (tensegrity_pneumatics.table_fit)',
    )
    residual = table.lookup(p, c).force - f
    return TableFit(
        table, float(np.sqrt(np.mean(residual**2))), float(np.max(np.abs(residual))), int(p.size)
    )


def read_samples(path: str | Path, nominal_length: float | None = None):
    """Read samples from a CSV with header ``pressure_pa,contraction,force_n`` (or
    ``pressure_pa,displacement_m,force_n`` with ``nominal_length``: displacement from the
    nominal length, positive = contraction). Returns (pressure, contraction, force).
    """
    path = Path(path)
    try:
        lines = [
            ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith('#')
        ]
    except OSError as exc:
        raise ValueError(f'cannot read samples {path}: {exc.strerror}') from exc
    header = [h.strip() for h in lines[0].split(',')]
    if (
        header[0] != 'pressure_pa'
        or header[2] != 'force_n'
        or header[1] not in ('contraction', 'displacement_m')
    ):
        raise ValueError(f'{path}: header must be pressure_pa,contraction|displacement_m,force_n')
    try:
        data = np.array([[float(x) for x in ln.split(',')] for ln in lines[1:]])
    except ValueError as exc:
        raise ValueError(f'{path}: {exc}') from None
    if data.ndim != 2 or data.shape[1] != 3:
        raise ValueError(f'{path}: every row needs 3 values')
    c = data[:, 1]
    if header[1] == 'displacement_m':
        if not nominal_length:
            raise ValueError('displacement_m samples need the nominal length')
        c = c / nominal_length
    return data[:, 0], c, data[:, 2]
