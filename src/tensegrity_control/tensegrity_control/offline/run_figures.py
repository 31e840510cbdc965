"""The two figures of a closed-loop run, as the thesis draws them (Figs. 6.27-6.35, 7.x).

One place for the offline scenarios (``tensegrity-scenario --plots``) and for recorded
bags (``tensegrity-plot``), on one time base (the sample stamps):

- :func:`response_figure`: demand and response per workspace DOF [mm], and the mean
  muscle force against its demand [N];
- :func:`muscles_figure`: per muscle (a legend entry each) its force [N], gauge pressure
  [bar] and displacement [mm] measured, as the thesis does, as the contraction from the
  290 mm nominal length (mid-stroke is 36.25 mm);
- :func:`twin_figure`: a recording against its twin's replay, one column per muscle:
  displacement [mm], pressure [bar] and force [N], the recording thick and grey, the twin
  thin and coloured over it (both visible where they agree);
- :func:`dead_band_figure`: each relay's input (``C e`` [mm], ``D e_f`` [N]) against its
  band ``+-B(t)``, ``+-Bf(t)`` (an adaptive dead band's changes over the run).

They take SI arrays and show mm and bar (the axis labels say so); the title carries the
run's name and its tolerances (B, Bf) and force demand; legends sit to the right of the
data; a position panel spans at least :data:`MIN_POSITION_SPAN_MM`, so a DOF that never
moved is a flat line, not its noise blown up.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from tensegrity_control.analysis.response_metrics import dof_names
from tensegrity_tools.rig.limits import MID_STROKE_LENGTH, MUSCLE_NOMINAL_LENGTH

__all__ = [
    'run_title',
    'response_figure',
    'muscles_figure',
    'dead_band_figure',
    'twin_figure',
    'CONTRACTION_AT_MID_STROKE',
]

#: The contraction from the nominal 290 mm at mid-stroke (displacement 0) [m].
CONTRACTION_AT_MID_STROKE = MUSCLE_NOMINAL_LENGTH - MID_STROKE_LENGTH
#: A position panel spans at least this [mm]: a DOF that never moved is drawn as a flat
#: line at its true size (its ADC noise, microns), not auto-scaled into apparent motion.
MIN_POSITION_SPAN_MM = 2.0


def _legend_outside(ax, **kwargs) -> None:
    """A legend to the right of ``ax``, off the data."""
    ax.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)


def _at_least(ax, span: float) -> None:
    """Widen ``ax``'s y range to ``span`` about its middle when its data span less."""
    low, high = ax.get_ylim()
    if high - low < span:
        mid = 0.5 * (low + high)
        ax.set_ylim(mid - 0.5 * span, mid + 0.5 * span)


def run_title(
    name: str,
    position_tolerance: float | None = None,
    force_tolerance: float | None = None,
    force_demand: float | None = None,
) -> str:
    """``name: B = 0.4 mm, Bf = 3 N, f_d = 200 N`` (the parts that are known)."""
    parts = []
    if position_tolerance is not None:
        parts.append(f'B = {position_tolerance * 1e3:g} mm')
    if force_tolerance is not None:
        parts.append(f'Bf = {force_tolerance:g} N')
    if force_demand is not None:
        parts.append(f'f_d = {force_demand:g} N')
    return f'{name}: {", ".join(parts)}' if parts else name


def response_figure(
    t: np.ndarray,
    demand: np.ndarray,
    feedback: np.ndarray,
    force: np.ndarray,
    force_demand: np.ndarray | float,
    title: str,
    names: Sequence[str] | None = None,
):
    """Demand and response per DOF (``names``: the structure's coordinates; default the
    rig's), mean force and its demand, against time [s].
    """
    import matplotlib.pyplot as plt

    d = demand.shape[1]
    names = list(names) if names is not None else list(dof_names(d))
    fig, ax = plt.subplots(d + 1, 1, figsize=(9.5, 2.2 * (d + 1) + 0.5), sharex=True)
    for k in range(d):
        ax[k].plot(t, demand[:, k] * 1e3, 'k--', label='demand')
        ax[k].plot(t, feedback[:, k] * 1e3, label='response')
        ax[k].set_ylabel(f'{names[k]} [mm]')
        ax[k].grid(alpha=0.3)
        _at_least(ax[k], MIN_POSITION_SPAN_MM)
    _legend_outside(ax[0])
    ax[d].plot(t, force, label='mean force')
    ax[d].plot(t, np.broadcast_to(force_demand, t.shape), 'k--', label='demand')
    ax[d].set(ylabel='mean force [N]', xlabel='time [s]')
    ax[d].grid(alpha=0.3)
    _legend_outside(ax[d])
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def muscles_figure(
    t: np.ndarray,
    muscle_force: np.ndarray,
    pressure: np.ndarray,
    displacement: np.ndarray,
    title: str,
    t_force: np.ndarray | None = None,
    labels: Sequence[str] | None = None,
):
    """Per muscle: force [N], gauge pressure [bar], contraction from 290 mm [mm].

    ``displacement`` is the toolkit's (from mid-stroke, + = contraction) [m];
    ``t_force`` the force samples' times if they differ from ``t``.
    """
    import matplotlib.pyplot as plt

    a = pressure.shape[1]
    labels = list(labels or (f'muscle {i}' for i in range(a)))
    styles = ['-', '--', '-.', ':']
    fig, ax = plt.subplots(3, 1, figsize=(9.5, 8), sharex=True)
    series = (
        (t if t_force is None else t_force, muscle_force, 'muscle force [N]'),
        (t, pressure / 1e5, 'pressure [bar gauge]'),
        (t, (displacement + CONTRACTION_AT_MID_STROKE) * 1e3, 'contraction from 290 mm [mm]'),
    )
    for axis, (tt, y, label) in zip(ax, series):
        for i in range(a):
            axis.plot(tt, y[:, i], ls=styles[i % len(styles)], label=labels[i])
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    _legend_outside(ax[0])
    ax[2].set_xlabel('time [s]')
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def dead_band_figure(
    t: np.ndarray,
    position_error: np.ndarray,
    position_tolerance: np.ndarray,
    force_error: np.ndarray,
    force_tolerance: np.ndarray,
    title: str,
):
    """Per relay channel: its input against its band, position [mm] above, force [N] below.

    ``position_error`` and ``force_error`` are ``C e`` [m] and ``D e_f`` [N], (n, a);
    the tolerances B [m] and Bf [N] in force at each sample, (n, a).
    """
    import matplotlib.pyplot as plt

    a = position_error.shape[1]
    fig, ax = plt.subplots(2, 1, figsize=(9.5, 6), sharex=True)
    for axis, x, band, scale, label in (
        (ax[0], position_error, position_tolerance, 1e3, 'C e [mm]'),
        (ax[1], force_error, force_tolerance, 1.0, 'D e_f [N]'),
    ):
        for i in range(a):
            (line,) = axis.plot(t, x[:, i] * scale, lw=0.7, label=f'channel {i}')
            colour = line.get_color()
            axis.plot(t, band[:, i] * scale, color=colour, lw=1.6, ls='--')
            axis.plot(t, -band[:, i] * scale, color=colour, lw=1.6, ls='--')
        axis.set_ylabel(label)
        axis.grid(alpha=0.3)
    _legend_outside(ax[0], fontsize=8)
    ax[0].set_title('relay inputs (thin) and their dead bands +-B, +-Bf (dashed)', fontsize=9)
    ax[1].set_xlabel('time [s]')
    fig.suptitle(title)
    fig.tight_layout()
    return fig


#: The recording's trace in :func:`twin_figure`: thick, grey, under the twin's.
RECORDED_STYLE = {'color': '0.55', 'lw': 2.6, 'alpha': 0.8}


def twin_figure(t: np.ndarray, recorded, twin, title: str):
    """A recording against its twin's replay, one column per muscle (a second row of
    columns past six): displacement [mm], gauge pressure [bar], force [N].

    ``recorded`` and ``twin`` have ``displacement`` [m], ``pressure`` [Pa] and ``force``
    [N] arrays (n, a) (:class:`~tensegrity_control.offline.twin.Recording` and
    ``Prediction``); a recording without forces (no ``muscle/forces`` in the bag) shows
    the twin's alone, and says so.
    """
    import matplotlib.pyplot as plt

    a = twin.pressure.shape[1]
    fig, ax = plt.subplots(3, a, figsize=(3.2 * a + 1.5, 7.5), sharex=True, squeeze=False)
    rows = (
        ('displacement', 1e3, 'displacement [mm]'),
        ('pressure', 1e-5, 'pressure [bar gauge]'),
        ('force', 1.0, 'force [N]'),
    )
    for r, (name, scale, label) in enumerate(rows):
        rec, model = getattr(recorded, name), getattr(twin, name)
        for i in range(a):
            axis = ax[r, i]
            if rec is not None:
                axis.plot(t, rec[:, i] * scale, label='recorded', **RECORDED_STYLE)
            axis.plot(t, model[:, i] * scale, color=f'C{i}', lw=1.0, label='twin')
            axis.grid(alpha=0.3)
            if r == 0:
                axis.set_title(f'muscle {i}')
        ax[r, 0].set_ylabel(label)
    for axis in ax[-1]:
        axis.set_xlabel('time [s]')
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], label='recorded', **RECORDED_STYLE),
        Line2D([], [], color='k', lw=1.0, label="twin (the muscle's colour)"),
    ]
    note = None if recorded.force is not None else 'no recorded forces in the bag'
    fig.legend(handles=handles, loc='upper right', fontsize=8, title=note, title_fontsize=8)
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 0.92, 1))
    return fig
