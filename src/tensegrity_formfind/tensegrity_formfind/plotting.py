"""Pictures of form-finding results: members coloured by force (thesis Figs. 3.6-3.9)."""

from __future__ import annotations

import numpy as np

__all__ = ['plot_result']


def plot_result(result, views: bool = True, title: str | None = None):
    """A 3-D view with members coloured by force [N] and, with ``views``, the top, front
    and side orthogonal views (Figs. 3.7-3.9). Returns the matplotlib figure.
    """
    import matplotlib.pyplot as plt
    from matplotlib import cm, colors

    s = result.structure
    a, b = s.connectivity.T
    pa = result.positions[a] + result.members.r_a
    pb = result.positions[b] + result.members.r_b
    f = result.forces
    lim = max(float(np.max(np.abs(f))), 1e-9)
    norm = colors.TwoSlopeNorm(vmin=-lim, vcenter=0.0, vmax=lim)
    cmap = plt.get_cmap('coolwarm')
    fig = plt.figure(figsize=(12, 8) if views else (7, 6))
    ax = fig.add_subplot(2, 2, 1, projection='3d') if views else fig.add_subplot(projection='3d')
    for i in range(s.num_members):
        width = 3.0 if s.compressive[i] else 1.5
        style = ':' if result.slack[i] else '-'
        ax.plot(*np.c_[pa[i], pb[i]], style, color=cmap(norm(f[i])), lw=width)
    ax.scatter(*result.positions.T, color='k', s=12)
    for k, lab in enumerate(s.node_labels):
        ax.text(*result.positions[k], lab, fontsize=7)
    ax.set(xlabel='x [m]', ylabel='y [m]', zlabel='z [m]')
    ax.set_box_aspect(np.ptp(result.positions, axis=0) + 1e-3)
    ax.set_title(title or s.name or 'equilibrium')
    fig.colorbar(
        cm.ScalarMappable(norm=norm, cmap=cmap),
        ax=ax,
        shrink=0.6,
        label='member force [N] (tension +)',
    )
    if views:
        for pos, (i, j, name) in zip(
            (2, 3, 4), ((0, 1, 'top (x-y)'), (0, 2, 'front (x-z)'), (1, 2, 'side (y-z)'))
        ):
            axv = fig.add_subplot(2, 2, pos)
            for m in range(s.num_members):
                axv.plot(
                    [pa[m, i], pb[m, i]],
                    [pa[m, j], pb[m, j]],
                    color=cmap(norm(f[m])),
                    lw=3.0 if s.compressive[m] else 1.5,
                )
            axv.set_aspect('equal')
            axv.set_title(name)
            axv.set_xlabel('xyz'[i] + ' [m]')
            axv.set_ylabel('xyz'[j] + ' [m]')
    fig.tight_layout()
    return fig
