"""The 2-D muscle force lookup table: (gauge pressure, contraction) -> tension.

Thesis sections 5.5.2 and 6.2.1: the rig estimates each muscle's force from its pressure
and displacement with a table measured on an Instron machine; the force is never
negative (a muscle only pulls).

Axes: gauge pressure [Pa] and relative contraction ``kappa = 1 - L / L_nominal`` (0 at the
nominal, unpressurised length; 0.25 is the DMSP's maximum). Interpolation is bilinear
(checked in the tests against
:class:`scipy.interpolate.RegularGridInterpolator`); a point outside the table is clamped
to its edge and flagged.

CSV format (``ForceTable.from_csv`` / ``to_csv``)::

    # any comment lines
    # axis: contraction            <- or 'displacement_m' (then the columns are lengths
    #                                 change from nominal, positive = contraction) [m]
    # nominal_length_m: 0.290      <- needed with 'displacement_m'
    pressure_pa,0.0,0.05,0.10,...  <- header: column axis values
    0,0,0,0,...                    <- one row per pressure [Pa gauge]: forces [N]
    100000,150.0,90.0,...

Rows and columns strictly increasing, every force finite and >= 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    'ForceTable',
    'LookupResult',
    'default_table',
    'convert_dmsp20_300_map',
    'contraction_from_displacement',
    'bilinear_force',
    'DEFAULT_TABLE_FILE',
]

DEFAULT_TABLE_FILE = Path(__file__).parent / 'data' / 'dmsp20_290_force_table.csv'
#: Zero-contraction length of the published DMSP-20-300 map [m] (see the CSV's header).
DMSP20_300_ZERO_LENGTH = 0.296


def contraction_from_displacement(
    displacement: ArrayLike, zero_length: ArrayLike, nominal_length: float
) -> np.ndarray:
    """Relative contraction of a muscle displaced from its zero length.

    ``L = zero_length - displacement`` (displacement positive = contraction, as in
    MuscleSensors) and ``kappa = 1 - L / nominal_length``.

    Examples
    --------
    >>> float(contraction_from_displacement(0.0, 0.25375, 0.29))   # mid-stroke: 12.5 %
    0.125
    """
    L = np.asarray(zero_length, dtype=float) - np.asarray(displacement, dtype=float)
    return 1.0 - L / nominal_length


@dataclass(frozen=True)
class LookupResult:
    """Forces [N] and, per point, whether it was clamped to the table's edge."""

    force: np.ndarray
    clamped: np.ndarray


@numba.njit(cache=True)
def bilinear_force(P, C, F, p, c):
    """Force [N] at gauge pressure ``p`` [Pa] and contraction ``c`` on the grid (P, C, F):
    bilinear, clamped to the grid's edge, never negative. Returns ``(force, clamped)``;
    NaN in, NaN out (not clamped). Compiled: the force lookup node (through
    :meth:`ForceTable.lookup`) and the simulated rig use this one function.
    """
    if np.isnan(p) or np.isnan(c):
        return np.nan, False
    pc = min(max(p, P[0]), P[-1])
    cc = min(max(c, C[0]), C[-1])
    i = min(max(np.searchsorted(P, pc, side='right') - 1, 0), P.size - 2)
    j = min(max(np.searchsorted(C, cc, side='right') - 1, 0), C.size - 2)
    u = (pc - P[i]) / (P[i + 1] - P[i])
    v = (cc - C[j]) / (C[j + 1] - C[j])
    f = (
        (1 - u) * (1 - v) * F[i, j]
        + (1 - u) * v * F[i, j + 1]
        + u * (1 - v) * F[i + 1, j]
        + u * v * F[i + 1, j + 1]
    )
    return max(f, 0.0), (pc != p) or (cc != c)


@numba.njit(cache=True)
def _lookup_many(P, C, F, p, c, force, clamped):
    for k in range(p.size):
        force[k], clamped[k] = bilinear_force(P, C, F, p[k], c[k])


class ForceTable:
    """A rectangular force table on (gauge pressure, contraction).

    Parameters
    ----------
    pressures : array_like, shape (n,)
        Gauge pressures [Pa], strictly increasing.
    contractions : array_like, shape (m,)
        Relative contractions [-], strictly increasing.
    forces : array_like, shape (n, m)
        Tensions [N], finite and >= 0.
    source : str
        Where the data came from (kept in the CSV's comments).

    Raises
    ------
    ValueError
        On a shape mismatch, unsorted axes, or a negative or non-finite force.
    """

    def __init__(
        self, pressures: ArrayLike, contractions: ArrayLike, forces: ArrayLike, source: str = ''
    ):
        p = np.asarray(pressures, dtype=float)
        c = np.asarray(contractions, dtype=float)
        f = np.asarray(forces, dtype=float)
        for name, axis in (('pressures', p), ('contractions', c)):
            if axis.ndim != 1 or axis.size < 2:
                raise ValueError(f'{name} needs at least 2 values')
            if not np.all(np.isfinite(axis)) or np.any(np.diff(axis) <= 0):
                raise ValueError(f'{name} must be finite and strictly increasing')
        if f.shape != (p.size, c.size):
            raise ValueError(
                f'forces must be {p.size} x {c.size} (pressures x contractions), got {f.shape}'
            )
        if not np.all(np.isfinite(f)):
            raise ValueError('forces contain NaN or infinite values')
        if np.any(f < 0):
            i, j = np.argwhere(f < 0)[0]
            raise ValueError(
                f'negative force {f[i, j]} N at {p[i]} Pa, contraction {c[j]} '
                '(a muscle only pulls)'
            )
        self.pressures, self.contractions, self.forces, self.source = p, c, f, source

    def lookup(self, pressure: ArrayLike, contraction: ArrayLike) -> LookupResult:
        """Bilinear force at each (pressure [Pa gauge], contraction [-]) point, vectorised.

        Points outside the table are clamped to its edge (``clamped`` True); the force is
        never negative. NaN inputs give NaN forces (callers flag them as invalid).

        Examples
        --------
        >>> t = default_table()
        >>> r = t.lookup([6e5, 6e5], [0.0, 0.30])
        >>> r.force.round(1).tolist(), r.clamped.tolist()
        ([1460.1, 0.0], [False, True])
        """
        p, c = np.broadcast_arrays(
            np.asarray(pressure, dtype=float), np.asarray(contraction, dtype=float)
        )
        force = np.empty(p.shape)
        clamped = np.empty(p.shape, dtype=bool)
        _lookup_many(
            self.pressures,
            self.contractions,
            self.forces,
            p.ravel(),
            c.ravel(),
            force.reshape(-1),
            clamped.reshape(-1),
        )
        return LookupResult(force, clamped)

    def force_and_slopes(
        self, pressure: ArrayLike, contraction: ArrayLike
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The force law with its derivatives, for the statics and the kinematics: the
        tension [N] of :meth:`lookup` (the same bilinear law, clamped to the table's edge,
        never negative) and its slopes dF/dp [N/Pa] and dF/dc [N] (each cell's own; zero
        beyond the edge along that axis, and where the muscle is slack).

        Examples
        --------
        >>> t = default_table()
        >>> f, df_dp, df_dc = t.force_and_slopes([4e5], [0.125])
        >>> bool(f[0] == t.lookup([4e5], [0.125]).force[0]), bool(df_dp[0] > 0 > df_dc[0])
        (True, True)
        """
        P, C, F = self.pressures, self.contractions, self.forces
        p, c = np.broadcast_arrays(
            np.asarray(pressure, dtype=float), np.asarray(contraction, dtype=float)
        )
        pc, cc = np.clip(p, P[0], P[-1]), np.clip(c, C[0], C[-1])
        i = np.clip(np.searchsorted(P, pc, side='right') - 1, 0, P.size - 2)
        j = np.clip(np.searchsorted(C, cc, side='right') - 1, 0, C.size - 2)
        dp, dc = P[i + 1] - P[i], C[j + 1] - C[j]
        u, v = (pc - P[i]) / dp, (cc - C[j]) / dc
        f00, f01, f10, f11 = F[i, j], F[i, j + 1], F[i + 1, j], F[i + 1, j + 1]
        f = (1 - u) * (1 - v) * f00 + (1 - u) * v * f01 + u * (1 - v) * f10 + u * v * f11
        df_dp = np.where(pc == p, ((1 - v) * (f10 - f00) + v * (f11 - f01)) / dp, 0.0)
        df_dc = np.where(cc == c, ((1 - u) * (f01 - f00) + u * (f11 - f10)) / dc, 0.0)
        slack = f <= 0.0
        return (
            np.where(slack, 0.0, f),
            np.where(slack, 0.0, df_dp),
            np.where(slack, 0.0, df_dc),
        )

    # --- files ------------------------------------------------------------------------
    @classmethod
    def from_csv(cls, path: str | Path) -> 'ForceTable':
        """Read a table in the CSV format of this module's docstring.

        Raises
        ------
        ValueError
            Naming the file, line and reason.
        """
        path = Path(path)
        try:
            lines = path.read_text().splitlines()
        except OSError as exc:
            raise ValueError(f'cannot read force table {path}: {exc.strerror}') from exc
        meta, rows, header, comments = {}, [], None, []
        for number, line in enumerate(lines, 1):
            text = line.strip()
            if not text:
                continue
            if text.startswith('#'):
                body = text[1:].strip()
                if ':' in body and body.split(':', 1)[0].strip() in ('axis', 'nominal_length_m'):
                    key, value = body.split(':', 1)
                    meta[key.strip()] = value.strip()
                else:
                    comments.append(body)
                continue
            cells = [x.strip() for x in text.split(',')]
            try:
                values = (
                    [float(x) for x in cells[1:]] if header is None else [float(x) for x in cells]
                )
            except ValueError:
                raise ValueError(f'{path}:{number}: not a number in {text!r}') from None
            if header is None:
                if cells[0] != 'pressure_pa':
                    raise ValueError(f"{path}:{number}: header must start with 'pressure_pa'")
                header = values
            else:
                if len(values) != len(header) + 1:
                    raise ValueError(
                        f'{path}:{number}: {len(values)} values, expected {len(header) + 1}'
                    )
                rows.append(values)
        if header is None or not rows:
            raise ValueError(f'{path}: no table found')
        axis = meta.get('axis', 'contraction')
        columns = np.asarray(header)
        if axis == 'displacement_m':
            if 'nominal_length_m' not in meta:
                raise ValueError(f"{path}: axis 'displacement_m' needs '# nominal_length_m: ...'")
            columns = columns / float(meta['nominal_length_m'])
        elif axis != 'contraction':
            raise ValueError(
                f"{path}: axis must be 'contraction' or 'displacement_m', got {axis!r}"
            )
        data = np.asarray(rows)
        try:
            return cls(data[:, 0], columns, data[:, 1:], source=' '.join(comments))
        except ValueError as exc:
            raise ValueError(f'{path}: {exc}') from None

    def to_csv(self, path: str | Path, comment: str = '') -> None:
        """Write the table (contraction axis) in this module's CSV format."""
        lines = [f'# {line}' for line in (comment or self.source).splitlines() if line]
        lines += [
            '# axis: contraction',
            'pressure_pa,' + ','.join(f'{c:.6g}' for c in self.contractions),
        ]
        for p, row in zip(self.pressures, self.forces):
            lines.append(f'{p:.6g},' + ','.join(f'{f:.6g}' for f in row))
        Path(path).write_text('\n'.join(lines) + '\n')


def convert_dmsp20_300_map(
    path: str | Path, zero_length: float = DMSP20_300_ZERO_LENGTH
) -> ForceTable:
    """The published DMSP-20-300 force map as a table on relative contraction.

    The map (Martens & Boblan 2017, Appendix A1; header of the file) gives forces at six
    muscle lengths of a 300 mm DMSP-20 whose zero-contraction length is 0.296 m. Muscles
    of one bore and braid pull with the same force at the same pressure and the same
    *relative* contraction (the force depends on the braid angle, which the relative
    contraction fixes), so each length becomes ``kappa = 1 - L / 0.296`` and the table
    applies to the 290 mm muscle through its own ``kappa = 1 - L / 0.290``. A row of zeros
    at 0 Pa gauge is added (no pressure, no pull), which the map implies but does not list.
    """
    path = Path(path)
    header, rows, comments = None, [], []
    for line in path.read_text().splitlines():
        if line.startswith('#'):
            comments.append(line[1:].strip())
        elif line.strip():
            cells = line.split(',')
            if header is None:
                header = [float(c.rsplit('_', 1)[-1].rstrip('m')) for c in cells[1:]]
            else:
                rows.append([float(x) for x in cells])
    lengths = np.asarray(header)
    data = np.asarray(rows)
    order = np.argsort(1.0 - lengths / zero_length)
    contractions = (1.0 - lengths / zero_length)[order]
    pressures = np.concatenate([[0.0], data[:, 0]])
    forces = np.vstack([np.zeros(len(lengths)), data[:, 1:]])[:, order]
    source = '\n'.join(
        comments
        + [
            f'Mapped onto contraction kappa = 1 - L / {zero_length} m (see force_table.py); '
            'a zero row at 0 Pa added.'
        ]
    )
    return ForceTable(pressures, contractions, forces, source=source)


def default_table() -> ForceTable:
    """The packaged table for the DMSP-20-290 (from the published DMSP-20-300 map)."""
    return ForceTable.from_csv(DEFAULT_TABLE_FILE)
