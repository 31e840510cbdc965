"""Commands answer samples: a valve command is applied only if it answers a recent sample.

The DAQ node and the simulated plant stamp every sample they publish; the controller
stamps each command with the sample it answers. :class:`CommandWindow` keeps the stamps
of the last ``size`` samples and accepts a command only if its stamp is one of them, so a
replayed bag, a backlog released after a stall or a duplicate cannot move a valve, by
construction, and on any pair of clocks (the stamps compared are the sampling host's
own). A command that opens nothing (all zeros) is always accepted: closing is safe.
"""

from __future__ import annotations

from collections import deque
from typing import Sequence

__all__ = ['CommandWindow', 'DEFAULT_WINDOW']

#: How many of the newest samples a command may answer (the node parameter's default).
DEFAULT_WINDOW = 3


class CommandWindow:
    """The stamps of the last ``size`` samples, and the count of commands dropped.

    Examples
    --------
    >>> w = CommandWindow(2)
    >>> w.sampled(10); w.sampled(20); w.sampled(30)
    >>> w.accepts(30, [1, 0]), w.accepts(10, [1, 0]), w.accepts(10, [0, 0]), w.dropped
    (True, False, True, 1)
    """

    def __init__(self, size: int = DEFAULT_WINDOW):
        if size < 1:
            raise ValueError(f'the command window must hold >= 1 sample, got {size}')
        self._stamps: deque[int] = deque(maxlen=size)
        self.dropped = 0

    def sampled(self, stamp: int) -> None:
        """A sample stamped ``stamp`` [ns] was published."""
        self._stamps.append(stamp)

    def accepts(self, stamp: int, command: Sequence[int]) -> bool:
        """Whether a command stamped ``stamp`` may be applied (counts it if not)."""
        if stamp in self._stamps or not any(command):
            return True
        self.dropped += 1
        return False

    def clear(self) -> None:
        """Forget the samples (the sampling restarted)."""
        self._stamps.clear()
