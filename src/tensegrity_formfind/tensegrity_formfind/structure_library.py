"""Where structure files are found: the packaged library and a search path.

The structures that ship with the toolkit (the rig, its one- and three-cell variants, the
thesis example, prisms, ...) are package data of ``tensegrity_formfind``
(``tensegrity_formfind/structures/*.yaml``), found with :mod:`importlib.resources`, so
they are there from any working directory and any install (``colcon build`` with or
without ``--symlink-install``, ``pip install``).

A structure is named by a path. :func:`resolve_structure` tries, in order:

1. the path itself, if absolute;
2. relative to the working directory (the CLIs; not the ``form_find`` service, whose
   working directory is not the caller's);
3. each directory of ``$TENSEGRITY_STRUCTURE_PATH`` (``:``-separated, like ``PATH``);
4. the packaged library (``rig.yaml``, ``structures/rig.yaml`` and the old
   ``config/structures/rig.yaml`` all name the packaged rig).

A path that none of them holds raises :class:`FileNotFoundError` naming every place tried.
"""

from __future__ import annotations

import os
from importlib.resources import files
from pathlib import Path

__all__ = ['STRUCTURES_DIR', 'SEARCH_PATH_VARIABLE', 'resolve_structure', 'packaged_structures']

#: The packaged structure files.
STRUCTURES_DIR = Path(str(files('tensegrity_formfind') / 'structures'))
#: Environment variable of extra directories to search (``:``-separated).
SEARCH_PATH_VARIABLE = 'TENSEGRITY_STRUCTURE_PATH'
#: Leading directories that name the packaged library when a path is not found elsewhere.
_LIBRARY_PREFIXES = (('config', 'structures'), ('structures',))


def packaged_structures() -> list[str]:
    """File names of the packaged structures."""
    return sorted(p.name for p in STRUCTURES_DIR.glob('*.yaml'))


def _library_candidates(path: Path) -> list[Path]:
    parts = path.parts
    out = [STRUCTURES_DIR / path]
    for prefix in _LIBRARY_PREFIXES:
        if parts[: len(prefix)] == prefix and len(parts) > len(prefix):
            out.append(STRUCTURES_DIR.joinpath(*parts[len(prefix) :]))
    return out


def resolve_structure(path: str | os.PathLike, *, from_cwd: bool = True) -> Path:
    """The structure file that ``path`` names (see the module docstring for the order).

    Parameters
    ----------
    path : str or path-like
        Absolute, or relative to the working directory, a search-path directory or the
        packaged library.
    from_cwd : bool
        Whether to try the working directory (False for a service answering a caller).

    Raises
    ------
    FileNotFoundError
        If no candidate is a file; the message lists every candidate tried.

    Examples
    --------
    >>> resolve_structure('rig.yaml').name
    'rig.yaml'
    """
    p = Path(path)
    if p.is_absolute():
        candidates = [p]
    else:
        candidates = [Path.cwd() / p] if from_cwd else []
        extra = [d for d in os.environ.get(SEARCH_PATH_VARIABLE, '').split(os.pathsep) if d]
        candidates += [Path(d) / p for d in extra]
        candidates += _library_candidates(p)
    for c in candidates:
        if c.is_file():
            return c
    tried = ', '.join(str(c) for c in candidates)
    raise FileNotFoundError(f'structure file {str(path)!r} not found; tried: {tried}')
