"""Tests for npqft.specs against the thesis' worked numbers and analytic identities."""

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from npqft import specs as S

TU_711 = control.tf([21, 8.399], [2.128, 9.511, 21.87, 8.399])
TL_712 = control.tf([1.653], [1, 2.314, 1.653])
TD_713 = control.tf([1, 1.5, 0], [1, 3, 2.5])
W_72 = np.array([0.5, 1, 2, 3, 4, 5, 6, 6.6])
# Table 7.2 as printed
DELTA_72 = np.array([1.6371, 4.4214, 10.5499, 13.9899, 15.1838, 15.5307, 15.6235, 15.6380])
LD_72 = np.array([7.6782, -1.3048, -12.5075, -19.7175, -24.8792, -28.8625, -32.0981, -33.7830])


def test_worked_example_section_551():
    z = S.zeta_from_overshoot(0.1)
    assert z == pytest.approx(0.5912, abs=5e-5)
    assert S.natural_frequency_from_settling(z, 3.0) == pytest.approx(2.2555, abs=5e-5)
    # the rounded zeta does not give the printed 2.2555: the thesis used the unrounded value
    assert abs(S.natural_frequency_from_settling(0.5912, 3.0) - 2.2555) > 1e-4


def test_lower_model_readings():
    # "zeta = 0.9, e_ss = 2 %" -> w_n = 0.9 rad/s (e_ss enters as 2)
    tl = S.lower_tracking_model(0.9, 2.0)
    assert np.sqrt(tl.den[0][0][2]) == pytest.approx(0.9)
    # section 7.5 -> Eq. (7.12)
    tl = S.lower_tracking_model(0.9, 1.4)
    np.testing.assert_allclose(tl.den[0][0], [1, 2.314, 1.653], atol=6e-4)
    np.testing.assert_allclose(tl.num[0][0], [1.653], atol=6e-4)


def test_disturbance_model_is_eq_713_and_step_is_exp_cos():
    td = S.disturbance_model(1.5, 0.5)
    np.testing.assert_allclose(td.num[0][0], [1, 1.5, 0])
    np.testing.assert_allclose(td.den[0][0], [1, 3, 2.5])
    t = np.linspace(0, 8, 801)
    np.testing.assert_allclose(
        S.step_envelope(td, t), np.exp(-1.5 * t) * np.cos(0.5 * t), atol=1e-6
    )


def test_upper_model_step_matches_eq_56_and_overshoot():
    tu = S.upper_tracking_model(0.1, 3.0)
    z, wn = 0.5911550337988974, 2.2554715042601066
    t = np.linspace(0, 10, 2001)
    wd = wn * np.sqrt(1 - z**2)
    y = 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z * wn / wd * np.sin(wd * t))
    np.testing.assert_allclose(S.step_envelope(tu, t), y, atol=1e-6)
    assert y.max() - 1 == pytest.approx(0.1, abs=1e-4)


def test_added_zero_and_pole_keep_dc_gain_and_widen_band():
    tu = S.upper_tracking_model(0.1, 3.0, zeros=[2.0])
    tl = S.lower_tracking_model(0.9, 2.0, poles=[1.0])
    assert float(np.real(tu(0))) == pytest.approx(1.0)
    assert float(np.real(tl(0))) == pytest.approx(1.0)
    w = np.array([3.0])
    base = S.tracking_spread_db(
        S.upper_tracking_model(0.1, 3.0), S.lower_tracking_model(0.9, 2.0), w
    )
    assert S.tracking_spread_db(tu, tl, w)[0] > base[0] + 3


def test_table_72_columns():
    d = S.tracking_spread_db(TU_711, TL_712, W_72)
    ld = S.disturbance_loop_db(TD_713, W_72)
    # coefficients are printed to 4 significant digits: agreement to 1e-3 dB
    np.testing.assert_allclose(d, DELTA_72, atol=1e-3)
    np.testing.assert_allclose(ld, LD_72, atol=1e-3)


def test_disturbance_loop_db_is_minus_inf_where_td_exceeds_one():
    td = control.tf([2.0], [1.0])
    assert S.disturbance_loop_db(td, [1.0])[0] == -np.inf


def test_bandwidths_section_75():
    assert S.bandwidth(TU_711, -12.0) == pytest.approx(6.223, abs=5e-3)
    wb = S.bandwidth(TU_711, -3.0)
    assert S.magnitude_db(TU_711, [wb])[0] == pytest.approx(-3.0, abs=1e-9)
    # the printed 3.073 rad/s is not the -3 dB frequency of the printed Eq. (7.11)
    assert wb == pytest.approx(3.389, abs=1e-3)


def test_bandwidth_second_order_analytic():
    z, wn = 0.5, 2.0
    exact = wn * np.sqrt(1 - 2 * z**2 + np.sqrt(4 * z**4 - 4 * z**2 + 2))
    assert S.bandwidth(S.second_order(z, wn), 20 * np.log10(np.sqrt(0.5))) == pytest.approx(exact)


def test_bandwidth_never_crossing():
    with pytest.raises(ValueError, match="never falls to level_db"):
        S.bandwidth(control.tf([1.0], [1.0]), -3.0)


def test_margins_from_gamma_on_the_m_circle():
    g = 1.2
    gm, pm = S.margins_from_gamma(g)
    # gain-margin point L = -1/gm and phase-margin point L = exp(j(pm-180)) both lie on |T| = g
    for L in (-1.0 / gm, np.exp(1j * np.radians(pm - 180.0))):
        assert abs(L / (1 + L)) == pytest.approx(g)
    assert pm == pytest.approx(2 * np.degrees(np.arcsin(1 / (2 * g))))


@given(st.floats(0.6, 20.0))
@settings(max_examples=50, deadline=None)
def test_gamma_margin_roundtrip(g):
    gm, pm = S.margins_from_gamma(g)
    assert S.gamma_from_margins(gm=gm) == pytest.approx(g)
    assert S.gamma_from_margins(pm_deg=pm) == pytest.approx(g)
    assert S.gamma_from_margins(gm=gm, pm_deg=pm) == pytest.approx(g)


def test_gamma_from_margins_takes_the_stricter():
    assert S.gamma_from_margins(gm=2.0, pm_deg=60.0) == pytest.approx(min(1.0, 1.0))
    assert S.gamma_from_margins(gm=3.0, pm_deg=30.0) == pytest.approx(0.5)


@given(st.floats(0.001, 0.95))
@settings(max_examples=50, deadline=None)
def test_overshoot_roundtrip(os_):
    assert S.overshoot_from_zeta(S.zeta_from_overshoot(os_)) == pytest.approx(os_)


def test_bad_inputs():
    with pytest.raises(ValueError, match=r"overshoot must lie in \(0.0, 1.0\)"):
        S.zeta_from_overshoot(1.5)
    with pytest.raises(ValueError, match="settling_time must be a finite number > 0"):
        S.natural_frequency_from_settling(0.5, -1)
    with pytest.raises(ValueError, match="zeta must be >= 0.707"):
        S.lower_tracking_model(0.5, 2.0)
    with pytest.raises(ValueError, match="zeros must be positive finite corner"):
        S.upper_tracking_model(0.1, 3.0, zeros=[-1.0])
    with pytest.raises(ValueError, match="gm must be a ratio > 1"):
        S.gamma_from_margins(gm=0.5)
    with pytest.raises(ValueError, match="give at least one of gm"):
        S.gamma_from_margins()
    with pytest.raises(ValueError, match="b must be a finite number >= 0"):
        S.disturbance_model(1.0, -1.0)


def test_qftspecs_validation():
    ok = S.QFTSpecs(1.2, TU_711, TL_712, TD_713, freqs=W_72)
    assert ok.kinds == ("stability", "tracking", "output_disturbance")
    assert ok.gamma_db == pytest.approx(20 * np.log10(1.2))
    np.testing.assert_allclose(ok.tracking_spread_db(W_72), DELTA_72, atol=1e-3)
    with pytest.raises(ValueError, match="gamma must be a finite number > 0, got 0"):
        S.QFTSpecs(0)
    with pytest.raises(ValueError, match="gamma must be a finite number > 0, got -1"):
        S.QFTSpecs(-1.0)
    with pytest.raises(ValueError, match="tracking_lower lies above tracking_upper at w ="):
        S.QFTSpecs(1.2, TL_712, TU_711, freqs=W_72)
    with pytest.raises(ValueError, match="must be given together"):
        S.QFTSpecs(1.2, tracking_upper=TU_711)
    with pytest.raises(TypeError, match="output_disturbance must be a control.TransferFunction"):
        S.QFTSpecs(1.2, output_disturbance="0.5")
    with pytest.raises(ValueError, match="output_disturbance must be a positive finite magn"):
        S.QFTSpecs(1.2, output_disturbance=-0.5)
    with pytest.raises(ValueError, match="freqs must be strictly increasing"):
        S.QFTSpecs(1.2, freqs=[1.0, 0.5])
    with pytest.raises(ValueError, match="control_effort must be a positive finite magnitude"):
        S.QFTSpecs(1.2, control_effort=-2.0)


def test_qftspecs_magnitudes():
    s = S.QFTSpecs(1.2, output_disturbance=TD_713, input_disturbance=0.3, control_effort=TD_713)
    w = np.array([1.0, 2.0])
    np.testing.assert_allclose(s.magnitude("input_disturbance", w), [0.3, 0.3])
    np.testing.assert_allclose(s.magnitude("control_effort", w), np.abs(TD_713(1j * w)))
    np.testing.assert_allclose(s.magnitude("stability", w), [1.2, 1.2])
    with pytest.raises(ValueError, match="these specs have no tracking models"):
        s.tracking_spread_db(w)


def test_eq_711_is_second_order_with_added_zero_and_pole():
    # Eq. (7.11) factors as a second-order model times (1 + s/0.4)/(1 + s/0.47) (§5.6)
    tu = control.tf([21, 8.399], [2.128, 9.511, 21.87, 8.399])
    r = np.roots([2.128, 9.511, 21.87, 8.399])
    c = r[np.argmax(r.imag)]
    wn, z = abs(c), -c.real / abs(c)
    p = -r[np.isreal(r)].real[0]
    ours = S.add_zeros_poles(S.second_order(z, wn), zeros=[8.399 / 21], poles=[p])
    w = np.geomspace(0.05, 50, 200)
    np.testing.assert_allclose(ours(1j * w), tu(1j * w), rtol=1e-3)
    # and its step response has the overshoot and settling time quoted in section 7.5
    t = np.linspace(0, 15, 15001)
    y = S.step_envelope(tu, t)
    assert y.max() - 1 == pytest.approx(0.17, abs=0.005)
    assert t[np.flatnonzero(np.abs(y - 1) > 0.02)[-1] + 1] == pytest.approx(5.0, abs=0.1)


def test_qftspecs_array_bounds_need_freqs():
    with pytest.raises(ValueError, match="input_disturbance given as an array needs freqs"):
        S.QFTSpecs(1.2, input_disturbance=[0.1, 0.2])
    with pytest.raises(ValueError, match="must have one value per frequency"):
        S.QFTSpecs(1.2, input_disturbance=[0.1, 0.2], freqs=[1.0, 2.0, 3.0])
    s = S.QFTSpecs(1.2, input_disturbance=[0.1, 0.2], freqs=[1.0, 2.0])
    np.testing.assert_allclose(s.magnitude("input_disturbance", [1.0, 2.0]), [0.1, 0.2])


def test_qftspecs_output_disturbance_as_constant_magnitude():
    """A float is a constant |T_D| (like input_disturbance): same bound as the array form."""
    s = S.QFTSpecs(1.2, output_disturbance=0.5)
    w = np.array([1.0, 2.0, 5.0])
    np.testing.assert_allclose(s.magnitude("output_disturbance", w), 0.5)
    assert s.kinds == ("stability", "output_disturbance")
    sa = S.QFTSpecs(1.2, output_disturbance=[0.5, 0.5, 0.5], freqs=w)
    np.testing.assert_allclose(sa.magnitude("output_disturbance", w), 0.5)


def test_gamma_below_one_warns_only_when_certainly_infeasible():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        S.QFTSpecs(0.5)  # allowed: feasible for a loop without integral action
        S.QFTSpecs(0.8, output_disturbance=0.5)  # 0.8 + 0.5 >= 1: T + S = 1 possible
        S.QFTSpecs(1.2, output_disturbance=TD_713)
    # |T| <= 0.5 and |S| <= 0.3 cannot both hold: |T| + |S| >= |T + S| = 1
    with pytest.warns(UserWarning, match=r"gamma = 0.5 < 1 with output_disturbance"):
        S.QFTSpecs(0.5, output_disturbance=0.3)
    # T_D -> 0 at low frequency: with gamma < 1 certainly infeasible there
    with pytest.warns(UserWarning, match=r"no loop can meet both"):
        S.QFTSpecs(0.9, output_disturbance=TD_713)


# --------------------------------------------------------------------------------------
# step_peak / upper_tracking_from_peak (Eq. 7.9-7.11 with given overshoot and peak time)
# --------------------------------------------------------------------------------------


@settings(max_examples=20, deadline=None)
@given(st.floats(0.2, 0.9), st.floats(0.5, 5.0))
def test_step_peak_second_order_is_eq_56(zeta, wn):
    # analytic: M_p = exp(-ζπ/√(1-ζ²)) at t_p = π/(ω_n √(1-ζ²))
    os_, tp = S.step_peak(S.second_order(zeta, wn), t_end=30.0, n=300001)
    d = np.sqrt(1 - zeta**2)
    # the peak is sampled on a grid of step h = 30/300000: a sample lies within h/2 of t_p,
    # where y = M_p + y''(t_p) (t - t_p)²/2 and |y''(t_p)| = ω_n² e^{-ζ ω_n t_p} <= ω_n²
    h = 30.0 / 300000
    assert os_ == pytest.approx(np.exp(-zeta * np.pi / d), abs=0.5 * wn**2 * (h / 2) ** 2 + 1e-12)
    assert tp == pytest.approx(np.pi / (wn * d), abs=1e-4)


def test_upper_tracking_from_peak_without_extras_inverts_eq_56():
    zeta = S.zeta_from_overshoot(0.12)
    tp = np.pi / (2.5 * np.sqrt(1 - zeta**2))
    fit = S.upper_tracking_from_peak(0.12, tp)
    assert fit.success
    assert fit.zeta == pytest.approx(zeta, rel=1e-4)
    assert fit.wn == pytest.approx(2.5, rel=1e-4)


def test_upper_tracking_from_peak_recovers_printed_eq_711():
    # independent: the printed Eq. 7.11, its step response on a dense grid (control), and its
    # factored (ζ, ω_n) from the roots; solving for that overshoot / peak time gives them back
    tu = control.tf([21, 8.399], [2.128, 9.511, 21.87, 8.399])
    r = np.roots([2.128, 9.511, 21.87, 8.399])
    c = r[np.argmax(r.imag)]
    wn, z = abs(c), -c.real / abs(c)
    p = -r[np.isreal(r)].real[0]
    t = np.linspace(0, 20, 200001)
    y = np.asarray(control.step_response(tu, T=t).outputs).ravel()
    os_, tp = y.max() / y[-1] - 1, t[np.argmax(y)]
    fit = S.upper_tracking_from_peak(os_, tp, zeros=[8.399 / 21], poles=[p])
    assert fit.zeta == pytest.approx(z, rel=2e-3)
    assert fit.wn == pytest.approx(wn, rel=2e-3)
    assert fit.overshoot == pytest.approx(os_, abs=1e-5)
    assert fit.peak_time == pytest.approx(tp, abs=1e-3)
    # and the model is Eq. 7.11 (to its printed 4 digits)
    w = np.geomspace(0.05, 50, 100)
    np.testing.assert_allclose(fit.model(1j * w), tu(1j * w), rtol=3e-3)


def test_upper_tracking_from_peak_meets_other_specs():
    fit = S.upper_tracking_from_peak(0.08, 2.0, zeros=[0.4], poles=[0.47])
    t = np.linspace(0, 20, 200001)
    y = np.asarray(control.step_response(fit.model, T=t).outputs).ravel()
    assert y.max() - 1 == pytest.approx(0.08, abs=1e-4)
    assert t[np.argmax(y)] == pytest.approx(2.0, abs=2e-3)


def test_step_peak_and_fit_bad_inputs():
    with pytest.raises(TypeError, match="model must be a control.TransferFunction"):
        S.step_peak([1, 2])
    with pytest.raises(ValueError, match="strictly proper"):
        S.step_peak(control.tf([1, 1], [1, 1]))
    with pytest.raises(ValueError, match="no pole at s = 0"):
        S.step_peak(control.tf([1], [1, 1, 0]))
    with pytest.raises(ValueError, match="n must be an integer >= 2"):
        S.step_peak(S.second_order(0.5, 1.0), n=1)
    with pytest.raises(ValueError, match="t_end"):
        S.step_peak(S.second_order(0.5, 1.0), t_end=-1.0)
    with pytest.raises(ValueError, match="overshoot"):
        S.upper_tracking_from_peak(0.0, 1.0)
    with pytest.raises(ValueError, match="peak_time"):
        S.upper_tracking_from_peak(0.1, -1.0)
    with pytest.raises(ValueError, match="zeros must be positive"):
        S.upper_tracking_from_peak(0.1, 1.0, zeros=[-1.0])
    with pytest.raises(ValueError, match="x0 must be"):
        S.upper_tracking_from_peak(0.1, 1.0, x0=(0.5,))


# --------------------------------------------------------------------------------------
# the package split: freqs argument, lti.freqresp, stable tracking models
# --------------------------------------------------------------------------------------


def test_freqs_argument_and_deprecated_w():
    tu = control.tf([1.0], [0.5, 1.0])
    tl = control.tf([1.0], [2.0, 1.0])
    w = np.array([0.5, 2.0])
    # by hand: 20log10|1/(1 + 0.5jw)| - 20log10|1/(1 + 2jw)|
    expect = 10 * np.log10((1 + 4 * w**2) / (1 + 0.25 * w**2))
    np.testing.assert_allclose(S.tracking_spread_db(tu, tl, w), expect)
    np.testing.assert_allclose(S.tracking_spread_db(tu, tl, freqs=w), expect)
    with pytest.warns(DeprecationWarning, match="argument w is deprecated"):
        np.testing.assert_allclose(S.tracking_spread_db(tu, tl, w=w), expect)
    sp = S.QFTSpecs(1.2, tu, tl, output_disturbance=0.5)
    np.testing.assert_allclose(sp.tracking_spread_db(freqs=w), expect)
    np.testing.assert_allclose(sp.magnitude("output_disturbance", freqs=w), [0.5, 0.5])
    with pytest.warns(DeprecationWarning, match="argument w is deprecated"):
        np.testing.assert_allclose(sp.magnitude("stability", w=w), [1.2, 1.2])
    with pytest.raises(TypeError, match="not both"), pytest.warns(DeprecationWarning):
        sp.magnitude("stability", w, w=w)
    with pytest.raises(TypeError, match="missing the argument freqs"):
        sp.magnitude("stability")


def test_magnitude_db_discrete_and_callable_through_lti_freqresp():
    # 1/(1 - 0.5 z^-1) = z/(z - 0.5) at z = 1: 2, i.e. 6.0206 dB
    dz = control.tf([1.0, 0.0], [1.0, -0.5], 0.1)
    assert S.magnitude_db(dz, [0.0])[0] == pytest.approx(20 * np.log10(2.0))
    assert S.magnitude_db(lambda f: 10.0 / (1j * f), [10.0])[0] == pytest.approx(0.0)
    with pytest.raises(TypeError, match="model must be a control.TransferFunction or callable"):
        S.magnitude_db("x", [1.0])


def test_qftspecs_rejects_unstable_tracking_models():
    stable = control.tf([1.0], [1.0, 1.0])
    unstable = control.tf([1.0], [1.0, -1.0])
    with pytest.raises(ValueError, match="tracking_upper must be a stable model"):
        S.QFTSpecs(1.2, unstable, stable)
    with pytest.raises(ValueError, match="tracking_lower must be a stable model"):
        S.QFTSpecs(1.2, stable, control.tf([1.0], [1.0, 0.0, 1.0]))  # poles +-j
