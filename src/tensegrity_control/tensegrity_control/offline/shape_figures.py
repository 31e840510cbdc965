"""The structure's shape during a recorded run: frames and an animation, coloured by force.

The sensors of a run (the rig's or the plant's ``muscle/sensors``: gauge pressures and
displacements) are solved for the whole shape sample by sample
(:class:`tensegrity_pneumatics.shape.ShapeTracker`), and drawn with
:func:`tensegrity_formfind.plotting.plot_shape` on one colour scale for every frame:

- :func:`shape_figure`: one 3-D panel per chosen time, with the largest mismatch of the
  solved muscle lengths against the measured ones in each panel's title [mm];
- :func:`write_animation`: a GIF (Pillow, which matplotlib depends on) of the run at a
  frame rate of run time.

Times in s from the run's start; forces in N on the colour bar.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_formfind.plotting import (
    FORCE_LABEL,
    colour_mappable,
    force_norm,
    kind_legend,
    plot_shape,
    up_first_axes,
)
from tensegrity_pneumatics.shape import ShapeSample, ShapeTracker

__all__ = [
    'SensorRecord',
    'shapes_at',
    'frame_times',
    'up_axis',
    'shape_figure',
    'write_animation',
]


class SensorRecord:
    """A run's sensor samples: stamps [s from the run's start], gauge pressures [Pa] and
    displacements [m], (k,) and (k, a).
    """

    def __init__(self, t: Sequence[float], pressure, displacement):
        self.t = np.asarray(t, dtype=float)
        self.pressure = np.asarray(pressure, dtype=float)
        self.displacement = np.asarray(displacement, dtype=float)
        k = self.t.size
        if k == 0 or self.pressure.shape[0] != k or self.displacement.shape != self.pressure.shape:
            raise ValueError(
                f'sensor record: {k} stamps, pressures {self.pressure.shape}, '
                f'displacements {self.displacement.shape}'
            )

    def index_at(self, time: float) -> int:
        """The sample nearest ``time`` [s]; a ValueError outside the record (by half a
        sample period or more).
        """
        period = float(np.median(np.diff(self.t))) if self.t.size > 1 else 0.0
        if not self.t[0] - period / 2 <= time <= self.t[-1] + period / 2:
            raise ValueError(
                f'time {time:g} s is outside the run ({self.t[0]:.3f} to {self.t[-1]:.3f} s)'
            )
        return int(np.argmin(np.abs(self.t - time)))


def shapes_at(
    tracker: ShapeTracker, record: SensorRecord, times: Sequence[float]
) -> list[ShapeSample]:
    """The shape at the sample nearest each of ``times`` [s], in the order given (each solve
    warm-started from the last).
    """
    out = []
    for time in times:
        i = record.index_at(time)
        out.append(tracker.solve(record.pressure[i], record.displacement[i], record.t[i]))
    return out


def frame_times(record: SensorRecord, fps: float) -> np.ndarray:
    """Frame times [s] at ``fps`` frames per second of run time over the whole record."""
    if not fps > 0:
        raise ValueError(f'frames per second must be positive, got {fps}')
    return np.arange(record.t[0], record.t[-1] + 1e-9, 1.0 / fps)


def _limit(samples: Sequence[ShapeSample], force_scale: float | None) -> float:
    if force_scale is not None:
        if not force_scale > 0:
            raise ValueError(f'the force scale must be positive [N], got {force_scale}')
        return force_scale
    return max(float(np.max(np.abs(s.member_forces))) for s in samples)


def _panel_title(s: ShapeSample) -> str:
    worst = s.largest_mismatch
    title = f't = {s.stamp:.2f} s'
    if np.isfinite(worst):
        title += f'\nsolved - measured length: {worst * 1e3:.3f} mm'
    return title


def up_axis(gravity) -> int:
    """The coordinate (0, 1, 2) most against ``gravity``: the structure's up axis."""
    return int(np.argmax(np.abs(np.asarray(gravity, dtype=float))))


def shape_figure(
    structure,
    samples: Sequence[ShapeSample],
    title: str = '',
    force_scale: float | None = None,
    up: int = 2,
):
    """One 3-D panel per sample (a square grid, at most 4 a row), one colour scale symmetric to
    ``force_scale`` [N] (default: the largest ``|force|`` of all samples), the coordinate
    ``up`` drawn vertical (:func:`up_axis` of the structure's gravity).
    """
    import matplotlib.pyplot as plt

    if not samples:
        raise ValueError('no shapes to draw')
    norm = force_norm(_limit(samples, force_scale))
    cols = min(int(np.ceil(np.sqrt(len(samples)))), 4)
    rows = -(-len(samples) // cols)
    fig = plt.figure(figsize=(4.5 * cols + 1.5, 4.5 * rows))
    axes = []
    for k, s in enumerate(samples):
        ax = fig.add_subplot(rows, cols, k + 1, projection='3d')
        plot_shape(structure, s.positions, s.member_forces, ax, norm, _panel_title(s), False, up)
        axes.append(ax)
    kind_legend(axes[0], structure.kinds)
    fig.colorbar(colour_mappable(norm), ax=axes, shrink=0.6, label=FORCE_LABEL)
    if title:
        fig.suptitle(title)
    return fig


def write_animation(
    structure,
    samples: Sequence[ShapeSample],
    path: Path,
    fps: float,
    title: str = '',
    force_scale: float | None = None,
    up: int = 2,
) -> Path:
    """A GIF of ``samples`` at ``fps`` frames per second, on one colour scale [N], the
    coordinate ``up`` drawn vertical.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    if not samples:
        raise ValueError('no shapes to animate')
    norm = force_norm(_limit(samples, force_scale))
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection='3d')
    dims = list(up_first_axes(up))
    every = np.concatenate([s.positions for s in samples])[:, dims]
    lo, hi = every.min(axis=0), every.max(axis=0)

    def draw(k: int):
        ax.clear()
        s = samples[k]
        plot_shape(structure, s.positions, s.member_forces, ax, norm, _panel_title(s), False, up)
        kind_legend(ax, structure.kinds)
        ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
        ax.set_box_aspect(hi - lo + 1e-3)
        return []

    fig.colorbar(colour_mappable(norm), ax=ax, shrink=0.6, label=FORCE_LABEL)
    if title:
        fig.suptitle(title)
    FuncAnimation(fig, draw, frames=len(samples), blit=False).save(
        path, writer=PillowWriter(fps=fps)
    )
    plt.close(fig)
    return path
