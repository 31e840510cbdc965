"""Why the plant compiles its own copies of three physics formulas.

The plant's step (``tensegrity_pneumatics.plant``) evaluates the valve flow (6.11)-(6.13),
the muscle volume (6.14)-(6.15) and the supply-line inflow (6.19) with its slope inside a
numba-compiled loop, about 5 000 sub-steps per simulated second, each with one valve flow
and one volume per muscle and two to three inflow evaluations. This bench times one
evaluation of each as the physics module's numpy function (the reference, called from
Python as an uncompiled step would) and as the plant's compiled kernel (called from a
compiled loop), in the same run, and prints the ratio and the time each would cost per
simulated second of the 4-muscle rig.

The kernels are written out in ``plant.py`` rather than called across modules because
numba's on-disk cache only watches the file of the function it compiles: a compiled step
that called a kernel in ``valve_flow.py`` would keep the old formula after an edit there.
``tests/unit/test_plant.py`` pins each kernel to its module (relative 1e-12).

    python bench/plant_kernels.py [--evaluations 200000]
"""

import argparse
import time

import numba
import numpy as np

from tensegrity_pneumatics.muscle import volume, volume_derivative
from tensegrity_pneumatics.parameters import load_parameters
from tensegrity_pneumatics.plant import _line_inflow_and_slope, _muscle_volume, _valve_flow
from tensegrity_pneumatics.supply_line import line_area, supply_inflow
from tensegrity_pneumatics.valve_flow import mass_flow

#: Evaluations of each formula per simulated second of the rig at dt = 0.2 ms: per sub-step
#: a valve flow and a volume per muscle (4) and about 2.5 inflow evaluations (Newton).
PER_SECOND = {'valve flow': 4 * 5000, 'muscle volume': 4 * 5000, 'line inflow': 2.5 * 5000}


@numba.njit(cache=True)
def _compiled_loop(which, xs, area, cd, cm, ck, pcr, k, T, b1, b0, ps, rst, res):
    total = 0.0
    for x in xs:
        if which == 0:
            total += _valve_flow(x, 1.01325e5, area, cd, cm, ck, pcr, k, T)
        elif which == 1:
            total += _muscle_volume(x, b1, b0)[0]
        else:
            total += _line_inflow_and_slope(ps, x, area, rst, res)[0]
    return total


def _per_call(fn, xs) -> float:
    t0 = time.perf_counter()
    for x in xs:
        fn(x)
    return (time.perf_counter() - t0) / len(xs)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--evaluations', type=int, default=200_000)
    n = ap.parse_args().evaluations
    p = load_parameters()
    v, m, line = p.valve, p.muscle, p.supply_line
    rng = np.random.default_rng(0)
    pressures = rng.uniform(1.5e5, 6.9e5, n)
    lengths = rng.uniform(0.20, 0.29, n)
    res = line.loss_scale * 4 * line.friction_factor * line.length / line.diameter
    args = (
        v.supply_area, v.discharge_coefficient, v.mass_flow_parameter, v.mass_flow_ratio,
        v.critical_pressure_ratio, p.heat_capacity_ratio, p.temperature,
        m.volume_slope, m.volume_intercept, p.supply_pressure,
        p.gas_constant * p.temperature, res,
    )  # fmt: skip
    cases = [
        ('valve flow', pressures, lambda x: mass_flow(x, 1.01325e5, v.supply_area, p)),
        ('muscle volume', lengths, lambda x: (volume(x, m), volume_derivative(x, m))),
        ('line inflow', pressures, lambda x: supply_inflow(x, p)),
    ]
    print(f'{n} evaluations each; per evaluation, module (numpy) against compiled kernel:')
    for which, (name, xs, reference) in enumerate(cases):
        area = line_area(p) if name == 'line inflow' else v.supply_area
        _compiled_loop(which, xs[:10], area, *args[1:])  # compile
        t0 = time.perf_counter()
        _compiled_loop(which, xs, area, *args[1:])
        compiled = (time.perf_counter() - t0) / n
        module = _per_call(reference, xs[: max(n // 20, 1)])
        print(
            f'  {name}: {module * 1e6:.2f} us against {compiled * 1e9:.1f} ns '
            f'({module / compiled:.0f}x); per simulated second of the rig '
            f'{module * PER_SECOND[name] * 1e3:.0f} ms against '
            f'{compiled * PER_SECOND[name] * 1e3:.2f} ms'
        )


if __name__ == '__main__':
    main()
