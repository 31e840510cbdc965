"""Tensegrity structure model and its YAML file format.

File format (SI units; angles in radians)::

    name: rig                       # optional
    description: free text          # optional
    nodes:
      - label: A0
        position: [0.0, 0.0, 0.0]   # node centre [m]
        size: 0.054                 # optional, cube side [m] (for pictures and mass)
        mass: 0.126                 # optional [kg]
    members:
      - label: A0B0
        nodes: [A0, B0]             # end nodes: the '-1' end, then the '+1' end
        kind: strut                 # strut | cable | actuated
        rest_length: 0.6144         # unloaded length between its joints [m], > 0
        stiffness: 2.0e6            # axial stiffness EA/L0 [N/m], > 0
        offsets: [[0, 0, 0.02], [0, 0, -0.02]]   # optional: joint offset from each end
                                    # node's centre, in the node's frame (= world frame at
                                    # zero node rotation) [m]; default zero (pin joints)
    supports:                       # optional; none = free (rigid-body modes handled)
      - {node: A0, dofs: all}       # all | [x, y, z, rx, ry, rz] (any subset)
    loads:                          # optional external loads
      - {node: B2, force: [0, 0, -10.0], moment: [0, 0, 0]}   # [N], [N m]

    # driving it, each optional (:mod:`tensegrity_formfind.actuation`):
    gravity: [0, -9.81, 0]          # [m/s^2]; default: towards the supports
    top: [A2, B2, C2]               # the top plate's nodes; default: the highest free ones
    control: {coordinates: [x, z, ry]}   # what a controller holds (or P, Q); default: the
                                         # coordinates the muscles move best

A strut must be in compression and a cable (or actuated member) in tension at
equilibrium; a cable shorter than its rest length is slack (no force) and flagged.
``Structure.load`` raises ``ValueError`` naming the field and the reason for an unknown
node, a zero length, a negative stiffness, a duplicate member, a disconnected structure,
two nodes at one position, a coordinate or length beyond any physical size
(:data:`MAX_SIZE`), a member whose two joints coincide, or nodes that all lie on a line:
everything that can be checked before a solver runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from tensegrity_formfind.actuation import (
    STANDARD_GRAVITY,
    Actuation,
    ControlSpec,
    actuation_from_dict,
)
from tensegrity_tools.parameter_files import load_yaml

__all__ = ['Structure', 'MEMBER_KINDS', 'DOF_NAMES']

MEMBER_KINDS = ('strut', 'cable', 'actuated')
#: Largest coordinate, rest length or offset a structure may have [m]: far beyond any
#: built structure, and small enough that float64 still resolves a micrometre there.
MAX_SIZE = 1e5
#: Nodes or joints closer than this fraction of the structure's size coincide.
COINCIDENT = 1e-9
DOF_NAMES = ('x', 'y', 'z', 'rx', 'ry', 'rz')


def _vector(path: str, value: Any, size: int = 3) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'{path}: expected {size} numbers, got {value!r}') from None
    if v.shape != (size,) or not np.all(np.isfinite(v)):
        raise ValueError(f'{path}: expected {size} finite numbers, got {value!r}')
    return v


def _bounded(path: str, v: np.ndarray) -> np.ndarray:
    if np.any(np.abs(v) > MAX_SIZE):
        raise ValueError(
            f'{path}: {np.max(np.abs(v)):.3g} m is beyond any physical size (at most '
            f'{MAX_SIZE:.0e} m; SI units: metres)'
        )
    return v


def _number(path: str, value: Any, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'{path}: expected a number, got {value!r}')
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f'{path}: must be finite')
    if positive and v <= 0:
        raise ValueError(f'{path}: must be > 0, got {v!r}')
    return v


@dataclass
class Structure:
    """A tensegrity structure: nodes, members, supports and loads (SI units).

    Arrays: ``positions`` (n, 3); ``connectivity`` (m, 2) node indices; ``kinds`` (m,);
    ``rest_lengths`` and ``stiffness`` (m,); ``offsets`` (m, 2, 3) in the node frames;
    ``fixed`` (n, 6) bool; ``forces`` and ``moments`` (n, 3); ``sizes`` and ``masses`` (n,).
    """

    node_labels: list[str]
    positions: np.ndarray
    member_labels: list[str]
    connectivity: np.ndarray
    kinds: np.ndarray
    rest_lengths: np.ndarray
    stiffness: np.ndarray
    offsets: np.ndarray
    fixed: np.ndarray
    forces: np.ndarray
    moments: np.ndarray
    sizes: np.ndarray
    masses: np.ndarray
    name: str = ''
    description: str = ''
    extra: dict = field(default_factory=dict)
    #: What the file says about driving it (gravity, top plate, controlled coordinates).
    actuation: Actuation = field(default_factory=Actuation)

    # --- sizes -----------------------------------------------------------------------
    @property
    def num_nodes(self) -> int:
        """Number of nodes."""
        return len(self.node_labels)

    @property
    def num_members(self) -> int:
        """Number of members."""
        return len(self.member_labels)

    @property
    def compressive(self) -> np.ndarray:
        """True for struts."""
        return self.kinds == 'strut'

    @property
    def has_supports(self) -> bool:
        """True when any node has a fixed degree of freedom."""
        return bool(self.fixed.any())

    def up_axis(self) -> int:
        """The structure's own up axis (0, 1, 2: x, y, z): the coordinate along which its
        nodes stand farthest from its supports (it stands on them; the rig: y). A
        structure without supports, or one held all round, is drawn z up.

        Examples
        --------
        >>> from tensegrity_formfind.structure_library import resolve_structure
        >>> Structure.load(resolve_structure('rig.yaml')).up_axis()
        1
        """
        if self.actuation.gravity is not None:
            return int(np.argmax(np.abs(self.actuation.gravity)))
        held = self.fixed.any(axis=1)
        if not held.any() or held.all():
            return 2
        rise = self.positions.mean(axis=0) - self.positions[held].mean(axis=0)
        span = np.ptp(self.positions, axis=0)
        if np.abs(rise).max() < 0.1 * span.max():
            return 2  # supports all round (a ring, a cable net): no side is the bottom
        return int(np.argmax(np.abs(rise)))

    def gravity_vector(self) -> np.ndarray:
        """Gravity [m/s^2]: the file's ``gravity``, or 9.81 towards the supports along
        :meth:`up_axis` (-z without supports).

        Examples
        --------
        >>> from tensegrity_formfind.structure_library import resolve_structure
        >>> Structure.load(resolve_structure('rig.yaml')).gravity_vector().tolist()
        [0.0, -9.81, 0.0]
        """
        if self.actuation.gravity is not None:
            return np.array(self.actuation.gravity, dtype=float)
        up = self.up_axis()
        held = self.fixed.any(axis=1)
        sign = 1.0
        if held.any() and not held.all():
            rise = self.positions.mean(axis=0)[up] - self.positions[held].mean(axis=0)[up]
            sign = 1.0 if rise >= 0 else -1.0  # a structure hanging from its supports
        g = np.zeros(3)
        g[up] = -sign * STANDARD_GRAVITY
        return g

    def node_index(self, label: str) -> int:
        """Index of the node called ``label`` (ValueError if there is none)."""
        try:
            return self.node_labels.index(label)
        except ValueError:
            raise ValueError(f'unknown node {label!r}') from None

    def member_index(self, label: str) -> int:
        """Index of the member called ``label`` (ValueError if there is none)."""
        try:
            return self.member_labels.index(label)
        except ValueError:
            raise ValueError(f'unknown member {label!r}') from None

    # --- variants ------------------------------------------------------------------------
    def with_rest_length_changes(self, changes: Mapping[str, float]) -> 'Structure':
        """A copy with rest lengths scaled by ``1 + fraction`` (-0.148 = contract 14.8 %)."""
        rest = self.rest_lengths.copy()
        for label, fraction in changes.items():
            f = _number(f'rest-length change of {label}', fraction, positive=False)
            if f <= -1:
                raise ValueError(f'rest-length change of {label}: {f} would make it <= 0')
            rest[self.member_index(label)] *= 1.0 + f
        return replace(self, rest_lengths=rest)

    def as_pin_jointed(self) -> 'Structure':
        """The node-centre model: joints moved to the node centres, each rest length
        extended by its two offsets (thesis 3.2-3.3: members meet at a point).
        """
        extra = np.linalg.norm(self.offsets[:, 0], axis=1) + np.linalg.norm(
            self.offsets[:, 1], axis=1
        )
        return replace(
            self, rest_lengths=self.rest_lengths + extra, offsets=np.zeros_like(self.offsets)
        )

    def with_loads(self, loads: Mapping[str, Sequence[float]]) -> 'Structure':
        """A copy with external forces [N] added at the named nodes."""
        forces = self.forces.copy()
        for label, f in loads.items():
            forces[self.node_index(label)] += _vector(f'load on {label}', f)
        return replace(self, forces=forces)

    def without_members(self, labels: Sequence[str]) -> 'Structure':
        """A copy without the named members (e.g. the passive structure)."""
        keep = np.array([lab not in set(labels) for lab in self.member_labels])
        for lab in labels:
            self.member_index(lab)
        actuation = self.actuation
        if (self.kinds[~keep] == 'actuated').any():  # its P and Q name the muscles
            actuation = replace(actuation, control=ControlSpec())
        return replace(
            self,
            actuation=actuation,
            member_labels=[m for m, k in zip(self.member_labels, keep) if k],
            connectivity=self.connectivity[keep],
            kinds=self.kinds[keep],
            rest_lengths=self.rest_lengths[keep],
            stiffness=self.stiffness[keep],
            offsets=self.offsets[keep],
        )

    # --- files -----------------------------------------------------------------------------
    @classmethod
    def load(cls, source: str | Path) -> 'Structure':
        """Load a structure from a YAML file path or YAML text."""
        text = str(source)
        if '\n' not in text and (text.endswith(('.yaml', '.yml')) or Path(text).is_file()):
            try:
                text = Path(text).read_text()
            except OSError as exc:
                raise ValueError(f'cannot read structure file {source}: {exc.strerror}') from exc
        try:
            # (libyaml's loader where PyYAML has it: 10 times faster on a structure file)
            data = load_yaml(text)
        except yaml.YAMLError as exc:
            raise ValueError(f'structure is not valid YAML: {exc}') from exc
        if not isinstance(data, Mapping):
            raise ValueError('structure: expected a mapping with nodes and members')
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> 'Structure':
        """Build and validate a structure from the file format's mapping."""
        known = {'name', 'description', 'nodes', 'members', 'supports', 'loads', 'notes'}
        known |= {'gravity', 'top', 'control'}
        unknown = set(data) - known
        if unknown:
            raise ValueError(f'structure: unknown key(s) {sorted(unknown)}')
        nodes = data.get('nodes')
        if not isinstance(nodes, list) or not nodes:
            raise ValueError('nodes: expected a non-empty list')
        labels, positions, sizes, masses = [], [], [], []
        for i, node in enumerate(nodes):
            path = f'nodes[{i}]'
            if not isinstance(node, Mapping) or 'position' not in node:
                raise ValueError(f'{path}: needs a position')
            label = str(node.get('label', i))
            if label in labels:
                raise ValueError(f'{path}: duplicate node label {label!r}')
            labels.append(label)
            positions.append(
                _bounded(
                    f'{path} ({label}).position', _vector(f'{path}.position', node['position'])
                )
            )
            sizes.append(_number(f'{path}.size', node['size']) if 'size' in node else 0.0)
            masses.append(
                _number(f'{path}.mass', node['mass'], positive=False) if 'mass' in node else 0.0
            )
        index = {lab: k for k, lab in enumerate(labels)}
        members = data.get('members')
        if not isinstance(members, list) or not members:
            raise ValueError('members: expected a non-empty list')
        mlabels, conn, kinds, rest, stiff, offsets, pairs = [], [], [], [], [], [], set()
        for i, mem in enumerate(members):
            path = f'members[{i}]'
            if not isinstance(mem, Mapping):
                raise ValueError(f'{path}: expected a mapping')
            ends = mem.get('nodes')
            if not isinstance(ends, list) or len(ends) != 2:
                raise ValueError(f'{path}.nodes: expected two node labels')
            for end in ends:
                if str(end) not in index:
                    raise ValueError(f'{path}.nodes: unknown node {end!r}')
            a, b = index[str(ends[0])], index[str(ends[1])]
            if a == b:
                raise ValueError(f'{path}.nodes: both ends are node {ends[0]!r}')
            label = str(mem.get('label', f'm{i + 1}'))
            if label in mlabels:
                raise ValueError(f'{path}: duplicate member label {label!r}')
            if (min(a, b), max(a, b)) in pairs:
                raise ValueError(f'{path}: duplicate member between {ends[0]!r} and {ends[1]!r}')
            pairs.add((min(a, b), max(a, b)))
            kind = mem.get('kind')
            if kind not in MEMBER_KINDS:
                raise ValueError(f'{path}.kind: expected one of {MEMBER_KINDS}, got {kind!r}')
            if 'rest_length' not in mem:
                raise ValueError(f'{path}.rest_length: missing')
            r = _number(f'{path}.rest_length', mem['rest_length'], positive=False)
            if r <= 0:
                raise ValueError(f'{path}.rest_length: zero or negative length {r!r}')
            _bounded(f'{path} ({label}).rest_length', np.array([r]))
            if 'stiffness' not in mem:
                raise ValueError(f'{path}.stiffness: missing')
            k = _number(f'{path}.stiffness', mem['stiffness'], positive=False)
            if k <= 0:
                raise ValueError(f'{path}.stiffness: negative or zero stiffness {k!r}')
            off = mem.get('offsets', [[0, 0, 0], [0, 0, 0]])
            if not isinstance(off, list) or len(off) != 2:
                raise ValueError(f'{path}.offsets: expected two vectors')
            mlabels.append(label)
            conn.append((a, b))
            kinds.append(kind)
            rest.append(r)
            stiff.append(k)
            offsets.append(
                [
                    _bounded(f'{path}.offsets', _vector(f'{path}.offsets[{j}]', off[j]))
                    for j in range(2)
                ]
            )
        n = len(labels)
        fixed = np.zeros((n, 6), dtype=bool)
        for i, sup in enumerate(data.get('supports') or []):
            path = f'supports[{i}]'
            if not isinstance(sup, Mapping) or str(sup.get('node')) not in index:
                raise ValueError(
                    f'{path}.node: unknown node '
                    f'{sup.get("node") if isinstance(sup, Mapping) else sup!r}'
                )
            dofs = sup.get('dofs', 'all')
            dofs = list(DOF_NAMES) if dofs == 'all' else dofs
            if not isinstance(dofs, list) or any(d not in DOF_NAMES for d in dofs):
                raise ValueError(f'{path}.dofs: expected all or a list of {DOF_NAMES}')
            for d in dofs:
                fixed[index[str(sup['node'])], DOF_NAMES.index(d)] = True
        forces = np.zeros((n, 3))
        moments = np.zeros((n, 3))
        for i, load in enumerate(data.get('loads') or []):
            path = f'loads[{i}]'
            if not isinstance(load, Mapping) or str(load.get('node')) not in index:
                raise ValueError(f'{path}.node: unknown node')
            k = index[str(load['node'])]
            forces[k] += _vector(f'{path}.force', load.get('force', [0, 0, 0]))
            moments[k] += _vector(f'{path}.moment', load.get('moment', [0, 0, 0]))
        s = cls(
            labels,
            np.array(positions),
            mlabels,
            np.array(conn, dtype=int),
            np.array(kinds),
            np.array(rest),
            np.array(stiff),
            np.array(offsets),
            fixed,
            forces,
            moments,
            np.array(sizes),
            np.array(masses),
            name=str(data.get('name', '')),
            description=str(data.get('description', '')),
            actuation=actuation_from_dict(data, labels, kinds.count('actuated')),
        )
        s._check_connected()
        s._check_geometry()
        return s

    def _check_geometry(self) -> None:
        """Coincident nodes, coincident joints of a member, all nodes on one line."""
        from scipy.spatial import cKDTree

        X = self.positions
        size = float(np.max(np.ptp(X, axis=0))) if self.num_nodes > 1 else 0.0
        tol = COINCIDENT * max(size, 1e-300)
        pairs = sorted(cKDTree(X).query_pairs(tol))
        if pairs:
            a, b = pairs[0]
            raise ValueError(
                f'nodes {self.node_labels[a]!r} and {self.node_labels[b]!r} are at the same '
                f'position {self.positions[a].tolist()} m'
            )
        a, b = self.connectivity[:, 0], self.connectivity[:, 1]
        joints = np.linalg.norm((X[b] + self.offsets[:, 1]) - (X[a] + self.offsets[:, 0]), axis=1)
        short = np.flatnonzero(joints <= tol)
        if short.size:
            i = int(short[0])
            raise ValueError(
                f'member {self.member_labels[i]!r}: its two joints coincide (node positions '
                'plus offsets): a member needs a length'
            )
        if self.num_nodes >= 3:
            spread = np.linalg.svd(X - X.mean(axis=0), compute_uv=False)
            if spread[1] <= COINCIDENT * spread[0]:
                raise ValueError('all nodes lie on one line: a tensegrity needs at least a plane')

    def _check_connected(self) -> None:
        seen = {0}
        frontier = [0]
        neighbours = [[] for _ in range(self.num_nodes)]
        for a, b in self.connectivity:
            neighbours[a].append(b)
            neighbours[b].append(a)
        while frontier:
            k = frontier.pop()
            for j in neighbours[k]:
                if j not in seen:
                    seen.add(j)
                    frontier.append(j)
        if len(seen) != self.num_nodes:
            lonely = [self.node_labels[k] for k in range(self.num_nodes) if k not in seen]
            raise ValueError(
                f'structure is disconnected: node(s) {lonely[:10]} not connected '
                f'to {self.node_labels[0]!r}'
            )

    def to_dict(self) -> dict:
        """The file format's mapping (inverse of :meth:`from_dict`)."""
        nodes = []
        for k, lab in enumerate(self.node_labels):
            node = {'label': lab, 'position': [float(x) for x in self.positions[k]]}
            if self.sizes[k] > 0:
                node['size'] = float(self.sizes[k])
            if self.masses[k] > 0:
                node['mass'] = float(self.masses[k])
            nodes.append(node)
        members = []
        for i, lab in enumerate(self.member_labels):
            a, b = self.connectivity[i]
            mem = {
                'label': lab,
                'nodes': [self.node_labels[a], self.node_labels[b]],
                'kind': str(self.kinds[i]),
                'rest_length': float(self.rest_lengths[i]),
                'stiffness': float(self.stiffness[i]),
            }
            if np.any(self.offsets[i]):
                mem['offsets'] = [[float(x) for x in self.offsets[i, j]] for j in range(2)]
            members.append(mem)
        out = {
            'name': self.name,
            'description': self.description,
            'nodes': nodes,
            'members': members,
        }
        supports = [
            {
                'node': self.node_labels[k],
                'dofs': 'all'
                if self.fixed[k].all()
                else [d for d, f in zip(DOF_NAMES, self.fixed[k]) if f],
            }
            for k in range(self.num_nodes)
            if self.fixed[k].any()
        ]
        if supports:
            out['supports'] = supports
        loads = [
            {
                'node': self.node_labels[k],
                'force': [float(x) for x in self.forces[k]],
                'moment': [float(x) for x in self.moments[k]],
            }
            for k in range(self.num_nodes)
            if self.forces[k].any() or self.moments[k].any()
        ]
        if loads:
            out['loads'] = loads
        out.update(self.actuation.to_dict())
        return out
