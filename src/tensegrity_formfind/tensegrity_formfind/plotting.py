"""Pictures of a structure: members coloured by force (thesis Figs. 3.6-3.9).

:func:`plot_result` draws a form-finding result; :func:`plot_shape` draws any shape of a
structure (node positions and member forces: a frame of a recorded run, say) into a 3-D
axis, on a colour scale it is given, so that several frames share one scale.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    'plot_result',
    'plot_shape',
    'force_norm',
    'colour_mappable',
    'kind_legend',
    'up_first_axes',
    'view_planes',
    'FORCE_LABEL',
]

#: The colour bar's label.
FORCE_LABEL = 'member force [N] (tension +)'
#: Line width and style per member kind: struts thick, muscles thick and dashed, cables thin.
WIDTH = {'strut': 3.0, 'actuated': 3.0, 'cable': 1.3}
STYLE = {'strut': '-', 'actuated': (0, (3.0, 1.2)), 'cable': '-'}
KIND_LABEL = {'strut': 'strut', 'cable': 'cable', 'actuated': 'muscle'}
CMAP = 'coolwarm'


def force_norm(limit: float):
    """The colour scale: blue compression, white zero, red tension, to ``limit`` [N]."""
    from matplotlib import colors

    limit = max(float(limit), 1e-9)
    return colors.TwoSlopeNorm(vmin=-limit, vcenter=0.0, vmax=limit)


def colour_mappable(norm):
    """What a colour bar of member forces on ``norm`` draws (``fig.colorbar(...)``)."""
    import matplotlib.pyplot as plt
    from matplotlib import cm

    return cm.ScalarMappable(norm=norm, cmap=plt.get_cmap(CMAP))


def _colour_bar(fig, ax, norm) -> None:
    """The force colour bar, well clear of a 3-D axis's labels (pad 0.12)."""
    fig.colorbar(colour_mappable(norm), ax=ax, shrink=0.6, pad=0.12, label=FORCE_LABEL)


def _draw_members(ax, kinds, pa, pb, forces, norm, slack=None, dims=(0, 1, 2)) -> None:
    """Each member a line from ``pa`` to ``pb`` coloured by its force on ``norm``."""
    import matplotlib.pyplot as plt

    cmap = plt.get_cmap(CMAP)
    for i, kind in enumerate(kinds):
        kind = str(kind)
        style = ':' if slack is not None and slack[i] else STYLE.get(kind, '-')
        ends = [[pa[i, d], pb[i, d]] for d in dims]
        ax.plot(*ends, linestyle=style, color=cmap(norm(forces[i])), lw=WIDTH.get(kind, 1.5))


def _few_ticks(ax, n: int = 4) -> None:
    """At most ``n`` ticks an axis (a small structure's 3-D ticks otherwise overlap)."""
    from matplotlib.ticker import MaxNLocator

    axes = [ax.xaxis, ax.yaxis] + ([ax.zaxis] if hasattr(ax, 'zaxis') else [])
    for axis in axes:
        axis.set_major_locator(MaxNLocator(n))


def up_first_axes(up: int) -> tuple[int, int, int]:
    """The coordinates drawn as a 3-D plot's x, y and z so that ``up`` (0, 1, 2: the
    structure's own up axis, against gravity) is drawn vertical, right-handed.
    """
    return ((up + 1) % 3, (up + 2) % 3, up)


def kind_legend(ax, kinds) -> None:
    """A legend of the member kinds present (their line styles, in black)."""
    from matplotlib.lines import Line2D

    present = [k for k in ('strut', 'actuated', 'cable') if k in {str(x) for x in kinds}]
    handles = [
        Line2D([], [], color='k', lw=WIDTH[k], linestyle=STYLE[k], label=KIND_LABEL[k])
        for k in present
    ]
    ax.legend(handles=handles, loc='upper left', fontsize=7, frameon=False)


def plot_shape(
    structure,
    positions: ArrayLike,
    forces: ArrayLike,
    ax=None,
    norm=None,
    title: str | None = None,
    colour_bar: bool = True,
    up: int = 2,
):
    """Draw ``structure`` at node ``positions`` (n, 3) [m], members (pin-jointed, centre
    to centre) coloured by ``forces`` [N] on ``norm`` (default: symmetric to the largest
    ``|force|``), into the 3-D ``ax`` (default: a new figure's), the coordinate ``up``
    (0, 1, 2: x, y, z) drawn vertical. Returns the axis.
    """
    import matplotlib.pyplot as plt

    X = np.asarray(positions, dtype=float)
    f = np.asarray(forces, dtype=float)
    if X.shape != (structure.num_nodes, 3) or f.shape != (structure.num_members,):
        raise ValueError(
            f'expected positions ({structure.num_nodes}, 3) and {structure.num_members} '
            f'forces, got {X.shape} and {f.shape}'
        )
    norm = norm or force_norm(np.max(np.abs(f)))
    if ax is None:
        ax = plt.figure(figsize=(7, 6)).add_subplot(projection='3d')
    a, b = structure.connectivity.T
    dims = up_first_axes(up)
    _draw_members(ax, structure.kinds, X[a], X[b], f, norm, dims=dims)
    ax.scatter(*X[:, list(dims)].T, color='k', s=8)
    names = ['xyz'[d] + ' [m]' for d in dims]
    ax.set(xlabel=names[0], ylabel=names[1], zlabel=names[2])
    ax.set_box_aspect(np.ptp(X[:, list(dims)], axis=0) + 1e-3)
    _few_ticks(ax)
    if title:
        ax.set_title(title)
    if colour_bar:
        _colour_bar(ax.figure, ax, norm)
    return ax


def view_planes(up: int) -> list[tuple[int, int, str]]:
    """The three orthogonal views of a structure whose up axis is ``up`` (0, 1, 2), named
    for it: the plan from above and two elevations, each as (horizontal, vertical, title).

    Examples
    --------
    >>> [name for _, _, name in view_planes(1)]  # a y-up structure (the rig)
    ['plan, from above (z-x)', 'elevation (z-y)', 'elevation (x-y)']
    """
    h1, h2, _ = up_first_axes(up)
    n = 'xyz'
    return [
        (h1, h2, f'plan, from above ({n[h1]}-{n[h2]})'),
        (h1, up, f'elevation ({n[h1]}-{n[up]})'),
        (h2, up, f'elevation ({n[h2]}-{n[up]})'),
    ]


def plot_result(result, views: bool = True, title: str | None = None):
    """A 3-D view with members coloured by force [N] and, with ``views``, the plan and two
    elevations (Figs. 3.7-3.9), each with the structure's own up axis
    (:meth:`~tensegrity_formfind.structure.Structure.up_axis`) vertical; struts thick,
    muscles dashed, cables thin, slack cables dotted. Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt

    s = result.structure
    a, b = s.connectivity.T
    pa = result.positions[a] + result.members.r_a
    pb = result.positions[b] + result.members.r_b
    f = result.forces
    norm = force_norm(np.max(np.abs(f)))
    kinds = np.where(s.compressive, 'strut', np.where(s.kinds == 'actuated', 'actuated', 'cable'))
    up = s.up_axis()
    dims = up_first_axes(up)
    fig = plt.figure(figsize=(12, 9) if views else (7, 6))
    ax = fig.add_subplot(2, 2, 1, projection='3d') if views else fig.add_subplot(projection='3d')
    _draw_members(ax, kinds, pa, pb, f, norm, slack=result.slack, dims=dims)
    X = result.positions[:, list(dims)]
    ax.scatter(*X.T, color='k', s=12)
    for k, lab in enumerate(s.node_labels):
        ax.text(*X[k], lab, fontsize=7)
    names = ['xyz'[d] + ' [m]' for d in dims]
    ax.set(xlabel=names[0], ylabel=names[1], zlabel=names[2])
    ax.set_box_aspect(np.ptp(X, axis=0) + 1e-3)
    _few_ticks(ax)
    ax.set_title(title or s.name or 'equilibrium')
    kind_legend(ax, kinds)
    _colour_bar(fig, ax, norm)
    if views:
        for pos, (i, j, name) in zip((2, 3, 4), view_planes(up)):
            axv = fig.add_subplot(2, 2, pos)
            _draw_members(axv, kinds, pa, pb, f, norm, slack=result.slack, dims=(i, j))
            axv.set_aspect('equal')
            axv.set_title(name)
            axv.set_xlabel('xyz'[i] + ' [m]')
            axv.set_ylabel('xyz'[j] + ' [m]')
    fig.tight_layout()
    return fig
