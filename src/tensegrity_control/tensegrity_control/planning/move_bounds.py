"""The physical limits of a move between two shapes the controller holds (thesis 8.2).

A move starts from a settled state (every muscle's pressure and length) and has arrived
when the controller's every channel is inside its band: the workspace positions ``P d``
within B of their demands and the virtual forces ``Q f`` within Bf (eqs. 4.16-4.17). Any
state in that box is an arrival, so the bounds are the least over the box:

- **least air**: the least supply air of :func:`tensegrity_pneumatics.air_bounds.least_air`
  from the start to an end state in the box;
- **quickest move**: the least over the box of
  :func:`tensegrity_pneumatics.air_bounds.quickest_move` (every valve open from the start,
  the filling muscles sharing the supply line).

The end states near the demanded one are linear in the demands (the statics' inverse,
:meth:`~tensegrity_pneumatics.kinematics.ActuatedStatics.holding`, differenced once per
channel), so each bound is a linear programme over the box (SciPy's HiGHS): the sum of
the positive air gains, and the largest muscle time, both linearised at the demanded end
(exact to first order in the bands, a few per cent of a 10 mm move). The time bound is
then re-evaluated exactly at the programme's end state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linprog

from tensegrity_control.law.transforms import Transforms
from tensegrity_pneumatics import muscle
from tensegrity_pneumatics.air_bounds import air_change, quickest_move
from tensegrity_pneumatics.kinematics import ActuatedStatics

__all__ = ['MuscleStates', 'MoveBounds', 'held_states', 'move_bounds']

#: Differencing steps of the end state: per position channel [m], per force channel [N].
POSITION_STEP, FORCE_STEP = 1e-4, 1.0


@dataclass(frozen=True)
class MuscleStates:
    """Every muscle's absolute pressure [Pa], own length [m] and air volume [m^3]."""

    pressure: np.ndarray
    length: np.ndarray
    volume: np.ndarray


@dataclass(frozen=True)
class MoveBounds:
    """The limits of one move (SI)."""

    least_air: float  # the least supply air to any arrival [kg]
    least_air_exact: float  # ... to the demanded end state itself [kg]
    quickest: float  # the least time to any arrival [s]
    quickest_exact: float  # ... to the demanded end state itself [s]
    start: MuscleStates
    end: MuscleStates  # the demanded end state


def held_states(
    statics: ActuatedStatics, transforms: Transforms, position: ArrayLike, force: ArrayLike
) -> MuscleStates:
    """The muscle states a controller holding ``position`` [m] and virtual ``force`` [N]
    brings the structure to (the statics' inverse).

    Raises
    ------
    ValueError
        If the demands hold no reachable, stable equilibrium within the limits.
    """
    r = statics.holding(transforms.P, transforms.Q, position, force)
    if not r.reachable:
        raise ValueError(f'demands {np.round(position, 6).tolist()} m: {r.message}')
    return _states(statics, r.equilibrium)


def move_bounds(
    statics: ActuatedStatics,
    transforms: Transforms,
    start: MuscleStates,
    position: ArrayLike,
    force: ArrayLike,
    position_tolerance: float,
    force_tolerance: float,
) -> MoveBounds:
    """The least air and the quickest move from ``start`` to an arrival at the demands
    ``position`` [m], ``force`` [N] within the bands [m], [N] (module docstring).
    """
    params = statics.model.cfg.pneumatics
    end = held_states(statics, transforms, position, force)
    d, a = transforms.num_dofs, transforms.num_actuators
    steps = np.r_[np.full(d, POSITION_STEP), np.full(a - d, FORCE_STEP)]
    demand = np.r_[np.asarray(position, float), np.asarray(force, float)]
    ends = []
    for k in range(a):
        moved = demand.copy()
        moved[k] += steps[k]
        ends.append(held_states(statics, transforms, moved[:d], moved[d:]))
    box = np.r_[np.full(d, position_tolerance), np.full(a - d, force_tolerance)]

    def gains(e: MuscleStates) -> np.ndarray:
        return air_change(start.pressure, start.volume, e.pressure, e.volume, params)

    air0 = gains(end)
    air_slopes = np.stack([(gains(e) - air0) / steps[k] for k, e in enumerate(ends)], axis=1)
    times0 = _times(start, end, params)
    time_slopes = np.stack(
        [(_times(start, e, params) - times0) / steps[k] for k, e in enumerate(ends)], axis=1
    )
    least = _least_sum_of_positive(air0, air_slopes, box)
    delta = _least_max(times0, time_slopes, box)
    at = _shifted(end, ends, delta / steps, params)
    quickest = min(float(_times(start, at, params).max()), float(times0.max()))
    return MoveBounds(
        least, float(np.maximum(air0, 0).sum()), quickest, float(times0.max()), start, end
    )


def _states(statics: ActuatedStatics, eq) -> MuscleStates:
    pp = statics.model.cfg.pneumatics
    L = np.asarray(eq.muscle_lengths, dtype=float)
    return MuscleStates(
        eq.pressures + pp.atmospheric_pressure, L.copy(), muscle.volume(L, pp.muscle)
    )


def _times(start: MuscleStates, end: MuscleStates, params) -> np.ndarray:
    return quickest_move(start.pressure, start.volume, end.pressure, end.volume, params)[1]


def _shifted(end: MuscleStates, ends: list[MuscleStates], weights: np.ndarray, params):
    """The end state moved by ``weights`` of each channel's difference (linear)."""
    p = end.pressure + sum(w * (e.pressure - end.pressure) for w, e in zip(weights, ends))
    L = end.length + sum(w * (e.length - end.length) for w, e in zip(weights, ends))
    return MuscleStates(p, L, muscle.volume(L, params.muscle))


def _least_sum_of_positive(g0: np.ndarray, G: np.ndarray, box: np.ndarray) -> float:
    """The least over |x| <= box of sum_i max(0, g0_i + G_i x): an LP in (x, s)."""
    a, n = G.shape[1], g0.size
    c = np.r_[np.zeros(a), np.ones(n)]
    A = np.hstack([G, -np.eye(n)])  # g0 + G x <= s
    res = linprog(
        c, A_ub=A, b_ub=-g0, bounds=[(-b, b) for b in box] + [(0, None)] * n, method='highs'
    )
    if not res.success:
        raise RuntimeError(f'the least-air programme failed: {res.message}')
    return float(res.fun)


def _least_max(t0: np.ndarray, T: np.ndarray, box: np.ndarray) -> np.ndarray:
    """The x in |x| <= box that minimises max_i (t0_i + T_i x): an LP in (x, tau)."""
    a, n = T.shape[1], t0.size
    c = np.r_[np.zeros(a), 1.0]
    A = np.hstack([T, -np.ones((n, 1))])  # t0 + T x <= tau
    res = linprog(c, A_ub=A, b_ub=-t0, bounds=[(-b, b) for b in box] + [(0, None)], method='highs')
    if not res.success:
        raise RuntimeError(f'the quickest-move programme failed: {res.message}')
    return res.x[:a]
