"""Tests of npqft.nmp: discrete Hilbert transform, MP equivalent and all-pass phase.

References are analytic: closed-form Hilbert impulse responses (Eq. (5.49), (5.53)),
scipy.signal.hilbert (Marple's analytic signal), exact all-pass phases of a delay
(-wT), a right-half-plane zero (-2 atan(w tau)) and an unstable pole, and the parametric
minimum-phase equivalent obtained by reflecting right-half-plane roots (computed here in
the tests, independently of the library).

Tolerances (stated, measured values in comments):
- fit route ("fit", rational fit + FFT Hilbert on 32768 bilinear-uniform intervals) on exact
  rational data: 1e-3 deg (measured ~1e-4 deg).
- Bode route ("bode", gain-phase integral on a dense non-uniform grid, 1500 random
  log-spaced points over 1e-3..1e4 rad/s, spline interpolation): 0.05 deg in 0.1..100 rad/s
  for damping >= 0.3 (measured ~0.005-0.02 deg); the two routes agree to 0.05 deg there.
"""

from __future__ import annotations

import contextlib
import warnings

import control
import numpy as np
import pytest
import scipy.signal as sig
from hypothesis import given, settings
from hypothesis import strategies as st

from npqft.fit import PoorFitWarning, fit_frequency_response
from npqft.nmp import (
    MIN_FREQS,
    BandEdgeWarning,
    NMPResult,
    bode_minimum_phase,
    discrete_hilbert,
    hilbert_minimum_phase,
    is_minimum_phase,
    minimum_phase_equivalent,
    nmp_decomposition,
)

B_719 = np.array([-0.006865, -0.005483, -0.5461, 3.529, -18.22, 116.5, 83.06, -254.2])
A_719 = np.array([1, 3.276, 92.68, 122.4, 2368, 2568, 549.4, -3046])

FIT_TOL_DEG = 1e-3
BODE_TOL_DEG = 0.05


@contextlib.contextmanager
def warnings_as_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def _dense_grid(n=1500, lo=1e-3, hi=1e4, seed=0):
    rng = np.random.default_rng(seed)
    return np.exp(np.sort(rng.uniform(np.log(lo), np.log(hi), n)))


def _mp_plant(s):
    # stable, minimum phase, type 0, relative degree 2, one resonance (zeta = 0.3)
    return 10.0 * (s + 2) / ((s + 1) * (s**2 + 3.0 * s + 25))


def _reflected_phase(b, a, w):
    """Exact MP phase: reflect RHP roots of B/A into the LHP (continuous over w)."""
    z, p = np.roots(b), np.roots(a)
    z = np.where(z.real > 0, -np.conj(z), z)
    p = np.where(p.real > 0, -np.conj(p), p)
    s = 1j * w[:, None]
    P = abs(b[0] / a[0]) * np.prod(s - z, axis=1) / np.prod(s - p, axis=1)
    return np.unwrap(np.angle(P))


# --------------------------------------------------------------------------------------
# discrete Hilbert transform
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [63, 64, 1, 2, 7])
def test_discrete_hilbert_is_imag_of_marple_analytic_signal(n):
    x = np.random.default_rng(n).standard_normal(n)
    np.testing.assert_allclose(discrete_hilbert(x), np.imag(sig.hilbert(x)), atol=1e-12)


def test_discrete_hilbert_along_axis():
    x = np.random.default_rng(0).standard_normal((3, 32))
    np.testing.assert_allclose(discrete_hilbert(x.T, axis=0).T, discrete_hilbert(x), atol=1e-12)


@pytest.mark.parametrize("n", [31, 32])
def test_discrete_hilbert_impulse_response_closed_form(n):
    delta = np.zeros(n)
    delta[0] = 1.0
    h = discrete_hilbert(delta)
    k = np.arange(1, n)
    if n % 2:  # Eq. (5.53)
        ref = (1.0 / np.tan(np.pi * k / n) - np.cos(np.pi * k) / np.sin(np.pi * k / n)) / n
    else:  # Eq. (5.49) with cot(pi n / N)
        ref = 2.0 / n * np.sin(np.pi * k / 2) ** 2 / np.tan(np.pi * k / n)
    assert h[0] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(h[1:], ref, atol=1e-12)


def test_discrete_hilbert_cos_to_sin():
    n = np.arange(100)
    for k in (1, 7, 49):
        c = np.cos(2 * np.pi * k * n / 100 + 0.3)
        s = np.sin(2 * np.pi * k * n / 100 + 0.3)
        np.testing.assert_allclose(discrete_hilbert(c), s, atol=1e-12)


def test_hilbert_minimum_phase_discrete_filter_exact():
    # a discrete minimum-phase filter: zeros and poles inside the unit circle
    b = np.real(np.poly([0.8, -0.5 + 0.6j, -0.5 - 0.6j]))
    a = np.real(np.poly([0.9 * np.exp(1j), 0.9 * np.exp(-1j), -0.3]))
    th = np.linspace(0, np.pi, 4097)
    _, H = sig.freqz(b, a, th)
    phi = hilbert_minimum_phase(np.log(np.abs(H)))
    np.testing.assert_allclose(phi, np.unwrap(np.angle(H)), atol=1e-9)


def test_hilbert_minimum_phase_nmp_filter_gives_reflected_phase():
    b = np.array([1.0, -2.0])  # zero at z = 2 (outside)
    th = np.linspace(0, np.pi, 2049)
    _, H = sig.freqz(b, 1, th)
    _, Hm = sig.freqz([2.0, -1.0], 1, th)  # zero reflected to 1/2, same magnitude
    np.testing.assert_allclose(np.abs(H), np.abs(Hm), rtol=1e-12)
    np.testing.assert_allclose(hilbert_minimum_phase(np.log(np.abs(H))), np.angle(Hm), atol=1e-9)


# --------------------------------------------------------------------------------------
# Bode gain-phase integral
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("interpolation", ["spline", "linear"])
def test_bode_constant_slope_and_first_order(interpolation):
    w = np.logspace(-2, 2, 200)
    # |1/s^2|: constant -40 dB/dec -> -180 deg everywhere (end slopes estimated)
    phi = bode_minimum_phase(w, 1 / w**2, interpolation=interpolation)
    np.testing.assert_allclose(np.degrees(phi), -180.0, atol=1e-9)
    # 1/(s+1) with the asymptotes given
    w = np.logspace(-4, 4, 2000)
    phi = bode_minimum_phase(
        w, np.abs(1 / (1j * w + 1)), end_slopes_db=(0, -20), interpolation=interpolation
    )
    np.testing.assert_allclose(phi, -np.arctan(w), atol=2e-5)


def test_bode_query_outside_and_inside_grid():
    w = np.logspace(-3, 3, 800)
    mag = np.abs(1 / (1j * w + 1))
    q = np.array([1e-4, 0.5, 2.0, 1e4])
    phi = bode_minimum_phase(w, mag, at=q, end_slopes_db=(0, -20))
    np.testing.assert_allclose(phi, -np.arctan(q), atol=1e-3)


# --------------------------------------------------------------------------------------
# minimum-phase equivalent and all-pass phase
# --------------------------------------------------------------------------------------
def test_mp_system_has_zero_allpass_phase_both_routes():
    w = _dense_grid()
    s = 1j * w
    P = _mp_plant(s)
    band = (w > 0.1) & (w < 100)
    r_fit = nmp_decomposition(w, P, method="fit")
    r_bode = nmp_decomposition(w, P, method="bode", end_slopes_db=(0, -40))
    assert isinstance(r_fit, NMPResult) and r_fit.method == "fit"
    assert np.max(np.abs(np.degrees(r_fit.allpass_phase))) < FIT_TOL_DEG
    assert np.max(np.abs(np.degrees(r_bode.allpass_phase[band]))) < BODE_TOL_DEG
    assert not r_fit.is_nmp and not r_bode.is_nmp
    for r in (r_fit, r_bode):
        np.testing.assert_allclose(np.abs(r.mp_response), np.abs(P), rtol=1e-12)
        np.testing.assert_allclose(np.exp(1j * r.phase), P / np.abs(P), atol=1e-12)
        np.testing.assert_allclose(
            np.angle(r.mp_response * np.exp(1j * r.allpass_phase) / P), 0, atol=1e-9
        )


def test_delay_allpass_phase_is_minus_w_T():
    T = 0.02
    w = _dense_grid()
    s = 1j * w
    P = _mp_plant(s) * np.exp(-s * T)
    band = (w > 0.1) & (w < 100)
    # Bode route: the delay adds nothing to |P|, so the all-pass is -wT on the whole grid
    _, ap = minimum_phase_equivalent(w, P, method="bode", end_slopes_db=(0, -40))
    np.testing.assert_allclose(np.degrees(ap[band]), np.degrees(-w[band] * T), atol=BODE_TOL_DEG)
    # fit route with the delay known
    fit = fit_frequency_response(w, P, 1, 3, delay=T)
    _, ap = minimum_phase_equivalent(w, P, method="fit", fit=fit)
    np.testing.assert_allclose(np.degrees(ap), np.degrees(-w * T), atol=FIT_TOL_DEG)
    # fit route without telling it: a rational fit over a band where wT <= 2
    wb = np.logspace(-1, 2, 300)
    Pb = _mp_plant(1j * wb) * np.exp(-1j * wb * T)
    _, ap = minimum_phase_equivalent(wb, Pb, method="fit", orders=(5, 7))
    np.testing.assert_allclose(np.degrees(ap), np.degrees(-wb * T), atol=0.5)


def test_rhp_zero_allpass_phase():
    tau = 0.5
    w = _dense_grid()
    s = 1j * w
    P = _mp_plant(s) * (1 - tau * s)
    ref = np.degrees(-2 * np.arctan(w * tau))
    band = (w > 0.1) & (w < 100)
    r = nmp_decomposition(w, P, method="fit")
    np.testing.assert_allclose(np.degrees(r.allpass_phase), ref, atol=FIT_TOL_DEG)
    assert r.is_nmp
    r = nmp_decomposition(w, P, method="bode", end_slopes_db=(0, -20))
    np.testing.assert_allclose(np.degrees(r.allpass_phase[band]), ref[band], atol=BODE_TOL_DEG)


def test_unstable_pole_allpass_phase():
    # P = 1/(s - 2) = -1 * (s + 2)/(2 - s) * 1/(s + 2): MP equivalent -1/(s + 2) (the sign
    # is the negative DC gain, kept in mp_response), all-pass 2 atan(w/2) (low limit 0)
    w = _dense_grid()
    P = 1.0 / (1j * w - 2.0)
    ref = 2 * np.arctan(w / 2)
    r = nmp_decomposition(w, P, method="fit", orders=(0, 1))
    assert r.sign == -1.0
    np.testing.assert_allclose(r.allpass_phase, ref, atol=np.radians(FIT_TOL_DEG))
    r = nmp_decomposition(w, P, method="bode", end_slopes_db=(0, -20))
    assert r.sign == -1.0
    band = (w > 0.1) & (w < 100)
    np.testing.assert_allclose(r.allpass_phase[band], ref[band], atol=np.radians(BODE_TOL_DEG))


def test_routes_agree_on_dense_nonuniform_grid():
    # NMP plant: RHP zero, delay and a resonance; Bode route vs fit route (known delay)
    T, tau = 0.01, 0.2
    w = _dense_grid(seed=5)
    s = 1j * w
    P = _mp_plant(s) * (1 - tau * s) * np.exp(-s * T)
    fit = fit_frequency_response(w, P, 2, 3, delay=T)
    _, ap_fit = minimum_phase_equivalent(w, P, method="fit", fit=fit)
    _, ap_bode = minimum_phase_equivalent(w, P, method="bode", end_slopes_db=(0, -20))
    band = (w > 0.1) & (w < 100)
    diff = np.degrees(np.abs(ap_fit - ap_bode))[band]
    assert diff.max() < BODE_TOL_DEG


def test_thesis_eq_7_19_fit_route_matches_root_reflection():
    # the fitted NMP driveline nominal of Eq. (7.19): 3 RHP poles and 4 RHP zeros,
    # on a uniform template-like grid 0.5..100 rad/s
    w = np.linspace(0.5, 100, 400)
    P = np.polyval(B_719, 1j * w) / np.polyval(A_719, 1j * w)
    r = nmp_decomposition(w, P, method="fit", orders=(7, 7))
    assert r.fit is not None and r.fit.error.max_relative < 1e-8
    exact = _reflected_phase(B_719, A_719, w)
    np.testing.assert_allclose(np.degrees(r.mp_phase), np.degrees(exact), atol=FIT_TOL_DEG)
    ap_exact = np.unwrap(np.angle(P)) - exact
    ap_exact -= 2 * np.pi * np.round((ap_exact[0] - r.allpass_phase[0]) / (2 * np.pi))
    np.testing.assert_allclose(r.allpass_phase, ap_exact, atol=np.radians(FIT_TOL_DEG))
    assert r.is_nmp and r.max_allpass_deg > 90


def test_thesis_literal_linear_grid_truncation():
    # the thesis' uniform grid in w (32768 points): with the grid ending at the top of the
    # band the truncated kernel costs degrees (measured 5.3 deg); 10x wider is close
    # (0.044 deg); the default bilinear grid is exact to ~1e-6 deg (test above)
    w = np.linspace(0.5, 100, 400)
    P = np.polyval(B_719, 1j * w) / np.polyval(A_719, 1j * w)
    exact = np.degrees(_reflected_phase(B_719, A_719, w))
    err = []
    for w_max in (100.0, 1000.0):
        r = nmp_decomposition(w, P, orders=(7, 7), grid="linear", w_max=w_max)
        err.append(np.max(np.abs(np.degrees(r.mp_phase) - exact)))
    # measured 5.3 and 0.044 deg; the first only has to show the truncation costs more
    # than the fit tolerance FIT_TOL_DEG by far, the second that 10x wider cures it to
    # within 0.1 deg (2x measured: the truncated kernel's tail is not bounded here)
    assert err[0] > 1.0 and err[1] < 0.1
    with pytest.raises(ValueError, match="w_max must be >= freqs\\[-1\\] = 100.0, got 50.0"):
        nmp_decomposition(w, P, orders=(7, 7), grid="linear", w_max=50.0)
    with pytest.raises(ValueError, match="grid='linear' needs a model with finite nonzero gain"):
        nmp_decomposition(w, 1 / (1j * w), orders=(0, 1), grid="linear")
    with pytest.raises(ValueError, match="grid must be 'bilinear' or 'linear', got 'log'"):
        nmp_decomposition(w, P, orders=(7, 7), grid="log")


def test_bode_route_needs_a_wide_grid():
    # documented limitation: on the QFT band only, the gain-phase integral misses the
    # magnitude outside it; on a wide dense grid the same band is accurate
    tau = 0.5
    narrow = np.linspace(0.5, 20, 200)
    wide = _dense_grid()
    res = []
    for w in (narrow, wide):
        s = 1j * w
        P = _mp_plant(s) * (1 - tau * s)
        _, ap = minimum_phase_equivalent(w, P, method="bode")
        band = (w > 0.5) & (w < 20)
        res.append(np.max(np.abs(np.degrees(ap[band] + 2 * np.arctan(w[band] * tau)))))
    assert res[0] > 1.0 and res[1] < BODE_TOL_DEG


def test_is_minimum_phase():
    w = _dense_grid()
    s = 1j * w
    assert is_minimum_phase(w, _mp_plant(s), end_slopes_db=(0, -40))
    assert not is_minimum_phase(w, _mp_plant(s) * (1 - 0.5 * s), end_slopes_db=(0, -20))
    assert not is_minimum_phase(w, _mp_plant(s) * np.exp(-0.05 * s), end_slopes_db=(0, -40))
    assert is_minimum_phase(w, _mp_plant(s), method="fit")
    # the tolerance: a 1e-5 s delay reaches 5.7 deg at 1e4 rad/s
    Pd = _mp_plant(s) * np.exp(-1e-5 * s)
    assert is_minimum_phase(w, Pd, tol_deg=6.0, end_slopes_db=(0, -40))
    assert not is_minimum_phase(w, Pd, tol_deg=5.0, end_slopes_db=(0, -40))


@settings(max_examples=15, deadline=None)
@given(
    poles=st.lists(st.floats(0.05, 50.0), min_size=1, max_size=3),
    zeros=st.lists(st.floats(0.05, 50.0), min_size=0, max_size=2),
    gain=st.floats(0.01, 100.0),
)
def test_property_random_mp_systems_have_zero_allpass(poles, zeros, gain):
    poles = np.unique(np.round(poles, 2))
    zeros = np.unique(np.round(zeros, 2))
    zeros = zeros[: poles.size]  # proper
    b = gain * np.real(np.poly(-zeros)) if zeros.size else np.array([gain])
    a = np.real(np.poly(-poles))
    w = np.logspace(-3, 4, 700)
    P = np.polyval(b, 1j * w) / np.polyval(a, 1j * w)
    r = nmp_decomposition(w, P, method="fit", orders=(zeros.size, poles.size))
    assert np.max(np.abs(np.degrees(r.allpass_phase))) < FIT_TOL_DEG
    rel_deg = 20.0 * (zeros.size - poles.size)
    _, ap = minimum_phase_equivalent(w, P, method="bode", end_slopes_db=(0, rel_deg))
    band = (w > 1e-2) & (w < 1e3)
    assert np.max(np.abs(np.degrees(ap[band]))) < BODE_TOL_DEG


# --------------------------------------------------------------------------------------
# band edges, short grids (review G item 7)
# --------------------------------------------------------------------------------------
W_REV = np.linspace(0.2, 20, 200)  # the reviewer's grid
Q_REV = np.array([1.0, 5.0, 10.0, 19.0])
T_REV = 0.05


def _reviewer_case(w):
    s = 1j * w
    return 9.0 / (s**2 + 1.8 * s + 9.0) * np.exp(-T_REV * s)


def test_short_grid_is_rejected_with_the_minimum():
    w = np.array([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=f"at least {MIN_FREQS} frequencies .* got 3"):
        minimum_phase_equivalent(w, _reviewer_case(w))
    w = np.logspace(-1, 1, MIN_FREQS - 1)
    for method in ("fit", "bode"):
        with pytest.raises(ValueError, match=f"got {MIN_FREQS - 1}"):
            nmp_decomposition(w, _reviewer_case(w), method=method)
    w = np.logspace(-1, 1, MIN_FREQS)
    nmp_decomposition(w, 1 / (1j * w + 1), method="fit", orders=(0, 1))  # accepted


def test_band_edge_error_estimate_matches_a_wrong_end_slope():
    # documented estimate: a slope error of D dB/decade beyond the top end changes the phase
    # at a factor k below it by (D/20)(2/pi) chi_2(1/k) rad (19, 12, 3.7 deg for D = 20)
    w = np.logspace(-2, 1, 600)
    mag = np.abs(9.0 / ((1j * w) ** 2 + 1.8j * w + 9.0))
    for k, ref_deg in ((2, 18.80), (3, 12.32), (10, 3.65)):
        right = bode_minimum_phase(w, mag, at=[10.0 / k], end_slopes_db=(0, -40))
        wrong = bode_minimum_phase(w, mag, at=[10.0 / k], end_slopes_db=(0, -20))
        assert np.degrees(wrong - right)[0] == pytest.approx(ref_deg, abs=0.01)


def test_reviewer_case_band_edge_diagnosed_and_cured():
    P = _reviewer_case(W_REV)
    exact = -np.degrees(Q_REV * T_REV)  # -2.86, -14.32, -28.65, -54.43
    # a delay-free automatic fit absorbs the delay: -37.7 deg at 10 rad/s, warned about
    with pytest.warns(BandEdgeWarning, match="within a factor 3 of the grid ends"):
        r = nmp_decomposition(W_REV, P, at=Q_REV, delay=0)
    np.testing.assert_array_equal(r.freqs, Q_REV)
    np.testing.assert_array_equal(r.reliable, [True, True, False, False])
    assert r.grid_range == (0.2, 20.0)
    # measured 9.0 deg: the test only shows the failure is far outside the 1e-3 deg of
    # the cured route below (5 deg = 5000x that); its size is not a property of the method
    assert abs(r.allpass_phase_deg[2] - exact[2]) > 5
    assert not r.ok and "within a factor 3 of the grid ends" in r.message
    # the default (delay="auto", issue 8) fits the delay: exact, still warned at the edges
    with pytest.warns(BandEdgeWarning):
        r = nmp_decomposition(W_REV, P, at=Q_REV)
    assert r.fit.delay == pytest.approx(T_REV, rel=1e-6)
    np.testing.assert_allclose(r.allpass_phase_deg, exact, atol=1e-3)
    # bode route, end slopes estimated: 0.64 / 1.33 deg off at 10 / 19 rad/s, warned
    with pytest.warns(BandEdgeWarning):
        r = nmp_decomposition(W_REV, P, method="bode", at=Q_REV)
    err = np.abs(r.allpass_phase_deg - exact)
    # measured 0.13-0.30, 0.64 and 1.33 deg: no error bound of the Bode integral with
    # estimated end slopes is derived here; the bounds (about 1.5x the measured values)
    # pin the diagnosis "degrees, growing towards the band edge" and would catch a
    # regression of a factor 1.5 (the lower bound 0.3 says the edge error is real)
    assert err[:2].max() < 0.35 and 0.3 < err[2] < 1.0 and err[3] < 2.0
    # cures: the true asymptotes (0.24 / 0.58 deg), a model beyond the grid (exact), or a
    # fit with the delay estimated (exact); no warning once the route was told
    with warnings_as_errors():
        r = nmp_decomposition(W_REV, P, method="bode", at=Q_REV, end_slopes_db=(0, -40))
        assert np.max(np.abs(r.allpass_phase_deg - exact)) < 0.7
        G0 = control.tf([9.0], [1.0, 1.8, 9.0])
        r = nmp_decomposition(W_REV, P, method="bode", at=Q_REV, extend=G0)
        assert np.max(np.abs(r.allpass_phase_deg - exact)) < 0.01
        # a callable: only the shape of its magnitude matters (scaled to meet the data)
        r = nmp_decomposition(
            W_REV, P, method="bode", at=Q_REV, extend=lambda w: 1 / np.abs(9 - w**2 + 2j * w)
        )
        assert np.max(np.abs(r.allpass_phase_deg - exact)) < 1.0
    f = fit_frequency_response(W_REV, P, 0, 2, delay="estimate")
    with pytest.warns(BandEdgeWarning):
        r = nmp_decomposition(W_REV, P, fit=f, at=Q_REV)
    np.testing.assert_allclose(r.allpass_phase_deg, exact, atol=1e-3)
    # query interpolation keeps |mp| = |P| and P = exp(j ap) mp at the query points
    s = 1j * Q_REV
    Pq = 9.0 / (s**2 + 1.8 * s + 9.0) * np.exp(-T_REV * s)
    np.testing.assert_allclose(np.abs(r.mp_response), np.abs(Pq), rtol=1e-6)
    np.testing.assert_allclose(r.mp_response * np.exp(1j * r.allpass_phase), Pq, rtol=1e-5)


def test_query_inside_grid_no_warning():
    w = _dense_grid()
    P = _mp_plant(1j * w) * (1 - 0.5j * w)
    q = np.array([0.1, 1.0, 10.0, 100.0])
    with warnings_as_errors():
        r = nmp_decomposition(w, P, method="fit", at=q)
    np.testing.assert_allclose(r.allpass_phase, -2 * np.arctan(0.5 * q), atol=1e-5)
    assert r.reliable.all()


def test_auto_fit_warns_when_no_order_fits():
    rng = np.random.default_rng(3)
    w = np.logspace(-1, 1, 12)
    P = np.exp(rng.standard_normal(12) + 1j * rng.uniform(-3, 3, 12))  # no rational model
    with pytest.warns(PoorFitWarning, match="POOR fit"):
        r = nmp_decomposition(w, P, method="fit", max_order=2)
    assert not r.fit.ok


# --------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------
W = np.logspace(-1, 1, 20)
P0 = 1.0 / (1j * W + 1)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"freqs": W[::-1]}, ValueError, "freqs must be strictly increasing"),
        ({"freqs": W - 1}, ValueError, "freqs must be positive"),
        ({"response": P0[:5]}, ValueError, "response and freqs must have the same length"),
        ({"response": np.where(W > 1, np.inf, P0)}, ValueError, "response must be finite"),
        ({"response": np.where(W > 1, 0, P0)}, ValueError, "response must be nonzero"),
        ({"method": "cepstrum"}, ValueError, "method must be 'fit' or 'bode', got 'cepstrum'"),
        ({"orders": (1,)}, ValueError, "orders must be \\(nb, na\\)"),
        ({"orders": (-1, 2)}, ValueError, "nb must be an integer >= 0, got -1"),
        ({"orders": (20, 20)}, ValueError, "too many unknowns"),
        ({"fit": "P"}, TypeError, "fit must be a FitResult"),
        ({"n_grid": 4}, ValueError, "n_grid must be an integer >= 16, got 4"),
        ({"tol_deg": 0}, ValueError, "tol_deg must be a finite number > 0, got 0"),
        ({"at": [0.05, 1.0]}, ValueError, "at must lie inside the data grid"),
        ({"edge_factor": 0.5}, ValueError, "edge_factor must be >= 1, got 0.5"),
        ({"extend": P0}, ValueError, "extend= is for method='bode'"),
        ({"method": "bode", "extend": "P"}, TypeError, "extend must be a control.Transfer"),
        (
            {"method": "bode", "extend": lambda w: 0 * w},
            ValueError,
            "extend's magnitude must be finite and > 0",
        ),
        (
            {"method": "bode", "end_slopes_db": (0,)},
            ValueError,
            "end_slopes_db must be two numbers",
        ),
    ],
)
def test_nmp_decomposition_bad_input(kwargs, exc, match):
    args = {"freqs": W, "response": P0}
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        nmp_decomposition(args.pop("freqs"), args.pop("response"), **args)


def test_bode_and_hilbert_bad_input():
    with pytest.raises(ValueError, match="magnitude must be > 0, got -1.0"):
        bode_minimum_phase(W, np.where(W > 1, -1.0, 1.0))
    with pytest.raises(ValueError, match="interpolation must be 'spline' or 'linear'"):
        bode_minimum_phase(W, np.abs(P0), interpolation="cubic")
    with pytest.raises(ValueError, match="freqs must have at least 3 elements, got 2"):
        bode_minimum_phase(W[:2], np.abs(P0[:2]))
    with pytest.raises(ValueError, match="log_magnitude must have at least 3 element"):
        hilbert_minimum_phase([0.0, 1.0])
    with pytest.raises(TypeError, match="x must be real"):
        discrete_hilbert(P0)


# --------------------------------------------------------------------------------------
# issue 8: minimum_phase_equivalent with DEFAULT arguments (the most accurate route)
# --------------------------------------------------------------------------------------
# Tolerance of the default route, derived: the data are rational times a delay, so the
# automatic fit (with delay="auto") is exact up to rounding; the test asserts it
# (max relative error < 1e-8, i.e. < 1e-8 neper in ln|P|, which moves the Hilbert phase by
# about as much, ~1e-6 deg).  The data phase is taken from the data itself, so the all-pass
# error is the MP-phase error of the bilinear FFT Hilbert transform on M = 32768 intervals
# (cepstral aliasing; 1e-6 deg measured on Eq. (7.19), module docstring).  Allowed:
# DEFAULT_TOL_DEG = 1e-4 deg, two orders above both.  For scale: the Bode route is 0.1-0.3
# deg off on these grids, and the delay-free fit route (before issue 8) 4.8-46 deg.
DEFAULT_TOL_DEG = 1e-4
T_DEF, TAU_DEF = 0.15, 0.5


def _issue8_grids():
    rng = np.random.default_rng(8)
    return {
        "log60": np.geomspace(0.05, 50, 60),  # the issue's grid
        "random60": np.exp(np.sort(rng.uniform(np.log(0.05), np.log(50), 60))),
        "two-density": np.unique(np.r_[np.geomspace(0.05, 2, 15), np.geomspace(2, 50, 50)]),
    }


def _issue8_plants(w):
    s = 1j * w
    lag = 9.0 / (s**2 + 1.8 * s + 9.0)  # type 0, relative degree 2, zeta = 0.3
    return {
        "delay": (lag * np.exp(-T_DEF * s), -w * T_DEF),
        "rhp-zero": (lag * (1 - TAU_DEF * s), -2 * np.arctan(w * TAU_DEF)),
        "delay+rhp-zero": (
            lag * (1 - TAU_DEF * s) * np.exp(-T_DEF * s),
            -w * T_DEF - 2 * np.arctan(w * TAU_DEF),
        ),
        "minimum-phase": (lag * (s + 2.0) / (s + 4.0), 0 * w),
    }


@pytest.mark.parametrize("grid", ["log60", "random60", "two-density"])
@pytest.mark.parametrize("plant", ["delay", "rhp-zero", "delay+rhp-zero", "minimum-phase"])
def test_default_route_is_accurate_on_delay_and_rhp_zero_plants(grid, plant):
    w = _issue8_grids()[grid]
    P, ap_exact = _issue8_plants(w)[plant]
    with warnings_as_errors():  # no PoorFitWarning, nothing to warn about
        mp, ap = minimum_phase_equivalent(w, P)
        r = nmp_decomposition(w, P)
    err = np.degrees(np.abs(ap - ap_exact))
    assert err.max() < DEFAULT_TOL_DEG, f"{plant} on {grid}: {err.max():.3g} deg"
    np.testing.assert_allclose(np.abs(mp), np.abs(P), rtol=1e-12)
    assert r.fit.error.max_relative < 1e-8 and r.ok
    assert r.is_nmp == (plant != "minimum-phase")
    if "delay" in plant:
        assert r.fit.delay == pytest.approx(T_DEF, rel=1e-6) and r.fit.delay_estimated
    else:
        assert r.fit.delay == 0.0  # minimum-phase and RHP-zero fits need no delay search


def test_issue8_delay_case_before_and_after():
    # the case of the issue: 0.15 s delay, 60 log-spaced points 0.05-50 rad/s.  Before:
    # the delay-free automatic fit (now delay=0) was degrees off with no warning; the Bode
    # route 0.2 deg; now the default is exact (DEFAULT_TOL_DEG)
    w = _issue8_grids()["log60"]
    P, ap_exact = _issue8_plants(w)["delay"]
    inner = (w >= 3 * w[0]) & (w <= w[-1] / 3)
    old = nmp_decomposition(w, P, delay=0)
    bode = nmp_decomposition(w, P, method="bode")
    new = nmp_decomposition(w, P)
    err = {k: np.degrees(np.abs(r.allpass_phase - ap_exact))[inner].max() for k, r in
           (("old", old), ("bode", bode), ("new", new))}  # fmt: skip
    assert err["old"] > 1.0 and 0.01 < err["bode"] < 0.5 and err["new"] < DEFAULT_TOL_DEG


def test_delay_option_of_the_fit_route():
    w = _issue8_grids()["log60"]
    P, ap_exact = _issue8_plants(w)["delay"]
    r = nmp_decomposition(w, P, orders=(0, 2))  # given orders: the delay is found too
    assert r.fit.delay == pytest.approx(T_DEF, rel=1e-6)
    np.testing.assert_allclose(r.allpass_phase, ap_exact, atol=np.radians(DEFAULT_TOL_DEG))
    r = nmp_decomposition(w, P, orders=(0, 2), delay=T_DEF)  # a known delay
    np.testing.assert_allclose(r.allpass_phase, ap_exact, atol=np.radians(DEFAULT_TOL_DEG))
    with pytest.warns(PoorFitWarning):
        r = nmp_decomposition(w, P, orders=(0, 2), delay=0)
    assert not r.ok and r.message.startswith("poor fit: POOR fit (orders 0/2)")


# --------------------------------------------------------------------------------------
# issue 8: at= (query= deprecated), route options, NMPResult.ok / .message
# --------------------------------------------------------------------------------------
def test_query_is_a_deprecated_alias_of_at():
    w = np.logspace(-2, 2, 200)
    s = 1j * w
    P = (2 - s) / ((s + 1) * (s + 5))
    q = np.array([0.1, 1.0, 3.0])
    new = nmp_decomposition(w, P, at=q)
    with pytest.warns(DeprecationWarning, match=r"\(query=\) is deprecated, use at="):
        old = nmp_decomposition(w, P, query=q)
    np.testing.assert_array_equal(old.allpass_phase, new.allpass_phase)
    np.testing.assert_allclose(new.allpass_phase, -2 * np.arctan(q / 2), atol=1e-6)
    mag = np.abs(P)
    with pytest.warns(DeprecationWarning, match=r"\(query=\) is deprecated, use at="):
        old = bode_minimum_phase(w, mag, query=q)
    np.testing.assert_array_equal(old, bode_minimum_phase(w, mag, at=q))


def test_route_options_are_checked_per_route():
    with pytest.raises(ValueError, match="end_slopes_db= is for method='bode'"):
        nmp_decomposition(W, P0, end_slopes_db=(0, -20))
    with pytest.raises(ValueError, match="orders= is for method='fit'"):
        nmp_decomposition(W, P0, method="bode", orders=(0, 1))
    with pytest.raises(TypeError, match="unexpected option 'ordres'; method='fit' takes orders"):
        nmp_decomposition(W, P0, ordres=(0, 1))


def test_nmp_result_ok_and_message():
    w = np.logspace(-2, 2, 200)
    s = 1j * w
    r = nmp_decomposition(w, 1 / (s + 1))
    assert r.ok and r.issues == ()
    assert r.message.startswith("fit route: minimum phase, max |all-pass phase|")
    with pytest.warns(BandEdgeWarning):
        r = nmp_decomposition(w, 1 / (s + 1), at=[0.015, 1.0])
    assert not r.ok and "\n" not in r.message and "widen the grid" in r.message
    # the Bode route told what lies beyond the grid: no issue
    r = nmp_decomposition(w, 1 / (s + 1), method="bode", at=[0.015, 1.0], end_slopes_db=(0, -20))
    assert r.ok and r.message.startswith("bode route: minimum phase")


# -- the sign of the gain is not an all-pass (review finding 7) -----------------------------


@pytest.mark.parametrize("method", ["fit", "bode"])
def test_negative_gain_minimum_phase_plant_is_minimum_phase_with_sign_minus_one(method):
    w = np.geomspace(0.05, 50, 120)
    s = 1j * w
    P = -2.0 / (s + 1.0) ** 2
    opts = {"end_slopes_db": (0, -40)} if method == "bode" else {}
    res = nmp_decomposition(w, P, method=method, **opts)
    assert res.sign == -1.0
    assert not res.is_nmp, res.message
    assert "negative gain" in res.message
    # the split still reproduces the plant: P = mp_response * exp(j allpass_phase)
    inner = (w > 0.2) & (w < 10)
    np.testing.assert_allclose(
        (res.mp_response * np.exp(1j * res.allpass_phase))[inner], P[inner], rtol=2e-2
    )


def test_negative_gain_with_delay_keeps_only_the_delay_in_the_allpass():
    w = np.geomspace(0.05, 50, 60)
    s = 1j * w
    P = -np.exp(-0.15 * s) / (s + 1.0)
    mp, ap = minimum_phase_equivalent(w, P)
    np.testing.assert_allclose(ap, -0.15 * w, atol=1e-5)  # analytic all-pass of the delay
    np.testing.assert_allclose(mp * np.exp(1j * ap), P, rtol=1e-6)


def test_unstable_real_pole_is_a_sign_and_an_allpass():
    # P = 1/(s - 1) = -1 * (s + 1)/(1 - s) * 1/(s + 1): all-pass phase 2 atan(w), sign -1
    w = np.geomspace(0.05, 50, 80)
    s = 1j * w
    res = nmp_decomposition(w, 1.0 / (s - 1.0))
    assert res.sign == -1.0 and res.is_nmp
    np.testing.assert_allclose(res.allpass_phase, 2 * np.arctan(w), atol=1e-5)
