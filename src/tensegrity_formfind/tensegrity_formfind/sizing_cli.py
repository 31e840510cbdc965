"""``tensegrity-size``: strut and cable sizing of thesis 3.6 (SI inputs; mm in the output).

tensegrity-size strut --compression 3562 --length 0.2278          # Table 3.3
tensegrity-size tube --mass 0.2 --length 0.2 --material aluminium  # 3.6.1
tensegrity-size cable --tension 3090.6
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from tensegrity_formfind.sizing import (
    ALUMINIUM,
    CARBON_FIBRE,
    cable_diameter,
    optimum_strut,
    optimum_tube_fixed_area,
)

MATERIALS = {'carbon': CARBON_FIBRE, 'aluminium': ALUMINIUM}


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-size',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest='what', required=True)
    s = sub.add_parser('strut', help='lightest tube for a compression')
    s.add_argument('--compression', type=float, required=True, help='[N]')
    s.add_argument('--length', type=float, required=True, help='[m]')
    t = sub.add_parser('tube', help='best tube of a given mass')
    t.add_argument('--mass', type=float, required=True, help='[kg]')
    t.add_argument('--length', type=float, required=True, help='[m]')
    c = sub.add_parser('cable', help='cable diameter for a tension')
    c.add_argument('--tension', type=float, required=True, help='[N]')
    for q in (s, t, c):
        q.add_argument('--material', choices=sorted(MATERIALS), default='carbon')
        q.add_argument('--json', action='store_true')
    args = p.parse_args(argv)
    m = MATERIALS[args.material]
    try:
        if args.what == 'strut':
            r = optimum_strut(args.compression, args.length, m)
            out = {
                'diameter_mm': r.diameter * 1e3,
                'thickness_mm': r.thickness * 1e3,
                'load_N': r.load,
            }
        elif args.what == 'tube':
            r = optimum_tube_fixed_area(args.mass / (m.density * args.length), args.length, m)
            out = {
                'diameter_mm': r.diameter * 1e3,
                'thickness_mm': r.thickness * 1e3,
                'load_N': r.load,
            }
        else:
            out = {'diameter_mm': cable_diameter(args.tension, m) * 1e3}
    except ValueError as exc:
        print(f'tensegrity-size: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(out) if args.json else '\n'.join(f'{k:14s} {v:.4g}' for k, v in out.items()))
    return 0


if __name__ == '__main__':
    sys.exit(main())
