"""The one check of a valve command (tensegrity_msgs/ValveCommand), for every consumer.

A command has one entry per muscle: ``+1`` opens the supply valve, ``-1`` the discharge
valve, ``0`` holds (both closed). Both valves of a muscle can never be commanded open at
once: that is what a single -1/0/+1 per muscle encodes. The DAQ node, its ``set_valves``
service, its interlocks and the simulated plant all accept a command only through
:func:`parse_valve_command`.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ['parse_valve_command', 'valve_command_problem', 'VALVE_VALUES']

#: The values a valve command entry may take: discharge, hold, supply.
VALVE_VALUES = (-1, 0, 1)


def valve_command_problem(values: Sequence[int] | np.ndarray, num_muscles: int) -> str:
    """Why ``values`` is not a valid command for ``num_muscles`` muscles ('' if it is)."""
    u = np.asarray(values)
    if u.shape != (num_muscles,):
        return f'need {num_muscles} values in -1, 0, 1, got {u.size}'
    if not np.all(np.isin(u, VALVE_VALUES)):
        return f'need {num_muscles} values in -1, 0, 1, got {u.tolist()}'
    return ''


def parse_valve_command(values: Sequence[int] | np.ndarray, num_muscles: int) -> np.ndarray:
    """The command as an int array, checked.

    Raises
    ------
    ValueError
        If it has the wrong length or an entry outside -1, 0, 1 (the message says which).

    Examples
    --------
    >>> parse_valve_command([1, 0, -1, 0], 4).tolist()
    [1, 0, -1, 0]
    """
    problem = valve_command_problem(values, num_muscles)
    if problem:
        raise ValueError(problem)
    return np.asarray(values, dtype=int)
