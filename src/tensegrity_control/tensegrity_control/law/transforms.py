"""Co-ordinate transformations P, C, Q, D of the multi-axis controller.

Thesis section 4.5, Fig. 4.18 and eqs. (4.14)-(4.17). For ``a`` actuators and ``d``
position degrees of freedom:

- ``P`` (d x a) maps actuator displacements to workspace positions, ``delta_c = P delta_a``;
- ``C`` (a x d) maps workspace position errors back to actuator space;
- ``Q`` ((a-d) x a) maps actuator forces to virtual forces, ``f_d = Q f_a``;
- ``D`` (a x (a-d)) maps virtual force errors back to actuator space.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_tools.parameter_files import node_parameters

__all__ = [
    'Transforms',
    'rig_transforms',
    'transforms_from_parameters',
    'transforms_from_files',
    'TRANSFORM_PARAMETERS',
    'CONTROLLER_NODE',
]

#: The controller node's parameters that make its transforms.
TRANSFORM_PARAMETERS = ('num_actuators', 'num_dofs', 'P', 'C', 'Q', 'D')
#: The controller's fully qualified name in the launch scripts' graphs.
CONTROLLER_NODE = '/tensegrity/controller'

#: Names of the rig's workspace coordinates (thesis eq. 4.15).
RIG_DOF_NAMES = ('bend', 'shear', 'twist')


def _matrix(name: str, value: ArrayLike, shape: tuple[int, int]) -> np.ndarray:
    m = np.asarray(value, dtype=float)
    if m.ndim == 1 and m.size == shape[0] * shape[1]:
        m = m.reshape(shape)
    if m.shape != shape:
        raise ValueError(f'{name} must be {shape[0]} x {shape[1]}, got shape {m.shape}')
    if not np.all(np.isfinite(m)):
        raise ValueError(f'{name} has non-finite entries')
    return m


@dataclass(frozen=True)
class Transforms:
    """The four transformation matrices, shape-checked on construction.

    Parameters
    ----------
    P, C, Q, D : array_like
        Matrices of shapes (d, a), (a, d), (a-d, a), (a, a-d); a flat sequence of the
        right size is reshaped row by row.
    num_actuators, num_dofs : int
        ``a`` and ``d``, with ``1 <= d < a``.

    Raises
    ------
    ValueError
        On a wrong shape, a non-finite entry, or d not in [1, a-1].
    """

    P: np.ndarray
    C: np.ndarray
    Q: np.ndarray
    D: np.ndarray

    def __init__(
        self,
        P: ArrayLike,
        C: ArrayLike,
        Q: ArrayLike,
        D: ArrayLike,
        num_actuators: int | None = None,
        num_dofs: int | None = None,
    ):
        P_arr = np.atleast_2d(np.asarray(P, dtype=float))
        a = int(num_actuators) if num_actuators is not None else P_arr.shape[1]
        d = int(num_dofs) if num_dofs is not None else (P_arr.shape[0] if P_arr.ndim == 2 else 0)
        if not 1 <= d < a:
            raise ValueError(f'need 1 <= num_dofs < num_actuators, got d={d}, a={a}')
        object.__setattr__(self, 'P', _matrix('P', P, (d, a)))
        object.__setattr__(self, 'C', _matrix('C', C, (a, d)))
        object.__setattr__(self, 'Q', _matrix('Q', Q, (a - d, a)))
        object.__setattr__(self, 'D', _matrix('D', D, (a, a - d)))
        object.__setattr__(self, '_P_pinv', np.linalg.pinv(self.P))
        object.__setattr__(self, '_Q_pinv', np.linalg.pinv(self.Q))

    @property
    def num_actuators(self) -> int:
        """Number of actuators a."""
        return self.P.shape[1]

    @property
    def num_dofs(self) -> int:
        """Number of workspace position DOFs d."""
        return self.P.shape[0]

    @property
    def num_forces(self) -> int:
        """Number of virtual force DOFs, a - d."""
        return self.Q.shape[0]

    def force_demand(self, mean: float) -> np.ndarray:
        """Virtual force demands for a mean muscle force ``mean`` [N]: ``mean`` on the first
        force coordinate (the mean force, eq. 4.17), 0 on any others (P's null space beyond
        it: no differential force).
        """
        out = np.zeros(self.num_forces)
        out[0] = mean
        return out

    def muscle_forces(self, force: ArrayLike) -> np.ndarray:
        """Least-norm muscle forces giving virtual forces ``force``: ``Q^+ force`` (the
        rig's mean force: each muscle the demand itself).
        """
        return self._Q_pinv @ np.asarray(force, dtype=float)

    def actuator_displacements(self, position: ArrayLike) -> np.ndarray:
        """Least-norm actuator displacements giving workspace ``position``: ``P^+ position``."""
        return self._P_pinv @ np.asarray(position, dtype=float)

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> 'Transforms':
        """Build from a mapping with keys P, C, Q, D (nested lists or flat with a, d given).

        Missing C and D default to ``P^T`` and ``a Q^T`` (the rig's choice, thesis 4.5.2).
        """
        try:
            P = np.asarray(config['P'], dtype=float)
            Q = np.asarray(config['Q'], dtype=float)
        except KeyError as exc:
            raise ValueError(f'transform config lacks {exc.args[0]}') from exc
        a = config.get('num_actuators')
        d = config.get('num_dofs')
        if P.ndim == 2:
            d, a = P.shape if a is None else (d if d is not None else P.shape[0], a)
        if a is None or d is None:
            raise ValueError('flat P needs num_actuators and num_dofs')
        P2 = _matrix('P', P, (int(d), int(a)))
        Q2 = _matrix('Q', Q, (int(a) - int(d), int(a)))
        C = config.get('C', P2.T)
        D = config.get('D', int(a) * Q2.T)
        return cls(P2, C, Q2, D, num_actuators=a, num_dofs=d)


def transforms_from_parameters(values: Mapping[str, Any]) -> Transforms:
    """The transforms of a controller with these parameters (its node's names).

    ``num_actuators``, ``num_dofs``, ``P`` and ``Q`` (row-major flat lists, or nested)
    default to the rig's (:func:`rig_transforms`, the controller node's defaults) when
    absent; ``C`` and ``D`` empty or absent are ``P^T`` and ``a Q^T``.

    Raises
    ------
    ValueError
        A matrix of the wrong size or with a non-finite entry, or d not in [1, a-1].
    """
    rig = rig_transforms()
    a = int(values.get('num_actuators', rig.num_actuators))
    d = int(values.get('num_dofs', rig.num_dofs))
    spec: dict[str, Any] = {
        'P': np.ravel(np.asarray(values.get('P', rig.P), dtype=float)).tolist(),
        'Q': np.ravel(np.asarray(values.get('Q', rig.Q), dtype=float)).tolist(),
        'num_actuators': a,
        'num_dofs': d,
    }
    for key, shape in (('C', (a, d)), ('D', (a, a - d))):
        flat = np.ravel(np.asarray(values.get(key, []), dtype=float))
        if flat.size == 0:
            continue  # the default: P^T, a Q^T
        if flat.size != shape[0] * shape[1]:
            raise ValueError(f'{key} must have {shape[0]} x {shape[1]} entries, got {flat.size}')
        spec[key] = flat.reshape(shape)
    return Transforms.from_config(spec)


def transforms_from_files(paths: Sequence[str | Path], node: str = CONTROLLER_NODE) -> Transforms:
    """The transforms a controller ``node`` runs with when started with the parameter
    files ``paths`` (``--params-file``, in that order; see
    :func:`tensegrity_tools.parameter_files.node_parameters`).

    Raises
    ------
    ValueError
        An unreadable file or transforms that are not valid (the message says which).
    """
    values = node_parameters(paths, node)
    return transforms_from_parameters({k: values[k] for k in TRANSFORM_PARAMETERS if k in values})


def rig_transforms() -> Transforms:
    """The rig's transforms: a = 4 muscles (members 15, 18, 21, 24), d = 3 (bend, shear, twist).

    Thesis eqs. (4.15)-(4.17): ``P = 1/2 [[1, 1, -1, -1], [1, -1, -1, 1], [1, -1, 1, -1]]``,
    ``C = P^T``, ``Q = 1/4 [1 1 1 1]``, ``D = 4 Q^T``.

    Examples
    --------
    >>> t = rig_transforms()
    >>> t.P.shape, t.C.shape, t.Q.shape, t.D.shape
    ((3, 4), (4, 3), (1, 4), (4, 1))
    """
    P = 0.5 * np.array([[1, 1, -1, -1], [1, -1, -1, 1], [1, -1, 1, -1]], dtype=float)
    Q = 0.25 * np.ones((1, 4))
    return Transforms(P, P.T, Q, 4 * Q.T)
