import array

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from tensegrity_pneumatics.force_estimation import FLAG_CLAMPED, FLAG_INVALID_INPUT, ForceEstimator
from tensegrity_pneumatics.force_table import (
    ForceTable,
    contraction_from_displacement,
    convert_dmsp20_300_map,
    default_table,
)
from tensegrity_pneumatics.table_fit import fit_force_table, read_samples


def test_shipped_table_is_the_converted_reference(shared_reference):
    converted = convert_dmsp20_300_map(shared_reference / 'dmsp20_force_map.csv')
    shipped = default_table()
    np.testing.assert_allclose(shipped.pressures, converted.pressures)
    np.testing.assert_allclose(shipped.contractions, converted.contractions, rtol=1e-5)
    np.testing.assert_allclose(shipped.forces, converted.forces, rtol=1e-5)
    assert 'Martens & Boblan' in shipped.source


def test_datasheet_facts():
    t = default_table()
    # About 1500 N at 6 bar and 0 % contraction.
    assert t.lookup(6e5, 0.0).force == pytest.approx(1500, rel=0.05)
    # No force left at 25 % (the maximum contraction), at any pressure.
    assert np.all(t.lookup(t.pressures, 0.25).force == 0.0)
    # Force falls with contraction and rises with pressure.
    assert np.all(np.diff(t.forces, axis=1) <= 0) and np.all(np.diff(t.forces, axis=0) >= 0)


def test_bilinear_against_scipy_and_corners():
    t = default_table()
    ref = RegularGridInterpolator((t.pressures, t.contractions), t.forces)
    rng = np.random.default_rng(0)
    p = rng.uniform(0, 6.75e5, 500)
    c = rng.uniform(0, 0.25, 500)
    np.testing.assert_allclose(t.lookup(p, c).force, ref(np.c_[p, c]), rtol=1e-12)
    np.testing.assert_allclose(t.lookup(t.pressures[3], t.contractions[1]).force, t.forces[3, 1])
    # Hand-computed bilinear at the centre of one cell.
    pm = 0.5 * (t.pressures[-2] + t.pressures[-1])
    cm = 0.5 * (t.contractions[0] + t.contractions[1])
    assert t.lookup(pm, cm).force == pytest.approx(t.forces[-2:, :2].mean())


def test_clamping_and_never_negative():
    t = default_table()
    r = t.lookup([-1e4, 9e5, 3e5, 3e5], [0.1, 0.1, -0.05, 0.3])
    np.testing.assert_array_equal(r.clamped, True)
    assert r.force[0] == 0.0 and r.force[1] == pytest.approx(t.lookup(6.75e5, 0.1).force)
    assert np.all(r.force >= 0)
    r = t.lookup([np.nan], [0.1])
    assert np.isnan(r.force[0]) and not r.clamped[0]


@pytest.mark.parametrize(
    'text, match',
    [
        ('pressure_pa,0,0.1\n0,0,0\n1e5,-5,0\n', 'negative force'),
        ('pressure_pa,0.1,0\n0,0,0\n1e5,5,0\n', 'strictly increasing'),
        ('pressure_pa,0,0.1\n0,0,0\n1e5,5\n', 'expected 3'),
        ('pressure,0,0.1\n0,0,0\n', "must start with 'pressure_pa'"),
        ('pressure_pa,0,0.1\n0,0,x\n', 'not a number'),
        ('# axis: displacement_m\npressure_pa,0,0.01\n0,0,0\n1e5,5,0\n', 'nominal_length_m'),
    ],
)
def test_bad_csv_rejected_with_reason(tmp_path, text, match):
    f = tmp_path / 't.csv'
    f.write_text(text)
    with pytest.raises(ValueError, match=match):
        ForceTable.from_csv(f)


def test_csv_round_trip_and_displacement_axis(tmp_path):
    t = default_table()
    f = tmp_path / 't.csv'
    t.to_csv(f)
    u = ForceTable.from_csv(f)
    np.testing.assert_allclose(u.forces, t.forces, rtol=1e-5)
    f.write_text(
        '# axis: displacement_m\n# nominal_length_m: 0.29\npressure_pa,0,0.029\n'
        '0,0,0\n1e5,100,50\n'
    )
    np.testing.assert_allclose(ForceTable.from_csv(f).contractions, [0.0, 0.1])


def test_fit_recovers_a_known_table():
    t = default_table()
    rng = np.random.default_rng(1)
    p = rng.uniform(0, 6.75e5, 3000)
    c = rng.uniform(0, 0.25, 3000)
    noise = rng.normal(0, 3.0, p.size)
    fit = fit_force_table(p, c, t.lookup(p, c).force + noise, t.pressures, t.contractions)
    assert fit.rms_residual == pytest.approx(3.0, rel=0.15)  # the noise, not model error
    assert np.max(np.abs(fit.table.forces - t.forces)) < 15.0
    with pytest.raises(ValueError, match='same number'):
        fit_force_table([1, 2, 3, 4], [0.1] * 3, [1] * 4, t.pressures, t.contractions)


def test_read_samples(tmp_path):
    f = tmp_path / 's.csv'
    f.write_text('pressure_pa,displacement_m,force_n\n1e5,0.029,50\n2e5,0.0,100\n')
    p, c, force = read_samples(f, nominal_length=0.29)
    np.testing.assert_allclose(c, [0.1, 0.0])
    f.write_text('p,c,f\n')
    with pytest.raises(ValueError, match='header'):
        read_samples(f)


def test_estimator_flags():
    est = ForceEstimator(default_table(), [0.25375] * 4)
    force, flags, problems = est.estimate([2e5, np.nan, 3e5, 11e5], [0.0, 0.0, 0.1, 0.0])
    assert flags.tolist() == [0, FLAG_INVALID_INPUT, FLAG_INVALID_INPUT, FLAG_INVALID_INPUT]
    assert np.isnan(force[1:]).all() and force[0] >= 0
    assert len(problems) == 2
    # Stretched past the table's 0 % contraction: clamped, flagged.
    force, flags, _ = est.estimate([3e5] * 4, [-0.04] * 4)
    assert flags.tolist() == [FLAG_CLAMPED] * 4
    force, flags, _ = est.estimate([3e5] * 4, [0.0] * 4, channel_ok=[True, False, True, True])
    assert flags[1] == FLAG_INVALID_INPUT
    with pytest.raises(ValueError, match='expected 4'):
        est.estimate([1e5] * 3, [0.0] * 4)
    assert contraction_from_displacement(0.03625, 0.25375, 0.29) == pytest.approx(0.25)


def test_estimate_into_the_callers_arrays_is_estimate_and_its_problems_come_after():
    """The node's path (estimate_into, then problems off the path) against estimate; a
    message's array.array fields give the same as numpy arrays; the return is the OR of
    the flags set."""
    est = ForceEstimator(default_table(), [0.25375] * 4)
    force, flags = np.full(4, -1.0), np.full(4, 99, dtype=np.uint8)
    clean, one_faulty = np.zeros(4, dtype=bool), np.array([False, False, True, False])
    cases = (
        ([2e5, 3e5, 4e5, 5e5], [0.0, 0.01, -0.01, 0.02], clean, []),
        ([2e5, 3e5, 4e5, 5e5], [0.0] * 4, one_faulty, ['faulty channel(s) of muscle(s) [2]']),
        (
            [2e5, np.nan, 3e5, 11e5],
            [0.0] * 4,
            clean,
            ['pressure of muscle(s) [1, 3] invalid or outside [-10000, 1.01e+06]'],
        ),
        ([2e5, 9.5e5, 3e5, 4e5], [0.0, 0.06, 0.0, 0.0], clean, []),  # beyond the table
    )
    seen = 0
    for p, d, faulty, words in cases:
        set_flags = est.estimate_into(p, d, faulty, force, flags)
        ref_force, ref_flags, ref_problems = est.estimate(p, d, channel_ok=~faulty)
        np.testing.assert_array_equal(force, ref_force)  # the same kernel, same inputs
        np.testing.assert_array_equal(flags, ref_flags)
        assert set_flags == int(np.bitwise_or.reduce(ref_flags))
        assert bool(set_flags & FLAG_INVALID_INPUT) == bool(ref_problems)
        assert est.problems(p, d, faulty) == ref_problems == words  # NaN and 11 bar: one line
        as_message = est.estimate_into(
            array.array('d', p), array.array('d', d), faulty, force, flags
        )
        assert as_message == set_flags
        np.testing.assert_array_equal(force, ref_force)
        np.testing.assert_array_equal(flags, ref_flags)
        seen |= set_flags
    assert seen == FLAG_CLAMPED | FLAG_INVALID_INPUT  # each kind of flag came up
    for short in ([1e5] * 3, array.array('d', [1e5] * 3)):
        with pytest.raises(ValueError, match='3 pressures and 4 displacements, expected 4'):
            est.estimate_into(short, [0.0] * 4, clean, force, flags)


def test_the_compiled_estimate_is_the_table_lookup_at_the_contraction():
    """The estimator's kernel against the vectorised table and contraction_from_displacement
    (an independent path), on random samples in and out of the sensors' range."""
    rng = np.random.default_rng(0)
    table, zero = default_table(), np.array([0.25375, 0.25, 0.26, 0.255])
    est = ForceEstimator(table, zero)
    for _ in range(300):
        p, d = rng.uniform(-0.3e5, 10.5e5, 4), rng.uniform(-0.07, 0.07, 4)
        p[rng.random(4) < 0.05] = np.nan
        ok_channel = rng.random(4) > 0.05
        force, flags, problems = est.estimate(p, d, channel_ok=ok_channel)
        ok = ok_channel & (p >= -0.1e5) & (p <= 10.1e5) & (np.abs(d) <= 0.0625)
        ref = table.lookup(p[ok], contraction_from_displacement(d[ok], zero[ok], 0.290))
        np.testing.assert_array_equal(force[ok], ref.force)
        np.testing.assert_array_equal(flags[ok], np.where(ref.clamped, FLAG_CLAMPED, 0))
        assert np.isnan(force[~ok]).all() and (flags[~ok] == FLAG_INVALID_INPUT).all()
        assert bool(problems) == (not ok.all())
    with pytest.raises(ValueError, match='channel_ok'):
        est.estimate([1e5] * 4, [0.0] * 4, channel_ok=[True] * 3)


def test_the_force_law_and_its_slopes_are_the_lookups_and_its_derivatives():
    """One force law: force_and_slopes gives lookup's force (the same bilinear law, to
    rounding), and its slopes match central differences inside the cells (where the law is
    linear along each axis, so the difference is exact to rounding: 1e-6 relative)."""
    t = default_table()
    rng = np.random.default_rng(0)
    p = rng.uniform(t.pressures[0], t.pressures[-1], 200)
    c = rng.uniform(t.contractions[0], t.contractions[-1], 200)
    f, df_dp, df_dc = t.force_and_slopes(p, c)
    np.testing.assert_allclose(f, t.lookup(p, c).force, rtol=1e-12, atol=1e-9)
    hp, hc = 1.0, 1e-7  # [Pa], [-]: far inside any cell (cells are 0.25 bar and 1 % wide)
    live = f > 1.0
    fd_p = (t.lookup(p + hp, c).force - t.lookup(p - hp, c).force) / (2 * hp)
    fd_c = (t.lookup(p, c + hc).force - t.lookup(p, c - hc).force) / (2 * hc)
    np.testing.assert_allclose(df_dp[live], fd_p[live], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(df_dc[live], fd_c[live], rtol=1e-6, atol=1e-3)


def test_beyond_the_table_the_slope_along_that_axis_is_zero():
    t = default_table()
    f, df_dp, df_dc = t.force_and_slopes([t.pressures[-1] + 1e5], [0.1])
    assert (
        df_dp[0] == 0.0 and df_dc[0] != 0.0 and f[0] == t.lookup([t.pressures[-1]], [0.1]).force[0]
    )
