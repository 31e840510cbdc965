"""``tensegrity-workspace STRUCTURE``: map the top plate's reachable poses.

Writes a CSV (one reachable pose per row; mm, degrees, bar, N and N/mm, as its header
says) and, with ``--plot``, a figure of the reachable region in the two lateral directions
and the twist about the structure's up axis (the rig's x, z and y); prints the extents.
``--samples N`` draws N pressure sets instead of the levels^a grid (for many muscles). SI inside
(:mod:`tensegrity_pneumatics.workspace`); the units shown are converted at this edge.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import POSE_NAMES, ActuatedStatics
from tensegrity_pneumatics.workspace import WorkspaceMap, map_workspace
from tensegrity_tools.cli_args import check_output

__all__ = ['main', 'write_csv', 'plot_workspace']

MM, BAR = 1e3, 1e-5


def _user(name: str, value: np.ndarray) -> np.ndarray:
    """A pose coordinate in mm (positions) or degrees (rotations)."""
    return value * MM if name in ('x', 'y', 'z') else np.degrees(value)


def write_csv(w: WorkspaceMap, path: Path) -> None:
    """One row per reachable pose: x..z [mm], rx..rz [deg], then per muscle displacement
    [mm], gauge pressure [bar], force [N]; the plate's stiffness along x, y, z [N/mm].
    """
    a = w.pressures.shape[1]
    header = [f'{n}_{"mm" if n in "xyz" else "deg"}' for n in POSE_NAMES]
    header += [f'd{j}_mm' for j in range(a)] + [f'p{j}_bar' for j in range(a)]
    header += [f'f{j}_N' for j in range(a)] + ['kx_N_per_mm', 'ky_N_per_mm', 'kz_N_per_mm']
    with open(path, 'w', newline='') as fh:
        out = csv.writer(fh)
        out.writerow(header)
        for i in range(len(w.poses)):
            pose = [_user(n, w.poses[i, k]) for k, n in enumerate(POSE_NAMES)]
            row = pose + list(w.displacements[i] * MM) + list(w.pressures[i] * BAR)
            row += list(w.forces[i]) + list(w.stiffness[i] / MM)
            out.writerow([f'{v:.6g}' for v in row])


def plot_workspace(w: WorkspaceMap, title: str, up: int = 1):
    """Figure: the reachable top-plate poses in the two lateral directions (across the
    structure's ``up`` axis, 0-2: the rig's y) and each against the twist about ``up``.
    """
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    h1, h2 = sorted(k for k in range(3) if k != up)
    n1, n2, axis = 'xyz'[h1], 'xyz'[h2], 'xyz'[up]
    x, z = w.poses[:, h1] * MM, w.poses[:, h2] * MM
    twist = np.degrees(w.poses[:, 3 + up])
    lateral = np.hypot(*w.stiffness[:, [h1, h2]].T) / MM / np.sqrt(2)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.4))
    sc = axes[0].scatter(x, z, c=twist, s=4, cmap='coolwarm')
    fig.colorbar(sc, ax=axes[0], label=f'twist about {axis} [deg]')
    axes[0].set(xlabel=f'{n1} [mm]', ylabel=f'{n2} [mm]', title='lateral (colour: twist)')
    axes[0].set_aspect('equal')
    for ax, coord, name in ((axes[1], x, f'{n1} [mm]'), (axes[2], z, f'{n2} [mm]')):
        sc = ax.scatter(coord, twist, c=lateral, s=4, cmap='viridis')
        ax.set(xlabel=name, ylabel=f'twist about {axis} [deg]')
    fig.colorbar(sc, ax=axes[2], label='lateral plate stiffness [N/mm]')
    axes[1].set_title(f'lateral {n1} and twist (colour: stiffness)')
    axes[2].set_title(f'lateral {n2} and twist')
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog='tensegrity-workspace',
        description='Map the top plate\'s reachable poses (forward kinematics on a grid of '
        'muscle pressures, within the stroke and force limits).',
    )
    p.add_argument('structure', help='structure file (e.g. rig.yaml; packaged ones by name)')
    p.add_argument('--levels', type=int, default=7, help='pressures per muscle (default 7)')
    p.add_argument('--low', type=float, default=1.0, help='lowest gauge pressure [bar] (1)')
    p.add_argument(
        '--samples',
        type=int,
        help='draw this many pressure sets instead of the grid (many muscles: the grid has '
        'levels^a points)',
    )
    p.add_argument('--seed', type=int, default=0, help='of --samples (default 0)')
    p.add_argument('--out', type=Path, default=Path('workspace.csv'), help='the CSV written')
    p.add_argument('--plot', type=Path, help='also write this figure (PNG)')
    p.add_argument('--json', action='store_true', help='print the summary as JSON')
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        check_output(args.out, '--out')  # before the minutes of the map
        check_output(args.plot, '--plot')
        structure = Structure.load(resolve_structure(args.structure))
        statics = ActuatedStatics.from_structure(structure)
        start = time.perf_counter()
        w = map_workspace(
            statics,
            args.levels,
            args.low / BAR,
            progress=_progress(),
            samples=args.samples,
            seed=args.seed,
        )
    except (OSError, ValueError) as exc:
        print(f'tensegrity-workspace: {exc}', file=sys.stderr)
        return 2
    seconds = time.perf_counter() - start
    write_csv(w, args.out)
    if args.plot:
        title = f'{structure.name}: {len(w.poses)} reachable poses'
        fig = plot_workspace(w, title, structure.up_axis())
        fig.savefig(args.plot, dpi=120)
    summary = {
        'structure': structure.name,
        'reachable': len(w.poses),
        'tried': w.tried,
        'no_equilibrium': w.failed,
        'seconds': round(seconds, 2),
        'extents': {
            f'{n}_{"mm" if n in "xyz" else "deg"}': [
                round(float(_user(n, np.array(v))), 3) for v in ab
            ]
            for n, ab in w.extents.items()
        },
        'csv': str(args.out),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        tried = 'samples' if args.samples else 'grid points'
        print(f'{summary["reachable"]} of {w.tried} {tried} reachable ({seconds:.1f} s)')
        for name, (lo, hi) in summary['extents'].items():
            print(f'  {name:7s} {lo:9.2f} .. {hi:9.2f}')
        print(f'wrote {args.out}' + (f' and {args.plot}' if args.plot else ''))
    return 0


def _progress():
    """Tqdm on a terminal, else nothing."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return lambda it, total: tqdm(it, total=total, unit='pose', leave=False)


if __name__ == '__main__':
    raise SystemExit(main())
