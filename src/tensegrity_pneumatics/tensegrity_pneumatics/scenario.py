"""Closed-loop scenarios of thesis 6.6 and 7.2, offline: controller core + plant in lockstep.

``tensegrity-scenario NAME [--json] [--plots DIR] [--duration S]``. Every 10 ms sample: the
plant's sensors (quantised, as the DAQ would report them), the force lookup, one
multi-axis control step, the valve command held over the next sample.

Metrics per scenario: per DOF the steady-state error (the mean |error| over the last 20 %
of each constant-demand segment, square waves), the force error (mean |f_d - f_r| over the
same windows), a limit-cycle verdict (valve reversals sustained in those windows), and for
sines the phase lag and amplitude ratio of the demanded DOF (least-squares fit of the
fundamental after the first period).
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_control.multi_axis import ControllerConfig, control_step
from tensegrity_control.relay_simulation import detect_limit_cycle
from tensegrity_control.waveforms import waveform
from tensegrity_formfind.structure import Structure
from tensegrity_pneumatics.force_estimation import ForceEstimator
from tensegrity_pneumatics.force_table import default_table
from tensegrity_pneumatics.plant import Plant, PlantConfig
from tensegrity_pneumatics.sensor_model import SensorModel

__all__ = ['Scenario', 'SCENARIOS', 'run_scenario', 'ScenarioResult']

SAMPLE = 0.01
DOFS = ('bend', 'shear', 'twist')
STRUCTURES = Path(__file__).resolve().parents[3] / 'config' / 'structures'


@dataclass(frozen=True)
class Scenario:
    """A demand: per DOF (kind, amplitude [m], period [s]) after ``delay``; force [N]; B."""

    name: str
    waves: tuple[tuple[str, float, float], ...]
    force: float
    tolerance: float
    force_tolerance: float = 3.0
    delay: float = 3.0
    duration: float = 15.0
    structure: str = 'rig.yaml'


def _per_dof(kind, amp, period, dof):
    w = [('constant', 0.0, period)] * 3
    w[dof] = (kind, amp, period)
    return tuple(w)


SCENARIOS = {
    'square10-b02': Scenario('square10-b02', _per_dof('square', 0.010, 3.0, 0), 200.0, 0.2e-3),
    'square10-b04': Scenario('square10-b04', _per_dof('square', 0.010, 3.0, 0), 200.0, 0.4e-3),
    'square10-shear-b04': Scenario('square10-shear-b04', _per_dof('square', 0.010, 3.0, 1), 200.0, 0.4e-3),
    'square10-twist-b04': Scenario('square10-twist-b04', _per_dof('square', 0.010, 3.0, 2), 200.0, 0.4e-3),
    'sine10': Scenario('sine10', _per_dof('sine', 0.010, 3.0, 0), 200.0, 0.4e-3),
    'square40': Scenario('square40', _per_dof('square', 0.040, 10.0, 0), 100.0, 0.4e-3, duration=23.0),
    'sine40': Scenario('sine40', _per_dof('sine', 0.040, 10.0, 0), 100.0, 0.4e-3, duration=23.0),
    'mixed-square': Scenario('mixed-square', (('square', 0.014, 3.0), ('square', 0.012, 3.0),
                                              ('square', 0.010, 3.0)), 150.0, 0.4e-3),
    'mixed-sine': Scenario('mixed-sine', (('sine', 0.014, 3.0), ('sine', 0.012, 3.0),
                                          ('sine', 0.010, 3.0)), 150.0, 0.4e-3),
    'onecell-square10-b02': Scenario('onecell-square10-b02', _per_dof('square', 0.010, 3.0, 0),
                                     200.0, 0.2e-3, structure='rig_one_cell.yaml'),
}


@dataclass
class ScenarioResult:
    scenario: Scenario
    t: np.ndarray
    demand: np.ndarray        # (n, 3) [m]
    feedback: np.ndarray      # (n, 3) [m]
    force: np.ndarray         # (n,) mean muscle force [N]
    pressure: np.ndarray      # (n, a) gauge [Pa]
    muscle_force: np.ndarray  # (n, a) [N]
    displacement: np.ndarray  # (n, a) [m]
    u: np.ndarray             # (n, a)
    metrics: dict = field(default_factory=dict)

    def plot(self, out: Path) -> list[Path]:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        out.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
        for k in range(3):
            ax[k].plot(self.t, self.demand[:, k] * 1e3, 'k--', label='demand')
            ax[k].plot(self.t, self.feedback[:, k] * 1e3, label='response')
            ax[k].set_ylabel(f'{DOFS[k]} [mm]')
        ax[0].legend()
        ax[3].plot(self.t, self.force)
        ax[3].axhline(self.scenario.force, color='k', ls='--')
        ax[3].set(ylabel='mean force [N]', xlabel='time [s]')
        fig.suptitle(self.scenario.name)
        a = out / f'{self.scenario.name}_response.png'
        fig.savefig(a, dpi=100)
        fig2, ax2 = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
        ax2[0].plot(self.t, self.muscle_force)
        ax2[0].set_ylabel('muscle force [N]')
        ax2[1].plot(self.t, self.pressure / 1e5)
        ax2[1].set_ylabel('pressure [bar gauge]')
        ax2[2].plot(self.t, self.displacement * 1e3)
        ax2[2].set(ylabel='displacement [mm]', xlabel='time [s]')
        b = out / f'{self.scenario.name}_muscles.png'
        fig2.savefig(b, dpi=100)
        plt.close('all')
        return [a, b]


def _demand(sc: Scenario, t: np.ndarray) -> np.ndarray:
    cols = []
    for kind, amp, period in sc.waves:
        if kind == 'constant':
            cols.append(np.zeros_like(t))
        else:
            cols.append(waveform(kind, t, amplitude=amp, period=period, delay=sc.delay))
    return np.stack(cols, axis=1)


def run_scenario(sc: Scenario, duration: float | None = None, dt: float = 1e-4) -> ScenarioResult:
    """Run one scenario offline and compute its metrics."""
    T = duration or sc.duration
    n = int(round(T / SAMPLE))
    t = np.arange(n) * SAMPLE
    demand = _demand(sc, t)
    plant = Plant(Structure.load(STRUCTURES / sc.structure), PlantConfig(dt=dt))
    a = plant.num_muscles
    sensors = SensorModel(a)
    estimator = ForceEstimator(default_table(), np.full(a, plant.cfg.muscle_zero_length))
    cfg = ControllerConfig(position_tolerance=sc.tolerance, force_tolerance=sc.force_tolerance)
    fb = np.zeros((n, 3))
    force = np.zeros(n)
    pressure = np.zeros((n, a))
    mforce = np.zeros((n, a))
    disp = np.zeros((n, a))
    u_log = np.zeros((n, a), dtype=np.int8)
    for i in range(n):
        _, p, d, _ = sensors.measure(plant.gauge_pressure(), plant.displacement())
        f, _, _ = estimator.estimate(p, d)
        out = control_step(cfg, demand[i], [sc.force], d, f, p)
        fb[i], force[i], pressure[i], mforce[i], disp[i], u_log[i] = (
            out.position_feedback, out.force_feedback[0], p, f, d, out.u)
        plant.advance(out.u, SAMPLE)
    r = ScenarioResult(sc, t, demand, fb, force, pressure, mforce, disp, u_log)
    r.metrics = metrics(r)
    return r


def _windows(demand: np.ndarray, fraction: float = 0.2) -> list[slice]:
    changes = np.flatnonzero(np.any(np.diff(demand, axis=0) != 0, axis=1)) + 1
    bounds = np.concatenate([[0], changes, [len(demand)]])
    return [slice(int(b - fraction * (b - a)), int(b)) for a, b in zip(bounds[:-1], bounds[1:])
            if b - a > 10]


def metrics(r: ScenarioResult) -> dict:
    sc = r.scenario
    out: dict = {'scenario': sc.name, 'tolerance_mm': sc.tolerance * 1e3, 'force_demand_N': sc.force}
    # Sustained valve reversals once each demand level has settled. A sine never settles
    # (tracking it reverses the valves by design), so sines get no verdict.
    if any(k == 'sine' for k, _, _ in sc.waves):
        out['limit_cycle'] = None
    else:
        cycle = detect_limit_cycle(r.t, r.u, r.demand, settle_fraction=0.6)
        out['limit_cycle'] = bool(cycle.limit_cycle)
    if all(k in ('square', 'constant') for k, _, _ in sc.waves):
        wins = _windows(r.demand)
        err = np.concatenate([np.abs(r.feedback[w] - r.demand[w]) for w in wins])
        out['steady_state_error_mm'] = dict(zip(DOFS, (err.mean(axis=0) * 1e3).round(4).tolist()))
        ferr = np.concatenate([np.abs(r.force[w] - sc.force) for w in wins])
        out['force_error_N'] = float(ferr.mean().round(3))
    else:
        sel = r.t >= sc.delay + sc.waves[0][2]
        out['sine'] = {}
        for k, (kind, amp, period) in enumerate(sc.waves):
            if kind != 'sine':
                continue
            w = 2 * np.pi / period
            tt = r.t[sel] - sc.delay
            A = np.c_[np.sin(w * tt), np.cos(w * tt), np.ones_like(tt)]
            coef = np.linalg.lstsq(A, r.feedback[sel, k], rcond=None)[0]
            ampl = np.hypot(coef[0], coef[1])
            phase = np.arctan2(coef[1], coef[0])           # response = amp sin(w t + phase)
            out['sine'][DOFS[k]] = {'amplitude_ratio': float(round(ampl / amp, 4)),
                                    'phase_lag_s': float(round(-phase / w, 4))}
        out['force_error_N'] = float(np.abs(r.force[sel] - sc.force).mean().round(3))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog='tensegrity-scenario', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('name', choices=sorted(SCENARIOS))
    p.add_argument('--json', action='store_true')
    p.add_argument('--plots', type=Path)
    p.add_argument('--duration', type=float)
    args = p.parse_args(argv)
    r = run_scenario(SCENARIOS[args.name], args.duration)
    if args.plots:
        r.plot(args.plots)
    print(json.dumps(r.metrics, indent=2) if args.json else
          '\n'.join(f'{k}: {v}' for k, v in r.metrics.items()))
    return 0


if __name__ == '__main__':
    sys.exit(main())
