"""``tensegrity-formfind``: form-find a structure file and report, save or draw the result.

    tensegrity-formfind thesis_example.yaml \\
        --actuate A1C2=-14.8 --actuate B1C2=-14.8 --actuate C1A2=20.2 --actuate C1B2=20.2 \\
        --plot bend.png --out bend.yaml

``--actuate MEMBER=PERCENT`` changes a rest length by PERCENT % (negative: contract);
``--load NODE=FX,FY,FZ`` adds a force [N]; ``--hold A0,B0,C0`` reports the positions with
those nodes where the file has them (a structure without supports is solved in the frame
of an automatic support, which the output's ``frame`` names). Output lengths in m, forces
in N. Exit codes: 0 converged, 1 not converged, 2 bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import yaml

from tensegrity_formfind.frames import hold
from tensegrity_formfind.report import result_summary
from tensegrity_formfind.solver import form_find
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import packaged_structures, resolve_structure
from tensegrity_tools.cli_args import check_output


def _pairs(items: Sequence[str], what: str) -> dict[str, str]:
    out = {}
    for item in items or []:
        if '=' not in item:
            raise ValueError(f'{what} {item!r}: expected NAME=VALUE')
        key, value = item.split('=', 1)
        out[key.strip()] = value.strip()
    return out


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog='tensegrity-formfind',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        'file',
        help='structure YAML (tensegrity_formfind format): a path, or the '
        'name of a packaged one (' + ', '.join(packaged_structures()) + ')',
    )
    p.add_argument('--actuate', action='append', metavar='MEMBER=PERCENT')
    p.add_argument('--load', action='append', metavar='NODE=FX,FY,FZ')
    p.add_argument('--pin-jointed', action='store_true', help='3 DOF per node (no rotation)')
    p.add_argument('--tolerance', type=float, help='RMS residual force [N]')
    p.add_argument('--max-iterations', type=int, default=200)
    p.add_argument('--json', action='store_true', help='print JSON instead of YAML')
    p.add_argument('--out', type=Path, help='write the result (YAML) here')
    p.add_argument('--plot', type=Path, help='write a picture (PNG) here')
    p.add_argument(
        '--hold',
        metavar='NODES',
        help='comma-separated nodes (at least 3) to report the positions with held where '
        'the file has them (a rigid motion: forces are unchanged)',
    )
    p.add_argument('--no-progress', action='store_true')
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        s = Structure.load(resolve_structure(args.file))
        changes = {k: float(v) / 100.0 for k, v in _pairs(args.actuate, '--actuate').items()}
        loads = {
            k: [float(x) for x in v.split(',')] for k, v in _pairs(args.load, '--load').items()
        }
        s = s.with_rest_length_changes(changes).with_loads(loads)
        held = [n.strip() for n in args.hold.split(',')] if args.hold else []
        for n in held:
            s.node_index(n)
        check_output(args.out, '--out')
        check_output(args.plot, '--plot')
    except (ValueError, FileNotFoundError) as exc:
        print(f'tensegrity-formfind: {exc}', file=sys.stderr)
        return 2
    bar = None
    if not args.no_progress and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=args.max_iterations, desc='form-finding', unit='it', leave=False)

    def progress(i, rms):
        if bar is not None:
            bar.update(1)
            bar.set_postfix(residual=f'{rms:.2e} N')

    try:
        result = form_find(
            s,
            finite=not args.pin_jointed,
            tolerance=args.tolerance,
            max_iterations=args.max_iterations,
            progress=progress,
        )
        frame = None
        if held:
            result = hold(result, held)
            frame = f'{", ".join(held)} held where the file has them'
    except ValueError as exc:
        print(f'tensegrity-formfind: {exc}', file=sys.stderr)
        return 2
    finally:
        if bar is not None:
            bar.close()
    summary = result_summary(result, frame)
    text = json.dumps(summary, indent=2) if args.json else yaml.safe_dump(summary, sort_keys=False)
    if args.out:
        args.out.write_text(yaml.safe_dump(summary, sort_keys=False))
    if args.plot:
        import matplotlib

        matplotlib.use('Agg')
        fig = result.plot()
        fig.savefig(args.plot, dpi=110)
    try:
        print(text)
    except BrokenPipeError:  # e.g. piped into head
        pass
    return 0 if result.converged else 1


if __name__ == '__main__':
    sys.exit(main())
