"""The DAQ's sample stamps: the task start from the reads, however late the first one."""

from __future__ import annotations

import numpy as np

from tensegrity_daq.sample_clock import task_start

PERIOD = 10_000_000  # ns


def test_stamps_converge_on_the_earliest_read_and_keep_rising():
    """Reads 0.1-2 ms after their samples, the first one 7 ms late: within two samples the
    stamps are at most the smallest read delay late, and never go back."""
    rng = np.random.default_rng(0)
    true_start = 5_000_000_000
    delays = np.r_[7_000_000, rng.uniform(100_000, 2_000_000, 999).astype(int)]
    start, stamps = None, []
    for k, delay in enumerate(delays):
        start = task_start(start, true_start + k * PERIOD + delay - k * PERIOD, PERIOD)
        stamps.append(start + k * PERIOD)
    stamps = np.array(stamps)
    truth = true_start + np.arange(delays.size) * PERIOD
    assert np.all(np.diff(stamps) > 0)
    assert stamps[0] - truth[0] == 7_000_000  # the first read's lateness, at first
    late = stamps[2:] - truth[2:]
    assert late.min() >= delays[1:].min() and late.max() <= delays[1:3].min()
