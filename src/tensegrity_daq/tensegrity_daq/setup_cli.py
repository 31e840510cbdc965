"""``tensegrity-daq-setup``: find the NI board, check the board file, set safe power-up states.

::

    tensegrity-daq-setup --list-devices
    tensegrity-daq-setup --check config/daq_board.yaml
    tensegrity-daq-setup --power-up-low config/daq_board.yaml

``--power-up-low`` stores, in the device, a low power-up state for every valve line (and
the heartbeat line): after a power cycle or a device reset, before any software runs, the
valves stay closed. It is done once per board (docs/how-to/rig-bringup.md). Exit codes: 0 done,
1 a driver error, 2 a board file that is malformed or does not match the device.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

from tensegrity_daq.backend import BackendError
from tensegrity_daq.nidaqmx_backend import NidaqmxBackend, list_devices
from tensegrity_tools.parameter_files import load_yaml


def _backend(board_file: str, muscles: int) -> NidaqmxBackend:
    board = load_yaml(Path(board_file).read_text()) or {}
    if not isinstance(board, dict):
        raise ValueError(f'{board_file}: not a mapping of board settings')
    return NidaqmxBackend(muscles, board)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog='tensegrity-daq-setup', description=__doc__.split('\n')[0]
    )
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument('--list-devices', action='store_true', help='devices the driver sees')
    group.add_argument('--check', metavar='BOARD', help='check a board file against the device')
    group.add_argument(
        '--power-up-low', metavar='BOARD', help='store low power-up states for its DO lines'
    )
    parser.add_argument('--muscles', type=int, default=4, help='number of muscles (default 4)')
    args = parser.parse_args(argv)
    try:
        if args.list_devices:
            print('\n'.join(list_devices()))
            return 0
        backend = _backend(args.check or args.power_up_low, args.muscles)
        if args.check:
            backend.check_device()
            print(f'{args.check}: matches {backend.cfg.device}')
        else:
            lines = backend.store_power_up_low()
            print(f'{backend.cfg.device}: power-up state low on {", ".join(lines)}')
        return 0
    except (OSError, ValueError, yaml.YAMLError) as exc:
        print(f'tensegrity-daq-setup: {exc}', file=sys.stderr)
        return 2
    except BackendError as exc:
        print(f'tensegrity-daq-setup: {exc}', file=sys.stderr)
        return 2 if str(exc).startswith('board file') else 1


if __name__ == '__main__':
    raise SystemExit(main())
