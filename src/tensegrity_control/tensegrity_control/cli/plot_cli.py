"""``tensegrity-plot BAG [--out DIR] [--title T] [--controller-config YAML]
[--shape T ...] [--animate FPS] [--structure FILE] [--force-scale N]``: figures and
metrics of a recorded run, and the structure's shape during it.

Reads ``/tensegrity/controller/state`` and ``/tensegrity/muscle/sensors`` (and
``muscle/forces``) from an MCAP bag and writes, like the thesis's figures
(:mod:`tensegrity_control.offline.run_figures`, all on the sample stamps' time base):
``response.png`` (demand and response per DOF, the mean force) and ``muscles.png`` (per
muscle, with a legend: force, pressure, contraction from 290 mm), titled with the run's
name (``--title``, default the bag's folder), B and Bf (from ``--controller-config``, the
controller's parameter file) and the force demand; and
``metrics.json`` (:mod:`tensegrity_control.analysis.response_metrics`, as ``tensegrity-scenario``):
per DOF the steady-state error (mean ``|error|`` over the last 20 % of every constant-demand
segment), the force error, a limit-cycle verdict and, for sinusoidal demands, phase lag
and amplitude ratio. A run whose controller/state carries the bands in force (every run
since the adaptive dead band) also gets ``dead_band.png``
(:func:`~tensegrity_control.offline.run_figures.dead_band_figure`: each relay's input
against ``+-B(t)``) and ``dead_band`` in the metrics (the first and last bands, the changes);
without ``--controller-config`` the titles take B and Bf from there.

``--shape T ...`` (times in s from the run's start) also writes ``shape.png``: the whole
structure at those times, solved from the recorded pressures
(:mod:`tensegrity_control.offline.shape_figures`), members coloured by force on one scale
[N] (``--force-scale``, default the largest in the frames), each panel titled with the
largest difference of the solved muscle lengths from the measured ones [mm];
``--animate FPS`` a GIF of the whole run, ``shape.gif``, at FPS frames per second of run
time. ``--structure`` names the structure (default ``rig.yaml``; a packaged name or a
file). A bag of sensors alone (no controller) gives the shape figures only.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from tensegrity_control.analysis.response_metrics import response_metrics
from tensegrity_tools.bag import BagError, BagInfo, decode_messages, read_bag, run_name
from tensegrity_tools.fields import time_ns


def _stamp(m) -> float:
    return time_ns(m.header.stamp) * 1e-9


def _tolerances(path: Path | None) -> tuple[float | None, float | None]:
    """B [m] and Bf [N] from a controller parameter file (``/**: ros__parameters:``)."""
    if path is None:
        return None, None
    import yaml

    params = next(iter((yaml.safe_load(path.read_text()) or {}).values()), {})
    params = params.get('ros__parameters', {}) if isinstance(params, dict) else {}
    return params.get('position_tolerance'), params.get('force_tolerance')


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog='tensegrity-plot',
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument('bag', type=Path)
    p.add_argument('--out', type=Path)
    p.add_argument('--namespace', default='/tensegrity')
    p.add_argument('--title', help="the run's name in the figures (default: the bag folder)")
    p.add_argument(
        '--controller-config',
        type=Path,
        help='controller parameter file: B and Bf for the titles (e.g. config/controller.yaml)',
    )
    p.add_argument(
        '--shape',
        type=float,
        nargs='+',
        metavar='T',
        help="also draw the structure's shape at these times [s from the run's start]",
    )
    p.add_argument(
        '--animate',
        type=float,
        metavar='FPS',
        help="also write the shape through the run as a GIF, FPS frames a second of run time",
    )
    p.add_argument(
        '--structure',
        default='rig.yaml',
        help="the structure (default rig.yaml): its shapes, and its controller's coordinate names",
    )
    p.add_argument('--force-scale', type=float, help="the shapes' colour scale, +- N")
    args = p.parse_args(argv)
    ns = args.namespace.rstrip('/')
    topics = [f'{ns}/controller/state', f'{ns}/muscle/sensors', f'{ns}/muscle/forces']
    shapes = bool(args.shape or args.animate)
    try:
        report = BagInfo(args.bag)
        needed = topics[1] if shapes else topics[0]
        if not any(True for _ in read_bag(args.bag, [needed], report)):
            raise BagError(f'{args.bag}: no {needed} messages')
        tolerances = _tolerances(args.controller_config)
    except (BagError, OSError, ValueError, AttributeError) as exc:
        print(f'tensegrity-plot: {exc}', file=sys.stderr)
        return 2
    data = decode_messages(args.bag, topics)
    states = [m for _, m in data[topics[0]] if not m.holding and len(m.position_demand)]
    sensors = [m for _, m in data[topics[1]]]
    forces = [m for _, m in data[topics[2]]]
    starts = [_stamp(m) for m in (states[:1] + sensors[:1])]
    t0 = min(starts) if starts else 0.0  # the run's start
    out = args.out or args.bag.parent / f'{args.bag.name}_plots'
    name = args.title or run_name(args.bag)
    if shapes:
        try:
            _shape_figures(args, sensors, t0, out, name)
        except (ValueError, OSError) as exc:
            print(f'tensegrity-plot: {exc}', file=sys.stderr)
            return 2
    if len(states) < 10:
        if shapes:
            print(f'no control steps: shape figures only, in {out}', file=sys.stderr)
            return 0
        print('tensegrity-plot: fewer than 10 control steps in the bag', file=sys.stderr)
        return 2
    t = np.array([_stamp(m) for m in states]) - t0
    demand = np.array([m.position_demand for m in states])
    feedback = np.array([m.position_feedback for m in states])
    force = np.array([m.force_feedback[0] for m in states])
    force_demand = np.array([m.force_demand[0] for m in states])
    u = np.array([m.u for m in states])
    names = _coordinate_names(args.structure, demand.shape[1])
    metrics = response_metrics(t, demand, feedback, force, force_demand, u, names=names)
    metrics['samples'] = len(states)
    bands = _bands(states)
    if bands is not None:
        metrics['dead_band'] = _band_metrics(*bands)
        if tolerances == (None, None):
            tolerances = (float(bands[0][0].max()), float(bands[1][0].max()))
    out.mkdir(parents=True, exist_ok=True)
    (out / 'metrics.json').write_text(json.dumps(metrics, indent=2))
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from tensegrity_control.offline.run_figures import (
        dead_band_figure,
        muscles_figure,
        response_figure,
        run_title,
    )

    title = run_title(name, *tolerances, float(np.median(force_demand)))
    response_figure(t, demand, feedback, force, force_demand, title, names).savefig(
        out / 'response.png', dpi=100
    )
    if bands is not None:
        dead_band_figure(
            t,
            np.array([m.actuator_position_error for m in states]),
            bands[0],
            np.array([m.actuator_force_error for m in states]),
            bands[1],
            title,
        ).savefig(out / 'dead_band.png', dpi=100)
    if sensors and forces:
        muscles_figure(
            np.array([_stamp(m) for m in sensors]) - t0,
            np.array([m.force for m in forces]),
            np.array([m.pressure for m in sensors]),
            np.array([m.displacement for m in sensors]),
            title,
            t_force=np.array([_stamp(m) for m in forces]) - t0,
        ).savefig(out / 'muscles.png', dpi=100)
    plt.close('all')
    print(json.dumps(metrics, indent=2))
    print(f'plots and metrics in {out}', file=sys.stderr)
    return 0


def _coordinate_names(structure: str, d: int) -> tuple[str, ...]:
    """The run's DOF names: its structure's controller's, if it has d (else dof0...)."""
    from tensegrity_control.analysis.kinematic_transforms import controller_names
    from tensegrity_control.analysis.response_metrics import dof_names

    try:
        names = controller_names(structure)
    except (ValueError, OSError):
        return dof_names(d)
    return names if len(names) == d else dof_names(d)


def _bands(states) -> tuple[np.ndarray, np.ndarray] | None:
    """The bands in force per step (n, a) [m], [N], if every state carries them."""
    if not all(len(m.position_tolerance) and len(m.force_tolerance) for m in states):
        return None  # (a bag recorded before the field existed)
    B = np.array([m.position_tolerance for m in states])
    Bf = np.array([m.force_tolerance for m in states])
    return B, Bf


def _band_metrics(B: np.ndarray, Bf: np.ndarray) -> dict:
    """The first and last bands [mm], [N] and how often any changed."""
    return {
        'first_mm': (B[0] * 1e3).round(4).tolist(),
        'last_mm': (B[-1] * 1e3).round(4).tolist(),
        'first_force_N': Bf[0].round(3).tolist(),
        'last_force_N': Bf[-1].round(3).tolist(),
        'changes': int(np.count_nonzero(np.any(np.diff(np.hstack([B, Bf]), axis=0) != 0, axis=1))),
    }


def _shape_figures(args, sensors, t0: float, out: Path, name: str) -> None:
    """``shape.png`` at ``args.shape`` and ``shape.gif`` at ``args.animate`` frames a second."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from tensegrity_control.offline.shape_figures import (
        SensorRecord,
        frame_times,
        shape_figure,
        shapes_at,
        up_axis,
        write_animation,
    )
    from tensegrity_formfind.structure import Structure
    from tensegrity_formfind.structure_library import resolve_structure
    from tensegrity_pneumatics.kinematics import ActuatedStatics
    from tensegrity_pneumatics.shape import ShapeTracker

    if not sensors:
        raise ValueError('no sensor samples in the bag: no shape to solve')
    structure = Structure.load(resolve_structure(args.structure))
    statics = ActuatedStatics.from_structure(structure)
    tracker = ShapeTracker(statics)
    up = up_axis(statics.model.gravity)
    record = SensorRecord(
        [_stamp(m) - t0 for m in sensors],
        [m.pressure for m in sensors],
        [m.displacement for m in sensors],
    )
    out.mkdir(parents=True, exist_ok=True)
    if args.shape:
        samples = shapes_at(tracker, record, args.shape)
        fig = shape_figure(structure, samples, name, args.force_scale, up)
        fig.savefig(out / 'shape.png', dpi=100)
        plt.close(fig)
        for s in samples:
            print(
                f't = {s.stamp:.3f} s: largest muscle length mismatch '
                f'{s.largest_mismatch * 1e3:.3f} mm',
                file=sys.stderr,
            )
    if args.animate:
        tracker.reset()
        samples = shapes_at(tracker, record, frame_times(record, args.animate))
        gif = out / 'shape.gif'
        write_animation(structure, samples, gif, args.animate, name, args.force_scale, up)


if __name__ == '__main__':
    sys.exit(main())
