"""A digital twin of the rig: replay a recorded run through the plant model, score it, fit it.

:func:`replay` feeds a run's applied valve commands (``valve/state``, from the rig's DAQ or
the simulated plant) into :class:`~tensegrity_pneumatics.plant.Plant`, sample by sample,
from the state its first sample implies. The prediction goes through the DAQ's 16-bit
sensor model, so a twin of a noise-free simulated run reproduces it to the ADC step.
:func:`prediction_errors` scores the prediction per channel: RMS and max error of
pressure [bar], displacement [mm], force [N] and the workspace DOFs [mm].

:func:`fit` identifies model parameters from the run by bounded least squares
(``scipy.optimize.least_squares``, thesis 6.6-7.7 compare by hand). The residuals are
every predicted sample's displacement (per 0.1 mm) and pressure (per 2 kPa). Parameters
(:data:`FIT_PARAMETERS`):

- ``supply_area``, ``discharge_area``: the valve orifice areas (Table 6.2);
- ``muscle_damping`` (Table 6.3);
- ``line_loss``: the supply line's loss scale (6.19);
- ``friction``: Coulomb joint friction;
- ``zero_offsets``: each muscle's length offset at the neutral shape.

It returns the fitted values, their standard errors from the Jacobian, and the RMS before
and after. :func:`write_parameters` writes them as a plant parameter file
(:func:`~tensegrity_pneumatics.plant.plant_config_from_file`: ``tensegrity-scenario
--params``, the plant node's ``plant_file``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_formfind.structure import Structure
from tensegrity_pneumatics.force_estimation import ForceEstimator
from tensegrity_pneumatics.force_table import default_table
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_pneumatics.sensor_model import SensorModel

__all__ = [
    'Recording',
    'Prediction',
    'FitResult',
    'FIT_PARAMETERS',
    'replay',
    'prediction_errors',
    'fit',
    'write_parameters',
]

#: What ``fit`` can identify: name -> (kind, lower, upper). ``log``: a factor on the
#: nominal value (searched in log space); ``N``, ``mm``: absolute, in those units.
FIT_PARAMETERS = {
    'supply_area': ('log', 0.2, 5.0),
    'discharge_area': ('log', 0.2, 5.0),
    'muscle_damping': ('log', 0.1, 10.0),
    'line_loss': ('log', 0.1, 10.0),
    'friction': ('N', 0.0, 100.0),
    'zero_offsets': ('mm', -10.0, 10.0),  # one per muscle
}
#: Residual scales: displacement per 0.1 mm, pressure per 2 kPa.
DISPLACEMENT_SCALE, PRESSURE_SCALE = 1e-4, 2e3


@dataclass
class Recording:
    """A run as arrays (SI): sample times, the sensors, the valve commands applied.

    ``applied[k]`` is what the valves did from ``switch[k]`` [s] after sample k (when the
    command answering it was written) to sample k + 1, and ``held[k]`` what they did from
    sample k until then (valve/state: the sample's own write and the last). Without
    ``switch`` every command acts from its sample; without ``held`` the valves hold the
    previous sample's ``applied`` (closed before the first).
    """

    t: np.ndarray  # (n,) [s]
    pressure: np.ndarray  # (n, a) gauge [Pa]
    displacement: np.ndarray  # (n, a) from mid-stroke, + = contraction [m]
    applied: np.ndarray  # (n, a) -1 / 0 / +1
    force: np.ndarray | None = None  # (n, a) [N] (muscle/forces), if recorded
    switch: np.ndarray | None = None  # (n,) [s] after each sample
    held: np.ndarray | None = None  # (n, a) -1 / 0 / +1

    def __post_init__(self):
        n, a = np.shape(self.pressure)
        if n < 2 or np.shape(self.displacement) != (n, a) or np.shape(self.applied) != (n, a):
            raise ValueError('a recording needs >= 2 samples of pressure, displacement, applied')
        if self.switch is not None and np.shape(self.switch) != (n,):
            shape = np.shape(self.switch)
            raise ValueError(f'switch needs one time per sample ({n}), got {shape}')
        if self.held is not None and np.shape(self.held) != (n, a):
            raise ValueError(f'held needs ({n}, {a}) valve states, got {np.shape(self.held)}')

    def valves_held(self) -> np.ndarray:
        """``held``, or each sample's valves as the previous sample left them."""
        if self.held is not None:
            return np.asarray(self.held)
        return np.vstack([np.zeros_like(self.applied[:1]), self.applied[:-1]])


@dataclass
class Prediction:
    """The twin's sensors at each recorded sample and its muscle forces: ``force`` as the
    force lookup computes it from those sensors (what ``muscle/forces`` carries: the
    packaged table, mid-stroke zero lengths), so that it compares like with like with a
    recording; ``tension`` the model's own muscle tension (the table at the model's exact
    state, plus the muscle damping), which no sensor reports.
    """

    pressure: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    tension: np.ndarray
    from_rest: bool = True  # False: the first sample was not the model's rest state


@dataclass
class FitResult:
    """Fitted parameters, their standard errors, the RMS before and after, the config."""

    values: dict[str, float | list[float]]
    std: dict[str, float | list[float]]
    rms_before: dict[str, float]
    rms_after: dict[str, float]
    config: PlantConfig = field(repr=False)


def replay(
    rec: Recording,
    structure: Structure,
    config: PlantConfig | None = None,
    quantize: bool = True,
) -> Prediction:
    """The plant driven by the recorded commands; its sensors per sample, DAQ-quantised
    (``quantize``) or the model's own values (smooth in the parameters: for fitting).
    """
    plant = Plant(structure, config or PlantConfig())
    a = plant.num_muscles
    if rec.pressure.shape[1] != a:
        raise ValueError(f'the recording has {rec.pressure.shape[1]} muscles, the plant {a}')
    sensors = SensorModel(a)
    lookup = ForceEstimator(default_table(), np.full(a, plant.cfg.muscle_zero_length))
    from_rest = _start_from(plant, rec, sensors)
    period = float(np.median(np.diff(rec.t)))
    out_p, out_d, out_f, out_t = (np.empty_like(rec.pressure, dtype=float) for _ in range(4))
    held = rec.valves_held()
    switch = np.zeros(len(rec.t)) if rec.switch is None else rec.switch
    for k in range(len(rec.t)):
        if k:
            plant.advance_switching(held[k - 1], rec.applied[k - 1], switch[k - 1], period)
        if quantize:
            _, out_p[k], out_d[k], _ = sensors.measure(
                plant.gauge_pressure(), plant.displacement()
            )
        else:
            out_p[k], out_d[k] = plant.gauge_pressure(), plant.displacement()
        out_f[k] = lookup.estimate(out_p[k], out_d[k])[0]
        out_t[k] = plant.force
    return Prediction(out_p, out_d, out_f, out_t, from_rest)


def _start_from(plant: Plant, rec: Recording, sensors: SensorModel) -> bool:
    """The model's rest state (True), unless the first sample's pressures say otherwise:
    then those pressures at the neutral shape (False; the shape is not recorded).
    """
    _, p0, _, _ = sensors.measure(plant.gauge_pressure(), plant.displacement())
    if np.max(np.abs(p0 - rec.pressure[0])) <= 2 * 10.0 / 32768 * 1e5:  # 2 ADC steps
        return True
    from tensegrity_pneumatics.muscle import air_mass, volume

    prm = plant.cfg.pneumatics
    plant.pressure = rec.pressure[0] + prm.atmospheric_pressure
    plant.air = air_mass(plant.pressure, volume(plant.length, prm.muscle), prm)
    return False


def prediction_errors(
    rec: Recording, pred: Prediction, P: np.ndarray | None = None
) -> dict[str, dict[str, list[float]]]:
    """Per channel RMS and max ``|predicted - recorded|``: bar, mm, N, and with ``P`` (the
    controller's, d x a: the structure's own, :func:`structure_transforms`) the DOFs in mm.
    """
    if P is not None and np.shape(P)[1:] != (rec.pressure.shape[1],):
        raise ValueError(f'P {np.shape(P)} does not fit {rec.pressure.shape[1]} muscles')
    series = {
        'pressure_bar': (pred.pressure - rec.pressure) / 1e5,
        'displacement_mm': (pred.displacement - rec.displacement) * 1e3,
    }
    if rec.force is not None:
        series['force_N'] = pred.force - rec.force
    if P is not None:
        series['dof_mm'] = (pred.displacement - rec.displacement) @ P.T * 1e3
    return {
        name: {
            'rms': np.sqrt(np.mean(e[1:] ** 2, axis=0)).round(5).tolist(),
            'max': np.max(np.abs(e[1:]), axis=0).round(5).tolist(),
        }
        for name, e in series.items()
    }


def _layout(names: Sequence[str], a: int) -> list[tuple[str, int]]:
    unknown = sorted(set(names) - set(FIT_PARAMETERS))
    if unknown:
        raise ValueError(f'cannot fit {unknown}: choose from {sorted(FIT_PARAMETERS)}')
    return [(n, i) for n in names for i in range(a if n == 'zero_offsets' else 1)]


def _configure(base: PlantConfig, layout, x: np.ndarray) -> PlantConfig:
    prm, cfg = base.pneumatics, {}
    valve, line = prm.valve, prm.supply_line
    offsets = list(base.muscle_length_offsets) or [0.0] * sum(
        n == 'zero_offsets' for n, _ in layout
    )
    for (name, i), v in zip(layout, x):
        if name == 'supply_area':
            valve = replace(valve, supply_area=prm.valve.supply_area * np.exp(v))
        elif name == 'discharge_area':
            valve = replace(valve, discharge_area=prm.valve.discharge_area * np.exp(v))
        elif name == 'line_loss':
            line = replace(line, loss_scale=prm.supply_line.loss_scale * np.exp(v))
        elif name == 'muscle_damping':
            cfg['muscle_damping'] = base.muscle_damping * np.exp(v)
        elif name == 'friction':
            cfg['friction_coulomb'] = float(v)
        else:
            offsets[i] = v * 1e-3
    if any(n == 'zero_offsets' for n, _ in layout):
        cfg['muscle_length_offsets'] = tuple(offsets)
    return replace(base, pneumatics=replace(prm, valve=valve, supply_line=line), **cfg)


def _residuals(rec: Recording, pred: Prediction) -> np.ndarray:
    return np.concatenate(
        [
            ((pred.displacement - rec.displacement)[1:] / DISPLACEMENT_SCALE).ravel(),
            ((pred.pressure - rec.pressure)[1:] / PRESSURE_SCALE).ravel(),
        ]
    )


def _rms(rec: Recording, pred: Prediction) -> dict[str, float]:
    return {
        'displacement_mm': float(
            np.sqrt(np.mean((pred.displacement - rec.displacement) ** 2)) * 1e3
        ),
        'pressure_bar': float(np.sqrt(np.mean((pred.pressure - rec.pressure) ** 2)) / 1e5),
    }


def fit(
    rec: Recording,
    structure: Structure,
    names: Sequence[str],
    base: PlantConfig | None = None,
    max_evaluations: int = 300,
) -> FitResult:
    """Identify ``names`` (:data:`FIT_PARAMETERS`) from the recording; see the module."""
    from scipy.optimize import least_squares

    base = base or PlantConfig()
    layout = _layout(names, rec.pressure.shape[1])
    lower, upper = [], []
    for name, _ in layout:
        kind, lo, hi = FIT_PARAMETERS[name]
        lower.append(np.log(lo) if kind == 'log' else lo)
        upper.append(np.log(hi) if kind == 'log' else hi)
    x0 = np.clip(np.zeros(len(layout)), lower, upper)

    def residuals(x):
        config = _configure(base, layout, x)
        return _residuals(rec, replay(rec, structure, config, quantize=False))

    before = _rms(rec, replay(rec, structure, base))
    sol = least_squares(
        residuals,
        x0,
        bounds=(lower, upper),
        diff_step=1e-2,
        x_scale='jac',
        max_nfev=max_evaluations,
    )
    config = _configure(base, layout, sol.x)
    dof = max(sol.fun.size - sol.x.size, 1)
    cov = np.linalg.pinv(sol.jac.T @ sol.jac) * (2 * sol.cost / dof)
    sigma = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    values, std = _report(layout, sol.x, sigma, base)
    return FitResult(values, std, before, _rms(rec, replay(rec, structure, config)), config)


def _report(layout, x, sigma, base: PlantConfig):
    """The fitted values in SI (areas in m^2, damping in N s/m, offsets in m)."""
    prm = base.pneumatics
    nominal = {
        'supply_area': prm.valve.supply_area,
        'discharge_area': prm.valve.discharge_area,
        'muscle_damping': base.muscle_damping,
        'line_loss': prm.supply_line.loss_scale,
    }
    values: dict = {}
    std: dict = {}
    for (name, i), v, s in zip(layout, x, sigma):
        kind = FIT_PARAMETERS[name][0]
        if kind == 'log':
            values[name], std[name] = nominal[name] * np.exp(v), nominal[name] * np.exp(v) * s
        elif kind == 'N':
            values[name], std[name] = float(v), float(s)
        else:
            values.setdefault(name, []).append(v * 1e-3)
            std.setdefault(name, []).append(s * 1e-3)
    return values, std


def write_parameters(result: FitResult, path: Path) -> None:
    """The fitted model as a plant parameter file (plant_config_from_file)."""
    import yaml

    cfg = result.config
    data = {
        'pneumatics': {
            'valve': {
                'supply_area': float(cfg.pneumatics.valve.supply_area),
                'discharge_area': float(cfg.pneumatics.valve.discharge_area),
            },
            'supply_line': {'loss_scale': float(cfg.pneumatics.supply_line.loss_scale)},
        },
        'plant': {
            'muscle_damping': float(cfg.muscle_damping),
            'friction_coulomb': float(cfg.friction_coulomb),
            'muscle_length_offsets': [float(v) for v in cfg.muscle_length_offsets],
        },
    }
    header = '# Plant parameters fitted by tensegrity-twin --fit (SI: m^2, N s/m, N, m)\n'
    Path(path).write_text(header + yaml.safe_dump(data, sort_keys=False))
