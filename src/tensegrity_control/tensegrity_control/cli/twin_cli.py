"""``tensegrity-twin BAG``: replay a recorded run through the plant model, score it, fit it.

    tensegrity-twin runs/my_bag --out runs/my_bag_twin
    tensegrity-twin runs/my_bag --fit supply_area muscle_damping zero_offsets --out DIR
    tensegrity-scenario square10-b04 --params DIR/fitted.yaml     # the fitted model

Reads ``muscle/sensors`` and ``valve/state`` (what the DAQ or the plant applied each
sample) and ``muscle/forces`` from the bag, replays the applied commands through the plant
from the state the first sample implies (:mod:`tensegrity_control.offline.twin`), prints per
channel RMS and max errors (pressure in bar, displacement in mm, force in N, the DOFs in
mm) as JSON and draws ``twin.png`` (recorded against predicted). ``--fit`` identifies the
named parameters by bounded least squares, prints each with its standard error and the
RMS before and after, and writes ``fitted.yaml`` (a plant parameter file).
Exit codes: 0 done, 2 a bag or argument that cannot be used.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_control.offline.twin import (
    FIT_PARAMETERS,
    Recording,
    fit,
    prediction_errors,
    replay,
)
from tensegrity_tools.bag import BagError, decode_messages, run_name
from tensegrity_tools.fields import time_ns


def recording_from_bag(bag: Path, ns: str = '/tensegrity') -> Recording:
    """The samples that have both their sensors and their applied valve state: per
    sample, the valves of its first write (``held``) and of its last (``applied``) from
    that write's time on (``switch``).
    """
    topics = [f'{ns}/muscle/sensors', f'{ns}/valve/state', f'{ns}/muscle/forces']
    data = decode_messages(bag, topics)
    sensors = {time_ns(m.header.stamp): m for _, m in data[topics[0]]}
    writes: dict[int, list] = {}  # per sample, its writes in order (the sample's, on arrival)
    for _, m in data[topics[1]]:
        writes.setdefault(time_ns(m.header.stamp), []).append(m)
    states = {s: w[-1] for s, w in writes.items()}
    forces = {time_ns(m.header.stamp): m for _, m in data[topics[2]]}
    stamps = sorted(set(sensors) & set(states))
    if len(stamps) < 2:
        raise BagError(f'{bag}: fewer than 2 samples with both {topics[0]} and {topics[1]}')
    with_force = all(s in forces for s in stamps)
    return Recording(
        t=(np.array(stamps) - stamps[0]) * 1e-9,
        pressure=np.array([sensors[s].pressure for s in stamps], dtype=float),
        displacement=np.array([sensors[s].displacement for s in stamps], dtype=float),
        applied=np.array([states[s].applied for s in stamps], dtype=int),
        force=np.array([forces[s].force for s in stamps], dtype=float) if with_force else None,
        switch=np.array([max(time_ns(states[s].write_time) - s, 0) * 1e-9 for s in stamps]),
        held=np.array([writes[s][0].applied for s in stamps], dtype=int),
    )


def _figure(rec: Recording, pred, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from tensegrity_control.offline.run_figures import twin_figure

    fig = twin_figure(rec.t, rec, pred, title)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _controller_P(structure, base):
    """The structure's controller P (its file's, else derived): the DOFs' errors in mm."""
    from tensegrity_control.analysis.kinematic_transforms import structure_transforms
    from tensegrity_pneumatics.kinematics import ActuatedStatics

    return structure_transforms(ActuatedStatics.from_structure(structure, base))[0].P


def _twin(args, rec: Recording, structure, base):
    """The replay (and with ``--fit`` the fit): the report, the prediction to draw, the
    fit's result (None without ``--fit``). ValueError for a bag that does not match the
    structure (its muscle count).
    """
    prediction = replay(rec, structure, base)
    P = _controller_P(structure, base)
    report: dict = {
        'samples': len(rec.t),
        'started_from': 'rest'
        if prediction.from_rest
        else "the first sample's pressures (not at rest: the shape is not in the bag)",
        'errors': prediction_errors(rec, prediction, P),
    }
    result = None
    if args.fit:
        result = fit(rec, structure, args.fit, base)
        report['fit'] = {
            'values': result.values,
            'std': result.std,
            'rms_before': result.rms_before,
            'rms_after': result.rms_after,
        }
        prediction = replay(rec, structure, result.config)
        report['errors_fitted'] = prediction_errors(rec, prediction, P)
    return report, prediction, result


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-twin',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('bag', type=Path)
    p.add_argument('--out', type=Path, help='folder for twin.png and fitted.yaml')
    p.add_argument(
        '--structure',
        default='rig.yaml',
        help="the recorded structure (a path or packaged); its controller's P: the DOFs' errors",
    )
    p.add_argument('--params', type=Path, help='plant parameter file to start from')
    p.add_argument('--fit', nargs='+', choices=sorted(FIT_PARAMETERS), metavar='PARAM')
    p.add_argument('--namespace', default='/tensegrity')
    args = p.parse_args(argv)
    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure
    from tensegrity_pneumatics.plant_config import PlantConfig, plant_config_from_file

    try:
        rec = recording_from_bag(args.bag, args.namespace.rstrip('/'))
        structure = Structure.load(resolve_structure(args.structure))
        base = plant_config_from_file(args.params) if args.params else PlantConfig()
        report, prediction, result = _twin(args, rec, structure, base)
        out = args.out or args.bag.parent / f'{args.bag.name}_twin'
        out.mkdir(parents=True, exist_ok=True)
    except (BagError, OSError, ValueError) as exc:
        print(f'tensegrity-twin: {exc}', file=sys.stderr)
        return 2
    if result is not None:
        from tensegrity_control.offline.twin import write_parameters

        write_parameters(result, out / 'fitted.yaml')
        report['fit']['parameters_file'] = str(out / 'fitted.yaml')
    _figure(rec, prediction, out / 'twin.png', f'twin of {run_name(args.bag)}')
    print(json.dumps(report, indent=2, default=float))
    return 0


if __name__ == '__main__':
    sys.exit(main())
