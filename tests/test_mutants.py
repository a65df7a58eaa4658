"""Tests that kill the mutants that survived the issue-17 mutation probe.

Each test checks the library against a truth computed here independently (a literal
full-grid evaluation of Eq. 7.4-7.6, the analytic spectrum of white noise, the thesis
equations 4.1-4.12 typed from the parameters, a shoelace centroid by hand):

(a) local smoothing: the conjugate DFT bins above Nyquist (windows that cross π/dt);
(b) local smoothing with zero padding: periodograms scaled by the record length N, not
    by n_fft (the noise spectrum was 4x too small with n_fft = 4N);
(c) driveline: the sign of the shaft damping c_s (Eq. 4.8) in the right-hand side, the
    shaft-torque output and the linearisation;
(d) templates: the default nominal is the area centroid of the hull, not a mean of points.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from npqft.ident import estimate_frfset, local_smoothing, smoothing_weights
from npqft.plants import driveline as dl
from npqft.plants.driveline import DrivelineParams, linearise, simulate, steady_state
from npqft.templates import hull_centroid, templates_from_responses

# --------------------------------------------------------------------------------------
# (a) local smoothing across the Nyquist frequency
# --------------------------------------------------------------------------------------

DT = 0.01
N = 1024


def _h(w):
    """H(z) = 0.5 z^-1 / (1 - 0.5 z^-1) on the unit circle, with its first two derivatives."""
    s = np.exp(-1j * np.asarray(w) * DT)
    h = 0.5 * s / (1 - 0.5 * s)
    d1 = -1j * DT * s * 0.5 / (1 - 0.5 * s) ** 2
    d2 = -(DT**2) * s * 0.5 * (1 + 0.5 * s) / (1 - 0.5 * s) ** 3
    return h, d1, d2


def _periodic_pair():
    """A flat-spectrum periodic input (every bin |U_k| = 1) and y = H u exactly (circular)."""
    rng = np.random.default_rng(0)
    k = np.arange(N // 2 + 1)
    uk = np.exp(2j * np.pi * rng.random(k.size))
    uk[0], uk[-1] = 0.0, 1.0
    wk = 2 * np.pi * k / (N * DT)
    return np.fft.irfft(uk, N), np.fft.irfft(_h(wk)[0] * uk, N)


def test_local_smoothing_window_across_nyquist_against_full_grid_and_analytic_frf():
    """Eq. (7.4)-(7.6) sum over the FULL DFT grid ω_i = 2πi/(N dt), i = 0..N-1, so a window
    crossing π/dt holds bins i > N/2, the conjugates of bins N - i. Dropping them biased the
    estimate at 310 rad/s (window 300-320, Nyquist 314.16) by 0.9 %."""
    u, y = _periodic_pair()
    freqs, width = np.array([250.0, 300.0, 310.0]), 10.0
    frf = local_smoothing(u, y, DT, freqs, width=width)
    # independent: the literal full-grid weighted sums with numpy's complex FFT
    uf, yf = np.fft.fft(u), np.fft.fft(y)
    grid = 2 * np.pi * np.arange(N) / (N * DT)
    wts = smoothing_weights(freqs, grid, width)
    assert np.count_nonzero(wts[2, grid > np.pi / DT]) >= 8  # the window crosses π/dt
    g_full = (wts * (yf * np.conj(uf))).sum(axis=1) / (wts * np.abs(uf) ** 2).sum(axis=1)
    np.testing.assert_allclose(frf.response, g_full, rtol=1e-12)  # round-off only
    # analytic: |U_i| = 1, so G is the W-weighted mean of the (2π/dt-periodic, smooth) H
    # over the window; Taylor with remainder, G - H(Ω) - H'(Ω) m1 <= max|H''| m2 / 2 with
    # m1, m2 the weights' first and second moments about Ω
    for k, om in enumerate(freqs):
        w = wts[k]
        m1 = np.sum(w * (grid - om)) / w.sum()
        m2 = np.sum(w * (grid - om) ** 2) / w.sum()
        h0, d1, _ = _h(om)
        d2max = np.abs(_h(np.linspace(om - width, om + width, 2001))[2]).max()
        assert abs(frf.response[k] - h0 - d1 * m1) <= 0.5 * d2max * m2 * (1 + 1e-9)


# --------------------------------------------------------------------------------------
# (b) zero-padded periodograms keep the density scale dt/N
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("pad", [1, 4])
def test_zero_padded_noise_spectrum_is_sigma2_dt(pad):
    """White output noise of variance σ² has the two-sided density Φ_v = σ² dt (package
    docstring: P = dt/N |X|², X the DTFT of the N-sample record, E|X(ω)|² = N σ² at every ω,
    padded or not). With y = G u + e, u and e independent white, the estimate
    Φ_yy − |Φ_yu|²/Φ_uu at one frequency is Φ_v · χ²(2(ν−1))/(2ν) for ν effectively
    averaged bins (Bendat & Piersol 2010, §9.2.4), i.e. its mean is Φ_v (1 − 1/ν) and its
    relative standard deviation sqrt((ν − 1))/ν <= 1/sqrt(ν). The tolerance is 6 standard
    errors of the mean over R records, counting the frequencies as one (their windows
    overlap), plus the 1/ν bias. A scale dt/n_fft instead gives 1/pad = 0.25."""
    rng = np.random.default_rng(20260417)
    r, sigma = 200, 0.3
    u = rng.standard_normal((r, N))
    e = sigma * rng.standard_normal((r, N))
    y = 2.0 * u + e
    freqs = np.linspace(40.0, 240.0, 6)
    s = estimate_frfset(u, y, DT, freqs, width=15.0, n_fft=pad * N)
    nu = np.asarray(s.meta["effective_bins"])
    assert np.all(nu > 20)
    ratio = s.noise_spectrum / (sigma**2 * DT)
    mean = ratio.mean()
    tol = 6.0 / np.sqrt(r * nu.min()) + 1.0 / nu.min()
    assert abs(mean - 1.0) <= tol, (mean, tol)
    assert tol < 0.25  # the test can tell a factor 1/4 (or 4) apart


def test_zero_padded_noise_spectrum_chi2_confidence():
    """One record, one frequency: the estimate lies in the two-sided 1e-6 χ² interval."""
    rng = np.random.default_rng(7)
    u = rng.standard_normal(N)
    y = 0.5 * u + 0.2 * rng.standard_normal(N)
    frf = local_smoothing(u, y, DT, [100.0, 140.0], width=40.0, n_fft=4 * N)
    nu = frf.meta["effective_bins"][0]
    dof = 2 * (nu - 1)
    lo, hi = chi2.ppf([5e-7, 1 - 5e-7], dof) / (2 * nu)
    assert lo <= frf.noise_spectrum[0] / (0.04 * DT) <= hi
    assert hi < 4 * lo  # the interval excludes the 4x scaling error


# --------------------------------------------------------------------------------------
# (c) the shaft damping c_s (Eq. 4.8: T_w = k_s θ_s + c_s (ω_co − ω_w))
# --------------------------------------------------------------------------------------

PS = DrivelineParams(c_s=25.0, c_bl=3.0)


def _rhs_thesis(x: np.ndarray, te: float, p: DrivelineParams) -> np.ndarray:
    """Eq. (4.1)-(4.11) from the field values of ``p`` (engine torque te given, no delay)."""
    th_cl, th_bl, th_s, we, wt, wco, ww = x
    a = abs(th_cl)
    spring = p.k_cl1 * min(a, p.alpha_cl1)
    spring += p.k_cl2 * max(min(a, p.alpha_cl2) - p.alpha_cl1, 0.0)
    spring += p.k_cl3 * max(a - p.alpha_cl2, 0.0)
    t_cl = np.sign(th_cl) * spring + p.c_cl * (we - wt)  # Eq. (4.2)
    rate = wt / p.t_r - wco
    if abs(th_bl) > p.alpha_bl:  # Eq. (4.7): contact
        t_ts = p.k_bl * (th_bl - np.sign(th_bl) * p.alpha_bl) + p.c_bl * rate
    else:
        t_ts = 0.0
    t_w = p.k_s * th_s + p.c_s * (wco - ww)  # Eq. (4.8)
    t_l = 0.5 * p.C_d * p.rho * p.A * p.r_w**3 * ww * abs(ww)  # Eq. (4.11)
    return np.array(
        [
            we - wt,
            rate,
            wco - ww,
            (te - t_cl - p.b_e * we) / p.J_e,
            (t_cl - t_ts / p.t_r - p.b_t * wt) / p.J_t,
            (t_ts - t_w - p.b_co * wco) / p.J_co,
            (t_w - t_l - p.b_eq * ww) / p.J_v,
        ]
    )


def _states():
    """States off equilibrium in every clutch segment, backlash open and closed."""
    rng = np.random.default_rng(3)
    x = np.column_stack(
        [
            rng.choice([0.004, -0.012, 0.0176, -0.0177], 12),
            rng.choice([0.03, 0.0650, -0.0652], 12),
            rng.uniform(-0.02, 0.02, 12),
            rng.uniform(20.0, 60.0, 12),
            rng.uniform(20.0, 60.0, 12),
            rng.uniform(1.0, 5.0, 12),
            rng.uniform(1.0, 5.0, 12),
        ]
    )
    return x


def test_driveline_rhs_with_shaft_damping_against_thesis_equations():
    from npqft.plants.driveline._simulate import _make_evaluate

    evaluate, _ = _make_evaluate(PS)
    x = _states()
    te = np.full(x.shape[0], 80.0)  # positive demand: the restriction never acts
    damp = np.abs(x[:, 1]) > PS.alpha_bl
    f, _, _ = evaluate(x, (te, damp, np.zeros(x.shape[0], np.int8)))
    ref = np.array([_rhs_thesis(xi, 80.0, PS) for xi in x])
    np.testing.assert_allclose(f, ref, rtol=1e-12, atol=1e-9)


def test_driveline_shaft_torque_output_with_shaft_damping():
    torque = np.full(60, 120.0)
    torque[10:] = 60.0
    res = simulate(PS, torque, 0.01, initial_state=120.0, progress=False)
    t_w = PS.k_s * res.shaft_angle + PS.c_s * (res.coupling_speed - res.wheel_speed)
    assert np.ptp(res.coupling_speed - res.wheel_speed) > 1e-3  # the damper works
    np.testing.assert_allclose(res.shaft_torque, t_w, rtol=1e-12, atol=1e-9)


def test_driveline_linearisation_with_shaft_damping_is_the_jacobian():
    """``linearise(clutch="tangent")`` against central differences of Eq. (4.1)-(4.11)."""
    x0 = steady_state(PS, 100.0)
    sys = linearise(PS, 100.0, clutch="tangent")
    h = np.array([1e-9, 1e-9, 1e-9, 1e-6, 1e-6, 1e-6, 1e-6])
    jac = np.column_stack(
        [
            (
                _rhs_thesis(x0 + h[j] * np.eye(7)[j], 100.0, PS)
                - _rhs_thesis(x0 - h[j] * np.eye(7)[j], 100.0, PS)
            )
            / (2 * h[j])
            for j in range(7)
        ]
    )
    # the stop stiffness 1e10 makes column 0 huge; compare each column relative to its size
    scale = np.maximum(np.abs(jac).max(axis=0), 1.0)
    np.testing.assert_allclose(sys.A / scale, jac / scale, atol=1e-6)
    # closed backlash at 100 N m: its contact damping c_bl acts on ω_co too
    assert sys.A[5, 5] == pytest.approx(-(PS.c_s + PS.c_bl + PS.b_co) / PS.J_co, rel=1e-9)
    assert sys.A[6, 5] == pytest.approx(PS.c_s / PS.J_v, rel=1e-9)
    assert dl.DrivelineParams().c_s == 0.0  # Table 7.1 itself has no shaft damping


# --------------------------------------------------------------------------------------
# (d) the default nominal is the hull's area centroid
# --------------------------------------------------------------------------------------

#: a trapezoid (0, 6, 4 + 2j, 2j) with two interior points; by hand: a 4 x 2 rectangle
#: (area 8, centroid (2, 1)) plus the triangle (4, 0), (6, 0), (4, 2) (area 2, centroid
#: (14/3, 2/3)): area 10, centroid ((16 + 28/3)/10, (8 + 4/3)/10) = (38/15, 14/15).
#: The mean of the four vertices is (2.5, 1), of all six points (2.35, 1.0).
TRAPEZOID = np.array([0, 6, 4 + 2j, 2j, 1 + 1j, 1.1 + 1j])
AREA_CENTROID = 38 / 15 + 14j / 15


def _shoelace(xy):
    x, y = xy[:, 0], xy[:, 1]
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    a = c.sum() / 2
    return np.array([((x + x1) * c).sum(), ((y + y1) * c).sum()]) / (6 * a)


def test_area_centroid_by_hand_differs_from_means():
    hull = np.array([[0, 0], [6, 0], [4, 2], [0, 2]], float)
    assert _shoelace(hull) == pytest.approx([38 / 15, 14 / 15], rel=1e-14)
    assert abs(TRAPEZOID[:4].mean() - AREA_CENTROID) > 0.07  # 1e10 times the tolerance
    assert abs(TRAPEZOID.mean() - AREA_CENTROID) > 0.07
    assert hull_centroid(TRAPEZOID) == pytest.approx(AREA_CENTROID, rel=1e-12)


def test_default_nominal_is_the_area_centroid_of_a_non_degenerate_set():
    """templates_from_responses(nominal="centroid", the default) at two frequencies; the
    second set is the first rotated and scaled (the centroid is equivariant)."""
    w = np.array([1.0, 2.0])
    rot = 0.3 * np.exp(-1j * np.radians(100))
    resp = np.column_stack([TRAPEZOID + 0.5, rot * (TRAPEZOID + 0.5)])
    ts = templates_from_responses(w, resp)
    np.testing.assert_allclose(
        ts.nominal, [AREA_CENTROID + 0.5, rot * (AREA_CENTROID + 0.5)], rtol=1e-12
    )


def test_nichols_centroid_is_the_area_centroid_in_phase_and_db():
    pts = 2.0 * np.exp(1j * np.radians(-120)) * (1 + 0.4 * TRAPEZOID / 6)
    ph = np.degrees(np.angle(pts))
    mg = 20 * np.log10(np.abs(pts))
    from scipy.spatial import ConvexHull

    xy = np.column_stack([ph, mg])
    c = _shoelace(xy[ConvexHull(xy).vertices])
    expect = 10 ** (c[1] / 20) * np.exp(1j * np.radians(c[0]))
    assert hull_centroid(pts, "nichols") == pytest.approx(expect, rel=1e-12)
    assert abs(hull_centroid(pts, "nichols") - pts.mean()) > 1e-3


# --------------------------------------------------------------------------------------
# survivors of the ident run: Welch frame layout and the default smoothing grid
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(("n_frames", "overlap"), [(4, 0.5), (6, 0.25), (1, 0.0)])
def test_direct_equals_scipy_welch(n_frames, overlap):
    """Eq. (3.14)-(3.18) over overlapping Hann frames is Welch's H1 estimate: the same
    frames as scipy.signal.csd (frame length M from n = M + (m - 1) M (1 - overlap))."""
    from scipy import signal

    rng = np.random.default_rng(11)
    n = 1000
    u = rng.standard_normal(n)
    y = signal.lfilter([0.3, 0.1], [1, -0.6], u) + 0.2 * rng.standard_normal(n)
    frf = estimate_frfset(
        u[None], y[None], DT, method="direct", n_frames=n_frames, overlap=overlap,
        remove_mean=False,
    )  # fmt: skip
    m_len = frf.meta["frame_length"]
    hop = m_len if n_frames == 1 else round(m_len * (1 - overlap))
    assert m_len + (n_frames - 1) * hop <= n < m_len + 1 + (n_frames - 1) * (hop + 1)
    kw = dict(fs=1 / DT, window="hann", nperseg=m_len, noverlap=m_len - hop, detrend=False)
    _, puu = signal.welch(u[: m_len + (n_frames - 1) * hop], **kw)
    _, puy = signal.csd(u[: m_len + (n_frames - 1) * hop], y[: m_len + (n_frames - 1) * hop], **kw)
    k = np.arange(1, m_len // 2 + 1)
    np.testing.assert_allclose(frf.freqs, 2 * np.pi * k / (m_len * DT), rtol=1e-12)
    np.testing.assert_allclose(frf.response[0], puy[k] / puu[k], rtol=1e-9)


@pytest.mark.parametrize("n", [100, 1024, 4096])
def test_local_smoothing_default_grid_is_every_step_th_bin(n):
    """Default freqs: every max(2, N//128)-th DFT bin 2πk/(N dt) (docstring), from bin
    ``step`` up to the last whose window (half width = step bins) stays below Nyquist."""
    rng = np.random.default_rng(1)
    u = rng.standard_normal(n)
    frf = local_smoothing(u, 0.5 * u, DT)
    step = max(2, n // 128)
    k = np.arange(step, n // 2 - step + 1, step)
    assert k[-1] + step <= n // 2 < k[-1] + 2 * step
    np.testing.assert_allclose(frf.freqs, 2 * np.pi * k / (n * DT), rtol=1e-12)
    np.testing.assert_allclose(frf.response, 0.5, rtol=1e-12)


# --------------------------------------------------------------------------------------
# survivors of the templates run: two-point templates and the phase branch of an FRF set
# --------------------------------------------------------------------------------------


def test_two_point_template_centroid_is_the_midpoint():
    """A two-point hull is a segment: its centroid is the midpoint (both planes)."""
    assert hull_centroid([1.0, 3 + 2j]) == pytest.approx(2 + 1j, rel=1e-14)
    a, b = 2.0 * np.exp(-1j), 0.5 * np.exp(-2j)
    mid = np.sqrt(abs(a * b)) * np.exp(-1.5j)  # midpoint in (phase, dB)
    assert hull_centroid([a, b], "nichols") == pytest.approx(mid, rel=1e-12)


def test_templates_from_frfset_passes_the_phase_branch():
    from npqft.ident import FRFSet

    w = np.array([1.0, 2.0])
    resp = np.array([[1j, 1 + 1j], [2j, 1 + 2j]]) * -1
    s = FRFSet(w, resp, np.ones(resp.shape), np.zeros(resp.shape))
    from npqft.templates import templates_from_frfset

    for branch in (0.0, -360.0, 360.0):
        ts = templates_from_frfset(s, branch_deg=branch)
        assert branch - 360 < ts.nominal_phase_deg[0] <= branch


# --------------------------------------------------------------------------------------
# survivors of the ident run: the ETFE's default bins, width validation
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [9, 64, 101])
def test_etfe_default_bins_are_every_positive_dft_bin(n):
    """By default the DFT bins 2πk/(N dt), k = 1..N//2 (docstring), each exactly Y_k/U_k."""
    from npqft.ident import dft_frequencies, etfe

    rng = np.random.default_rng(n)
    u, y = rng.standard_normal(n), rng.standard_normal(n)
    frf = etfe(u, y, DT)
    k = np.arange(1, n // 2 + 1)
    np.testing.assert_allclose(frf.freqs, 2 * np.pi * k / (n * DT), rtol=1e-12)
    np.testing.assert_allclose(frf.freqs, dft_frequencies(n, DT), rtol=1e-12)
    np.testing.assert_allclose(frf.response, np.fft.fft(y)[k] / np.fft.fft(u)[k], rtol=1e-9)


def test_local_smoothing_rejects_non_positive_width():
    u = np.random.default_rng(0).standard_normal(256)
    for bad in (-1.0, 0.0):
        with pytest.raises(ValueError, match="width must be positive"):
            local_smoothing(u, u, DT, [10.0, 20.0], width=bad)
