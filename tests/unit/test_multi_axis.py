import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tensegrity_control.law.multi_axis import (
    ControllerConfig,
    control_step,
    limit_demand,
    valve_bits,
)
from tensegrity_control.law.transforms import rig_transforms
from tensegrity_tools.rig.limits import MAX_DISPLACEMENT

CFG = ControllerConfig()
F200 = [200.0] * 4


def test_at_demand_everything_holds():
    out = control_step(CFG, [0, 0, 0], [200.0], [0, 0, 0, 0], F200)
    np.testing.assert_array_equal(out.u, 0)


@pytest.mark.parametrize(
    'dof, pattern', [(0, [1, 1, -1, -1]), (1, [1, -1, -1, 1]), (2, [1, -1, 1, -1])]
)
def test_each_dof_drives_its_antagonistic_pattern(dof, pattern):
    demand = np.zeros(3)
    demand[dof] = 0.01
    out = control_step(CFG, demand, [200.0], np.zeros(4), F200)
    np.testing.assert_array_equal(out.u, pattern)
    np.testing.assert_allclose(out.actuator_position_error, 0.005 * np.array(pattern))


def test_force_loop_moves_all_muscles_together():
    low = control_step(CFG, [0, 0, 0], [200.0], np.zeros(4), [190.0] * 4)
    high = control_step(CFG, [0, 0, 0], [200.0], np.zeros(4), [210.0] * 4)
    np.testing.assert_array_equal(low.u, 1)
    np.testing.assert_array_equal(high.u, -1)


def test_position_dead_band_is_in_actuator_space():
    # 0.7 mm bend error is 0.35 mm per muscle: inside B = 0.4 mm.
    out = control_step(CFG, [0.7e-3, 0, 0], [200.0], np.zeros(4), F200)
    np.testing.assert_array_equal(out.u, 0)
    out = control_step(CFG, [0.9e-3, 0, 0], [200.0], np.zeros(4), F200)
    np.testing.assert_array_equal(out.u, [1, 1, -1, -1])


def test_negative_feedback_with_a_static_plant():
    # A plant in which u = +1 contracts a muscle (and raises its force): iterating the
    # controller must converge into the dead bands, from any start.
    rng = np.random.default_rng(0)
    stiffness = 2.0e4  # N/m per muscle
    for _ in range(20):
        da = rng.uniform(-0.02, 0.02, 4)
        demand = rng.uniform(-0.01, 0.01, 3)
        for _ in range(4000):
            fa = 200.0 + stiffness * da.mean() + 0.1 * stiffness * (da - da.mean())
            out = control_step(CFG, demand, [200.0], da, fa)
            if not out.u.any():
                break
            da = da + 2e-5 * out.u
        assert not out.u.any()
        assert np.all(np.abs(out.actuator_position_error) <= CFG.position_tolerance + 1e-12)


def test_demand_clamped_to_stroke():
    t = rig_transforms()
    dr, clamped = limit_demand([0.1, 0.05, 0.0], t, MAX_DISPLACEMENT)
    assert clamped
    assert np.max(np.abs(t.C @ dr)) == pytest.approx(MAX_DISPLACEMENT)
    np.testing.assert_allclose(dr[1] / dr[0], 0.5)  # direction kept
    out = control_step(CFG, [0.1, 0, 0], [200.0], np.zeros(4), F200)
    assert out.demand_clamped
    dr, clamped = limit_demand([0.01, 0.0, 0.0], t, MAX_DISPLACEMENT)
    assert not clamped and dr[0] == 0.01


def test_force_and_pressure_limits_block_supply_only():
    cfg = ControllerConfig(force_limit=250.0)
    forces = [190.0, 260.0, 180.0, 170.0]  # mean 200 N: the force loop is satisfied
    out = control_step(cfg, [0.01, 0, 0], [200.0], np.zeros(4), forces)
    np.testing.assert_array_equal(out.u, [1, 0, -1, -1])
    np.testing.assert_array_equal(out.supply_blocked, [False, True, False, False])
    out = control_step(
        CFG, [0.01, 0, 0], [200.0], np.zeros(4), F200, pressure=[6.1e5, 1e5, 1e5, 1e5]
    )
    np.testing.assert_array_equal(out.u, [0, 1, -1, -1])
    # A discharge command is still allowed above the limit.
    out = control_step(CFG, [-0.01, 0, 0], [200.0], np.zeros(4), [460.0] * 4)
    np.testing.assert_array_equal(out.u, [-1, -1, 0, 0])


@pytest.mark.parametrize(
    'kwargs, match',
    [
        (dict(position_demand=[0.0, 0.0]), 'position_demand needs 3'),
        (dict(force=[1.0, np.nan, 1.0, 1.0]), 'force has NaN'),
        (dict(displacement=[0.0] * 5), 'displacement needs 4'),
    ],
)
def test_bad_inputs_raise(kwargs, match):
    args = dict(
        position_demand=[0.0] * 3, force_demand=[200.0], displacement=[0.0] * 4, force=F200
    )
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        control_step(CFG, **args)


def test_config_validation():
    with pytest.raises(ValueError, match='position_tolerance'):
        ControllerConfig(position_tolerance=-1e-3)
    with pytest.raises(ValueError, match='force_limit'):
        ControllerConfig(force_limit=float('nan'))


def test_valve_bits_never_both_open():
    supply, discharge = valve_bits([-1, 0, 1])
    np.testing.assert_array_equal(supply, [False, False, True])
    np.testing.assert_array_equal(discharge, [True, False, False])
    assert not np.any(supply & discharge)


@settings(max_examples=300, deadline=None)
@given(
    demand=st.lists(st.floats(-0.08, 0.08), min_size=3, max_size=3),
    force_demand=st.floats(20.0, 440.0),
    disp=st.lists(st.floats(-0.04, 0.04), min_size=4, max_size=4),
    force=st.lists(st.floats(0.0, 700.0), min_size=4, max_size=4),
    pressure=st.lists(st.floats(0.0, 8e5), min_size=4, max_size=4),
)
def test_the_compiled_law_equals_fig_4_18_written_in_numpy(
    demand, force_demand, disp, force, pressure
):
    # Fig. 4.18 / eqs. (4.2), (4.14)-(4.17) independently in numpy, demand limit included.
    t = CFG.transforms
    dr = np.array(demand)
    needed = np.abs(np.linalg.pinv(t.P) @ dr).max()
    if needed > CFG.max_displacement:
        dr = dr * CFG.max_displacement / needed
    da, fa, pa = np.array(disp), np.array(force), np.array(pressure)
    ea = t.C @ (dr - t.P @ da)
    efa = t.D @ (np.array([force_demand]) - t.Q @ fa)
    u = np.sign(np.sign(ea) * (np.abs(ea) > CFG.position_tolerance)
                + np.sign(efa) * (np.abs(efa) > CFG.force_tolerance))  # fmt: skip
    u[((fa > CFG.force_limit) | (pa > CFG.pressure_limit)) & (u > 0)] = 0
    out = control_step(CFG, demand, [force_demand], disp, force, pressure)
    np.testing.assert_array_equal(out.u, u)
    np.testing.assert_allclose(out.position_demand, dr, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(out.actuator_position_error, ea, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(out.actuator_force_error, efa, rtol=1e-12, atol=1e-12)


def test_the_cached_demand_limit_follows_every_change():
    # limit_demand keeps its last answer: a new demand, other transforms or another stroke
    # are computed afresh; the answer is read-only, so no caller edits the cache; a
    # writeable demand edited in place is a new demand.
    from tensegrity_control.law.transforms import Transforms

    t = rig_transforms()
    first, clamped = limit_demand([0.1, 0.0, 0.0], t, 0.03625)
    assert clamped and first[0] == pytest.approx(0.0725)
    with pytest.raises(ValueError, match='read-only'):
        first[0] = 99.0
    again, _ = limit_demand([0.1, 0.0, 0.0], t, 0.03625)
    assert again[0] == pytest.approx(0.0725)
    edited = np.array([0.1, 0.0, 0.0])
    assert limit_demand(edited, t, 0.03625)[1]
    edited[0] = 0.01
    assert limit_demand(edited, t, 0.03625) == (pytest.approx([0.01, 0, 0]), False)
    unclamped, _ = limit_demand(edited, t, 0.03625)
    edited[0] = 0.02  # the answer is a copy: editing the demand does not edit it
    assert unclamped[0] == pytest.approx(0.01)
    held = np.array([0.1, 0.0, 0.0])
    held.flags.writeable = False  # a read-only demand (the supervisor's) is known by identity
    assert limit_demand(held, t, 0.03625)[0] is limit_demand(held, t, 0.03625)[0]
    base = np.array([0.1, 0.0, 0.0])
    view = base[:]
    view.flags.writeable = False  # read-only, but its memory is another's: by its bytes
    assert limit_demand(view, t, 0.03625)[1]
    base[0] = 0.01
    assert limit_demand(view, t, 0.03625) == (pytest.approx([0.01, 0, 0]), False)
    assert limit_demand([0.1, 0.0, 0.0], t, 0.05)[0][0] == pytest.approx(0.1)
    assert limit_demand([0.01, 0.0, 0.0], t, 0.03625)[0][0] == pytest.approx(0.01)
    doubled = Transforms(2 * t.P, t.C, t.Q, t.D)
    # (P doubled: half the stroke per DOF, so 0.1 m is within reach)
    assert limit_demand([0.1, 0.0, 0.0], doubled, 0.03625) == (pytest.approx([0.1, 0, 0]), False)
