"""``tensegrity-stability-plots OUT``: the figures of thesis 4.4 and 6.6 into a folder
(:mod:`tensegrity_control.analysis.stability_plots`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from tensegrity_control.analysis import stability_plots
from tensegrity_control.analysis.stability_plots import write_all

__all__ = ['main']


def main(argv: Sequence[str] | None = None) -> int:
    """Command line of ``tensegrity-stability-plots``."""
    p = argparse.ArgumentParser(
        prog='tensegrity-stability-plots',
        description=stability_plots.__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('out', type=Path, help='output folder')
    args = p.parse_args(argv)
    for path in write_all(args.out):
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())
