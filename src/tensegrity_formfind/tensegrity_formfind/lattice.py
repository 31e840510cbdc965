"""Generators of the thesis's cell structures and of classic tensegrities.

Cells (the reconstruction in ``../shared/reference/geometry``, checked by our own
equilibrium-matrix counts and form-finding, see the structure files): nodes on a
body-centred cubic lattice of spacing h in a frame rotated 45 deg about Z; layer k holds
A_k, B_k (the ends of a Z strut) and the apex C_k, alternating side. Within a layer: strut
A_kB_k, cables A_kC_k, B_kC_k; from layer k to k+1: struts A_kA_k+1, B_kB_k+1, C_kC_k+1
and cables A_kC_k+1, B_kC_k+1, C_kA_k+1, C_kB_k+1. Struts run along cube axes (length
2h) into the node faces, cables along body diagonals (sqrt(3) h) into the corners.
``cells`` cells have 3 cells + 3 nodes, 4 cells + 1 struts and 6 cells + 2 cables.
"""

from __future__ import annotations

import numpy as np

from tensegrity_formfind.structure import Structure

__all__ = ['cell_structure', 'prism', 'expanded_octahedron', 'snelson_x']

# The lattice frame is rotated 45 deg about Z from the world frame, so that the cells
# follow +Y (the long axis), X is the width and Z the height.
_ROT45 = np.array(
    [
        [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0],
        [-np.sin(np.pi / 4), np.cos(np.pi / 4), 0.0],
        [0.0, 0.0, 1.0],
    ]
)


def _lattice_sites(k: int) -> tuple[np.ndarray, np.ndarray]:
    """Layer k's (x, y) lattice sites of its Z struts (A_k, B_k) and of its apex C_k.

    A_k, B_k sit at lattice (-k, k) for even k, shifted for odd k, so that the layers
    alternate side (the reconstruction).
    """
    if k % 2 == 0:
        return np.array([-k, k, 0.0]), np.array([1.0 - k, 1.0 + k, 0.0])
    return np.array([1.0 - k, 1.0 + k, 0.0]), np.array([-k, k, 0.0])


def _labels(floors: int):
    """Label functions of the strut-end rows and the apexes: the thesis's A_k, B_k, C_k
    for one floor; ``N{k}_{row}`` and ``C{k}_{floor}`` for several.
    """
    if floors == 1:
        return (lambda k, r: f'{"AB"[r]}{k}'), (lambda k, f: f'C{k}')
    return (lambda k, r: f'N{k}_{r}'), (lambda k, f: f'C{k}_{f}')


def cell_structure(
    cells: int,
    h: float,
    strut_offset: float,
    cable_offset: float,
    strut_stiffness: float,
    cable_stiffness: float,
    actuated_cell: int | None = None,
    actuated_stiffness: float | None = None,
    strut_rest: float | None = None,
    cable_rest: float | None = None,
    node_size: float = 0.0,
    node_mass: float = 0.0,
    fix_layer0: bool = False,
    name: str = '',
    floors: int = 1,
) -> Structure:
    """A structure of ``cells`` unit cells (thesis Fig. 3.5 for 3 cells, Fig. 5.8 for 2),
    or, with ``floors`` > 1, a plate of ``cells`` x ``floors`` cells.

    Parameters
    ----------
    h : float
        Lattice spacing [m]: struts are 2h between node centres, cables sqrt(3) h.
    strut_offset, cable_offset : float
        Joint offset from the node centre along the member [m] (a cable offset of c along
        each cube axis is ``sqrt(3) c`` along the diagonal).
    strut_stiffness, cable_stiffness : float
        Axial stiffness [N/m].
    actuated_cell : int, optional
        Cell whose four crossing cables (A_kC_k+1, B_kC_k+1, C_kA_k+1, C_kB_k+1) are
        actuated members (thesis members 15, 18, 21, 24 in the middle cell of three), in
        every floor.
    strut_rest, cable_rest : float, optional
        Rest lengths [m]; default the joint-to-joint lengths of the lattice.
    fix_layer0 : bool
        Support layer 0 fully (the rig's base; a plate's base edge).
    floors : int
        Cells stacked along Z (the lattice's third axis, across the cells' long axis Y):
        floor f's B nodes are floor f+1's A nodes (rows ``N{k}_{r}`` of Z-strut ends,
        apexes ``C{k}_{f}``). Each floor is the one-floor structure, and the floors share
        only those nodes: each floor's self-stress is one of the plate's, so the plate can
        be prestressed with every cable in tension and every strut in compression (with
        all cables 0.1 % short it is, and stable: ``tests/unit/test_formfind_scale.py``).
    """
    if cells < 1:
        raise ValueError('cells must be >= 1')
    if floors < 1:
        raise ValueError('floors must be >= 1')
    row, apex = _labels(floors)
    pos, order = {}, []
    for k in range(cells + 1):
        ab, c = _lattice_sites(k)
        for r in range(floors + 1):
            pos[row(k, r)] = _ROT45 @ ((ab + [0.0, 0.0, 2.0 * r]) * h)
            order.append(row(k, r))
        for f in range(floors):
            pos[apex(k, f)] = _ROT45 @ ((c + [0.0, 0.0, 2.0 * f + 1.0]) * h)
            order.append(apex(k, f))
    members = []

    def add(a: str, b: str, kind: str):
        d = pos[b] - pos[a]
        u = d / np.linalg.norm(d)
        off = strut_offset if kind == 'strut' else cable_offset
        length = np.linalg.norm(d) - 2 * off
        rest = strut_rest if kind == 'strut' else cable_rest
        stiff = (
            strut_stiffness
            if kind == 'strut'
            else (actuated_stiffness or cable_stiffness)
            if kind == 'actuated'
            else cable_stiffness
        )
        members.append(
            {
                'label': f'{a}{b}',
                'nodes': [a, b],
                'kind': kind,
                'rest_length': float(rest if rest is not None else length),
                'stiffness': float(stiff),
                'offsets': [(u * off).tolist(), (-u * off).tolist()],
            }
        )

    for k in range(cells + 1):
        for f in range(floors):
            add(row(k, f), row(k, f + 1), 'strut')
            add(row(k, f), apex(k, f), 'cable')
            add(row(k, f + 1), apex(k, f), 'cable')
    for k in range(cells):
        n = k + 1
        for r in range(floors + 1):
            add(row(k, r), row(n, r), 'strut')
        for f in range(floors):
            add(apex(k, f), apex(n, f), 'strut')
        kind = 'actuated' if k == actuated_cell else 'cable'
        for f in range(floors):
            a, b, c, c_next = row(k, f), row(k, f + 1), apex(k, f), apex(n, f)
            for one, other in ((a, c_next), (b, c_next), (c, row(n, f)), (c, row(n, f + 1))):
                add(one, other, kind)
    data = {
        'name': name,
        'nodes': [
            {
                'label': lab,
                'position': pos[lab].tolist(),
                **({'size': node_size} if node_size else {}),
                **({'mass': node_mass} if node_mass else {}),
            }
            for lab in order
        ],
        'members': members,
    }
    if fix_layer0:
        base = [row(0, r) for r in range(floors + 1)] + [apex(0, f) for f in range(floors)]
        data['supports'] = [{'node': lab, 'dofs': 'all'} for lab in base]
    return Structure.from_dict(data)


def prism(
    n: int,
    radius: float = 0.1,
    height: float = 0.2,
    twist: float | None = None,
    strut_stiffness: float = 1e6,
    cable_stiffness: float = 1e4,
    prestretch: float = 0.02,
) -> Structure:
    """A regular n-strut tensegrity prism.

    Bottom and top n-gons of cables, n vertical cables joining vertex i of the bottom
    to vertex i of the top, n struts from bottom i to top i+1. ``twist`` [rad] is the
    angle about the axis between a strut's two ends; at equilibrium it is
    90 deg + 180 deg / n. The default start is 0.25 rad short of that, so that
    form-finding has to find it. Cables get rest lengths ``prestretch`` shorter than their
    start length.
    """
    if n < 3:
        raise ValueError('a prism needs n >= 3')
    twist = np.pi / 2 + np.pi / n - 0.25 if twist is None else twist
    th = 2 * np.pi * np.arange(n) / n
    offset = twist - 2 * np.pi / n  # top vertex i relative to bottom vertex i
    bottom = np.c_[radius * np.cos(th), radius * np.sin(th), np.zeros(n)]
    top = np.c_[radius * np.cos(th + offset), radius * np.sin(th + offset), np.full(n, height)]
    X = np.vstack([bottom, top])
    labels = [f'b{i}' for i in range(n)] + [f't{i}' for i in range(n)]
    members = []

    def add(i, j, kind):
        L = float(np.linalg.norm(X[j] - X[i]))
        rest = L if kind == 'strut' else L * (1 - prestretch)
        members.append(
            {
                'label': f'{labels[i]}{labels[j]}',
                'nodes': [labels[i], labels[j]],
                'kind': kind,
                'rest_length': rest,
                'stiffness': strut_stiffness if kind == 'strut' else cable_stiffness,
            }
        )

    for i in range(n):
        add(i, (i + 1) % n, 'cable')
        add(n + i, n + (i + 1) % n, 'cable')
        add(i, n + i, 'cable')
        add(i, n + (i + 1) % n, 'strut')
    return Structure.from_dict(
        {
            'name': f'{n}-strut prism',
            'nodes': [{'label': lab, 'position': x.tolist()} for lab, x in zip(labels, X)],
            'members': members,
        }
    )


def expanded_octahedron(
    strut_length: float = 0.3,
    cable_stiffness: float = 1e4,
    strut_stiffness: float = 1e6,
    prestretch: float = 0.02,
    perturb: float = 0.02,
) -> Structure:
    """The expanded octahedron: 6 struts in three parallel pairs, 24 equal cables.

    At equilibrium with equal cables the strut : cable length ratio is sqrt(8/3).
    Struts along x at (y, z) = (0, +-a), along y at (z, x) = (0, +-a), along z at
    (x, y) = (0, +-a); the start uses ``a`` off the equilibrium by ``perturb``.
    """
    s = strut_length / 2
    a = strut_length / 4 * (1 + perturb)  # equilibrium: a = L / 4
    X, labels = [], []
    for axis, name in ((0, 'x'), (1, 'y'), (2, 'z')):
        for side, sign in (('p', 1), ('m', -1)):
            for end, e in (('1', -1), ('2', 1)):
                p = np.zeros(3)
                p[axis] = e * s
                p[(axis + 2) % 3] = sign * a
                X.append(p)
                labels.append(f'{name}{side}{end}')
    X = np.array(X)
    members = []
    for i in range(0, 12, 2):
        members.append(
            {
                'label': f'{labels[i]}{labels[i + 1]}',
                'nodes': [labels[i], labels[i + 1]],
                'kind': 'strut',
                'rest_length': float(np.linalg.norm(X[i + 1] - X[i])),
                'stiffness': strut_stiffness,
            }
        )
    # Cables: every node to its 4 nearest nodes of the struts along the other two axes.
    pairs = set()
    for i in range(12):
        d = np.linalg.norm(X - X[i], axis=1)
        d[i // 4 * 4 : i // 4 * 4 + 4] = np.inf
        for j in np.argsort(d)[:4]:
            pairs.add((min(i, j), max(i, j)))
    for i, j in sorted(pairs):
        L = float(np.linalg.norm(X[j] - X[i]))
        members.append(
            {
                'label': f'{labels[i]}{labels[j]}',
                'nodes': [labels[i], labels[j]],
                'kind': 'cable',
                'rest_length': L * (1 - prestretch),
                'stiffness': cable_stiffness,
            }
        )
    return Structure.from_dict(
        {
            'name': 'expanded octahedron',
            'nodes': [{'label': lab, 'position': x.tolist()} for lab, x in zip(labels, X)],
            'members': members,
        }
    )


def snelson_x(
    size: float = 0.2,
    cable_stiffness: float = 1e4,
    strut_stiffness: float = 1e6,
    prestretch: float = 0.02,
) -> Structure:
    """Snelson's X: two crossing struts held by four cables in a plane, slightly out of plane.

    A planar square with struts along its diagonals, offset out of plane by a small gap
    (0.05 size) so that the struts do not touch; cables along its sides.
    """
    g = 0.025 * size
    X = np.array([[0, 0, g], [size, size, g], [size, 0, -g], [0, size, -g]], dtype=float)
    labels = ['a', 'b', 'c', 'd']
    members = [
        {'label': 'ab', 'nodes': ['a', 'b'], 'kind': 'strut'},
        {'label': 'cd', 'nodes': ['c', 'd'], 'kind': 'strut'},
    ]
    for i, j in ((0, 2), (2, 1), (1, 3), (3, 0)):
        members.append(
            {'label': labels[i] + labels[j], 'nodes': [labels[i], labels[j]], 'kind': 'cable'}
        )
    for m in members:
        i, j = (labels.index(x) for x in m['nodes'])
        L = float(np.linalg.norm(X[j] - X[i]))
        m['rest_length'] = L if m['kind'] == 'strut' else L * (1 - prestretch)
        m['stiffness'] = strut_stiffness if m['kind'] == 'strut' else cable_stiffness
    return Structure.from_dict(
        {
            'name': 'Snelson X',
            'nodes': [{'label': lab, 'position': x.tolist()} for lab, x in zip(labels, X)],
            'members': members,
        }
    )
