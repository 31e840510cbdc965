"""The simulated rig: structure dynamics coupled to the pneumatics (thesis 6.5-6.6).

Structure: the form-finding structure's nodes (point masses: the 54 mm node cubes) and
members; every member is a uniform bar with a *consistent* mass matrix
``m/6 [[2I, I], [I, 2I]]`` (exact kinetic energy of a rigid rod, so the struts' rotational
inertia is right); the muscles carry the mass of their cylinders (Table 6.3). Struts and
cables are elastic (their form-finding axial stiffness) with a small viscous damping
ratio; the muscles pull with the force table at their own pressure and contraction plus
150 N s/m along their length (Table 6.3), and optionally friction (off by default): the
node joints' friction lumped along each muscle's travel, Coulomb ``F_c tanh(L'/v_s)``
(regularised over ``v_s``, 2 mm/s, so that the explicit integrator stays stable) plus
viscous ``c_f L'`` -- the thesis's own explanation of the rig being slower than its
simulation (7.2.2, 7.7). Supports: the structure file's (the rig's base
layer is fixed); gravity along ``gravity`` (default: the structure's,
:meth:`~tensegrity_formfind.structure.Structure.gravity_vector`: its file's, else towards
the supports it stands on; the rig's -y, its long axis upwards).

Pneumatics per muscle (thesis 6.2): valve mass flow (6.11)-(6.13) through the supply or
discharge orifice, each valve opening with a first-order lag, mass continuity (6.1),
pressure dynamics (6.10) with the volume of (6.14)-(6.15) at the muscle's length; one
shared supply line (6.16)-(6.19) integrated implicitly (its loss law is infinitely stiff
at zero flow). Each muscle's air through its valves is booked: drawn from the supply and
let out (:attr:`Plant.supplied_air`, :attr:`Plant.discharged_air`, per muscle in
``air_io``), the measure of a move's air (:mod:`tensegrity_pneumatics.air_bounds`).

Integration at a fixed step ``dt`` (default 0.2 ms), compiled with numba, second order
throughout but for the supply line:

- the structure by leapfrog (kick-drift; symplectic; velocities live at half steps, the
  first step is a half kick from rest), the damping forces with the velocity extrapolated
  to the whole step;
- each muscle's pressure (6.10) by the two-step Adams-Bashforth rule;
- each valve's first-order opening exactly (the command is held over the step);
- the supply line by implicit Euler (first order; its loss law is infinitely stiff at
  zero flow).

The structure's highest mode (the rig's: 1.14 kHz) bounds the leapfrog's step at
``2 / w_max`` (0.279 ms); the plant refuses a ``dt`` above :data:`STEP_MARGIN` of it.
Valve commands are held over each call of :meth:`Plant.advance` (the 10 ms sample).
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.linalg import eigh

from tensegrity_formfind.structure import Structure
from tensegrity_pneumatics.force_table import bilinear_force
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_pneumatics.rig_model import RigModel

__all__ = ['Plant']


def _highest_mode(K: np.ndarray, M: np.ndarray, free: np.ndarray) -> float:
    """The highest natural frequency [rad/s] of the structure on its free nodes: the largest
    root of ``det(K - w^2 M) = 0`` (K the pin-jointed tangent stiffness, M per node and axis).
    """
    dofs = (3 * free[:, None] + np.arange(3)).ravel()
    M3 = np.kron(M[np.ix_(free, free)], np.eye(3))
    w2 = eigh(K[np.ix_(dofs, dofs)], M3, eigvals_only=True)
    return float(np.sqrt(max(w2.max(), 0.0)))


# The three kernels below are second writings of their physics modules' numpy functions,
# kept here on purpose: numba's on-disk cache watches only the file of the function it
# compiles, so a step that called kernels in valve_flow.py or muscle.py would keep an old
# formula after an edit there; and the numpy functions cost 190-2,200x a compiled call
# (bench/plant_kernels.py: 0.35 s per simulated second against 0.3 ms). Each is pinned to
# its module by tests/unit/test_plant.py (relative 1e-12).
@numba.njit(cache=True)
def _muscle_volume(length, b1, b0):
    # Eqs. (6.14)-(6.15), compiled (muscle.volume, muscle.volume_derivative): the volume
    # [m^3] and dV/dL [m^3/m] at ``length`` [m]; the polynomial is in cm.
    Lc = length * 100.0
    return np.pi * (b1 * Lc * Lc + b0) * Lc * 1e-6, np.pi * (3.0 * b1 * Lc * Lc + b0) * 1e-4


@numba.njit(cache=True)
def _valve_flow(pu, pd, area, cd, cm, ck, pcr, k, T):
    # Eqs. (6.11)-(6.13): from pu to pd (>= 0; zero when pd >= pu).
    if pu <= pd:
        return 0.0
    pr = pd / pu
    if pr <= pcr:
        f = 1.0
    else:
        f = ck * pr ** (1.0 / k) * np.sqrt(max(1.0 - pr ** ((k - 1.0) / k), 0.0))
    return cd * cm * area * pu * f / np.sqrt(T)


@numba.njit(cache=True)
def _line_inflow_and_slope(ps, pu, area, rst, resistance_fixed):
    # Flow into the line [kg/s] by the isothermal compressible loss (6.19) with fixed
    # friction (supply_line.supply_inflow), and its derivative d/d(pu) (<= 0; -inf at ps).
    if pu >= ps:
        return 0.0, -np.inf
    r = resistance_fixed + 2.0 * np.log(ps / pu)
    n = ps * ps - pu * pu
    root = np.sqrt(n / (rst * r))
    dq = (-2.0 * pu * r + 2.0 * n / pu) / (rst * r * r)
    return area * root, area * 0.5 / root * dq


#: The longest step the plant accepts, as a fraction of the leapfrog's limit 2 / w_max
#: (the member and muscle damping lower the limit a little: the rig's is 0.279 ms
#: undamped, and 0.286 ms diverges while 0.25 ms does not).
STEP_MARGIN = 0.9

#: Absolute tolerance of the implicit supply-line step [Pa] (1e-8 of the supply pressure).
LINE_TOLERANCE = 1e-3

#: The largest slope g' at which a small Newton step ends the supply-line step. g' >= 1, so
#: |p - root| <= |g(p)|: where g' is near 1 a step below the tolerance is as good as a
#: residual below it, but next to the supply pressure g' grows without bound (the inflow's
#: slope is infinite at ps), Newton's steps shrink while the root is still far, and only the
#: bracket or the residual may end the iteration.
LINE_NEWTON_SLOPE_LIMIT = 100.0


@numba.njit(cache=True)
def _line_step(pu, total_in, dt, ps, patm, area, length, rst, resistance_fixed):
    """One implicit Euler step of (6.16): the root in [patm, ps] of
    ``g(p) = p - pu - dt Rs T / (A l) (ms'(p) - m_in')``, g increasing (g' >= 1).
    Newton from the last pressure, kept inside a shrinking bracket (bisection when a
    Newton step leaves it): two or three iterations where plain bisection needs 40. It ends
    on a small step where the slope is moderate, on the residual, or on the bracket.
    """
    c = dt * rst / (area * length)
    lo, hi = patm, ps
    p = min(max(pu, lo), hi)
    for _ in range(60):
        inflow, slope = _line_inflow_and_slope(ps, p, area, rst, resistance_fixed)
        g = p - pu - c * (inflow - total_in)
        if g > 0.0:
            hi = p
        else:
            lo = p
        dg = 1.0 - c * slope
        step = g / dg if np.isfinite(dg) else 0.0
        new = p - step
        newton = lo < new < hi and step != 0.0
        if abs(g) <= LINE_TOLERANCE:  # g' >= 1: p is already within the tolerance
            return new if newton else p
        if not newton:
            new = 0.5 * (lo + hi)
        small_step = abs(new - p) <= LINE_TOLERANCE and dg <= LINE_NEWTON_SLOPE_LIMIT
        if small_step or hi - lo <= LINE_TOLERANCE:
            return new
        p = new
    return p


@numba.njit(cache=True)
def _advance(
    cmd,
    pu,
    steps,
    start,
    X,
    V,
    A,
    free,
    Minv_free,
    conn,
    kind,
    rest,
    stiff,
    damp,
    g_force,
    muscles,
    fitting,
    P_abs,
    m_air,
    air_io,
    pdot_prev,
    s_sup,
    s_dis,
    leak,
    dt,
    prm,
    TP,
    TC,
    TF,
    ideal,
    ideal_k,
    out_force,
    out_length,
):
    # prm: [patm, ps, T, Rs, k, cd, cm, ck, pcr, a_sup, a_dis, tau, b1, b0, Lnom,
    #       line_on, line_area, line_len, line_res, muscle_damping, F_c, c_f, v_s]
    patm, ps, T, Rs, kk = prm[0], prm[1], prm[2], prm[3], prm[4]
    cd, cm, ck, pcr = prm[5], prm[6], prm[7], prm[8]
    a_sup, a_dis, tau = prm[9], prm[10], prm[11]
    b1, b0, Lnom = prm[12], prm[13], prm[14]
    line_on, line_area, line_len, line_res, cmus = prm[15], prm[16], prm[17], prm[18], prm[19]
    f_c, c_f, v_s = prm[20], prm[21], prm[22]
    n = X.shape[0]
    nm = conn.shape[0]
    F = np.zeros((n, 3))
    rst = Rs * T
    alpha = 1.0 - np.exp(-dt / tau) if tau > 0.0 else 1.0
    W = np.empty_like(V)  # the velocity at the whole step, for the damping
    for step in range(steps):
        for q in range(n):
            for c in range(3):
                W[q, c] = V[q, c] + 0.5 * dt * A[q, c]
        for q in range(n):
            for c in range(3):
                F[q, c] = g_force[q, c]
        total_in = 0.0
        for i in range(nm):
            a = conn[i, 0]
            b = conn[i, 1]
            d0 = X[b, 0] - X[a, 0]
            d1 = X[b, 1] - X[a, 1]
            d2 = X[b, 2] - X[a, 2]
            L = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            e0, e1, e2 = d0 / L, d1 / L, d2 / L
            Ldot = (W[b, 0] - W[a, 0]) * e0 + (W[b, 1] - W[a, 1]) * e1 + (W[b, 2] - W[a, 2]) * e2
            if kind[i] == 2:  # muscle
                j = muscles[i]
                if ideal:
                    f = ideal_k * (L - rest[i])
                    if f < 0.0:
                        f = 0.0
                else:
                    Lm = L - fitting[j]  # the muscle itself, without its fittings
                    contraction = 1.0 - Lm / Lnom
                    f = bilinear_force(TP, TC, TF, P_abs[j] - patm, contraction)[0] + cmus * Ldot
                    if f_c > 0.0 or c_f > 0.0:  # joint friction resists the travel
                        f += f_c * np.tanh(Ldot / v_s) + c_f * Ldot
                    if f < 0.0:
                        f = 0.0
                    # Pneumatics of this muscle (6.1), (6.10), (6.14)-(6.15), cm units.
                    vol, dvdl = _muscle_volume(Lm, b1, b0)
                    vdot = dvdl * Ldot
                    up = pu if line_on > 0.5 else ps
                    # (A valve less than 1e-9 open is closed: no flow to compute.)
                    m_in = 0.0
                    if s_sup[j] > 1e-9:
                        m_in = s_sup[j] * _valve_flow(up, P_abs[j], a_sup, cd, cm, ck, pcr, kk, T)
                    m_out = 0.0
                    if s_dis[j] > 1e-9:
                        m_out = s_dis[j] * _valve_flow(
                            P_abs[j], patm, a_dis, cd, cm, ck, pcr, kk, T
                        )
                    if leak[j] > 0.0:
                        m_out += _valve_flow(P_abs[j], patm, leak[j], cd, cm, ck, pcr, kk, T)
                    total_in += m_in
                    air_io[j, 0] += dt * m_in  # from the supply
                    air_io[j, 1] += dt * m_out  # discharged (and leaked)
                    mdot = m_in - m_out
                    pdot = -kk * P_abs[j] * vdot / vol + kk * rst * mdot / vol
                    m_air[j] += dt * mdot
                    if start and step == 0:
                        pdot_prev[j] = pdot  # (Euler for the first step)
                    P_abs[j] += dt * (1.5 * pdot - 0.5 * pdot_prev[j])
                    pdot_prev[j] = pdot
                    if P_abs[j] < 1000.0:
                        P_abs[j] = 1000.0
                    out_force[j] = f
                    # Valve opening lags (Table 6.2 response time).
                    want_sup = 1.0 if cmd[j] > 0 else 0.0
                    want_dis = 1.0 if cmd[j] < 0 else 0.0
                    s_sup[j] += alpha * (want_sup - s_sup[j])  # (alpha 1: no lag)
                    s_dis[j] += alpha * (want_dis - s_dis[j])
            else:
                f = stiff[i] * (L - rest[i]) + damp[i] * Ldot
                if kind[i] == 1 and stiff[i] * (L - rest[i]) < 0.0:
                    f = 0.0  # slack cable
            # Tension f pulls a towards b and b towards a.
            F[a, 0] += f * e0
            F[a, 1] += f * e1
            F[a, 2] += f * e2
            F[b, 0] -= f * e0
            F[b, 1] -= f * e1
            F[b, 2] -= f * e2
        # Supply line (6.16): implicit Euler (its loss law is infinitely stiff at zero flow).
        if line_on > 0.5:
            pu = _line_step(pu, total_in, dt, ps, patm, line_area, line_len, rst, line_res)
        # Leapfrog (kick-drift): v(t + dt/2) = v(t - dt/2) + dt M^-1 F(x(t), v), then
        # x(t + dt) = x(t) + dt v(t + dt/2). Symplectic and second order for the
        # conservative part: the energy error stays bounded (no drift).
        nf = free.size
        for qi in range(nf):
            q = free[qi]
            for c in range(3):
                acc = 0.0
                for ri in range(nf):
                    acc += Minv_free[qi, ri] * F[free[ri], c]
                V[q, c] += (0.5 * dt if start and step == 0 else dt) * acc
                A[q, c] = acc
        for qi in range(nf):
            q = free[qi]
            for c in range(3):
                X[q, c] += dt * V[q, c]
    # Each muscle's own length at the end (what the sensors read next).
    for i in range(nm):
        if kind[i] == 2:
            a = conn[i, 0]
            b = conn[i, 1]
            L = np.sqrt(
                (X[b, 0] - X[a, 0]) ** 2 + (X[b, 1] - X[a, 1]) ** 2 + (X[b, 2] - X[a, 2]) ** 2
            )
            out_length[muscles[i]] = L - fitting[muscles[i]]
    return pu


#: The names of :attr:`Plant.prm`'s entries, in order (the compiled integrator's ``prm``).
PRM_NAMES = (
    'atmospheric_pressure', 'supply_pressure', 'temperature', 'gas_constant',
    'heat_capacity_ratio', 'discharge_coefficient', 'mass_flow_parameter',
    'mass_flow_ratio', 'critical_pressure_ratio', 'supply_area', 'discharge_area',
    'response_time', 'volume_slope', 'volume_intercept', 'nominal_length',
    'supply_line_enabled', 'supply_line_area', 'supply_line_length', 'supply_line_loss',
    'muscle_damping', 'friction_coulomb', 'friction_viscous', 'friction_velocity',
)  # fmt: skip
#: What :meth:`Plant.change` may set mid-run, and its place in :attr:`Plant.prm`.
CHANGEABLE = {
    n: PRM_NAMES.index(n)
    for n in ('supply_area', 'discharge_area', 'muscle_damping', 'friction_coulomb')
}


class Plant:
    """The rig simulation. ``advance(commands, duration)`` runs the held valve commands."""

    def __init__(self, structure: Structure, config: PlantConfig | None = None):
        self.cfg = cfg = config or PlantConfig()
        if not (cfg.friction_coulomb >= 0 and cfg.friction_viscous >= 0):
            raise ValueError('friction_coulomb and friction_viscous must be >= 0')
        if not cfg.friction_velocity > 0:
            raise ValueError('friction_velocity must be > 0 [m/s]')
        #: The actuated structure at rest, shared with the statics (ActuatedStatics).
        self.model = model = RigModel(structure, cfg)
        s = self.structure = model.structure
        self.muscle_members, self.num_muscles = model.muscle_members, model.num_muscles
        self.leak = np.zeros(self.num_muscles)
        if cfg.leak_areas:
            self.leak[:] = cfg.leak_areas  # (a, ) or a ValueError
            if np.any(self.leak < 0):
                raise ValueError('leak_areas must be >= 0 [m^2]')
        self.fixed, self.free = model.fixed, model.free
        M = self.mass_matrix = model.mass_matrix
        self.Minv_free = np.linalg.inv(M[np.ix_(~self.fixed, ~self.fixed)])  # on the free nodes
        K = model.equilibrium.stiffness_matrix(sparse=False)
        self.highest_mode = _highest_mode(K, M, self.free)
        self.step_limit = 2.0 / self.highest_mode
        if not cfg.dt <= STEP_MARGIN * self.step_limit:
            raise ValueError(
                f'dt = {cfg.dt * 1e3:g} ms is too long for this structure: its highest mode, '
                f'{self.highest_mode / (2 * np.pi):.0f} Hz, makes the integrator unstable above '
                f'{self.step_limit * 1e3:.3f} ms (use dt <= {STEP_MARGIN:g} of that)'
            )
        self.conn, self.kind = model.conn, model.kind
        self.rest, self.stiff = model.rest, model.stiff
        # Damping of each elastic member: a ratio of its axial mode with the lighter node.
        node_mass = model.node_mass
        m_end = np.minimum(node_mass[self.conn[:, 0]], node_mass[self.conn[:, 1]])
        self.damp = 2 * cfg.member_damping_ratio * np.sqrt(self.stiff * m_end)
        self.muscle_index = -np.ones(s.num_members, dtype=np.int64)
        self.muscle_index[self.muscle_members] = np.arange(self.num_muscles)
        self.g_force = model.g_force
        pp = cfg.pneumatics
        line = pp.supply_line
        area = np.pi * line.diameter**2 / 4
        self.prm = np.array(
            [
                pp.atmospheric_pressure,
                pp.supply_pressure,
                pp.temperature,
                pp.gas_constant,
                pp.heat_capacity_ratio,
                pp.valve.discharge_coefficient,
                pp.valve.mass_flow_parameter,
                pp.valve.mass_flow_ratio,
                pp.valve.critical_pressure_ratio,
                pp.valve.supply_area,
                pp.valve.discharge_area,
                pp.valve.response_time,
                pp.muscle.volume_slope,
                pp.muscle.volume_intercept,
                pp.muscle.nominal_length,
                1.0 if line.enabled else 0.0,
                area,
                line.length,
                line.loss_scale * 4 * line.friction_factor * line.length / line.diameter,
                cfg.muscle_damping,
                cfg.friction_coulomb,
                cfg.friction_viscous,
                cfg.friction_velocity,
            ]
        )
        if self.prm.size != len(self.PRM_NAMES):  # (a new entry must be named too)
            raise RuntimeError('Plant.PRM_NAMES does not name every model parameter')
        self.table = cfg.table
        self.fitting = model.fitting
        self.reset()

    @property
    def neutral(self) -> np.ndarray:
        """The neutral equilibrium's node positions (n, 3) [m] (a copy)."""
        return self.model.neutral

    #: The names of :attr:`prm`'s entries, in order (the compiled integrator's ``prm``).
    PRM_NAMES = PRM_NAMES
    #: What :meth:`change` may set mid-run, and its place in :attr:`prm`.
    CHANGEABLE = CHANGEABLE

    def change(self, **values: float) -> None:
        """Change the rig mid-run (a fault, a new load: studies of the controller's
        adaptation): any of :attr:`CHANGEABLE`, SI units, from the next step on.

        Raises
        ------
        ValueError
            For another name, or a negative or non-finite value.
        """
        for name, value in values.items():
            if name not in self.CHANGEABLE:
                raise ValueError(f'cannot change {name!r}: choose from {sorted(self.CHANGEABLE)}')
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f'{name} must be finite and >= 0, got {value!r}')
        for name, value in values.items():
            self.prm[self.CHANGEABLE[name]] = float(value)

    def reset(self) -> None:
        """Neutral equilibrium, at rest, all muscles at the initial pressure."""
        self.X = self.model.neutral
        self.V = np.zeros_like(self.X)
        self.A = np.zeros_like(self.X)
        a = self.num_muscles
        self.pressure = np.full(a, self.cfg.initial_pressure)
        L = self._lengths_from_positions()
        from tensegrity_pneumatics.muscle import air_mass, volume

        self.air = air_mass(
            self.pressure, volume(L, self.cfg.pneumatics.muscle), self.cfg.pneumatics
        )
        self.air_io = np.zeros((a, 2))
        self.s_sup = np.zeros(a)
        self.pdot_prev = np.zeros(a)
        self._started = False
        self.s_dis = np.zeros(a)
        self.pu = self.cfg.pneumatics.supply_pressure
        self.force = np.zeros(a)
        self.length = L.copy()
        self.time = 0.0

    #: The state :meth:`snapshot` keeps (every array the integrator updates, and its clock).
    _STATE = ('X', 'V', 'A', 'pressure', 'air', 'air_io', 'pdot_prev', 's_sup', 's_dis',
              'force', 'length')  # fmt: skip

    def snapshot(self) -> dict:
        """A copy of the plant's state (positions, velocities, pressures, air, valves, the
        supply line, the clock), for :meth:`restore`: runs from one settled state.
        """
        state = {name: getattr(self, name).copy() for name in self._STATE}
        return state | {'pu': self.pu, 'time': self.time, '_started': self._started}

    def restore(self, state: dict) -> None:
        """Back to a :meth:`snapshot` (in place: the arrays keep their identity)."""
        for name in self._STATE:
            getattr(self, name)[...] = state[name]
        self.pu, self.time, self._started = state['pu'], state['time'], state['_started']

    @property
    def supplied_air(self) -> float:
        """Air drawn from the supply since :meth:`reset` [kg] (every muscle's supply valve)."""
        return float(self.air_io[:, 0].sum())

    @property
    def discharged_air(self) -> float:
        """Air let out since :meth:`reset` [kg] (discharge valves and leaks)."""
        return float(self.air_io[:, 1].sum())

    def muscle_lengths(self) -> np.ndarray:
        """Length of each muscle itself (member length less its fittings) [m]."""
        return self.length.copy()

    def _lengths_from_positions(self) -> np.ndarray:
        c = self.conn[self.muscle_members]
        return np.linalg.norm(self.X[c[:, 1]] - self.X[c[:, 0]], axis=1) - self.fitting

    def displacement(self) -> np.ndarray:
        """Muscle displacement from mid-stroke, contraction positive [m]."""
        return self.cfg.muscle_zero_length - self.length

    def gauge_pressure(self) -> np.ndarray:
        """Gauge pressure of each muscle [Pa]."""
        return self.pressure - self.cfg.pneumatics.atmospheric_pressure

    def advance(self, commands, duration: float) -> None:
        """Integrate ``duration`` [s] with valve commands (-1/0/+1 per muscle) held."""
        self._advance_steps(self._checked(commands), int(round(duration / self.cfg.dt)))

    def advance_switching(self, held, commands, switch: float, duration: float) -> None:
        """One sample with a command that reaches the valves late: ``held`` (the valves
        as the sample found them) for ``switch`` [s], then ``commands`` for the rest of
        ``duration`` [s]. Both in whole steps of ``dt``, together ``round(duration / dt)``
        steps (``switch`` is clipped to [0, duration]): the loop's command latency, as
        the DAQ writes a command on arrival.
        """
        held, cmd = self._checked(held), self._checked(commands)
        total = int(round(duration / self.cfg.dt))
        first = min(max(int(round(switch / self.cfg.dt)), 0), total)
        if first:
            self._advance_steps(held, first)
        self._advance_steps(cmd, total - first)

    def _checked(self, commands) -> np.ndarray:
        cmd = np.asarray(commands, dtype=np.int64)
        if cmd.shape != (self.num_muscles,) or np.abs(cmd).max() > 1:
            raise ValueError(f'commands must be {self.num_muscles} values in -1, 0, 1')
        return cmd

    def _advance_steps(self, cmd: np.ndarray, steps: int) -> None:
        pu = _advance(cmd, self.pu, steps, not self._started, *self.kernel_state())
        self.advanced(steps, pu)

    def kernel_state(self) -> tuple:
        """The compiled integrator's arguments after (cmd, pu, steps, start): the state
        arrays it updates in place and the model, in ``_advance``'s order (built at each
        call: a caller may have replaced an array, as the twin does the pressures).
        """
        c, t = self.cfg, self.table
        return (
            self.X, self.V, self.A, self.free, self.Minv_free, self.conn, self.kind,
            self.rest, self.stiff, self.damp, self.g_force, self.muscle_index, self.fitting,
            self.pressure, self.air, self.air_io, self.pdot_prev, self.s_sup, self.s_dis,
            self.leak, c.dt, self.prm, t.pressures, t.contractions, t.forces, c.ideal_muscles,
            c.ideal_muscle_stiffness, self.force, self.length,
        )  # fmt: skip

    @property
    def started(self) -> bool:
        """True once a step has run since :meth:`reset` (the integrator's first step is a
        half kick, the pressures' an Euler step).
        """
        return self._started

    def advanced(self, steps: int, pu: float) -> None:
        """Book ``steps`` integrator steps run on :meth:`kernel_state` (the supply line's
        pressure ``pu`` after them): the time, and that the run has started.
        """
        self.pu = pu
        self.time += steps * self.cfg.dt
        self._started = self._started or steps > 0

    def mechanical_energy(self) -> float:
        """Kinetic + elastic + gravitational energy [J] (muscle springs: ideal muscles only)."""
        kinetic = 0.5 * sum(self.V[:, c] @ self.mass_matrix @ self.V[:, c] for c in range(3))
        a, b = self.conn.T
        L = np.linalg.norm(self.X[b] - self.X[a], axis=1)
        k = np.where(self.kind == 2, self.cfg.ideal_muscle_stiffness, self.stiff)
        stretch = L - self.rest
        active = (self.kind == 0) | (stretch > 0)
        elastic = 0.5 * np.sum(k[active] * stretch[active] ** 2)
        gravity = -np.sum(self.g_force * self.X)
        return float(kinetic + elastic + gravity)
