"""The search's measures: the front, the hypervolume, the pick, the random baseline."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.design.cell_stack import CellStackDesign
from tensegrity_control.design.design_spec import load_spec
from tensegrity_control.design.evaluation import CONSTRAINTS, DesignEvaluation
from tensegrity_control.design.search import (
    REFERENCE_OFFSET,
    design_of,
    feasible_front,
    hypervolume,
    pick_design,
)


def _e(muscles, mass, margin, feasible=True, length=0.4):
    d = CellStackDesign(
        2, length, 0.6, 0.4, 200.0 + mass, ('all', 'none' if muscles == 4 else 'all')
    )
    g = np.zeros(len(CONSTRAINTS)) if feasible else np.ones(len(CONSTRAINTS))
    return DesignEvaluation(d, np.array([muscles, mass, -margin]), g, mass=mass, margin=margin)


def test_the_front_keeps_the_feasible_designs_none_beats():
    a, b, c = _e(4, 2.0, 1.0), _e(4, 2.5, 0.5), _e(8, 3.0, 3.0)  # b is beaten by a
    infeasible = _e(4, 1.0, 9.0, feasible=False)
    front = feasible_front([a, b, c, infeasible])
    assert [e.design for e in front] == [a.design, c.design]


def test_the_hypervolume_is_the_box_a_point_dominates():
    """In the normalised frame the ideal is 0 and the reference 1 on every axis, the
    nadir at r = 1 / (1 + REFERENCE_OFFSET) of the way: a point at the ideal dominates
    the unit cube (HV 1), one at the nadir on two axes (all muscle counts equal: that
    axis spans 1 by convention, and both sit at its 0) the box (1 - r)^2. A front
    with a dominated point adds nothing for it."""
    best, worst = _e(4, 1.0, 2.0), _e(4, 2.0, 1.0, length=0.5)
    hv_best, hv_worst = hypervolume([[best], [worst]])
    r = 1.0 / (1.0 + REFERENCE_OFFSET)
    assert hv_best == pytest.approx(1.0, rel=1e-12)
    assert hv_worst == pytest.approx((1 - r) ** 2, rel=1e-12)
    assert hypervolume([[best, worst], [worst]])[0] == pytest.approx(1.0, rel=1e-12)
    middle = _e(4, 1.5, 1.0, length=0.6)  # half way on mass, at the nadir on margin
    assert hypervolume([[worst, middle], [best]])[0] == pytest.approx(
        (1 - 0.5 * r) * (1 - r), rel=1e-12
    )


def test_the_pick_is_the_fewest_muscles_then_the_lightest_with_the_margin():
    spec = load_spec('winglet.yaml')
    light_thin = _e(4, 2.0, 0.1)  # below the pick's 20 % margin
    good = _e(4, 2.4, 0.5)
    heavy = _e(8, 3.0, 3.0)
    assert pick_design(spec, [light_thin, good, heavy]).design == good.design
    with pytest.raises(ValueError, match='margin of 0.2'):
        pick_design(spec, [light_thin])


def test_near_points_are_one_design():
    values = dict(cells=2, cell_length=0.45001, chord=0.6, thickness=0.4, prestress=200.01)
    values.update(placement_0='all', placement_1='none', placement_2='pair_c')
    a = design_of(values)
    b = design_of({**values, 'cell_length': 0.45004, 'placement_2': 'all'})
    assert a == b  # 0.03 mm apart, and the third cell's placement has no say
    assert a.placement == ('all', 'none')
