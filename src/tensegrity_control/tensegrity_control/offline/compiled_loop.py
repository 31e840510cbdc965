"""The offline closed loop in one compiled function: sensors, force lookup, control, plant.

:func:`tensegrity_control.offline.scenario.run_scenario`'s fast path. Every 10 ms sample it runs
the same kernels as the supervised loop, in the same order, without leaving numba:

- the sensor chain (:func:`tensegrity_pneumatics.sensor_model.sense`: quantised voltages,
  converted back with the DAQ's nominal calibration; the run's noise drawn beforehand in
  :class:`~tensegrity_pneumatics.sensor_model.SensorModel`'s order);
- the force lookup (:func:`tensegrity_pneumatics.force_estimation._estimate`);
- the control law (:func:`tensegrity_control.law.multi_axis.control_law`, the arithmetic of
  :func:`~tensegrity_control.law.multi_axis.control_step`; the demands limited beforehand by
  :func:`~tensegrity_control.law.multi_axis.limit_demand`, once per change);
- the plant (:func:`tensegrity_pneumatics.plant._advance`): the previous command for the
  command latency, then the new one for the rest of the sample
  (:meth:`~tensegrity_pneumatics.plant.Plant.advance_switching`'s split).

It leaves out the :class:`~tensegrity_control.law.supervisor.Supervisor`, which offline (every
sample fresh, paired and demanded) holds only for a faulty channel or an invalid force. The
loop stops at the first such sample and says so; the runner then runs the supervised loop
from the start, so a result is always the supervised loop's (the tests compare the two
sample by sample).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from tensegrity_control.law.multi_axis import ControllerConfig, control_law, limit_demand
from tensegrity_pneumatics.force_estimation import ForceEstimator, _estimate
from tensegrity_pneumatics.plant import Plant, _advance
from tensegrity_pneumatics.sensor_model import SensorModel, sense

__all__ = ['LoopLog', 'run_compiled']


@dataclass
class LoopLog:
    """Per sample (rows): what the controller saw and sent. SI units."""

    feedback: np.ndarray  # (n, d) P delta_a [m]
    force: np.ndarray  # (n,) the first virtual force Q f_a [N]
    pressure: np.ndarray  # (n, a) gauge [Pa]
    muscle_force: np.ndarray  # (n, a) [N]
    displacement: np.ndarray  # (n, a) [m]
    u: np.ndarray  # (n, a) valve commands applied
    supply_air: np.ndarray  # (n,) air drawn from the supply by the end of each sample [kg]


def _limited_demands(demand: np.ndarray, config: ControllerConfig) -> np.ndarray:
    """Each row through :func:`limit_demand`, computed once per change of the demand."""
    out = np.empty_like(demand)
    for i in range(demand.shape[0]):
        if i and (demand[i] == demand[i - 1]).all():
            out[i] = out[i - 1]
        else:
            out[i] = limit_demand(demand[i], config.transforms, config.max_displacement)[0]
    return out


def run_compiled(
    plant: Plant,
    sensors: SensorModel,
    estimator: ForceEstimator,
    config: ControllerConfig,
    demand: np.ndarray,
    force_demand: np.ndarray,
    sample: float,
    command_latency: float = 0.0,
) -> tuple[LoopLog, int]:
    """Run ``len(demand)`` samples of ``sample`` [s] from the plant's present state, each
    command reaching the valves ``command_latency`` [s] after its sample.

    ``force_demand`` is the virtual force demands, one row for the run or one per sample.
    Returns the log and -1, or, when a sample would make the supervisor hold (a channel
    out of range, an invalid force), the log so far and that sample's index.
    """
    n, a = demand.shape[0], plant.num_muscles
    t = config.transforms
    dr = _limited_demands(np.asarray(demand, dtype=float), config)
    fr = np.ascontiguousarray(
        np.broadcast_to(np.asarray(force_demand, dtype=float), (n, t.num_forces))
    )
    log = LoopLog(
        np.zeros((n, t.num_dofs)), np.zeros(n), np.zeros((n, a)), np.zeros((n, a)),
        np.zeros((n, a)), np.zeros((n, a), dtype=np.int8), np.zeros(n),
    )  # fmt: skip
    c, cal, tab = plant.cfg, sensors.calibration, estimator.table
    steps = int(round(sample / c.dt))
    late = min(max(int(round(command_latency / c.dt)), 0), steps)
    pu, stop = _closed_loop(
        # plant: its integrator's state and model, the pressures and lengths the sensors read
        plant.kernel_state(), plant.pu, steps, late, not plant.started, plant.pressure,
        plant.length, c.pneumatics.atmospheric_pressure, c.muscle_zero_length,
        # sensors
        cal.pressure_gain, cal.pressure_offset, cal.displacement_gain,
        cal.displacement_offset, cal.valid_voltage[0], cal.valid_voltage[1],
        sensors.draw_noise(n),
        # force lookup
        tab.pressures, tab.contractions, tab.forces, estimator.zero_lengths,
        estimator.nominal_length, *estimator.pressure_range, *estimator.displacement_range,
        # control
        t.P, t.C, t.Q, t.D, dr, fr, np.full(a, config.position_tolerance),
        np.full(a, config.force_tolerance),
        config.force_limit, config.pressure_limit,
        # log
        log.feedback, log.force, log.pressure, log.muscle_force, log.displacement, log.u,
        plant.air_io, log.supply_air,
    )  # fmt: skip
    plant.advanced((n if stop < 0 else stop) * steps, pu)
    return log, stop


@numba.njit(cache=True)
def _closed_loop(
    plant_state, pu, steps, late, start, P_abs, length, patm, zero_length,
    pg, po, dg, do, v_lo, v_hi, noise,
    EP, EC, EF, zero, nominal, p_lo, p_hi, d_lo, d_hi,
    P, C, Q, D, dr, fr, B, Bf, force_limit, pressure_limit,
    log_fb, log_force, log_p, log_f, log_d, log_u, air_io, log_air,
):  # fmt: skip
    a = P_abs.size
    nd, nf = P.shape[0], Q.shape[0]
    gauge, disp = np.empty(a), np.empty(a)
    v, p, d, status = np.empty(2 * a), np.empty(a), np.empty(a), np.empty(2 * a, np.uint8)
    f, flags, faulty = np.empty(a), np.empty(a, np.uint8), np.zeros(a, np.bool_)
    dc, fd, e, ef = np.empty(nd), np.empty(nf), np.empty(nd), np.empty(nf)
    ea, efa = np.empty(a), np.empty(a)
    uc, ud, u = np.empty(a, np.int8), np.empty(a, np.int8), np.empty(a, np.int8)
    blocked = np.empty(a, np.bool_)
    cmd, held = np.empty(a, np.int64), np.zeros(a, np.int64)
    for i in range(dr.shape[0]):
        for j in range(a):
            gauge[j] = P_abs[j] - patm
            disp[j] = zero_length - length[j]
        sense(gauge, disp, pg, po, dg, do, v_lo, v_hi, noise[i], v, p, d, status)
        if status.max() > 0:
            return pu, i
        if _estimate(EP, EC, EF, p, d, zero, nominal, p_lo, p_hi, d_lo, d_hi, faulty, f, flags):
            return pu, i
        if not control_law(
            P, C, Q, D, dr[i], fr[i], d, f, p, True, B, Bf, force_limit, pressure_limit,
            dc, fd, e, ef, ea, efa, uc, ud, u, blocked,
        ):  # fmt: skip
            return pu, i
        log_fb[i] = dc
        log_force[i] = fd[0]
        log_p[i], log_f[i], log_d[i], log_u[i] = p, f, d, u
        for j in range(a):
            cmd[j] = u[j]
        first = start and i == 0
        if late > 0:  # the valves as the sample found them, until the command arrives
            pu = _advance(held, pu, late, first, *plant_state)
            first = False
        pu = _advance(cmd, pu, steps - late, first, *plant_state)
        held[:] = cmd
        log_air[i] = air_io[:, 0].sum()
    return pu, -1
