"""The time of a hardware-timed sample on the host's clock (no ROS).

A board's samples come at ``start + index * period`` of its own clock; the host learns the
task's start only from the reads, each of which comes some time after its sample. The DAQ
node stamps each sample with :func:`task_start` plus its index times the period.
"""

from __future__ import annotations

__all__ = ['task_start']


def task_start(start_ns: int | None, estimate_ns: int, period_ns: int) -> int:
    """The sampling task's start [ns] on this clock, given the last one (None: none yet)
    and a new estimate (a read's time minus its index times the period).

    Every read comes after its sample, so the earliest estimate is the closest: the start
    moves to it, but earlier by at most half a period per sample, so that the stamps keep
    rising. A late first read (the start-up) would otherwise date every sample late.

    Examples
    --------
    >>> start = task_start(None, 7_000_000, 10_000_000)  # the first read, 7 ms late
    >>> start = task_start(start, 1_000_000, 10_000_000)  # a read 1 ms after its sample
    >>> start  # moved 5 ms (half a period) towards it
    2000000
    >>> task_start(start, 1_000_000, 10_000_000)
    1000000
    >>> task_start(1_000_000, 4_000_000, 10_000_000)  # a late read moves nothing
    1000000
    """
    if start_ns is None:
        return estimate_ns
    return max(min(start_ns, estimate_ns), start_ns - period_ns // 2)
