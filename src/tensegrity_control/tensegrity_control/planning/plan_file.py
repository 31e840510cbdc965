"""Plan files: a plan's demands as CSV, one row per sample, under a YAML header (SI).

::

    # tensegrity plan: 1
    # objective: air
    # structure: rig.yaml
    # sample_period_s: 0.01
    # dofs: [bend, shear, twist]
    # start_m: [0.0, 0.0, 0.0]
    # start_force_N: [200.0]
    # target_m: [0.008, -0.006, 0.005]
    # mean_force_N: 200.0
    # tolerance_m: 0.0004
    # force_tolerance_N: 3.0
    # bounds: {least_air_kg: ..., quickest_s: ...}
    # predicted: {supply_air_kg: ..., arrival_s: ..., final_error_m: [...]}
    t_s,bend_m,shear_m,twist_m,force_0_N
    0.0,0.0072,-0.0054,0.0045,200.0
    ...

Every header line starts with ``# `` and together they are YAML. The columns are the time
from the move's start [s], the position demands [m] (named by the structure's coordinates)
and the virtual force demands [N]. Numbers are written with 17 significant digits, so a
file read back gives the same demands to the bit. Whoever plays a plan holds ``start_m``
and ``start_force_N`` before it and its last row after it.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import yaml

from tensegrity_control.demand.plan_signal import PlanSignal

if TYPE_CHECKING:  # (the planner pulls in the offline loop: a player needs none of it)
    from tensegrity_control.planning.planner import Plan

__all__ = ['PlanFile', 'write_plan', 'read_plan', 'FORMAT_VERSION']

FORMAT_VERSION = 1


@dataclass(frozen=True)
class PlanFile:
    """A plan as read from its file (:func:`read_plan`)."""

    t: np.ndarray  # (n,) [s]
    position: np.ndarray  # (n, d) [m]
    force: np.ndarray  # (n, f) [N]
    header: dict  # the YAML header

    @property
    def names(self) -> tuple[str, ...]:
        """The position coordinates."""
        return tuple(self.header['dofs'])

    @property
    def start(self) -> np.ndarray:
        """The position demand held before the plan [m]."""
        return np.asarray(self.header['start_m'], dtype=float)

    @property
    def start_force(self) -> np.ndarray:
        """The virtual force demands held before the plan [N]."""
        return np.asarray(self.header['start_force_N'], dtype=float)

    @property
    def sample_period(self) -> float:
        """[s]."""
        return float(self.header['sample_period_s'])

    def signal(self, delay: float = 0.0) -> PlanSignal:
        """The plan as its players play it: its start, then its first row at ``delay`` [s]
        (ValueError: rows that do not match the header, a delay out of range).
        """
        return PlanSignal.of(
            self.position, self.force, self.sample_period, self.start, self.start_force, delay
        )


def _header(plan: 'Plan') -> dict:
    b = plan.bounds
    return {
        'tensegrity plan': FORMAT_VERSION,
        'objective': plan.objective,
        'structure': plan.structure,
        'sample_period_s': plan.sample_period or 0.01,
        'dofs': list(plan.names),
        'start_m': plan.start.tolist(),
        'start_force_N': plan.start_force.tolist(),
        'target_m': plan.target.tolist(),
        'mean_force_N': float(plan.mean_force),
        'tolerance_m': float(plan.tolerance),
        'force_tolerance_N': float(plan.force_tolerance),
        'shape': {k: float(v) for k, v in vars(plan.shape).items()},
        'bounds': {} if b is None else {'least_air_kg': b.least_air, 'quickest_s': b.quickest},
        'predicted': {k: v for k, v in plan.predicted.items()},
    }


def write_plan(plan: 'Plan', path: str | Path) -> Path:
    """Write ``plan`` to ``path`` (the module's format); returns the path."""
    path = Path(path)
    header = yaml.safe_dump(_header(plan), sort_keys=False, default_flow_style=None)
    columns = ['t_s', *(f'{n}_m' for n in plan.names)]
    columns += [f'force_{j}_N' for j in range(plan.force.shape[1])]
    rows = np.column_stack([plan.t, plan.position, plan.force])
    body = io.StringIO()
    np.savetxt(body, rows, delimiter=',', fmt='%.17g')
    text = ''.join(f'# {line}\n' for line in header.splitlines())
    path.write_text(text + ','.join(columns) + '\n' + body.getvalue())
    return path


def read_plan(path: str | Path) -> PlanFile:
    """Read a plan file.

    Raises
    ------
    ValueError
        A file that is not a plan of this format, or whose rows do not match its header
        (the message says which line).
    OSError
        A file that cannot be read.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    head = [line[2:] for line in lines if line.startswith('# ')]
    try:
        header = yaml.safe_load('\n'.join(head)) or {}
    except yaml.YAMLError as exc:
        raise ValueError(f'{path}: the header is not YAML: {exc}') from None
    if not isinstance(header, dict) or header.get('tensegrity plan') != FORMAT_VERSION:
        raise ValueError(f'{path}: not a tensegrity plan file (version {FORMAT_VERSION})')
    for key in ('dofs', 'start_m', 'start_force_N', 'sample_period_s', 'mean_force_N'):
        if key not in header:
            raise ValueError(f'{path}: the header has no {key!r}')
    body = [line for line in lines if line and not line.startswith('#')]
    d = len(header['dofs'])
    if not body or not body[0].startswith('t_s,'):
        raise ValueError(f'{path}: no column line (t_s, ...) after the header')
    columns = body[0].split(',')
    try:
        data = np.loadtxt(io.StringIO('\n'.join(body[1:])), delimiter=',', ndmin=2)
    except ValueError as exc:
        raise ValueError(f'{path}: a row is not numbers: {exc}') from None
    if data.shape[0] == 0 or data.shape[1] != len(columns) or len(columns) < d + 2:
        raise ValueError(
            f'{path}: expected rows of {len(columns)} numbers (t, {d} positions, forces)'
        )
    if not np.all(np.isfinite(data)):
        raise ValueError(f'{path}: a demand is not finite')
    if data.shape[0] > 1 and not np.allclose(
        np.diff(data[:, 0]), float(header['sample_period_s']), rtol=1e-6, atol=1e-9
    ):
        raise ValueError(f'{path}: the rows are not one sample period apart')
    return PlanFile(data[:, 0], data[:, 1 : 1 + d], data[:, 1 + d :], header)
