"""DAQ backends by name: ``open_backend('nidaqmx', 4, board)``.

The built-in backends are :data:`BUILTIN` (a name -> ``module:Class`` table, imported only
when opened: the NI backend needs ``nidaqmx``). Another package adds a board without
editing this one, through an entry point in the group ``tensegrity_daq.backends``::

    entry_points={'tensegrity_daq.backends': ['labjack = my_pkg.labjack:LabJackBackend']}

The class must subclass :class:`tensegrity_daq.backend.DaqBackend`.
"""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points
from typing import Any, Mapping

from tensegrity_daq.backend import DaqBackend

__all__ = ['BUILTIN', 'ENTRY_POINT_GROUP', 'available_backends', 'open_backend']

#: The backends of this package: name -> ``module:Class``.
BUILTIN = {
    'fake': 'tensegrity_daq.fake_backend:FakeBackend',
    'nidaqmx': 'tensegrity_daq.nidaqmx_backend:NidaqmxBackend',
}
#: The entry-point group through which other packages add backends.
ENTRY_POINT_GROUP = 'tensegrity_daq.backends'


def available_backends() -> dict[str, str]:
    """Every known backend: name -> ``module:Class`` (entry points after the built-ins)."""
    table = dict(BUILTIN)
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        table.setdefault(ep.name, ep.value)
    return table


def _load(target: str) -> type[DaqBackend]:
    module_name, _, class_name = target.partition(':')
    cls = getattr(importlib.import_module(module_name), class_name)
    if not (isinstance(cls, type) and issubclass(cls, DaqBackend)):
        raise ValueError(f'{target} is not a DaqBackend')
    return cls


def open_backend(name: str, num_muscles: int, config: Mapping[str, Any]) -> DaqBackend:
    """Open the backend called ``name`` for ``num_muscles`` muscles with ``config``.

    Raises
    ------
    ValueError
        If no backend has that name.
    tensegrity_daq.backend.BackendError
        If the backend cannot be opened (a missing driver, a bad board file).
    """
    table = available_backends()
    if name not in table:
        raise ValueError(f'unknown DAQ backend {name!r}: choose one of {sorted(table)}')
    return _load(table[name]).from_config(num_muscles, config)
