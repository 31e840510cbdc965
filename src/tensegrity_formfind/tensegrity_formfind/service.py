"""The form_find service's request handling, without ROS (testable on its own).

:func:`solve_request` validates a request, loads the structure and runs the solver. This
first version only validates and loads (the solver arrives with the form-finding issue):
it answers with the initial geometry and ``iterations = 0``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml


@dataclass
class FormFindRequest:
    """The fields of tensegrity_msgs/srv/FormFind's request, as plain Python."""

    structure_yaml: str = ''
    structure_path: str = ''
    actuate: dict[str, float] = field(default_factory=dict)
    loads: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    tolerance: float = 0.0
    max_iterations: int = 0
    pin_jointed: bool = False
    n_actuate: tuple[int, int] = (0, 0)
    n_loads: tuple[int, int] = (0, 0)


@dataclass
class FormFindReply:
    """What the service answers."""

    success: bool
    message: str
    iterations: int = 0
    residual: float = float('nan')
    node_labels: list[str] = field(default_factory=list)
    positions: np.ndarray | None = None
    angles: np.ndarray | None = None
    member_labels: list[str] = field(default_factory=list)
    forces: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lengths: np.ndarray = field(default_factory=lambda: np.zeros(0))
    eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0))
    stable: bool = False
    stability: str = ''


def _fail(message: str) -> FormFindReply:
    return FormFindReply(success=False, message=message)


def solve_request(req: FormFindRequest) -> FormFindReply:
    """Validate ``req``, load its structure and answer it (never raises)."""
    if req.n_actuate[0] != req.n_actuate[1]:
        return _fail(f'actuate_members has {req.n_actuate[0]} entries but actuate_fractions '
                     f'{req.n_actuate[1]}')
    if req.n_loads[0] != req.n_loads[1]:
        return _fail(f'load_nodes has {req.n_loads[0]} entries but loads {req.n_loads[1]}')
    if not np.isfinite(req.tolerance) or req.tolerance < 0:
        return _fail(f'tolerance must be >= 0, got {req.tolerance}')
    try:
        text = req.structure_yaml or Path(req.structure_path).read_text()
    except OSError as exc:
        return _fail(f'cannot read structure_path {req.structure_path!r}: {exc.strerror}')
    if not text.strip():
        return _fail('the request has neither structure_yaml nor structure_path')
    try:
        data = yaml.safe_load(text)
        nodes = data['nodes']
        labels = [str(n['label']) for n in nodes]
        positions = np.array([n['position'] for n in nodes], dtype=float).reshape(-1, 3)
        members = data.get('members', [])
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        return _fail(f'structure is not valid: {exc}')
    return FormFindReply(success=True, message='structure loaded (no solver yet)',
                         iterations=0, residual=float('nan'), node_labels=labels,
                         positions=positions, angles=np.zeros_like(positions),
                         member_labels=[str(m.get('label', i)) for i, m in enumerate(members)],
                         forces=np.zeros(len(members)), lengths=np.zeros(len(members)))
