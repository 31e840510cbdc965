"""The form_find service's request handling, without ROS (testable on its own).

:func:`solve_request` validates a request, loads the structure, applies the rest-length
changes and loads, runs the solver and answers; it never raises: a bad request gets
``success=False`` and the reason; a request that does not converge says so with the
residual reached.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tensegrity_formfind.analysis import stiffness_eigenvalues
from tensegrity_formfind.solver import FormFindResult, form_find
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure

__all__ = ['FormFindRequest', 'FormFindReply', 'solve_request']

#: Largest structure (nodes) the service solves, so that one request cannot stall it.
MAX_NODES = 5000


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
    result: FormFindResult | None = None


def _fail(message: str) -> FormFindReply:
    return FormFindReply(success=False, message=message)


def _structure(req: FormFindRequest) -> Structure:
    if req.structure_yaml.strip():
        return Structure.load(
            req.structure_yaml if '\n' in req.structure_yaml else req.structure_yaml + '\n'
        )
    if not req.structure_path:
        raise ValueError('the request has neither structure_yaml nor structure_path')
    try:
        path = resolve_structure(req.structure_path, from_cwd=False)
    except FileNotFoundError as exc:
        raise ValueError(f'structure_path: {exc}') from exc
    return Structure.load(path)


def solve_request(req: FormFindRequest) -> FormFindReply:
    """Validate ``req``, form-find its structure and answer it (never raises)."""
    if req.n_actuate[0] != req.n_actuate[1]:
        return _fail(
            f'actuate_members has {req.n_actuate[0]} entries but actuate_fractions '
            f'{req.n_actuate[1]}'
        )
    if req.n_loads[0] != req.n_loads[1]:
        return _fail(f'load_nodes has {req.n_loads[0]} entries but loads {req.n_loads[1]}')
    if not np.isfinite(req.tolerance) or req.tolerance < 0:
        return _fail(f'tolerance must be >= 0, got {req.tolerance}')
    try:
        s = _structure(req).with_rest_length_changes(req.actuate).with_loads(req.loads)
    except ValueError as exc:
        return _fail(str(exc))
    if s.num_nodes > MAX_NODES:
        return _fail(f'{s.num_nodes} nodes: the service solves at most {MAX_NODES}')
    try:
        r = form_find(
            s,
            finite=not req.pin_jointed,
            tolerance=req.tolerance or None,
            max_iterations=req.max_iterations or 200,
        )
        st = stiffness_eigenvalues(r)
    except (ValueError, np.linalg.LinAlgError) as exc:
        return _fail(f'form-finding failed: {exc}')
    message = r.message
    if r.wrong_sense.any():
        bad = [s.member_labels[i] for i in np.flatnonzero(r.wrong_sense)]
        message += f'; members in the wrong sense (slack cable or strut in tension): {bad}'
    return FormFindReply(
        success=r.converged,
        message=message,
        iterations=r.iterations,
        residual=r.residual_force,
        node_labels=list(s.node_labels),
        positions=r.positions,
        angles=r.angles,
        member_labels=list(s.member_labels),
        forces=r.forces,
        lengths=r.lengths,
        eigenvalues=st.eigenvalues,
        stable=st.stable,
        stability=st.verdict,
        result=r,
    )
