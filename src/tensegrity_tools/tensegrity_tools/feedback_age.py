"""How old a sensor sample is, from its stamp and its arrival, on any pair of clocks.

The stamp of a sample is the sampling host's time (the DAQ's or the plant's); its arrival
is this host's. Their difference is the transport latency plus the offset between the two
clocks, which may be milliseconds or seconds (two hosts without time sync, a simulated
clock). :class:`FeedbackAge` takes the smallest difference seen as the baseline, so a
sample's *age* is how much later than the best-delivered sample it arrived: zero on a
healthy stream, the length of the stall for a backlog released after one, whatever the
clock offset.

The two clocks also drift apart (a board's sample clock against the host's: tens of ppm),
so the baseline creeps upwards by :data:`MAX_CLOCK_DRIFT` of the sampled time between
samples: a drift that slow never makes a healthy stream look old, while a stall of
seconds moves the baseline by well under a millisecond.

A clock step between the hosts (a larger difference that persists while samples arrive at
their normal rate, unlike a backlog, which arrives faster than it was sampled) moves the
baseline after ``rebaseline_samples`` samples; until then every sample looks old and the
controller holds, which is the safe side.
"""

from __future__ import annotations

from collections import deque

__all__ = ['FeedbackAge', 'MAX_CLOCK_DRIFT']

#: The largest drift rate between the sampling clock and this one that is tracked (100 ppm).
MAX_CLOCK_DRIFT = 1e-4


class FeedbackAge:
    """The age of each sample relative to the best-delivered one (see the module docstring).

    Parameters
    ----------
    rebaseline_samples : int
        How many consecutive old samples, arriving at their sampling rate, make a clock
        step (the baseline then moves to them).

    Examples
    --------
    >>> age = FeedbackAge()
    >>> age.observe(stamp=0, arrival=5_000_000_000, stale=30_000_000)  # clocks 5 s apart
    0
    >>> age.observe(stamp=10_000_000, arrival=5_011_000_000, stale=30_000_000)  # 1 ms later
    1000000
    """

    def __init__(self, rebaseline_samples: int = 100):
        if rebaseline_samples < 2:
            raise ValueError('rebaseline_samples must be >= 2')
        self.rebaseline_samples = rebaseline_samples
        self.baseline: int | None = None  # smallest arrival - stamp seen [ns]
        self._last_stamp: int | None = None
        # (stamp, arrival) of the latest consecutive old samples
        self._old: deque[tuple[int, int]] = deque(maxlen=rebaseline_samples)

    def age(self, stamp: int, now: int) -> int:
        """Age [ns] at time ``now`` of the sample stamped ``stamp`` (0 before any sample)."""
        if self.baseline is None:
            return 0
        return max(0, now - stamp - self.baseline)

    def observe(self, stamp: int, arrival: int, stale: int) -> int:
        """Take a sample's arrival into the baseline; returns its age [ns].

        ``stale`` [ns] is the age above which a sample counts as old.
        """
        d = arrival - stamp
        if self.baseline is not None and self._last_stamp is not None:
            self.baseline += int(MAX_CLOCK_DRIFT * max(0, stamp - self._last_stamp))
        self._last_stamp = stamp
        if self.baseline is None or d < self.baseline:
            self.baseline = d
        age = d - self.baseline
        if age <= stale:
            if self._old:  # (the usual sample: nothing to clear)
                self._old.clear()
            return age
        self._old.append((stamp, arrival))
        if len(self._old) == self.rebaseline_samples and self._live():
            self.baseline = min(a - s for s, a in self._old)
            self._old.clear()
            return arrival - stamp - self.baseline
        return age

    def _live(self) -> bool:
        """The old samples arrived at (at least half) their sampling rate: not a backlog."""
        (s0, a0), (s1, a1) = self._old[0], self._old[-1]
        return s1 > s0 and (a1 - a0) >= 0.5 * (s1 - s0)

    def reset(self) -> None:
        """Forget the baseline (the sampling clock restarted)."""
        self.baseline = None
        self._last_stamp = None
        self._old.clear()
