"""Adaptive dead bands: each relay finds its smallest stable B and keeps it (no ROS).

Thesis 8.2 asks for a dead-band controller that adapts, so that its non-linearity does not
leave the rig in a limit cycle. Here every relay of Fig. 4.18 (the position relay G and
the force relay Gf of each of the a actuator channels, where the dead bands act on
``C e`` and ``D e_f``) adapts its own band:

1. **Start** from a given band (the describing-function rule's, 4.4, for the structure's
   identified axis with the loop's dead time; ``tensegrity-stability`` prints it), within
   ``[low, high]``.
2. **Detect a limit cycle** from the relay's own input ``x`` and output ``r``, as in
   relay-feedback auto-tuning (Astrom and Hagglund): ``reversals`` switchings of ``r``
   across the band (an opening opposite to the previous one: ``x`` went from beyond ``+B``
   to beyond ``-B``) within ``window`` seconds, at a steady pace (half-periods within
   ``regularity`` of their mean) and a steady amplitude (the peaks of ``|x|`` between
   reversals likewise), while the channel's demand stays within the band (tracking a moving
   demand reverses too, at the demand's own pace, and is not a cycle). Noise cannot reverse
   a relay whose band is wider than the noise's spread (``low``'s reason, in
   :class:`AdaptiveSettings`): its chatter opens the valve the same way again and again.
   The cycle's frequency and amplitude are estimated from the reversals.
3. **Widen** by the describing function's amplitude condition (4.7), (4.13): a cycle of
   amplitude ``M`` under band ``B`` satisfies ``N(M) G = 1`` with the loop's gain
   ``G = v |D(j w_lc)|``, so ``G = pi M / (4 sqrt(1 - (B/M)^2))`` is measured, and the
   smallest band that (4.13) calls stable is ``B_min = 2 G / pi``; the new band is
   ``B_min / target`` (the rule's margin, ``target`` = 0.7). Below ``M = sqrt(2) B``
   (the describing function's unstable branch) ``M = sqrt(2) B`` is used, so a widening is
   at least ``1 / target``.
4. **Narrow** once the relay, having acted, has been quiet (``r = 0``) for
   ``settle_time`` (one step a settle: a band is narrowed only where it was tried): by
   ``narrow_ratio``, never below ``low``, below ``hysteresis`` times the largest band that
   cycled, nor below the largest ``B_min`` (criterion (4.13) = 1) the cycles seen have
   measured, so that it does not hunt: the boundary between cycling and resting is not
   sharp (a relay loop with a dead zone can hold both, 4.4), and the describing function
   places it from the cycle itself.

Every change is bounded to ``[low, high]``, at most one per ``min_interval`` seconds per
relay, and comes with its reason (:class:`BandChange`); a cycle found at ``high`` is
reported once (a change from ``high`` to ``high``, its reason saying so) until the band
moves again: widening has reached its end, and the rig's cycle is for its operator. The
supervision's holds and the force, pressure and stroke limits are not touched: a held
sample is not seen here.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    'CRITERION_TARGET',
    'AdaptiveSettings',
    'BandChange',
    'CycleEstimate',
    'RelayBand',
    'AdaptiveDeadBands',
    'widened_tolerance',
]

#: The criterion (4.13) value the describing-function rule aims at (a margin below 1: the
#: describing function is optimistic in heavily damped loops). Used by
#: :func:`tensegrity_control.analysis.describing_function.recommended_tolerance` too.
CRITERION_TARGET = 0.7


def widened_tolerance(
    amplitude: float, tolerance: float, target: float = CRITERION_TARGET
) -> float:
    """The band that ends a limit cycle of ``amplitude`` M seen under band ``tolerance`` B.

    Thesis eqs. (4.7), (4.13): the cycle satisfies ``N(M) G = 1`` with
    ``N(M) = 4 / (pi M) sqrt(1 - (B / M)^2)``, so the loop's gain at the cycle's frequency
    is ``G = 1 / N(M)``; (4.13) holds (stable) for ``2 G / (pi B') < 1``, so
    ``B' = 2 G / (pi target)``. M is taken at least ``sqrt(2) B`` (where N peaks: the
    stable cycle is the larger root of ``N(M) G = 1``).

    Parameters
    ----------
    amplitude : float
        The cycle's amplitude M at the relay's input (same unit as ``tolerance``), > 0.
    tolerance : float
        The band B it cycled under, > 0.
    target : float
        The criterion value to aim at, in (0, 1].

    Returns
    -------
    float
        The new band, at least ``tolerance / target``.

    Examples
    --------
    >>> round(widened_tolerance(2.0, 1.0) / 1.0, 4)   # M = 2 B: B_min = 1.1547 B
    1.6496
    """
    if not (amplitude > 0 and tolerance > 0 and 0 < target <= 1):
        raise ValueError(
            f'need amplitude > 0, tolerance > 0, target in (0, 1]; got {amplitude!r}, '
            f'{tolerance!r}, {target!r}'
        )
    m = max(amplitude, math.sqrt(2.0) * tolerance)
    gain = math.pi * m / (4.0 * math.sqrt(1.0 - (tolerance / m) ** 2))
    return 2.0 * gain / (math.pi * target)


@dataclass(frozen=True)
class AdaptiveSettings:
    """How the bands adapt (SI units; see the module for the rules).

    Parameters
    ----------
    low, high : float
        Bounds of the position bands [m]. ``low`` 0.15 mm: the relay input ``C e`` carries
        the draw-wire sensors' noise (25 mm/V: 2 mV rms is 0.05 mm a muscle, 0.043 mm on
        the rig's ``C e``); a reversal needs the input to cross the whole band ``2 B``,
        which noise of that spread does practically never for ``2 B >= 7`` sigma. The
        16-bit DAQ's step (0.3 mV, 8 um) is far below.
    force_low, force_high : float
        Bounds of the force bands [N]. ``force_low`` 3 N (the thesis's Bf): the force
        lookup turns the displacement noise into force noise through the muscle's
        stiffness (up to about 34 N/mm at 5 bar, the force table), 1.7 N rms a muscle at
        2 mV, 0.85 N on ``D (f_r - Q f_a)``; crossing ``2 Bf`` then needs 7 sigma.
    reversals : int
        Reversals within ``window`` that make a cycle (4: two periods).
    window : float
        The longest time those reversals may span [s].
    regularity : float
        Largest spread of the half-periods, and of the amplitudes (max / min - 1): 1, as a
        half-period of a 4-8 Hz cycle is 6-12 samples, each read to a sample.
    settle_time : float
        Quiet time (relay output 0) after which a band narrows [s].
    narrow_ratio : float
        Each narrowing multiplies the band by this, in (0, 1).
    hysteresis : float
        A band never narrows below this times the largest band that cycled (> 1).
    min_interval : float
        Shortest time between two changes of one relay's band [s].
    target : float
        The describing-function criterion value a widening aims at (:data:`CRITERION_TARGET`).
    """

    low: float = 0.15e-3
    high: float = 2.0e-3
    force_low: float = 3.0
    force_high: float = 30.0
    reversals: int = 4
    window: float = 3.0
    regularity: float = 1.0
    settle_time: float = 0.5
    narrow_ratio: float = 0.8
    hysteresis: float = 1.2
    min_interval: float = 0.5
    target: float = CRITERION_TARGET

    def __post_init__(self):
        for name in ('low', 'high', 'force_low', 'force_high', 'window', 'settle_time'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'{name} must be finite and > 0, got {value!r}')
        if self.low > self.high or self.force_low > self.force_high:
            raise ValueError('each band needs low <= high')
        if int(self.reversals) < 3:
            raise ValueError(f'reversals must be >= 3, got {self.reversals!r}')
        if not 0 < self.narrow_ratio < 1:
            raise ValueError(f'narrow_ratio must be in (0, 1), got {self.narrow_ratio!r}')
        if not self.hysteresis > 1:
            raise ValueError(f'hysteresis must be > 1, got {self.hysteresis!r}')
        if not (self.regularity > 0 and self.min_interval >= 0 and 0 < self.target <= 1):
            raise ValueError('need regularity > 0, min_interval >= 0, target in (0, 1]')

    def position_start(self, recommended: float) -> float:
        """Where a position band starts from the describing-function rule's
        ``recommended`` B [m]: within ``[low, high]``.
        """
        return min(max(float(recommended), self.low), self.high)


@dataclass(frozen=True)
class CycleEstimate:
    """A limit cycle found at one relay: its frequency [rad/s] and amplitude at the relay's
    input (m or N), and the band it ran under.
    """

    frequency: float
    amplitude: float
    tolerance: float


@dataclass(frozen=True)
class BandChange:
    """One change of a relay's band, for the log and the bag."""

    time: float  # [s]
    loop: str  # 'position' or 'force'
    channel: int  # the actuator channel (0-based)
    old: float
    new: float
    reason: str
    cycle: CycleEstimate | None = None  # the cycle that widened it

    def describe(self) -> str:
        """One log line."""
        unit, scale = ('mm', 1e3) if self.loop == 'position' else ('N', 1.0)
        return (
            f'{self.loop} dead band of channel {self.channel}: {self.old * scale:.3g} -> '
            f'{self.new * scale:.3g} {unit} ({self.reason})'
        )


@dataclass
class RelayBand:
    """The adaptive band of one relay (plain Python: it runs every sample).

    ``observe(t, x, r, demand)`` with the relay's input ``x``, its output ``r`` under the
    present band, and the channel's demand (``C delta_r`` or ``D f_r``), returns the
    :class:`BandChange` made at this sample, or None.
    """

    tolerance: float
    low: float
    high: float
    settings: AdaptiveSettings
    loop: str = 'position'
    channel: int = 0
    largest_cycled: float = 0.0
    cycle_floor: float = 0.0  # the largest B_min the cycles seen have measured
    last_cycle: CycleEstimate | None = None
    _last_sign: int = 0
    _peak: float = 0.0
    _reversals: deque = field(default_factory=deque)  # (time, peak |x| before, demand)
    _quiet_since: float | None = None
    _last_change: float = -math.inf
    _moved: bool = False  # the relay acted since the band last narrowed
    _at_high_reported: bool = False  # a cycle at the upper bound was reported

    def __post_init__(self):
        self.tolerance = min(
            max(float(self.tolerance), self.low), self.high
        )  # (as position_start)

    def observe(self, t: float, x: float, r: int, demand: float) -> BandChange | None:
        """See the class."""
        self._peak = max(self._peak, abs(x))
        if r == 0:
            if self._quiet_since is None:
                self._quiet_since = t
            return self._maybe_narrow(t)
        self._quiet_since = None
        self._moved = True
        reversed_ = self._last_sign != 0 and r != self._last_sign
        self._last_sign = r
        if not reversed_:
            return None
        self._reversal(t, demand)
        cycle = self._cycle()  # (judged at each reversal: the newest ones, never stale)
        if cycle is None:
            return None
        self.last_cycle = cycle
        if t - self._last_change < self.settings.min_interval:
            return None  # rate-limited: the next reversal judges again
        return self._widen(t, cycle)

    def _reversal(self, t: float, demand: float) -> None:
        self._reversals.append((t, self._peak, demand))
        self._peak = 0.0
        while self._reversals and t - self._reversals[0][0] > self.settings.window:
            self._reversals.popleft()
        while len(self._reversals) > self.settings.reversals:
            self._reversals.popleft()

    def _cycle(self) -> CycleEstimate | None:
        """The cycle shown by the last ``reversals`` reversals, if they show one."""
        n = self.settings.reversals
        if len(self._reversals) < n:
            return None
        times = [rv[0] for rv in self._reversals]
        halves = [b - a for a, b in zip(times, times[1:])]
        peaks = [rv[1] for rv in self._reversals][1:]  # the first peak may be a step's
        demands = [rv[2] for rv in self._reversals]
        if max(demands) - min(demands) > self.tolerance:
            return None  # the demand moved: tracking it reverses too
        if not (
            _steady(halves, self.settings.regularity) and _steady(peaks, self.settings.regularity)
        ):
            return None
        half = sum(halves) / len(halves)
        return CycleEstimate(math.pi / half, sum(peaks) / len(peaks), self.tolerance)

    def _widen(self, t: float, cycle: CycleEstimate) -> BandChange | None:
        self.largest_cycled = max(self.largest_cycled, self.tolerance)
        boundary = widened_tolerance(cycle.amplitude, self.tolerance, 1.0)  # (4.13) = 1
        self.cycle_floor = max(self.cycle_floor, boundary)
        wanted = boundary / self.settings.target
        reason = (
            f'limit cycle at {cycle.frequency / (2 * math.pi):.2f} Hz, amplitude '
            f'{_show(cycle.amplitude, self.loop)}: describing-function rule (4.13)'
        )
        self._reversals.clear()
        if self.tolerance >= self.high:  # nowhere to go: say so once, until it changes
            if self._at_high_reported:
                return None
            self._at_high_reported = True
            self._last_change = t
            return BandChange(
                t, self.loop, self.channel, self.tolerance, self.tolerance,
                f'{reason}, but the band is at its upper bound: it cannot widen',
                cycle,
            )  # fmt: skip
        return self._change(t, min(wanted, self.high), reason, cycle)

    def _maybe_narrow(self, t: float) -> BandChange | None:
        quiet = (
            self._quiet_since is not None and t - self._quiet_since >= self.settings.settle_time
        )
        if not (quiet and self._moved) or t - self._last_change < self.settings.min_interval:
            return None
        self._moved = False  # one step a settle: the next needs the relay to act again
        floor = max(self.low, self.settings.hysteresis * self.largest_cycled, self.cycle_floor)
        new = max(floor, self.tolerance * self.settings.narrow_ratio)
        self._quiet_since = t  # another settle_time before the next step
        if new >= self.tolerance * (1 - 1e-9):
            return None
        return self._change(t, new, f'settled for {self.settings.settle_time:g} s', None)

    def _change(
        self, t: float, new: float, reason: str, cycle: CycleEstimate | None
    ) -> BandChange | None:
        old = self.tolerance
        if new == old:
            return None
        self.tolerance = new
        self._last_change = t
        self._at_high_reported = False
        return BandChange(t, self.loop, self.channel, old, new, reason, cycle)


def _steady(values: list[float], spread: float) -> bool:
    """All positive and ``max / min - 1 <= spread``."""
    lo = min(values)
    return lo > 0 and max(values) / lo - 1.0 <= spread


def _show(value: float, loop: str) -> str:
    return f'{value * 1e3:.3g} mm' if loop == 'position' else f'{value:.3g} N'


class AdaptiveDeadBands:
    """The adaptive bands of all ``a`` position relays and ``a`` force relays.

    Parameters
    ----------
    num_actuators : int
    position_start, force_start : float or array_like
        The starting bands [m], [N] (one for all or one per channel).
    settings : AdaptiveSettings

    Examples
    --------
    >>> bands = AdaptiveDeadBands(4, 0.6e-3, 3.0, AdaptiveSettings())
    >>> bands.position_tolerances.tolist()
    [0.0006, 0.0006, 0.0006, 0.0006]
    """

    def __init__(
        self, num_actuators: int, position_start, force_start, settings: AdaptiveSettings
    ):
        s = settings
        b = np.broadcast_to(np.asarray(position_start, dtype=float), (num_actuators,))
        bf = np.broadcast_to(np.asarray(force_start, dtype=float), (num_actuators,))
        if not (
            np.isfinite(b).all() and np.isfinite(bf).all() and (b > 0).all() and (bf > 0).all()
        ):
            raise ValueError('the starting dead bands must be finite and > 0')
        self.settings = settings
        self.position = [
            RelayBand(b[i], s.low, s.high, s, 'position', i) for i in range(num_actuators)
        ]
        self.force = [
            RelayBand(bf[i], s.force_low, s.force_high, s, 'force', i)
            for i in range(num_actuators)
        ]
        self.changes: list[BandChange] = []
        self._refresh()

    def _refresh(self) -> None:
        self.position_tolerances = np.array([r.tolerance for r in self.position])
        self.force_tolerances = np.array([r.tolerance for r in self.force])

    def observe(self, t: float, output, position_demand, force_demand) -> list[BandChange]:
        """One control step's signals: ``output`` a
        :class:`~tensegrity_control.law.multi_axis.ControlOutput` (its relay inputs
        ``actuator_position_error``, ``actuator_force_error`` and outputs ``uc``, ``ud``),
        the channels' demands ``C delta_r`` and ``D f_r``. Returns the changes made (also
        appended to :attr:`changes`).
        """
        made = []
        for relays, xs, rs, ds in (
            (self.position, output.actuator_position_error, output.uc, position_demand),
            (self.force, output.actuator_force_error, output.ud, force_demand),
        ):
            for relay, x, r, d in zip(relays, xs.tolist(), rs.tolist(), ds.tolist()):
                change = relay.observe(t, x, r, d)
                if change is not None:
                    made.append(change)
        if made:
            self.changes.extend(made)
            self._refresh()
        return made

    def cycles(self) -> list[CycleEstimate | None]:
        """The last cycle found at each position relay (None: none yet)."""
        return [r.last_cycle for r in self.position]
