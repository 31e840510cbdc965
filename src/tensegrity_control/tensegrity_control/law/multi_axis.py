"""One step of the multi-axis dead-band controller (thesis section 4.5, Fig. 4.18).

Sign conventions (those of tensegrity_msgs):

- actuator displacement ``delta_a`` is POSITIVE for CONTRACTION (muscle shorter than its
  zero, mid-stroke length) [m];
- actuator force ``f_a`` is tension [N];
- ``u = +1`` opens the supply valve, ``-1`` the discharge valve, ``0`` holds.

Opening a supply valve contracts its muscle and raises its tension, so with
``e = delta_r - P delta_a`` and ``u = sign(G(C e) + Gf(D (f_r - Q f_a)))`` both loops are
negative feedback: a positive error opens the supply valve, which reduces the error.
"""

from __future__ import annotations

import array
from dataclasses import dataclass, field
from typing import NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike

from tensegrity_control.law.transforms import Transforms, rig_transforms
from tensegrity_tools.rig.limits import FORCE_LIMIT, MAX_DISPLACEMENT, PRESSURE_LIMIT

__all__ = [
    'ControllerConfig',
    'ControlOutput',
    'control_law',
    'control_law_if_usual',
    'control_step_if_usual',
    'control_step',
    'feedback_sign_problem',
    'limit_demand',
    'load_control_law',
    'PreparedLaw',
    'prepare_law',
    'valve_bits',
    'workspace_feedback',
]


@dataclass(frozen=True)
class ControllerConfig:
    """Settings of the multi-axis controller.

    Parameters
    ----------
    transforms : Transforms
        P, C, Q, D (default: the rig's, :func:`rig_transforms`).
    position_tolerance : float
        Dead band B of the position loops, in actuator space [m] (thesis 6.6.2: 0.4 mm).
    force_tolerance : float
        Dead band Bf of the force loops, in actuator space [N] (thesis: 3 N).
    max_displacement : float
        Largest displacement of any muscle from mid-stroke that a demand may need [m].
    force_limit : float
        Above this tension [N] a muscle's supply valve never opens.
    pressure_limit : float
        Above this gauge pressure [Pa] a muscle's supply valve never opens.
    """

    transforms: Transforms = field(default_factory=rig_transforms)
    position_tolerance: float = 4.0e-4
    force_tolerance: float = 3.0
    max_displacement: float = MAX_DISPLACEMENT
    force_limit: float = FORCE_LIMIT
    pressure_limit: float = PRESSURE_LIMIT

    def __post_init__(self):
        for name in ('position_tolerance', 'force_tolerance'):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f'{name} must be finite and >= 0, got {value!r}')
        for name in ('max_displacement', 'force_limit', 'pressure_limit'):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f'{name} must be finite and > 0, got {value!r}')
        problem = feedback_sign_problem(self.transforms)
        if problem:
            raise ValueError(problem)


def feedback_sign_problem(transforms: Transforms) -> str:
    """Why the loops are not negative feedback ('' if they are).

    An error ``e`` moves the actuators by ``C e`` and the feedback by ``P C e``: the
    position loops are negative feedback only if ``P C`` is positive definite (its
    symmetric part, so ``e^T P C e > 0`` for every error), the force loops only if
    ``Q D`` is. A sign-flipped C or D fails this.

    Examples
    --------
    >>> feedback_sign_problem(rig_transforms())
    ''
    """
    t = transforms
    for name, m in (('P C', t.P @ t.C), ('Q D', t.Q @ t.D)):
        if m.size and np.linalg.eigvalsh(0.5 * (m + m.T)).min() <= 1e-12:
            return (
                f'{name} is not positive definite (eigenvalues of its symmetric part: '
                f'{np.round(np.linalg.eigvalsh(0.5 * (m + m.T)), 6).tolist()}): '
                'that loop would be positive feedback'
            )
    return ''


class ControlOutput(NamedTuple):
    """Every signal of one control step (the fields of tensegrity_msgs/ControllerState).

    A named tuple, not a dataclass: one is built every sample, and a tuple is built in one
    call (a frozen dataclass sets its 15 fields one by one).
    """

    position_demand: np.ndarray  # delta_r after limiting [m], d
    force_demand: np.ndarray  # f_r [N], a - d
    position_feedback: np.ndarray  # delta_c = P delta_a [m], d
    force_feedback: np.ndarray  # f_d = Q f_a [N], a - d
    position_error: np.ndarray  # delta_r - delta_c [m], d
    force_error: np.ndarray  # f_r - f_d [N], a - d
    actuator_position_error: np.ndarray  # C (delta_r - delta_c) [m], a
    actuator_force_error: np.ndarray  # D (f_r - f_d) [N], a
    uc: np.ndarray  # G(C e), a
    ud: np.ndarray  # Gf(D e_f), a
    u: np.ndarray  # valve command after the safety limits, a
    demand_clamped: bool  # the position demand was scaled into range
    supply_blocked: np.ndarray  # per muscle: supply refused (force or pressure limit)
    position_tolerance: np.ndarray  # the band B of each position relay [m], a
    force_tolerance: np.ndarray  # the band Bf of each force relay [N], a

    @property
    def supply(self) -> np.ndarray:
        """Per muscle: the supply valve opens."""
        return self.u > 0

    @property
    def discharge(self) -> np.ndarray:
        """Per muscle: the discharge valve opens."""
        return self.u < 0


def limit_demand(
    position_demand: ArrayLike, transforms: Transforms, max_displacement: float
) -> tuple[np.ndarray, bool]:
    """Scale a workspace demand so that no muscle needs more than ``max_displacement``.

    The actuator displacements a demand needs are the least-norm ``P^+ delta_r`` (the
    force loop adds a common mode that P does not see). If the largest exceeds the limit,
    the demand is scaled down along its own direction.

    The last result is kept, read-only (a demand lasts many samples). A demand given
    again as the same read-only array that owns its memory (the supervisor's) is known by
    its identity, any other by its bytes.

    Returns
    -------
    demand : ndarray
        The demand, possibly scaled [m].
    clamped : bool
        True when it was scaled.

    Examples
    --------
    >>> d, clamped = limit_demand([0.1, 0.0, 0.0], rig_transforms(), 0.03625)
    >>> round(float(d[0]), 5), clamped
    (0.0725, True)
    """
    global _last_limit
    demand = np.asarray(position_demand, dtype=float)
    hit = _last_limit
    same = hit[0] is transforms and hit[1] == max_displacement
    if same and demand is hit[2] and demand.base is None and not demand.flags.writeable:
        return hit[4], hit[5]  # a read-only array of its own memory: unchanged
    key = demand.tobytes()
    if same and hit[3] == key:  # an equal demand (one sent again): known by identity next
        _last_limit = (transforms, max_displacement, demand, key, hit[4], hit[5])
        return hit[4], hit[5]
    needed = np.abs(transforms.actuator_displacements(demand)).max() if demand.size else 0.0
    clamped = not needed <= max_displacement
    limited = demand * (max_displacement / needed) if clamped else demand.copy()
    limited.flags.writeable = False
    _last_limit = (transforms, max_displacement, demand, key, limited, clamped)
    return limited, clamped


#: The config's bands for every channel, built once: [(B, Bf, a), (B array, Bf array)].
_default_bands: list = [None, None]

#: The last call of :func:`limit_demand`: (transforms, max_displacement, demand, its
#: bytes, the read-only result, clamped).
_last_limit: tuple = (None, None, None, None, None, False)


@numba.njit(cache=True)
def _finite(v):
    for x in v:
        if not np.isfinite(x):
            return False
    return True


@numba.njit(cache=True)
def _matvec(A, x, out):
    for i in range(A.shape[0]):
        acc = 0.0
        for j in range(A.shape[1]):
            acc += A[i, j] * x[j]
        out[i] = acc


@numba.njit(cache=True)
def _relay(x, tolerance, out):
    # Eq. (4.2), G(x) with dead band +-tolerance[i] per channel
    # (tensegrity_control.law.dead_band.relay).
    for i in range(x.size):
        out[i] = 1 if x[i] > tolerance[i] else (-1 if x[i] < -tolerance[i] else 0)


@numba.njit(cache=True)
def control_law(
    P, C, Q, D, dr, fr, da, fa, pa, use_pressure, B, Bf, force_limit, pressure_limit,
    dc, fd, e, ef, ea, efa, uc, ud, u, blocked,
):  # fmt: skip
    """The arithmetic of :func:`control_step` (Fig. 4.18), compiled; outputs in place.

    ``dc = P da``, ``fd = Q fa``, ``e = dr - dc``, ``ef = fr - fd``, ``ea = C e``,
    ``efa = D ef``, ``uc = G(ea)``, ``ud = Gf(efa)`` (bands ``B``, ``Bf``: one per actuator
    channel), ``u = sign(uc + ud)``, then no supply
    where ``fa > force_limit`` (or, with ``use_pressure``, ``pa > pressure_limit``).
    Returns False, computing nothing, if an input is NaN or infinite (then
    :func:`control_step` says which); no other checks. The offline compiled loop
    (:mod:`tensegrity_control.offline.compiled_loop`) shares this one law.
    """
    if not (_finite(dr) and _finite(fr) and _finite(da) and _finite(fa) and _finite(pa)):
        return False
    _matvec(P, da, dc)
    _matvec(Q, fa, fd)
    for i in range(dc.size):
        e[i] = dr[i] - dc[i]
    for i in range(fd.size):
        ef[i] = fr[i] - fd[i]
    _matvec(C, e, ea)
    _matvec(D, ef, efa)
    _relay(ea, B, uc)
    _relay(efa, Bf, ud)
    for i in range(u.size):
        total = uc[i] + ud[i]
        u[i] = 1 if total > 0 else (-1 if total < 0 else 0)
        blocked[i] = fa[i] > force_limit or (use_pressure and pa[i] > pressure_limit)
        if blocked[i] and u[i] > 0:
            u[i] = 0
    return True


@numba.njit(cache=True)
def _control_law_fresh(
    P, C, Q, D, dr, fr, da, fa, pa, use_pressure, B, Bf, force_limit, pressure_limit
):  # fmt: skip
    """:func:`control_law` into fresh outputs: ``(finite, floats, ints, blocked)``, with
    ``dc, fd, e, ef, ea, efa`` one after another in ``floats`` and ``uc, ud, u`` in ``ints``
    (:func:`_control_output` splits them). Three arrays made here, not ten in Python: on a
    node's path each numpy call from Python costs ~10x its warm time after the idle wait
    for the sample (``bench/idle_cost.py``).
    """
    d, a = P.shape
    f = a - d
    floats = np.empty(2 * (d + f + a))
    ints = np.empty(3 * a, np.int8)
    blocked = np.empty(a, np.bool_)
    ok = control_law(
        P, C, Q, D, dr, fr, da, fa, pa, use_pressure, B, Bf, force_limit, pressure_limit,
        floats[:d], floats[d:d + f], floats[d + f:2 * d + f], floats[2 * d + f:2 * (d + f)],
        floats[2 * (d + f):2 * (d + f) + a], floats[2 * (d + f) + a:],
        ints[:a], ints[a:2 * a], ints[2 * a:], blocked,
    )  # fmt: skip
    return ok, floats, ints, blocked


def _control_output(
    limited: np.ndarray,
    fr: np.ndarray,
    law: tuple,
    clamped: bool,
    B: np.ndarray,
    Bf: np.ndarray,
) -> ControlOutput:
    """The step's signals from :func:`_control_law_fresh`'s ``(finite, floats, ints,
    blocked)``: views of its arrays, in its order.
    """
    _, floats, ints, blocked = law
    a = blocked.size
    d = limited.size
    f = a - d
    return ControlOutput(
        limited, fr, floats[:d], floats[d:d + f], floats[d + f:2 * d + f],
        floats[2 * d + f:2 * (d + f)], floats[2 * (d + f):2 * (d + f) + a],
        floats[2 * (d + f) + a:], ints[:a], ints[a:2 * a], ints[2 * a:], clamped, blocked,
        B, Bf,
    )  # fmt: skip


class PreparedLaw(NamedTuple):
    """What :func:`control_step_if_usual` needs that lasts as long as a demand and the
    config (:func:`prepare_law`).
    """

    params: np.ndarray  # P, C, Q, D, demand, force demand, B, Bf, limits: one read-only array
    num_actuators: int  # a
    num_dofs: int  # d
    position_demand: np.ndarray  # delta_r after limiting [m], d
    force_demand: np.ndarray  # f_r [N], a - d
    demand_clamped: bool  # the position demand was scaled into range
    position_tolerance: np.ndarray  # B of each position relay [m], a
    force_tolerance: np.ndarray  # Bf of each force relay [N], a


@numba.njit(cache=True)
def _unpack_law(params, a, d):
    """:class:`PreparedLaw`'s ``params`` as :func:`control_law`'s arguments (views)."""
    f = a - d
    P = params[: d * a].reshape((d, a))
    o = d * a
    C = params[o : o + a * d].reshape((a, d))
    o += a * d
    Q = params[o : o + f * a].reshape((f, a))
    o += f * a
    D = params[o : o + a * f].reshape((a, f))
    o += a * f
    dr, fr = params[o : o + d], params[o + d : o + d + f]
    o += d + f
    B, Bf = params[o : o + a], params[o + a : o + 2 * a]
    return P, C, Q, D, dr, fr, B, Bf, params[o + 2 * a], params[o + 2 * a + 1]


@numba.njit(cache=True)
def control_law_if_usual(params, a, d, invalid_flag, da, pa, status, fa, flag):
    """:func:`control_law` on a usual sample, all in one compiled call: ``(usual,
    floats, ints, blocked)`` as :func:`_control_law_fresh`'s, ``usual`` False (the outputs
    not computed) if the sample is not.

    A sample is usual when its displacements ``da``, pressures ``pa`` and forces ``fa``
    have one entry per actuator (``a``), no channel ``status`` is set, no force ``flag``
    has ``invalid_flag`` set, and every value is finite: the feedback a
    :class:`~tensegrity_control.law.supervisor.Supervisor` steps on; the caller's own
    checks say what was wrong with any other. The inputs may be any buffers (a message's
    ``array.array`` fields); the law is the same compiled :func:`control_law`, with the
    pressure limit on, the rest of its arguments one array (:func:`prepare_law`): a call
    of nine arguments, not twenty-six (numba checks the type of each, at the cold rate).
    """
    P, C, Q, D, dr, fr, B, Bf, force_limit, pressure_limit = _unpack_law(params, a, d)
    usual = len(da) == a and len(pa) == a and len(fa) == a
    for s in status:
        usual = usual and s == 0
    for x in flag:
        usual = usual and not x & invalid_flag
    if not usual:
        return False, np.empty(0), np.empty(0, np.int8), np.empty(0, np.bool_)
    return _control_law_fresh(
        P, C, Q, D, dr, fr, da, fa, pa, True, B, Bf, force_limit, pressure_limit
    )


def control_step_if_usual(
    law: PreparedLaw, invalid_flag: int, displacement, pressure, status, force, flag
) -> ControlOutput | None:
    """:func:`control_step` of a usual sample (:func:`control_law_if_usual`) with the
    prepared demand and config ``law``, all checks and arithmetic in one compiled call;
    None, nothing computed, if the sample is not usual.
    """
    a, d = law.num_actuators, law.num_dofs
    out = control_law_if_usual(
        law.params, a, d, invalid_flag, displacement, pressure, status, force, flag
    )
    if not out[0]:
        return None
    return _control_output(
        law.position_demand, law.force_demand, out, law.demand_clamped,
        law.position_tolerance, law.force_tolerance,
    )  # fmt: skip


def prepare_law(config: ControllerConfig, position_demand, force_demand) -> PreparedLaw:
    """The demand and the config as :func:`control_step_if_usual` takes them: the
    demand limited (:func:`limit_demand`), the config's bands, as :func:`control_step`
    computes them; ValueError for a demand of the wrong size.
    """
    t = config.transforms
    a, d = t.num_actuators, t.num_dofs
    fr = _vector('force_demand', force_demand, a - d)
    dr = _vector('position_demand', position_demand, d)
    limited, clamped = limit_demand(dr, t, config.max_displacement)
    B, Bf = _tolerances(config, None, a)
    # (in the order _unpack_law reads)
    params = np.concatenate(
        [t.P.ravel(), t.C.ravel(), t.Q.ravel(), t.D.ravel(), limited, fr, B, Bf,
         [config.force_limit, config.pressure_limit]]
    )  # fmt: skip
    params.flags.writeable = False  # shared by every step of the demand
    return PreparedLaw(params, a, d, limited, fr, clamped, B, Bf)


def workspace_feedback(transforms, da: ArrayLike, fa: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``(P da, Q fa)``: the feedbacks in the workspace, computed as :func:`control_law`
    computes them (its compiled products, not numpy's BLAS, whose kernels sum in another
    order on another CPU), so that a log of them equals the law's to the bit.
    """
    P, Q = transforms.P, transforms.Q
    dc, fd = np.empty(P.shape[0]), np.empty(Q.shape[0])
    _matvec(P, np.ascontiguousarray(da, dtype=float), dc)
    _matvec(Q, np.ascontiguousarray(fa, dtype=float), fd)
    return dc, fd


def load_control_law(config: ControllerConfig) -> None:
    """Run :func:`control_law` and :func:`control_law_if_usual` once, so that numba loads
    (or compiles) them now: 0.2 s from its cache, seconds to compile, which a node must not
    spend in its first sample.
    """
    t = config.transforms
    a, d = t.num_actuators, t.num_dofs
    control_step(config, np.zeros(d), np.full(a - d, 100.0), np.zeros(a), np.full(a, 100.0))
    # and the usual sample's law on a message's fields (float64[] and uint8[] arrays)
    law = prepare_law(config, np.zeros(d), np.full(a - d, 100.0))
    zeros, flags = array.array('d', [0.0] * a), array.array('B', [0] * a)
    control_step_if_usual(law, 0, zeros, zeros, array.array('B', [0] * 2 * a), zeros, flags)


def valve_bits(u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Supply and discharge valve states (True = open) for valve commands u in {-1, 0, 1}."""
    u = np.asarray(u)
    return u > 0, u < 0


def _vector(name: str, value: ArrayLike, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 1:
        arr = arr.reshape(-1)
    if arr.size != size:
        raise ValueError(f'{name} needs {size} entries, got {arr.size}')
    return arr


def _checked(name: str, value: ArrayLike, size: int) -> np.ndarray:
    arr = _vector(name, value, size)
    if not np.isfinite(arr).all():
        raise ValueError(f'{name} has NaN or infinite entries')
    return arr


def control_step(
    config: ControllerConfig,
    position_demand: ArrayLike,
    force_demand: ArrayLike,
    displacement: ArrayLike,
    force: ArrayLike,
    pressure: ArrayLike | None = None,
    tolerances: tuple[np.ndarray, np.ndarray] | None = None,
) -> ControlOutput:
    """One step of the multi-axis dead-band controller.

    Thesis Fig. 4.18, eqs. (4.2), (4.14)-(4.17).

    Parameters
    ----------
    config : ControllerConfig
    position_demand : array_like, shape (d,)
        Workspace position demand delta_r [m].
    force_demand : array_like, shape (a - d,)
        Virtual force demand f_r [N].
    displacement : array_like, shape (a,)
        Actuator displacements delta_a from mid-stroke, contraction positive [m].
    force : array_like, shape (a,)
        Actuator tensions f_a [N].
    pressure : array_like, shape (a,), optional
        Gauge pressures [Pa], for the pressure limit.
    tolerances : (ndarray, ndarray), optional
        The bands of the a position relays [m] and the a force relays [N], finite and >= 0
        (an adaptive dead band's, :mod:`tensegrity_control.law.adaptive_dead_band`);
        default the config's ``position_tolerance`` and ``force_tolerance`` for all.

    Returns
    -------
    ControlOutput

    Raises
    ------
    ValueError
        If an input has the wrong length or a NaN/inf entry.

    Examples
    --------
    >>> out = control_step(ControllerConfig(), [0.01, 0, 0], [200.0], [0, 0, 0, 0], [200.0] * 4)
    >>> out.u.tolist()   # bend +10 mm: contract muscles 1 and 2, extend 3 and 4
    [1, 1, -1, -1]
    """
    t = config.transforms
    a, d = t.num_actuators, t.num_dofs
    # One pass of plain steps: on a node's path every call costs ~10x its warm time after
    # the idle wait between samples (bench/graph_latency.py), so the finite check is the
    # kernel's and the default bands are built once.
    dr = _vector('position_demand', position_demand, d)
    fr = _vector('force_demand', force_demand, a - d)
    da = _vector('displacement', displacement, a)
    fa = _vector('force', force, a)
    pa = _vector('pressure', pressure, a) if pressure is not None else np.zeros(a)
    B, Bf = _tolerances(config, tolerances, a)
    limited, clamped = limit_demand(dr, t, config.max_displacement)
    law = _control_law_fresh(
        t.P, t.C, t.Q, t.D, limited, fr, da, fa, pa, pressure is not None, B, Bf,
        config.force_limit, config.pressure_limit,
    )  # fmt: skip
    if not law[0]:
        names = ('position_demand', 'force_demand', 'displacement', 'force', 'pressure')
        for name, value in zip(names, (dr, fr, da, fa, pa)):
            _checked(name, value, value.size)  # raises, naming the first
        raise ValueError('position_demand not finite once limited to the stroke')
    return _control_output(limited, fr, law, clamped, B, Bf)


def _tolerances(
    config: ControllerConfig, tolerances: tuple[np.ndarray, np.ndarray] | None, a: int
) -> tuple[np.ndarray, np.ndarray]:
    """The per-channel bands: the given ones (checked) or the config's for all."""
    if tolerances is None:
        key = (config.position_tolerance, config.force_tolerance, a)
        if _default_bands[0] != key:
            bands = np.full(a, key[0]), np.full(a, key[1])
            for band in bands:
                band.flags.writeable = False  # shared by every step's output
            _default_bands[:] = key, bands
        return _default_bands[1]
    B = _checked('position tolerances', tolerances[0], a)
    Bf = _checked('force tolerances', tolerances[1], a)
    if (B < 0).any() or (Bf < 0).any():
        raise ValueError('tolerances must be >= 0')
    return B, Bf
