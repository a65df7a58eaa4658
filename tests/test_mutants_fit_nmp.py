"""Tests that kill the surviving mutants of npqft.fit and npqft.nmp (issue 17, session 4).

Each test names the mutant(s) it kills (mutmut 3 names, ``<function>#<n>``; see
tests/mutation/RESULTS.md) and checks against independent truth: an analytic response,
a least-squares problem solved here with numpy, a documented rule written out, a
brute-force integral (scipy.integrate.quad), never the code's own earlier output.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.integrate
import scipy.signal as sig

from npqft.fit import PoorFitWarning, fit_frequency_response, invfreqs, invfreqz
from npqft.nmp import bode_minimum_phase, discrete_hilbert, nmp_decomposition

# --------------------------------------------------------------------------------------
# npqft.fit
# --------------------------------------------------------------------------------------


def _levi_z(h, w, nb, na, wt):
    """Levi's equation-error fit in z^-1, solved here: min sum wt |B - h A|^2, a[0] = 1."""
    zi = np.exp(-1j * w)
    Pb = zi[:, None] ** np.arange(nb + 1)
    Pa = zi[:, None] ** np.arange(1, na + 1)
    M = np.concatenate([Pb, -h[:, None] * Pa], axis=1) * np.sqrt(wt)[:, None]
    rhs = h * np.sqrt(wt)
    A = np.concatenate([M.real, M.imag])
    y = np.concatenate([rhs.real, rhs.imag])
    theta = np.linalg.lstsq(A, y, rcond=None)[0]
    return theta[: nb + 1], np.concatenate([[1.0], theta[nb + 1 :]])


def _under_modelled_z():
    """A third-order stable system sampled at 40 frequencies, to be fitted with 1/2."""
    b, a = [0.2, 0.3, 0.1], [1.0, -0.9, 0.5, -0.1]
    w, h = sig.freqz(b, a, np.linspace(0.05, 3.0, 40))
    return w, h


def test_invfreqz_default_is_levi_without_iterations():
    """Kills ``invfreqz#1`` (default ``n_iter`` 0 -> 1): the default (MATLAB without
    ``iter``) is Levi's linear solution, here solved independently; on data no 1/2 model
    fits exactly, one Gauss-Newton step moves it."""
    w, h = _under_modelled_z()
    b_ref, a_ref = _levi_z(h, w, 1, 2, np.ones(w.size))
    b, a = invfreqz(h, w, 1, 2)
    np.testing.assert_allclose(b, b_ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(a, a_ref, rtol=1e-9, atol=1e-12)
    b1, a1 = invfreqz(h, w, 1, 2, n_iter=1)
    assert np.max(np.abs(a1 - a_ref)) > 1e-6  # the iteration is visible at this tolerance


def test_invfreqz_stable_true_leaves_a_stable_fit_unchanged():
    """Kills ``_stable_with_margin#12`` (z-plane check always False): when Levi's fit
    already has its poles well inside the unit circle, ``stable=True`` must change nothing
    (the documented reflection applies to unstable poles only)."""
    w, h = _under_modelled_z()
    b0, a0 = invfreqz(h, w, 1, 2)
    assert np.max(np.abs(np.roots(a0))) < 0.99  # stable with a wide margin
    b1, a1 = invfreqz(h, w, 1, 2, stable=True)
    np.testing.assert_allclose(b1, b0, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(a1, a0, rtol=1e-12, atol=1e-14)


def test_invfreqs_stable_true_on_a_first_order_denominator():
    """Kills ``_stable_with_margin#4`` (``r.size == 0`` -> ``== 1``: a single root taken as
    stable): the data of 1/(s - 1) fitted with ``stable=True`` must have a stable pole; the
    best such pole for |1/(jw - 1)| = |1/(jw + 1)| is the mirror image, -1."""
    w = np.logspace(-1, 1, 50)
    h = 1.0 / (1j * w - 1.0)
    b, a = invfreqs(h, w, 0, 1)
    assert np.roots(a)[0] == pytest.approx(1.0, rel=1e-9)  # unconstrained: the true pole
    b, a = invfreqs(h, w, 0, 1, stable=True)
    assert np.roots(a)[0].real < 0


def test_fit_frequency_response_array_weights_equal_the_named_ones():
    """Kills ``_weights#20`` (array weights passed on with ``nb`` dropped: a TypeError):
    an array equal to 1/|h|^2 is the documented "relative" weighting, ones are "uniform"."""
    w = np.logspace(-1, 1.5, 60)
    s = 1j * w
    h = (s + 3.0) / ((s + 1.0) * (s**2 + 0.6 * s + 9.0))
    h = h * (1 + 0.02 * np.cos(7 * np.log(w)))  # no 1/3 model fits it exactly
    rel = fit_frequency_response(w, h, 1, 3, warn=False)
    arr = fit_frequency_response(w, h, 1, 3, weights=1.0 / np.abs(h) ** 2, warn=False)
    np.testing.assert_allclose(arr.a, rel.a, rtol=1e-10)
    np.testing.assert_allclose(arr.b, rel.b, rtol=1e-10)
    uni = fit_frequency_response(w, h, 1, 3, weights="uniform", warn=False)
    ones = fit_frequency_response(w, h, 1, 3, weights=np.ones(w.size), warn=False)
    np.testing.assert_allclose(ones.a, uni.a, rtol=1e-10)


def _weighted_cost(b, a, w, h, wt):
    s = 1j * w
    return float(np.sum(wt * np.abs(np.polyval(b, s) / np.polyval(a, s) - h) ** 2))


def test_fit_frequency_response_default_stops_at_a_local_minimum():
    """Kills ``fit_frequency_response#3`` (default ``tol`` 1e-12 -> 1.000000000001: the
    iteration stops after one step): with the defaults, the returned model is a minimum of
    the weighted output error, checked by brute force: no coefficient moved by
    +-1e-4 relative lowers the cost by more than 1e-10 of it."""
    w = np.logspace(-1, 1.5, 60)
    s = 1j * w
    h = 10.0 / ((s + 1.0) * (s + 4.0) * (s + 8.0))  # third order, fitted with 0/2
    r = fit_frequency_response(w, h, 0, 2, warn=False)
    wt = 1.0 / np.abs(h) ** 2
    c0 = _weighted_cost(r.b, r.a, w, h, wt)
    theta = np.concatenate([r.b, r.a[1:]])
    for j in range(theta.size):
        for step in (1e-4, -1e-4):
            t = theta.copy()
            t[j] *= 1 + step
            c = _weighted_cost(t[: r.b.size], np.concatenate([[1.0], t[r.b.size :]]), w, h, wt)
            assert c >= c0 * (1 - 1e-10), (j, step, c, c0)


def test_levenberg_marquardt_early_exit_is_scale_invariant():
    """Kills ``_gauss_newton#19`` (``cost <= 1e-28 * href`` -> ``1e-28 / href``): data a
    rational model fits exactly need no iteration at any scale of the data (the test is a
    relative one); a scale of 1e6 makes the absolute test fail."""
    w = np.logspace(-1, 1, 40)
    s = 1j * w
    h = 1.0 / (s**2 + 0.4 * s + 4.0)
    for scale in (1.0, 1e6):
        r = fit_frequency_response(w, scale * h, 0, 2, weights="uniform", warn=False)
        assert r.n_iter == 0 and r.converged, scale
        assert r.error.max_relative < 1e-10


def test_check_data_counts_only_weighted_frequencies():
    """Kills ``_check_data#94`` (``wt > 0`` -> ``wt >= 0``: zero-weight frequencies counted
    as equations): three frequencies of which two have zero weight give 2 real equations,
    too few for the 3 coefficients of a 0/2 fit."""
    w = np.array([0.5, 1.0, 2.0])
    h = 1.0 / (1j * w + 1.0) ** 2
    with pytest.raises(ValueError, match="too many unknowns: nb \\+ na \\+ 1 = 3 .* only 2 real"):
        invfreqs(h, w, 0, 2, weights=[0.0, 1.0, 0.0])
    b, a = invfreqs(h, w, 0, 1, weights=[0.0, 1.0, 0.0])  # 2 unknowns: fine
    assert a.size == 2


def test_invfreqz_names_the_first_frequency_above_pi():
    """Kills ``_check_data#31`` (the message picked ``w >= pi``): with pi itself on the
    grid (allowed) and 3.5 beyond it, the error names 3.5."""
    w = np.array([0.5, np.pi, 3.5])
    with pytest.raises(ValueError, match=r"w must lie in \[0, pi\] rad/sample, got 3.5"):
        invfreqz(np.ones(3), w, 0, 0)


# --------------------------------------------------------------------------------------
# npqft.nmp: discrete Hilbert transform, Bode's integral
# --------------------------------------------------------------------------------------


def test_discrete_hilbert_accepts_booleans_and_rejects_strings():
    """Kills ``discrete_hilbert#11`` (``x.dtype == bool`` -> ``!=``): a boolean sequence is
    real numbers 0/1 (its transform is that of the floats), a string array is refused."""
    x = np.array([True, False, False, True, True, False, True, False])
    np.testing.assert_allclose(discrete_hilbert(x), np.imag(sig.hilbert(x.astype(float))))
    with pytest.raises(TypeError, match="x must hold real numbers, got an array of dtype"):
        discrete_hilbert(np.array(["1.0", "2.0", "3.0"]))


def test_bode_minimum_phase_three_points_constant_slope():
    """Kills ``bode_minimum_phase#12`` (minimum 3 -> 4 points): three samples are enough,
    and a constant slope of -20 dB/decade has the phase -pi/2 exactly (Bode)."""
    w = np.array([0.1, 1.0, 10.0])
    for interpolation in ("linear", "spline"):
        phi = bode_minimum_phase(
            w, 1.0 / w, end_slopes_db=(-20.0, -20.0), interpolation=interpolation, n_fine=64
        )
        np.testing.assert_allclose(phi, -np.pi / 2, atol=1e-12)


def test_bode_minimum_phase_messages_name_the_argument_and_value():
    """Kills ``bode_minimum_phase#5`` (name ``freqs`` dropped), ``#84`` (the bad
    ``end_slopes_db`` not described) and, outside mutmut, ``#38`` (the deprecation
    warning's stacklevel)."""
    with pytest.raises(ValueError, match="freqs"):
        bode_minimum_phase([3.0, 2.0, 1.0], [1.0, 1.0, 1.0])
    w = np.logspace(-1, 1, 20)
    with pytest.raises(ValueError, match=r"end_slopes_db must be two numbers .*got \(1.0,\)"):
        bode_minimum_phase(w, 1.0 / w, end_slopes_db=(1.0,))
    with pytest.warns(DeprecationWarning) as rec:
        bode_minimum_phase(w, 1.0 / w, query=[1.0])
    # the warning points at the caller (under mutmut, at its trampoline: one frame more,
    # which hides #38 there; outside it, stacklevel 3 would name pytest's python.py)
    assert rec[0].filename == __file__ or rec[0].filename.endswith("trampoline.py")


def _end_slope_rule(u, L, low, fraction):
    """The documented default end slope: least squares over the end ``fraction`` of the
    log-frequency span, at least 3 points (then the 3 end points)."""
    span = u[-1] - u[0]
    sel = u <= u[0] + fraction * span if low else u >= u[-1] - fraction * span
    if np.count_nonzero(sel) < 3:
        sel = np.zeros(u.size, bool)
        sel[:3] = low
        sel[-3:] = not low
    return 20.0 * np.polyfit(u[sel], L[sel], 1)[0]  # dB/decade = 20 d ln|P| / d ln w


@pytest.mark.parametrize("n", [400, 20])
def test_bode_minimum_phase_default_end_slopes_follow_the_documented_rule(n):
    """Kills ``_end_slope#10`` (the low end selects nothing: 3 points instead of 5 % of
    the span, dense grid) and ``#34`` (the high-end fallback takes all but the first 3
    points, sparse grid): the default equals the call with the slopes of the documented
    rule given explicitly. The magnitude carries a ripple so the two selections differ."""
    w = np.geomspace(0.01, 10.0, n)
    u = np.log(w)
    mag = np.abs(1.0 / (1j * w + 1.0)) * np.exp(0.05 * np.sin(40.0 * u))
    L = np.log(mag)
    # slopes of ln|P| per unit ln w; end_slopes_db takes dB/decade = 20 * (d ln|P| / d ln w)
    lo = _end_slope_rule(u, L, True, 0.05)
    hi = _end_slope_rule(u, L, False, 0.05)
    ref = bode_minimum_phase(w, mag, end_slopes_db=(lo, hi), interpolation="linear")
    got = bode_minimum_phase(w, mag, interpolation="linear")
    np.testing.assert_allclose(got, ref, atol=1e-12)


def _bode_integral(u, L, dL, u0, a, b, s_lo, s_hi):
    """Bode's gain-phase integral by quadrature: (1/pi) int L'(v) ln coth(|v - u0|/2) dv,
    with L' = s_lo below a, dL inside [a, b], s_hi above b."""

    def kern(v):
        return np.log(1.0 / np.tanh(abs(v - u0) / 2.0))

    inner = scipy.integrate.quad(lambda v: dL(v) * kern(v), a, b, points=[u0], limit=400)[0]
    lo = scipy.integrate.quad(kern, -np.inf, a)[0] * s_lo
    hi = scipy.integrate.quad(kern, b, np.inf)[0] * s_hi
    return (inner + lo + hi) / np.pi


def test_bode_minimum_phase_spline_covers_the_first_interval():
    """Kills ``bode_minimum_phase#127`` (the fine grid starts at the second sample, so the
    first interval is modelled by the end slope): ln|P| a quadratic in u = ln w (which
    the cubic spline reproduces exactly), on a grid with a wide first interval, against
    Bode's integral by quadrature."""
    c2 = -0.08

    def L(v):
        return c2 * v**2

    def dL(v):
        return 2 * c2 * v

    u = np.concatenate([[-3.0], np.linspace(-1.0, 2.0, 60)])
    w = np.exp(u)
    s_lo, s_hi = dL(u[0]), dL(u[-1])
    q = np.array([0.5, 1.0, 3.0])
    phi = bode_minimum_phase(
        w, np.exp(L(u)), at=q, end_slopes_db=(20 * s_lo, 20 * s_hi), n_fine=2**16
    )
    ref = [_bode_integral(u, L, dL, np.log(x), u[0], u[-1], s_lo, s_hi) for x in q]
    # the spline is exact; the fine grid's piecewise-linear slopes err by O(d^2), d = 7.6e-5
    np.testing.assert_allclose(phi, ref, atol=1e-7)


# --------------------------------------------------------------------------------------
# npqft.nmp: the split
# --------------------------------------------------------------------------------------

W60 = np.geomspace(1.0, 100.0, 60)


def test_nmp_split_accepts_the_grid_ends_and_edge_factor_one():
    """Kills ``_check_at#12`` (``at`` equal to the first frequency refused),
    ``nmp_decomposition#24`` (``edge_factor`` 1 refused: documented to disable the
    warning) and ``#20`` (the argument name missing from the message)."""
    s = 1j * W60
    P = 1.0 / (s + 3.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # edge_factor=1: no BandEdgeWarning
        r = nmp_decomposition(W60, P, at=[W60[0], 10.0, W60[-1]], edge_factor=1.0, orders=(0, 1))
    np.testing.assert_allclose(r.mp_phase, -np.arctan(r.freqs / 3.0), atol=1e-7)
    r = nmp_decomposition(W60, P, edge_factor=1.5, orders=(0, 1))
    assert r.edge_factor == 1.5
    with pytest.raises(ValueError, match="edge_factor"):
        nmp_decomposition(W60, P, edge_factor=0.0, orders=(0, 1))


def test_unstable_pole_below_the_grid_has_negative_sign_and_zero_limit():
    """Kills ``_gain_sign#44`` (``2 pi`` -> ``3 pi`` in the branch of the sign) and
    ``nmp_decomposition#64`` (the fit route's sign read from the data instead of the
    model): 1/((s - 0.5)(s + 20)) on 1..100 rad/s has a negative DC gain (sign -1) and
    the all-pass phase 2 atan(w/0.5) (-pi + 2 atan(w/p) of the unstable pole, sign out),
    whose low-frequency limit is 0, though at w[0] it is already 127 deg."""
    s = 1j * W60
    r = nmp_decomposition(W60, 1.0 / ((s - 0.5) * (s + 20.0)), orders=(0, 2))
    assert r.sign == -1.0
    np.testing.assert_allclose(r.allpass_phase, 2 * np.arctan(W60 / 0.5), atol=1e-6)


def test_two_rhp_zeros_below_the_grid_keep_the_zero_limit():
    """The fit route knows the all-pass phase's limit at w = 0 (from its model): two RHP
    zeros at 0.6 rad/s, data from 1 rad/s, give -4 atan(w/0.6) (limit 0, as NMPResult
    documents), not that + 2 pi (before session 4: the branch was taken from the phase
    at the lowest frequency, -237 deg there)."""
    s = 1j * W60
    P = (s - 0.6) ** 2 / ((s + 1.0) * (s + 20.0) ** 2)
    r = nmp_decomposition(W60, P, orders=(2, 3))
    assert r.sign == 1.0
    np.testing.assert_allclose(r.allpass_phase, -4 * np.arctan(W60 / 0.6), atol=1e-6)


def test_minimum_phase_data_cost_no_delay_search(monkeypatch):
    """Kills ``_auto_fit#51`` (``reached`` always falsy): a delay-free fit that reaches
    ``fit_tol`` without RHP zeros is returned at once (documented: "minimum-phase data
    cost no delay search"), so the delay fit is never called."""
    import npqft.nmp._routes as routes

    def no_delay_fit(*args, **kwargs):
        raise AssertionError("the delay search ran on minimum-phase data")

    monkeypatch.setattr(routes, "_delay_fit", no_delay_fit)
    s = 1j * W60
    r = nmp_decomposition(W60, 5.0 / ((s + 2.0) * (s + 9.0)))
    assert r.fit.a.size == 3 and r.fit.delay == 0.0
    np.testing.assert_allclose(r.allpass_phase, 0.0, atol=1e-6)


def test_fixed_orders_poor_fit_warns_once():
    """Kills ``_fit_route#69`` (the trial fit with an estimated delay warns too): a poor
    fit with given orders gives one PoorFitWarning, for the fit that is used."""
    s = 1j * W60
    P = 1.0 / ((s + 1.0) * (s**2 + 0.2 * s + 100.0))  # a resonance a 0/1 fit cannot follow
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        r = nmp_decomposition(W60, P, orders=(0, 1))
    poor = [x for x in rec if issubclass(x.category, PoorFitWarning)]
    assert not r.fit.ok and len(poor) == 1


def test_linear_grid_relative_degree_two_against_the_analytic_phase():
    """Kills ``_mp_phase_of_fit#89`` (``|2jw + c|`` for ``|jw + c|`` in ln|P| on the
    thesis' linear grid: only models with a relative degree see it; Eq. (7.19)'s 7/7 has
    none): 10/((s+1)(s+5)) with the grid 100x beyond the band. The truncated kernel's
    error at w <= w_max/100 is 1.4 deg here (the test above: 0.044 deg for 7/7 at 10x);
    the mutant changes ln|P| by up to 2 ln 2 near c and the phase by ~0.3 rad."""
    w = np.linspace(0.1, 20.0, 200)
    s = 1j * w
    r = nmp_decomposition(
        w, 10.0 / ((s + 1.0) * (s + 5.0)), orders=(0, 2), grid="linear", w_max=2000.0
    )
    exact = -np.arctan(w) - np.arctan(w / 5.0)
    assert np.max(np.abs(r.mp_phase - exact)) < np.radians(2.0)


def test_bode_route_uses_the_given_end_slopes_beyond_the_extension():
    """Kills ``_bode_route#29`` (``end_slopes_db`` dropped when ``extend`` is given): the
    true asymptotes (0, -40 dB/decade) beyond a half-decade extension by the true model
    bring the phase closer to the exact one than the slopes estimated from the extension
    (with the mutant the two calls are the same)."""
    import control

    w = np.geomspace(0.5, 10.0, 150)
    s = 1j * w
    P = 1.0 / (s**2 + 0.8 * s + 4.0)
    G = control.tf([1.0], [1.0, 0.8, 4.0])
    exact = np.unwrap(np.angle(P))
    told = nmp_decomposition(
        w, P, method="bode", extend=G, extend_decades=0.5, end_slopes_db=(0.0, -40.0)
    )
    est = nmp_decomposition(w, P, method="bode", extend=G, extend_decades=0.5)
    e_told = np.max(np.abs(told.mp_phase - exact))
    e_est = np.max(np.abs(est.mp_phase - exact))
    assert e_told < 0.5 * e_est


@pytest.mark.parametrize("root", [1e3, 1e6, 1e7, 2e7, -1e5, -1e7])
def test_fit_route_far_root_mp_phase(root):
    """A plant with a pole far above the band (negative ``root``: an unstable one): the
    MP phase is -atan(w) - atan(w/|root|), the all-pass phase the rest, exactly; the fit
    (orders 0/2) is exact. Found from ``_fit_route#119`` (``far = 1e6 w[1]``, 1.08e6
    here, instead of ``1e6 w[-1]``), which *improved* the result: before session 4 a
    root between ~1e4 and 1e6 times the top frequency was kept in ln|R|, which the
    Hilbert grid (32768 steps in theta = 2 atan(w/c)) cannot resolve (measured on
    1..100 rad/s: 1.7e-4 rad at 1e6, 6.7e-4 at 1e7, 8.4e-4 at 2e7), and beyond it was
    dropped as a constant (1e-6 rad at 1e8). Now every root beyond 10 times the top is
    split off with its phase exact (1.2e-8 rad, the Hilbert error of the 1/(s+1) part)."""
    s = 1j * W60
    P = 1.0 / ((s + 1.0) * (s / root + 1.0))
    r = nmp_decomposition(W60, P, orders=(0, 2), delay=0.0)
    mp = -np.arctan(W60) - np.arctan(W60 / abs(root))
    np.testing.assert_allclose(r.mp_phase, mp, atol=1e-7)
    ap = np.arctan(W60 / abs(root)) - np.arctan(W60 / root)  # 0, or 2 atan(w/|root|)
    np.testing.assert_allclose(r.allpass_phase, ap, atol=1e-7)
    assert r.sign == 1.0  # DC gain 1 either way


def test_fit_route_far_rhp_zero():
    """A right-half-plane zero at 1e4 rad/s (4e2 times the top): all-pass -2 atan(w/1e4)."""
    s = 1j * W60
    P = (1.0 - s / 1e4) / ((s + 1.0) * (s + 30.0))
    r = nmp_decomposition(W60, P, orders=(1, 2), delay=0.0)
    np.testing.assert_allclose(r.allpass_phase, -2 * np.arctan(W60 / 1e4), atol=1e-7)
    mp = np.arctan(W60 / 1e4) - np.arctan(W60) - np.arctan(W60 / 30.0)
    np.testing.assert_allclose(r.mp_phase, mp, atol=1e-7)


def test_data_phase_is_taken_on_the_branch_of_the_model_phase():
    """Kills ``_RationalSplit.phase_P#4`` (the model's phase 1 rad off for a positive
    gain): the fit route takes the data phase on the 2 pi branch nearest the fitted
    model's continuous phase, so wherever the model's phase is within pi (here: pi - 0.1)
    of the data's, ``phase`` is the data's continuous phase (up to one constant multiple
    of 2 pi). A poor fit (0/1, no delay, to a lag with a 0.5 s delay: the model misses the
    phase by 0..4.9 rad) has frequencies where the miss is between pi - 1 and pi - 0.1."""
    w = np.geomspace(0.1, 10.0, 200)
    s = 1j * w
    true = -np.arctan(w) - 0.5 * w
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PoorFitWarning)
        r = nmp_decomposition(w, np.exp(-0.5 * s) / (s + 1.0), orders=(0, 1), delay=0.0)
    model = np.unwrap(np.angle(np.polyval(r.fit.b, s) / np.polyval(r.fit.a, s)))
    model += 2 * np.pi * np.round(-model[0] / (2 * np.pi))  # a positive-gain lag: 0 at w -> 0
    miss = np.abs(model - true)
    near = miss < np.pi - 0.1
    assert np.count_nonzero(near & (miss > np.pi - 1.0)) >= 5
    d = r.phase - true
    turns = (d - d[0]) / (2 * np.pi)
    np.testing.assert_allclose(turns[near], 0.0, atol=1e-6)


# --------------------------------------------------------------------------------------
# npqft.fit: the Levenberg-Marquardt loop (focus run of session 4)
# --------------------------------------------------------------------------------------


def _third_order_data():
    w = np.logspace(-1, 1.5, 60)
    s = 1j * w
    return w, 10.0 / ((s + 1.0) * (s + 4.0) * (s + 8.0))


def test_no_descent_left_is_a_converged_minimum():
    """Kills ``_gauss_newton#119``, ``#120`` (``converged`` None / False when no damped
    step lowers the cost): with ``tol=0`` the loop can only stop there, before
    ``n_iter``; the documented meaning is "the optimiser stopped at a (local) minimum",
    checked by brute force (no coefficient moved by +-1e-4 relative lowers the cost)."""
    w, h = _third_order_data()
    r = fit_frequency_response(w, h, 0, 2, tol=0.0, n_iter=2000, warn=False)
    assert r.converged is True and 0 < r.n_iter < 2000
    wt = 1.0 / np.abs(h) ** 2
    c0 = _weighted_cost(r.b, r.a, w, h, wt)
    theta = np.concatenate([r.b, r.a[1:]])
    for j in range(theta.size):
        for step in (1e-4, -1e-4):
            t = theta.copy()
            t[j] *= 1 + step
            c = _weighted_cost(t[: r.b.size], np.concatenate([[1.0], t[r.b.size :]]), w, h, wt)
            assert c >= c0 * (1 - 1e-10)


def test_one_iteration_is_one_iteration_and_not_converged():
    """Kills ``_gauss_newton#25``, ``#26`` (``converged`` None / True when the iterations
    run out), ``#33``, ``#34`` (the loop starts at 2 / ends at n_iter - 1: no iteration)
    and ``#35`` (one more than asked): ``n_iter=1`` on data no 0/2 model fits performs one
    accepted step (the cost falls) and has not met the tolerance."""
    w, h = _third_order_data()
    r0 = fit_frequency_response(w, h, 0, 2, n_iter=0, warn=False)
    r1 = fit_frequency_response(w, h, 0, 2, n_iter=1, warn=False)
    assert r1.n_iter == 1 and r1.converged is False
    wt = 1.0 / np.abs(h) ** 2
    assert _weighted_cost(r1.b, r1.a, w, h, wt) < _weighted_cost(r0.b, r0.a, w, h, wt)
    r2 = fit_frequency_response(w, h, 0, 2, n_iter=2, warn=False)
    assert r2.n_iter == 2
    assert _weighted_cost(r2.b, r2.a, w, h, wt) < _weighted_cost(r1.b, r1.a, w, h, wt)


# --------------------------------------------------------------------------------------
# npqft.nmp: the MP phase of a fit (focus run of session 4)
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "num, den, sign",
    [
        ([1.0], [1.0, 2.0, 0.0, 0.0], 1.0),  # 1/(s^2 (s + 2)): two poles at the origin
        ([3.0], [1.0, 2.0, 0.0], 1.0),  # an integrator
        ([1.0, 0.0], [1.0, 2.0, 1.0], 1.0),  # a zero at the origin
        ([-2.0], [1.0, 1.0], -1.0),  # a negative gain
    ],
)
def test_minimum_phase_plants_at_the_origin_have_zero_allpass(num, den, sign):
    """Kills ``_mp_phase_of_fit#46`` (``phase_R[0] - phase_F(0)``: the MP phase at w = 0
    off by m pi for m roots at the origin): minimum-phase plants with poles or a zero at
    the origin, or a negative gain, have a zero all-pass phase (the sign kept apart)."""
    s = 1j * W60
    P = np.polyval(num, s) / np.polyval(den, s)
    r = nmp_decomposition(W60, P, orders=(len(num) - 1, len(den) - 1), delay=0.0)
    assert r.sign == sign
    np.testing.assert_allclose(r.allpass_phase, 0.0, atol=1e-6)


def test_linear_grid_message_names_poles_or_zeros_at_the_origin():
    """Kills ``_mp_phase_of_fit#56``-``#58`` (the word in the message of grid='linear')."""
    s = 1j * W60
    with pytest.raises(ValueError, match=r"the fit has 1 pole\(s\) at the origin"):
        nmp_decomposition(W60, 1.0 / (s * (s + 1.0)), orders=(0, 2), grid="linear")
    with pytest.raises(ValueError, match=r"the fit has 1 zero\(s\) at the origin"):
        nmp_decomposition(W60, s / (s + 1.0) ** 2, orders=(1, 2), grid="linear")


def test_a_huge_tol_stops_after_the_first_accepted_step():
    """Kills ``_gauss_newton#31`` (the loop from 0: one iteration more than asked): by the
    documented rule (stop when an accepted step lowers the cost by less than ``tol`` times
    the cost) ``tol=1e300`` stops after the first accepted step, which is the one step of
    ``n_iter=1``: the same model, one iteration reported."""
    w, h = _third_order_data()
    one = fit_frequency_response(w, h, 0, 2, n_iter=1, warn=False)
    first = fit_frequency_response(w, h, 0, 2, n_iter=50, tol=1e300, warn=False)
    assert first.n_iter == 1 and first.converged is True
    np.testing.assert_array_equal(first.a, one.a)
    np.testing.assert_array_equal(first.b, one.b)


def test_negative_gain_with_a_low_grid_centre_has_zero_allpass():
    """Kills ``_mp_phase_of_fit#47`` (the MP phase at w = 0 read at the first grid point):
    -2/(s + 1) on 0.01..10 rad/s (grid centre c = 0.32 < 1, so ln|R| = ln|(s + c)/(s + 1)|
    has a positive MP phase at the first point), which would move the w = 0 limit of the
    all-pass phase from pi to just below it, onto the other 2 pi branch."""
    w = np.geomspace(0.01, 10.0, 60)
    s = 1j * w
    r = nmp_decomposition(w, -2.0 / (s + 1.0), orders=(0, 1), delay=0.0)
    assert r.sign == -1.0
    np.testing.assert_allclose(r.allpass_phase, 0.0, atol=1e-6)


def test_discrete_hilbert_integers_and_empty_input():
    """Kills ``discrete_hilbert#8`` (integers refused), ``#15`` (``and``: an empty or 0-d
    input reaches the FFT) and ``#20`` (the message): integers are real numbers (the
    transform of the floats); no sample is a ValueError that says so."""
    n = np.arange(16)
    np.testing.assert_allclose(discrete_hilbert(n % 3), np.imag(sig.hilbert((n % 3) * 1.0)))
    for bad in ([], 3.0, np.zeros((2, 0))):
        with pytest.raises(ValueError, match="x must have at least one sample along axis -1"):
            discrete_hilbert(bad)


@pytest.mark.parametrize("pole", [300.0, 3000.0])
def test_integrator_sign_ignores_the_round_off_coefficient(pole):
    """Kills ``_gain_sign#13`` (the zero threshold ``1e-14 / max|c|`` instead of
    ``1e-14 * max|c|``): the fit of 1e4/(s (s + pole)) has a trailing denominator
    coefficient of round-off size (~1e-15, either sign), which is not the lowest nonzero
    coefficient: the DC sign is that of 1e4/pole, +1, and the plant minimum phase."""
    s = 1j * W60
    r = nmp_decomposition(W60, 1e4 / (s * (s + pole)), orders=(0, 2), delay=0.0)
    assert r.sign == 1.0
    np.testing.assert_allclose(r.allpass_phase, 0.0, atol=1e-6)


def test_bode_route_sign_is_read_at_the_lowest_frequency():
    """Kills ``_gain_sign#5`` (the Bode route's sign read at the second frequency): the
    all-pass (1 - s)/(1 + s) (flat magnitude: Bode's MP phase is 0 exactly) sampled from
    w = tan(42.5 deg), where its phase is -85 deg (sign +1 by the documented rule), with
    -95 deg at the second frequency."""
    w = np.geomspace(np.tan(np.radians(42.5)), 100.0, 28)
    assert np.degrees(-2 * np.arctan(w[1])) < -90.0
    s = 1j * w
    r = nmp_decomposition(w, (1.0 - s) / (1.0 + s), method="bode")
    assert r.sign == 1.0
    np.testing.assert_allclose(r.allpass_phase, -2 * np.arctan(w), atol=1e-9)
