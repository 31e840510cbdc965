"""The limits of a move (tensegrity_control.planning.move_bounds) against brute force over
the arrival box and against closed-loop runs on the full plant, which no run may beat."""

import numpy as np
import pytest

from tensegrity_control.offline.scenario import controller_of
from tensegrity_control.planning.move_bounds import held_states, move_bounds
from tensegrity_control.planning.move_study import MOVES, study_move
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure
from tensegrity_pneumatics.air_bounds import least_air, quickest_move
from tensegrity_pneumatics.kinematics import ActuatedStatics
from tensegrity_pneumatics.plant import Plant

B, BF = 0.4e-3, 3.0


@pytest.fixture(scope='module')
def rig():
    plant = Plant(Structure.load(resolve_structure('rig.yaml')))
    transforms, _ = controller_of(plant)
    return ActuatedStatics(plant), transforms, plant.cfg.pneumatics


def test_the_box_bounds_are_below_every_arrival_and_reached_to_first_order(rig):
    """Arrivals sampled over the box (corners and random points, each its own inverse
    statics): none needs less air or time than the bounds (to the linearisation's 0.5 %),
    and the best sample comes within 1 % of them (the bounds are not loose)."""
    statics, transforms, params = rig
    force = transforms.force_demand(200.0)
    start = held_states(statics, transforms, [0.0, 0.0, 0.0], force)
    end = np.array([0.008, -0.006, 0.005])
    b = move_bounds(statics, transforms, start, end, force, B, BF)
    rng = np.random.default_rng(3)
    box = np.r_[np.full(3, B), np.full(1, BF)]
    corners = np.array(np.meshgrid(*[[-1, 1]] * 4)).reshape(4, -1).T
    airs, times = [], []
    for x in np.vstack([corners, rng.uniform(-1, 1, (8, 4))]) * box:
        e = held_states(statics, transforms, end + x[:3], force + x[3:])
        args = (start.pressure, start.volume, e.pressure, e.volume, params)
        airs.append(least_air(*args).supply)
        times.append(quickest_move(*args)[0])
    assert min(airs) >= b.least_air * (1 - 5e-3) and min(airs) <= b.least_air * 1.01
    assert min(times) >= b.quickest * (1 - 5e-3) and min(times) <= b.quickest * 1.01
    assert b.least_air < b.least_air_exact and b.quickest <= b.quickest_exact


@pytest.mark.parametrize('name', ['bend10', 'mixed'])
def test_no_closed_loop_run_beats_the_bounds(name):
    """The step and two ramps on the full plant (its controller, sensors, force lookup):
    each uses at least the least air and arrives no sooner than the quickest move."""
    bounds, runs = study_move(MOVES[name])
    for r in runs:
        assert r.supply_air >= bounds.least_air, r.method
        assert r.arrival >= bounds.quickest, r.method
        assert np.all(np.abs(r.final_error) <= MOVES[name].tolerance), r.method
