"""``tensegrity-stability-plots OUT_DIR``: figures like thesis Figs. 4.8-4.17.

- ``antagonistic_*.png``: time responses of two antagonistic actuators (Figs. 4.8-4.10);
- ``simplified_*.png``: time response and phase plane of the simplified system
  (Figs. 4.13-4.15);
- ``describing_function.png``: N(M) for B = 1 and 1.2 mm (Fig. 4.16);
- ``nyquist_12kg_1mm.png``: D(j w) against -1 / (v N(M)) (Fig. 4.17).
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np

from tensegrity_control.analysis.describing_function import (
    describing_function,
    limit_cycle_amplitude,
    limit_cycle_frequency,
    linear_part,
    stability_criterion,
)
from tensegrity_control.analysis.relay_simulation import (
    RelayResponse,
    simulate_antagonistic,
    simulate_simplified,
)
from tensegrity_control.demand.waveforms import square

TABLE_4_2 = dict(stiffness=1e3, damping=50.0, speed=0.014)


def plot_time_response(r: RelayResponse, title: str, window: tuple[float, float] | None = None):
    """Position (and force) against time, with the phase plane for the simplified system."""
    import matplotlib.pyplot as plt

    ncols = 2
    fig, axes = plt.subplots(1, ncols, figsize=(11, 3.8))
    axes[0].plot(r.t, r.demand * 1e3, 'k--', label='demand')
    axes[0].plot(r.t, r.y * 1e3, label='y')
    axes[0].set(xlabel='time [s]', ylabel='position [mm]', title=title)
    axes[0].legend()
    if r.force is not None:
        axes[1].plot(r.t, r.force, label='mean force')
        axes[1].plot(r.t, r.force_demand, 'k--', label='demand')
        axes[1].set(xlabel='time [s]', ylabel='force [N]')
        axes[1].legend()
    else:
        sel = slice(None) if window is None else (r.t >= window[0]) & (r.t <= window[1])
        err = (r.demand - r.y)[sel] * 1e3
        axes[1].plot(err, r.velocity[sel] * 1e3)
        axes[1].set(xlabel='error y_d - y [mm]', ylabel="y' [mm/s]", title='phase plane')
    fig.tight_layout()
    return fig


def plot_describing_function(tolerances=(1e-3, 1.2e-3)):
    """Figure: the describing function N(M) for each dead band B (thesis Fig. 4.7)."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    M = np.linspace(1e-4, 8e-3, 800)
    for B in tolerances:
        ax.plot(M * 1e3, describing_function(M, B), label=f'B = {B * 1e3:g} mm')
    ax.set(xlabel='M [mm]', ylabel='N(M) [1/m]', title='describing function (4.7)')
    ax.legend()
    return fig


def plot_nyquist(mass: float, tolerance: float):
    """Figure: D(jw) against -1/(v N(M)) for one mass and dead band (thesis Fig. 4.17).

    Both in seconds (D is base velocity [m/s] to position [m]; v N(M) is in 1/s). Where
    they meet, the predicted limit cycle is marked with its frequency and amplitude
    (:func:`~tensegrity_control.analysis.describing_function.limit_cycle_amplitude`);
    where they do not, the criterion (4.13) is shown instead.
    """
    import matplotlib.pyplot as plt

    k, c, v = TABLE_4_2['stiffness'], TABLE_4_2['damping'], TABLE_4_2['speed']
    fig, ax = plt.subplots(figsize=(7, 5))
    w = np.logspace(0.3, 2, 600)
    D = linear_part(w, mass, k, c)
    ax.plot(D.real, D.imag, label='D(j w), w = 2 to 100 rad/s')
    i = np.searchsorted(w, 5.0)
    ax.annotate('w increasing', xy=(D.real[i + 8], D.imag[i + 8]), xytext=(D.real[i], D.imag[i]),
                arrowprops=dict(arrowstyle='->', color='C0'), color='C0', fontsize=8,
                ha='right')  # fmt: skip
    M = np.linspace(1.001 * tolerance, 10e-3, 500)
    inv = -1.0 / (v * describing_function(M, tolerance))
    ax.plot(inv, np.zeros_like(inv), 'r', lw=3, alpha=0.6, label='-1 / (v N(M)), M > B')
    tip = -np.pi * tolerance / (2 * v)  # -1 / (v N_max), at M = sqrt(2) B
    ax.plot([tip], [0.0], 'r|', ms=14, mew=2)
    amplitude = limit_cycle_amplitude(mass, k, c, v, tolerance)
    w_lc = limit_cycle_frequency(mass, k, c)
    criterion = stability_criterion(mass, k, c, v, tolerance)
    if np.isfinite(amplitude):
        at = linear_part(w_lc, mass, k, c).real
        ax.plot([at], [0.0], 'ko', ms=8, mfc='none', mew=2, zorder=5,
                label='intersection: the predicted limit cycle')  # fmt: skip
        text = (f'w_lc = {w_lc:.3g} rad/s, M = {amplitude * 1e3:.3g} mm\n'
                f'criterion (4.13) = {criterion:.3g} > 1')  # fmt: skip
        ax.annotate(text, xy=(at, 0.0), xytext=(-0.58, -0.1), fontsize=9,
                    arrowprops=dict(arrowstyle='->', lw=0.8))  # fmt: skip
    else:
        text = f'no intersection: no limit cycle\ncriterion (4.13) = {criterion:.3g} < 1'
        ax.text(0.03, 0.06, text, transform=ax.transAxes, fontsize=9)
    ax.set(
        xlabel='Re [s]',
        ylabel='Im [s]',
        xlim=(-0.6, 0.05),
        ylim=(-0.4, 0.1),
        title=f'm = {mass:g} kg, B = {tolerance * 1e3:g} mm, k = {k:g} N/m, c = {c:g} N s/m, '
        f'v = {v * 1e3:g} mm/s',
    )
    ax.title.set_fontsize(10)
    ax.axhline(0.0, color='k', lw=0.5)
    ax.axvline(0.0, color='k', lw=0.5)
    ax.grid(alpha=0.3)
    ax.legend(loc='upper left', fontsize=8)
    fig.tight_layout()
    return fig


def write_all(out: Path) -> list[Path]:
    """Write every stability figure into ``out``; returns the files."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    written = []

    def save(fig, name):
        path = out / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    for mass, amp, force in [(10.0, 0.005, 150.0), (10.0, 0.03, 500.0), (15.0, 0.03, 500.0)]:
        r = simulate_antagonistic(
            mass,
            1e4,
            50.0,
            0.014,
            5e-4,
            0.5,
            partial(square, amplitude=amp, period=20.0),
            force,
            40.0,
        )
        save(
            plot_time_response(r, f'{amp * 1e3:g} mm, {force:g} N, m = {mass:g} kg'),
            f'antagonistic_{mass:g}kg_{amp * 1e3:g}mm.png',
        )
    for mass, B, window in [(6.0, 1e-3, (5, 10)), (12.0, 1e-3, (10, 20)), (12.0, 1.2e-3, (5, 10))]:
        r = simulate_simplified(
            mass,
            tolerance=B,
            demand=partial(square, amplitude=0.01, period=10.0),
            duration=20.0,
            **TABLE_4_2,
        )
        save(
            plot_time_response(r, f'm = {mass:g} kg, B = {B * 1e3:g} mm', window),
            f'simplified_{mass:g}kg_{B * 1e3:g}mm.png',
        )
    save(plot_describing_function(), 'describing_function.png')
    save(plot_nyquist(12.0, 1e-3), 'nyquist_12kg_1mm.png')
    return written
