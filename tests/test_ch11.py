"""Chapter 11: the vector margin against 1/‖S‖∞ on analytic loops, and the chapter module."""

import control
import numpy as np
import pytest
from scipy import optimize

from npqft.lti import freqresp
from npqft.verify import vector_margin

W = np.geomspace(1e-3, 1e3, 20001)


def test_vector_margin_of_an_integrator_loop_closed_form():
    # L = k/(s(s+1)): |1+L|² = ((k - ω²)² + ω²)/(ω⁴ + ω²); minimised by hand with k = 1 at
    # ω² = (1 + √3)/2
    vm = vector_margin(control.tf([1.0], [1.0, 1.0, 0.0]), W)
    x = (1 + np.sqrt(3)) / 2
    exact = np.sqrt((x * x - x + 1) / (x * x + x))
    assert vm.margin == pytest.approx(exact, rel=1e-6)
    assert vm.freq == pytest.approx(np.sqrt(x), rel=1e-3)


@pytest.mark.parametrize(
    "L",
    [
        control.tf([4.0], [1.0, 2.0, 1.0]),  # 4/(s+1)^2
        control.tf([2.0, 2.0], [1.0, 0.5, 1.0, 0.0]),  # 2(s+1)/(s(s²+0.5s+1))
        control.tf([10.0], [1.0, 6.0, 11.0, 6.0]),  # 10/((s+1)(s+2)(s+3))
    ],
)
def test_vector_margin_is_one_over_the_sensitivity_peak(L):
    S = control.feedback(control.tf([1.0], [1.0]), L)  # 1/(1 + L)
    # ‖S‖∞ independently: maximise |S(jω)| with a bounded scalar search from the grid peak
    s_mag = np.abs(freqresp(S, W))
    i = int(np.argmax(s_mag))
    lo, hi = np.log(W[max(i - 1, 0)]), np.log(W[min(i + 1, W.size - 1)])
    res = optimize.minimize_scalar(lambda x: -abs(freqresp(S, np.exp([x]))[0]),
                                   bounds=(lo, hi), method="bounded")  # fmt: skip
    vm = vector_margin(L, W)
    # on a grid the minimum can only be missed from above, here by < 1e-5 (20001 points)
    assert 1 / -res.fun * (1 - 1e-9) <= vm.margin <= 1 / -res.fun * (1 + 1e-5)
    assert vm.sensitivity_peak_db == pytest.approx(20 * np.log10(-res.fun), abs=1e-3)
    assert vm.ok and len(vm.table()) == W.size


def test_vector_margin_of_a_template_takes_the_worst_point():
    w = np.array([1.0, 2.0])
    pts = np.array([[-0.5 + 0j, -0.2 + 0j], [-0.8 + 0j, 0.3 + 0j]])
    vm = vector_margin(pts, w, level=0.3)
    np.testing.assert_allclose(vm.distance, [0.2, 0.8])
    assert vm.margin == pytest.approx(0.2) and vm.freq == 1.0 and not vm.ok
    assert "not above 0.3" in vm.message
    assert vm.summary()["margin"] == pytest.approx(0.2)


def test_vector_margin_errors():
    with pytest.raises(ValueError, match="shape"):
        vector_margin(np.ones(3), [1.0, 2.0])
    with pytest.raises(ValueError, match="level"):
        vector_margin(np.ones(2), [1.0, 2.0], level=-1)


# ------------------------------------------------------------------ the chapter module


def _synthetic_ltie():
    from scipy import signal

    from npqft.chapters._ch11_data import _finish

    rng = np.random.default_rng(4)
    dt, n = 0.01, 4096
    u = rng.standard_normal((6, n))
    gains = np.linspace(0.8, 1.2, 6)[:, None]
    y = gains * signal.lfilter([0.02], [1.0, -0.98], u, axis=-1)
    y = y + 0.01 * rng.standard_normal(y.shape)
    w = np.array([0.5, 1.0, 2.0, 4.0])
    dense = np.geomspace(0.3, 8.0, 30)
    opts = {"width": 0.4}
    return _finish("synthetic", u, y, dt, w, opts, dense, opts, (0, 1))


def test_inverse_section_identity_and_template_invariance():
    from npqft.chapters._ch11_sections import inverse_section

    lt = _synthetic_ltie()
    res = inverse_section(lt, 50.0)
    assert res["identity_error"] < 1e-12  # Λ̂ P̂_H1 = γ² on every record and frequency
    assert res["nichols_size_change"] < 1e-9  # a series Λ(jω) only moves a template
    lam = np.abs(freqresp(res["compensator"].model, lt.freqs))
    np.testing.assert_allclose(res["radius_ratio"], lam, rtol=1e-9)
    assert res["compensator"].ok


def test_schema_includes_the_time_domain_parameters_and_fast_settings():
    from npqft.chapters import ch11, schema

    assert schema("ch11") is ch11.SCHEMA
    names = ch11.SCHEMA.names
    assert {p.name for p in ch11.TIME_DOMAIN_PARAMS} <= set(names)
    assert {"fast", "output_dir", "rolloff", "confidence"} <= set(names)
    s = ch11.settings(ch11.SCHEMA.check({"fast": True}))
    assert s.levels.size == 4 and s.zeta0.size == 2 and s.ex2_maxiter == 40
    full = ch11.settings(ch11.SCHEMA.check({}))
    assert full.levels.size == 7 and full.ex2_maxiter == 60


def test_figure_rows_use_the_report_statuses():
    from npqft import report
    from npqft.chapters import ch11

    rows = ch11.figure_rows()
    assert [r[0] for r in rows] == [f"11.{i}" for i in range(1, 8)]
    assert all(r[2] in report.FIGURE_STATUSES for r in rows)
    assert "Fig. 11.7" in report.figure_table(rows)


def test_time_domain_joint_floor_settings_are_cheap_in_fast_mode():
    from npqft.chapters import _ch11_time as T

    fast, full = T._settings({"fast": True}), T._settings({"fast": False})
    assert fast["td_joint_records"] == 1 and full["td_joint_records"] == 4
    assert full["td_joint_grid"] == 0.2
