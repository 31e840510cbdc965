"""What every command-line tool checks of its arguments before it does any work.

Exit codes, the same in every CLI: 0 done, 1 a failure of the work itself (not
converged, a scenario that left the model's range), 2 bad input (an argument, a file);
a bad input is one line on stderr, never a traceback.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ['EXIT_OK', 'EXIT_FAILED', 'EXIT_BAD_INPUT', 'check_output']

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


def check_output(path: Path | None, option: str) -> None:
    """ValueError unless the file ``path`` can be written (its folder exists): checked
    first, so that a long computation is not lost to a typo in ``--out``.
    """
    if path is None:
        return
    folder = Path(path).parent
    if not folder.is_dir():
        raise ValueError(f'{option} {path}: the folder {folder} does not exist')
    if Path(path).is_dir():
        raise ValueError(f'{option} {path}: is a folder, not a file')
