import numpy as np
import pytest

from tensegrity_formfind.sizing import (
    ALUMINIUM,
    CARBON_FIBRE,
    cable_diameter,
    euler_buckling_load,
    optimum_strut,
    optimum_tube_fixed_area,
    resize_under_load,
    sheet_buckling_load,
    tube_stiffness_to_mass,
)
from tensegrity_formfind.structure import Structure
from tensegrity_formfind.structure_library import STRUCTURES_DIR


def test_aluminium_tube_of_3_6_1():
    # 0.2 m, 0.2 kg of aluminium: D = 35.6 mm, t = 3.3 mm, about 1 MN (thesis; equations.md).
    tube = optimum_tube_fixed_area(0.2 / (2700 * 0.2), 0.2, ALUMINIUM)
    assert tube.diameter == pytest.approx(35.6e-3, rel=0.01)
    assert tube.thickness == pytest.approx(3.3e-3, rel=0.02)
    assert tube.load == pytest.approx(1e6, rel=0.05)
    # At the optimum the two buckling loads are equal.
    assert sheet_buckling_load(tube.thickness, ALUMINIUM) == pytest.approx(
        euler_buckling_load(tube.diameter, tube.thickness, 0.2, ALUMINIUM), rel=1e-9
    )


def test_carbon_strut_of_table_3_3():
    s = optimum_strut(3562.0, 0.2278, CARBON_FIBRE)
    assert s.diameter * 1e3 == pytest.approx(13.52, abs=0.005)
    assert s.thickness * 1e3 == pytest.approx(0.14, abs=0.005)
    assert sheet_buckling_load(s.thickness, CARBON_FIBRE) == pytest.approx(3562.0)
    assert euler_buckling_load(s.diameter, s.thickness, 0.2278, CARBON_FIBRE) == pytest.approx(
        3562.0
    )


def test_cable_and_tube_of_table_3_4():
    assert cable_diameter(3090.6) * 1e3 == pytest.approx(1.81, abs=0.005)
    # Table 3.4's tube wall follows from the formulas at 9 kN; its diameter does not.
    tube = optimum_strut(9000.0, 0.5043)
    assert tube.thickness * 1e3 == pytest.approx(0.23, abs=0.005)


def test_bad_inputs():
    with pytest.raises(ValueError):
        optimum_strut(-1.0, 0.2)
    with pytest.raises(ValueError):
        cable_diameter(0.0)


def test_resizing_converges_under_load(repo):
    s = Structure.load(STRUCTURES_DIR / 'thesis_example.yaml')
    F = 1500.0  # per end node: 9 kN in total, thesis 3.6.1
    loads = {n: np.array([0, F, 0]) for n in ('A0', 'B0', 'C0')}
    loads.update({n: np.array([0, -F, 0]) for n in ('A3', 'B3', 'C3')})
    r = resize_under_load(s, loads, ['A3', 'B3', 'C3'], [0, -1, 0])
    fc, ft = r.history[-1]
    assert (
        abs(r.history[-1][0] - r.history[-2][0]) < 50
        and abs(r.history[-1][1] - r.history[-2][1]) < 50
    )
    assert r.strut.load == pytest.approx(fc) and r.cable_diameter == pytest.approx(
        cable_diameter(ft)
    )
    assert r.cable_rest_length < 0.1786  # more pre-stress to carry the load
    assert r.mass > 0 and r.stiffness_to_mass > 0
    # The loaded equilibrium of the resized structure keeps every member in its sense.
    assert fc > 3000 and ft > 2000


def test_tube_comparison_of_table_3_4():
    # Table 3.4: the carbon tube's stiffness-to-mass ratio is 331.74 MN/(m kg).
    assert tube_stiffness_to_mass(9000.0, 0.5043) / 1e6 == pytest.approx(331.74, rel=1e-3)
