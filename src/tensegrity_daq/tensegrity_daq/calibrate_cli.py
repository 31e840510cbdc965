"""``tensegrity-daq-calibrate``: record the zero offsets and write the calibration YAML.

With the rig at its neutral (mid-stroke) position and all valves closed, averages the
draw-wire voltages over ``--samples`` samples and sets each muscle's displacement zero
there; ``--pressure-zero`` also zeroes the pressure channels (only with the muscles vented
to the atmosphere). Gains are Table 5.5's unless a starting calibration is given.

    tensegrity-daq-calibrate --backend nidaqmx --board-file config/daq_board.yaml \\
        --out config/daq_calibration.yaml
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

import numpy as np
import yaml

from tensegrity_daq.backend import BackendError
from tensegrity_daq.backends import open_backend
from tensegrity_tools.parameter_files import load_yaml
from tensegrity_tools.rig.sensor_calibration import Calibration


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-daq-calibrate',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('--backend', default='nidaqmx', choices=['nidaqmx', 'fake'])
    p.add_argument('--board-file', type=Path)
    p.add_argument('--fake-state-file', default='')
    p.add_argument('--start', type=Path, help='starting calibration (gains); default Table 5.5')
    p.add_argument('--muscles', type=int, default=4)
    p.add_argument('--samples', type=int, default=200)
    p.add_argument('--rate', type=float, default=100.0)
    p.add_argument('--pressure-zero', action='store_true')
    p.add_argument('--out', type=Path, required=True)
    args = p.parse_args(argv)
    try:
        cal = Calibration.load(args.start) if args.start else Calibration.nominal(args.muscles)
        board = load_yaml(args.board_file.read_text()) if args.board_file else {}
        board = dict(board or {}, fake_state_file=args.fake_state_file)
        backend = open_backend(args.backend, cal.num_muscles, board)
        a = cal.num_muscles
        backend.start(args.rate)
        try:
            backend.write(np.zeros(a, bool), np.zeros(a, bool))
            samples = np.array([backend.read(1.0)[0] for _ in range(args.samples)])
        finally:
            backend.close()
        mean = samples.mean(axis=0)
        cal = cal.with_zero(mean[a:])
        if args.pressure_zero:
            cal = Calibration(
                cal.pressure_gain,
                -cal.pressure_gain * mean[:a],
                cal.displacement_gain,
                cal.displacement_offset,
                cal.valid_voltage,
            )
    except (ValueError, BackendError, OSError) as exc:
        print(f'tensegrity-daq-calibrate: {exc}', file=sys.stderr)
        return 2
    data = cal.to_dict()
    data['recorded'] = {
        'samples': args.samples,
        'mean_voltages': [float(v) for v in mean],
        'std_voltages': [float(v) for v in samples.std(axis=0)],
    }
    args.out.write_text(
        '# Rig calibration written by tensegrity-daq-calibrate (SI: Pa/V, m/V).\n'
        + yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    )
    print(f'wrote {args.out}: wire zeros at {np.round(mean[a:], 4).tolist()} V')
    return 0


if __name__ == '__main__':
    sys.exit(main())
