"""Kinematics of the rig: how fast, and how well the controller reaches IK poses.

    python bench/kinematics.py [--poses 20]

Prints the time of forward kinematics from the neutral shape and warm-started along a
path (baseline: the same path cold, in this process), of the Jacobian and of inverse
kinematics; then, for ``--poses`` reachable poses (x, z, twist about y at their mean
force), the closed loop offline (dead-band controller on the plant, B = 0.3 mm, 8 s):
the top plate's worst and mean error with the thesis's P and with kinematic P.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from tensegrity_control.analysis.kinematic_transforms import kinematic_transforms
from tensegrity_control.demand.pose_demand import pose_demand
from tensegrity_control.law.transforms import rig_transforms
from tensegrity_control.offline.scenario import run_pose_demand
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.plant import Plant

NAN = np.nan


def _timed(fn, repeat):
    t0 = time.perf_counter()
    for _ in range(repeat):
        out = fn()
    return (time.perf_counter() - t0) / repeat, out


def speed(statics: ActuatedStatics) -> None:
    p = np.array([3.2e5, 3.55e5, 4.1e5, 4.7e5])
    cold, eq = _timed(lambda: statics.forward(p), 20)
    path = [p + k * np.array([2e3, -1e3, 1.5e3, -2e3]) for k in range(50)]
    t0 = time.perf_counter()
    prev = eq
    for q in path:
        prev = statics.forward(q, start=prev)
    warm = (time.perf_counter() - t0) / len(path)
    t0 = time.perf_counter()
    for q in path:
        statics.forward(q)
    path_cold = (time.perf_counter() - t0) / len(path)
    jac, _ = _timed(lambda: statics.jacobian(eq), 20)
    want = np.array([eq.pose[0], NAN, eq.pose[2], NAN, eq.pose[4], NAN])
    ik, r = _timed(lambda: statics.inverse(want, mean_force=eq.muscle_forces.mean()), 5)
    print(f'forward from neutral   {cold * 1e3:7.2f} ms ({eq.iterations} Newton iterations)')
    print(
        f'forward along a path   {warm * 1e3:7.2f} ms warm vs {path_cold * 1e3:.2f} ms cold '
        f'(ratio {path_cold / warm:.2f})'
    )
    print(f'jacobian               {jac * 1e3:7.2f} ms')
    print(f'inverse (x, z, ry, F)  {ik * 1e3:7.2f} ms ({r.message})')


def closed_loop(statics: ActuatedStatics, poses: int) -> None:
    kt, _ = kinematic_transforms(statics)
    for name, transforms in (('thesis P', rig_transforms()), ('kinematic P', kt)):
        rng = np.random.default_rng(5)
        err = []
        for _ in range(poses):
            eq = statics.forward(rng.uniform(3e5, 5e5, 4))
            want = np.array([eq.pose[0], NAN, eq.pose[2], NAN, eq.pose[4], NAN])
            d = pose_demand(statics, want, eq.muscle_forces.mean(), transforms)
            _, pose = run_pose_demand(statics, d, transforms)
            e = pose - want
            err.append([np.abs(e[[0, 2]]).max() * 1e3, np.degrees(abs(e[4]))])
        worst, mean = np.max(err, axis=0), np.mean(err, axis=0)
        print(
            f'{name:12s} {poses} poses: worst {worst[0]:.2f} mm / {worst[1]:.3f} deg, '
            f'mean {mean[0]:.2f} mm / {mean[1]:.3f} deg'
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--poses', type=int, default=20)
    args = ap.parse_args()
    statics = ActuatedStatics(Plant(Structure.load(resolve_structure('rig.yaml'))))
    speed(statics)
    closed_loop(statics, args.poses)


if __name__ == '__main__':
    main()
