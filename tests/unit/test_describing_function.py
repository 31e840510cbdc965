import control
import numpy as np
import pytest

from tensegrity_control.analysis.describing_function import (
    coast_distance,
    describing_function,
    describing_function_max,
    limit_cycle_amplitude,
    limit_cycle_frequency,
    linear_part,
    minimum_tolerance,
    recommended_tolerance,
    stability_criterion,
    stability_report,
)

TABLE_4_2 = dict(stiffness=1e3, damping=50.0, speed=0.014)


def _relay(B):
    return lambda x: np.where(x > B, 1.0, np.where(x < -B, -1.0, 0.0))


@pytest.mark.parametrize('B', [0.2e-3, 1e-3, 1.2e-3])
def test_describing_function_against_python_control(B):
    M = np.linspace(1.05 * B, 20 * B, 25)
    numeric = control.describing_function(_relay(B), M, num_points=4000).real
    np.testing.assert_allclose(describing_function(M, B), numeric, rtol=2e-3)


def test_describing_function_maximum():
    B = 1e-3
    M = np.linspace(1.0001 * B, 10 * B, 200001)
    N = describing_function(M, B)
    assert N.max() == pytest.approx(describing_function_max(B), rel=1e-8)
    assert M[np.argmax(N)] == pytest.approx(np.sqrt(2) * B, rel=1e-4)
    assert describing_function(0.5 * B, B) == 0.0


def test_linear_part_matches_python_control_transfer_function():
    m, k, c = 12.0, 1e3, 50.0
    D = control.tf([c, k], [m, c, k, 0])
    w = np.logspace(-1, 2, 50)
    np.testing.assert_allclose(linear_part(w, m, k, c), D(1j * w), rtol=1e-12)


def test_limit_cycle_frequency_is_where_phase_is_minus_180():
    m, k, c = 12.0, 1e3, 50.0
    w = limit_cycle_frequency(m, k, c)
    assert np.angle(linear_part(w, m, k, c)) == pytest.approx(np.pi, abs=1e-9) or np.angle(
        linear_part(w, m, k, c)
    ) == pytest.approx(-np.pi, abs=1e-9)
    assert limit_cycle_frequency(1.0, 1e3, 50.0) == np.inf  # m k <= c^2


def test_delay_version_reduces_to_thesis_and_crosses_minus_180():
    m, k, c = 12.0, 1e3, 50.0
    w0 = limit_cycle_frequency(m, k, c)
    assert limit_cycle_frequency(m, k, c, delay=1e-9) == pytest.approx(w0, rel=1e-5)
    w = limit_cycle_frequency(1.0, 1e3, 50.0, delay=1e-3)  # heavily damped: finite now
    assert np.isfinite(w)
    phase = np.angle(linear_part(w, 1.0, 1e3, 50.0) * np.exp(-1j * w * 1e-3))
    assert abs(abs(phase) - np.pi) < 1e-7


@pytest.mark.parametrize(
    'mass, B, expected', [(6.0, 1e-3, 0.62), (12.0, 1e-3, 1.69), (12.0, 1.2e-3, 1.41)]
)
def test_criterion_table_4_2_values(mass, B, expected):
    assert stability_criterion(mass, tolerance=B, **TABLE_4_2) == pytest.approx(
        expected, abs=0.005
    )


def test_criterion_case_from_issue():
    assert stability_criterion(12.0, 1e3, 100.0, 0.014, 0.2e-3) == pytest.approx(0.89, abs=0.005)


def test_minimum_and_recommended_tolerance():
    Bmin = minimum_tolerance(12.0, **TABLE_4_2)
    assert stability_criterion(12.0, tolerance=Bmin, **TABLE_4_2) == pytest.approx(1.0)
    Brec = recommended_tolerance(12.0, **TABLE_4_2)
    assert stability_criterion(12.0, tolerance=Brec, **TABLE_4_2) <= 0.7 + 1e-12
    assert Brec >= coast_distance(12.0, **TABLE_4_2) / 2.0


def test_coast_distance_against_simulated_free_response():
    from scipy.integrate import solve_ivp

    for m, k, c in [(12.0, 1e3, 50.0), (20.0, 1e3, 300.0), (5.0, 1e3, 141.42135623730952)]:
        v = 0.014
        sol = solve_ivp(
            lambda t, s: [s[1], -(c * s[1] + k * s[0]) / m],
            (0, 5),
            [0.0, v],
            max_step=1e-4,
            rtol=1e-10,
            atol=1e-14,
        )
        assert coast_distance(m, k, c, v) == pytest.approx(sol.y[0].max(), rel=1e-4)


def test_report_and_validation():
    r = stability_report(12.0, tolerance=1e-3, **TABLE_4_2)
    assert r.stable is False and r.meets_recommendation is False
    assert stability_report(6.0, **TABLE_4_2).criterion is None
    with pytest.raises(ValueError, match='mass'):
        stability_criterion(-1.0, tolerance=1e-3, **TABLE_4_2)
    with pytest.raises(ValueError, match='tolerance'):
        describing_function(1.0, 0.0)


@pytest.mark.parametrize('mass', [12.0, 15.0, 20.0])
def test_the_predicted_limit_cycle_is_the_one_the_relay_loop_settles_into(mass):
    """Table 4.2, B = 1 mm: the harmonic balance's larger root against the simplified
    system of 4.4.1 simulated (the cycle after a 10 mm step, 12-20 s): amplitude within
    2 % and frequency within 1 % (0.7 % and 0.3 % measured); the balance itself exact."""
    from functools import partial

    from tensegrity_control.analysis.relay_simulation import simulate_simplified
    from tensegrity_control.demand.waveforms import square

    B = 1e-3
    M = limit_cycle_amplitude(mass, tolerance=B, **TABLE_4_2)
    w = limit_cycle_frequency(mass, TABLE_4_2['stiffness'], TABLE_4_2['damping'])
    D = abs(linear_part(w, mass, TABLE_4_2['stiffness'], TABLE_4_2['damping']))
    assert TABLE_4_2['speed'] * describing_function(M, B) * D == pytest.approx(1.0, abs=1e-12)
    assert M > np.sqrt(2) * B  # the stable root: past the peak of N(M)
    r = simulate_simplified(
        mass, tolerance=B, demand=partial(square, amplitude=0.01, period=40.0), duration=20.0,
        **TABLE_4_2,
    )  # fmt: skip
    sel = r.t > 12.0
    e = (r.demand - r.y)[sel]
    assert 0.5 * (e.max() - e.min()) == pytest.approx(M, rel=0.02)
    crossings = r.t[sel][np.flatnonzero(np.diff(np.sign(e - e.mean())) != 0)]
    assert 2 * np.pi / (2 * np.mean(np.diff(crossings))) == pytest.approx(w, rel=0.01)


def test_no_limit_cycle_is_predicted_where_the_criterion_holds():
    assert np.isnan(limit_cycle_amplitude(6.0, tolerance=1e-3, **TABLE_4_2))


@pytest.mark.parametrize('mass, cycles', [(12.0, True), (6.0, False)])
def test_the_nyquist_figure_has_units_and_marks_the_intersection(mass, cycles):
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from tensegrity_control.analysis.stability_plots import plot_nyquist

    fig = plot_nyquist(mass, 1e-3)
    try:
        ax = fig.axes[0]
        assert (ax.get_xlabel(), ax.get_ylabel()) == ('Re [s]', 'Im [s]')
        marks = [line for line in ax.get_lines() if 'intersection' in line.get_label()]
        texts = ' '.join(t.get_text() for t in ax.texts)
        if cycles:
            (mark,) = marks
            w = limit_cycle_frequency(mass, TABLE_4_2['stiffness'], TABLE_4_2['damping'])
            D = linear_part(w, mass, TABLE_4_2['stiffness'], TABLE_4_2['damping'])
            assert mark.get_xdata()[0] == pytest.approx(D.real) and abs(D.imag) < 1e-12
            import re

            shown = re.search(r'w_lc = ([\d.]+) rad/s, M = ([\d.]+) mm', texts)
            assert float(shown[1]) == pytest.approx(w, rel=5e-3)  # 3 digits shown
            M = limit_cycle_amplitude(mass, tolerance=1e-3, **TABLE_4_2)
            assert float(shown[2]) * 1e-3 == pytest.approx(M, rel=5e-3)
        else:
            assert not marks and 'no limit cycle' in texts
    finally:
        plt.close(fig)
