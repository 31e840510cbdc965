"""The design family, its spec and one design's judgement (tensegrity_control.design)."""

from __future__ import annotations

import numpy as np
import pytest

from tensegrity_control.design.cell_stack import CellStackDesign, cell_stack, muscle_labels
from tensegrity_control.design.design_spec import load_spec, spec_from_dict
from tensegrity_control.design.evaluation import (
    CONSTRAINTS,
    design_statics,
    evaluate_design,
    operating_pressure,
    reach_targets,
)
from tensegrity_formfind.sizing import ALUMINIUM, euler_buckling_load, strut_with_min_wall
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import resolve_structure

RIG_CELL = dict(cell_length=0.4627306776084767, chord=0.6544, thickness=0.4627306776084767)


def test_the_family_at_the_rigs_sizes_is_the_rig():
    """Two cells of the rig's size with muscles in the bottom cell: rig.yaml's nodes and
    rest lengths (to 1e-9 m: the file's digits), its muscles in the DAQ's order."""
    design = CellStackDesign(2, prestress=200.0, placement=('all', 'none'), **RIG_CELL)
    s = cell_stack(design, 4.1e6 * 0.6544, 1.6e6 * 0.5667, 1e4, 2.5e-4, 0.054, 0.125971)
    rig = Structure.load(resolve_structure('rig.yaml'))
    assert s.node_labels == rig.node_labels
    assert np.allclose(s.positions, rig.positions, atol=1e-9)
    order = [rig.member_labels.index(m) for m in s.member_labels]
    assert np.allclose(s.rest_lengths, rig.rest_lengths[order], atol=1e-9)
    assert np.array_equal(s.kinds, rig.kinds[order])
    # E A over each length: the rig's 4.1e6 and 1.6e6 N/m (its cables 566.7 mm to 0.1 mm)
    assert np.allclose(s.stiffness, rig.stiffness[order], rtol=2e-4)
    assert muscle_labels(design) == ['A0C1', 'B0C1', 'C0A1', 'C0B1']
    assert s.actuation.top == rig.actuation.top


def test_an_affine_cell_keeps_its_prestress():
    """A cell scaled along each axis (thesis 8.2's resizing) still form-finds to a
    stable equilibrium near its start, its muscles pulling the prestress asked."""
    spec = load_spec('winglet.yaml')
    design = CellStackDesign(1, 0.55, 0.8, 0.3, 150.0, ('all',))
    _, config, statics = design_statics(spec, design)
    eq = statics.model.equilibrium
    assert eq.converged
    s = cell_stack(design, 2.7e6, 0.9e6, 1e4, 2.5e-4)
    assert np.abs(eq.positions - s.positions).max() < 2e-3  # the prestress stretches 1-2 mm
    muscles = s.kinds == 'actuated'
    assert eq.forces[muscles] == pytest.approx(150.0, rel=0.05)


def test_the_operating_pressure_pulls_the_prestress_at_mid_stroke():
    spec = load_spec('winglet.yaml')
    design = CellStackDesign(1, prestress=180.0, placement=('all',), **RIG_CELL)
    _, config, statics = design_statics(spec, design)
    p0 = operating_pressure(config, 180.0)
    c = 1 - config.muscle_zero_length / config.pneumatics.muscle.nominal_length
    assert config.table.lookup([p0], [c]).force[0] == pytest.approx(180.0, abs=0.01)
    with pytest.raises(ValueError, match='beyond the force table'):
        operating_pressure(config, 5000.0)


def test_a_strut_of_least_wall_carries_its_load():
    """Below the optimum's wall the tube is Euler-sized at the least wall (eq. 3.42)."""
    tube = strut_with_min_wall(800.0, 0.7, ALUMINIUM, min_wall=1.5e-3)
    assert tube.thickness == 1.5e-3
    assert euler_buckling_load(tube.diameter, tube.thickness, 0.7, ALUMINIUM) == pytest.approx(
        800.0, rel=1e-9
    )
    big = strut_with_min_wall(2e5, 0.7, ALUMINIUM, min_wall=1e-4)
    assert big.thickness > 1e-4  # the thesis's optimum where it is thick enough


def test_every_target_of_a_feasible_design_is_reached_by_inverse_kinematics():
    """A winglet design (the search's pick, rounded): feasible, and every target is
    reached without the linearisation, by IK from the neutral shape (another start than
    the judgement's)."""
    spec = load_spec('winglet.yaml')
    design = CellStackDesign(2, 0.456, 0.504, 0.308, 222.0, ('none', 'all'))
    e = evaluate_design((spec, design))
    assert e.feasible, e.message
    assert e.margin > spec.min_margin
    _, _, statics = design_statics(spec, design, e.strut, e.cable_diameter)
    index, targets = reach_targets(spec)
    assert len(targets) == 8  # 4 corners and 4 axis ends
    for t in targets:
        want = np.full(6, np.nan)
        want[index] = t
        assert statics.inverse(want).reachable, t


def test_designs_that_cannot_work_say_why():
    winglet = load_spec('winglet.yaml')
    any_span = spec_from_dict({'task': {'reach': {'rz': [-0.05, 0.05]}}})
    cases = {
        'span': (winglet, CellStackDesign(1, 0.4, 0.6, 0.4, 200.0, ('all',))),  # < 0.9 m
        # a 0.25 m diagonal for a 0.254 m muscle and 20 mm of fittings
        'fitting': (any_span, CellStackDesign(1, 0.2, 0.3, 0.3, 200.0, ('all',))),
        'reach': (winglet, CellStackDesign(2, 0.5, 0.6, 0.4, 200.0, ('none', 'none'))),
    }
    for constraint, (spec, design) in cases.items():
        e = evaluate_design((spec, design))
        assert not e.feasible
        assert e.constraints[CONSTRAINTS.index(constraint)] > 0, (constraint, e.message)
        assert e.message


@pytest.mark.parametrize(
    ('change', 'message'),
    [
        ({'family': {'cells': [3, 1]}}, 'low < high'),
        ({'family': {'colour': 'red'}}, "unknown key.*colour"),
        ({'family': {'placements': ['none']}}, 'placements'),
        ({'family': {'strut_material': 'wood'}}, 'wood'),
        ({'task': {'reach': {'rq': [-0.1, 0.1]}}}, "unknown key.*rq"),
        ({'task': {'reach': {'rz': [0.01, 0.1]}}}, 'hold 0'),
        ({'task': {'reach': {'rz': [-0.1, 0.1]}, 'loads': {'lift': [1, 2]}}}, 'lift'),
        ({'search': {'population': 0}}, 'population'),
    ],
)
def test_a_bad_spec_is_refused_naming_the_key(change, message):
    data = {'task': {'reach': {'rz': [-0.05, 0.05]}}}
    for key, value in change.items():
        data[key] = {**data.get(key, {}), **value}
    with pytest.raises(ValueError, match=message):
        spec_from_dict(data)
