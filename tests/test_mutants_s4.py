"""Tests for the mutants issue 17 left open after session 3 (tests/mutation/RESULTS.md).

Each test names the mutant(s) it kills (mutmut 3.10.0 numbering, ``<function>#<n>``) and
checks the code against an independent truth: an analytic value, a hand-written sum of the
thesis equation, or the documented contract.
"""

from __future__ import annotations

import numpy as np
import pytest

from npqft.ident import (
    FRF,
    FRFSet,
    blackman_tukey,
    direct,
    estimate_frfset,
    interpolate_frfset,
)
from npqft.io import Record

# --------------------------------------------------------------------------- ident

DT = 0.01


def _pulse(n: int = 64) -> np.ndarray:
    # u = [1, 1, 0, ...]: |U(ω)|² = 2 + 2 cos(ω dt), exactly zero at Nyquist π/dt
    u = np.zeros(n)
    u[:2] = 1.0
    return u


def test_blackman_tukey_explicit_unexcited_frequency_is_an_error():
    # _blackman_tukey#172: `explicit` negated, so an unexcited requested frequency was
    # dropped silently. R_uu(0) = 2/N, R_uu(±1) = 1/N, nothing else: with a rectangular
    # lag window Φ_uu(ω) = dt (2 + 2 cos ω dt)/N, which vanishes at ω = π/dt.
    u = _pulse()
    freqs = [np.pi / (2 * DT), np.pi / DT]
    with pytest.raises(ValueError, match=r"no power at freqs\[1\]"):
        blackman_tukey(u, u, DT, freqs, lag_window="rectangular", max_lag=4, remove_mean=False)


def test_direct_explicit_unexcited_frequency_is_an_error():
    # _direct#159: `explicit` replaced by None (dropped instead of an error); one
    # rectangular frame, |U(π/dt)|² = |1 + e^{-jπ}|² = 0
    u = _pulse()
    freqs = [np.pi / (2 * DT), np.pi / DT]
    with pytest.raises(ValueError, match=r"no power at freqs\[1\]"):
        direct(u, u, DT, freqs, n_frames=1, window="boxcar", remove_mean=False)


def _bt_by_hand(u, y, dt, freqs, lw):
    """Eq. (3.21)-(3.28) written out: biased covariances, lag window, Fourier sum."""
    n = u.size
    m = (lw.size - 1) // 2
    lags = np.arange(-m, m + 1)

    def r(a, b, tau):  # (1/N) Σ_t a(t+τ) b(t)
        if tau >= 0:
            return np.dot(a[tau:], b[: n - tau]) / n
        return np.dot(a[: n + tau], b[-tau:]) / n

    ruu = np.array([r(u, u, k) for k in lags])
    ryu = np.array([r(y, u, k) for k in lags])
    e = np.exp(-1j * np.outer(freqs, lags * dt))
    return (e @ (ryu * lw)) / (e @ (ruu * lw))


def test_blackman_tukey_bartlett_lag_window_against_hand_sum():
    # _lag_window#30: Bartlett 1 − |τ|/(M+1) → 1 − |τ|/(M−1) (documented in the docstring)
    rng = np.random.default_rng(5)
    n, m = 400, 12
    e = rng.standard_normal(n + 50)
    u = np.convolve(e, [1.0, 0.8, 0.4], mode="same")[:n]  # coloured input
    y = np.convolve(u, [0.5, -0.3, 0.2, 0.1])[:n] + 0.05 * rng.standard_normal(n)
    u, y = u - u.mean(), y - y.mean()
    freqs = np.linspace(60.0, 250.0, 9)
    lw = 1.0 - np.abs(np.arange(-m, m + 1)) / (m + 1)
    g = blackman_tukey(u, y, DT, freqs, lag_window="bartlett", max_lag=m, remove_mean=False)
    np.testing.assert_allclose(g.response, _bt_by_hand(u, y, DT, freqs, lw), rtol=1e-10)


def test_interpolate_frfset_two_point_set_follows_gain_and_phase():
    # interpolate_frfset#44 (`f0.size == 1` → `== 2`: a 2-point set returned its first value)
    # ln|G| and the phase linear in ω: between 1 and 4 e^{j} at ω = 1, 2 the midpoint is 2 e^{j/2}
    s = FRFSet(np.array([1.0, 2.0]), np.array([[1.0 + 0j, 4.0 * np.exp(1j)]]))
    out = interpolate_frfset(s, [1.25, 1.5, 2.0])
    a = np.array([0.25, 0.5, 1.0])
    np.testing.assert_allclose(out.response[0], 4.0**a * np.exp(1j * a), rtol=1e-13)


def test_interpolate_frfset_zero_response_gives_finite_values():
    # interpolate_frfset#97 (`mag > 0` → `>= 0`: log(0) = -inf, and -inf * 0 = NaN at the
    # last node when the point before it is zero): at the nodes the interpolant equals the
    # data, between them its magnitude lies between the two nodes' magnitudes
    s = FRFSet(np.array([1.0, 2.0, 3.0]), np.array([[1.0 + 0j, 0.0 + 0j, 2.0 + 0j]]))
    out = interpolate_frfset(s, [1.0, 1.5, 2.0, 2.5, 3.0])
    assert np.all(np.isfinite(out.response))
    np.testing.assert_allclose(out.response[0, [0, 2, 4]], [1.0, 0.0, 2.0], atol=1e-300)
    assert np.all(np.abs(out.response[0, [1, 3]]) <= [1.0, 2.0])


def test_interpolate_frfset_range_tolerance_is_relative_to_max_of_hi_and_one():
    # interpolate_frfset#23 (the tolerance 1e-12 max(|hi|, 1) → 1e-12 max(|hi|, 2)): the
    # documented "no extrapolation", with a round-off allowance of 1e-12 (rad/s, below 1)
    s = FRFSet(np.array([0.25, 0.5]), np.array([[1.0 + 0j, 2.0 + 0j]]))
    interpolate_frfset(s, [0.5 + 0.5e-12])  # inside the allowance
    with pytest.raises(ValueError, match="no extrapolation"):
        interpolate_frfset(s, [0.5 + 1.5e-12])


def test_frf_at_keeps_method_and_meta():
    # FRF.at#11 (method None), #18 (meta dropped), _as_set#6 (method None on the way)
    frf = FRF(
        np.array([1.0, 2.0, 4.0]),
        np.array([1.0 + 1j, 2.0, 3.0 - 1j]),
        np.array([0.9, 0.8, 0.7]),
        np.array([0.1, 0.2, 0.3]),
        "blackman_tukey",
        {"max_lag": 12, "name": "run 3"},
    )
    out = frf.at([1.5, 3.0])
    assert out.method == "blackman_tukey"
    assert out.meta == {"max_lag": 12, "name": "run 3"}
    s = interpolate_frfset(
        FRFSet(frf.freqs, frf.response[np.newaxis], method="blackman_tukey"), [1.5]
    )
    assert s.method == "blackman_tukey"


def test_estimate_frfset_records_honour_remove_mean():
    # estimate_frfset#39 (remove_mean not passed on for a sequence of Records: the
    # estimator's default used instead). ETFE at given freqs (Eq. 3.8): Y(ω)/U(ω) with
    # X(ω) = Σ x_n e^{-jω n dt}, of the records with or without their means.
    rng = np.random.default_rng(11)
    n = 256
    t = DT * np.arange(n)
    recs, us, ys = [], [], []
    for i in range(2):
        u = rng.standard_normal(n) + 3.0  # DC offsets: the mean matters off the DFT bins
        y = np.convolve(u, [0.6, 0.3])[:n] - 1.5
        recs.append(Record(t, u, y, name=f"r{i}"))
        us.append(u)
        ys.append(y)
    freqs = np.array([2.3, 17.1, 101.7])
    e = np.exp(-1j * np.outer(np.arange(n) * DT, freqs))

    def etfe_by_hand(demean):
        rows = []
        for u, y in zip(us, ys, strict=True):
            if demean:
                u, y = u - u.mean(), y - y.mean()
            rows.append((y @ e) / (u @ e))
        return np.array(rows)

    for demean in (True, False):
        s = estimate_frfset(recs, freqs=freqs, method="etfe", remove_mean=demean)
        np.testing.assert_allclose(s.response, etfe_by_hand(demean), rtol=1e-10)
    assert not np.allclose(etfe_by_hand(True), etfe_by_hand(False), rtol=1e-3)


def test_dft_frequencies_and_default_max_lag_at_their_smallest_records():
    # dft_frequencies#8 (minimum n 2 → 3): two samples have the one bin k = 1 at π/dt;
    # default_max_lag#19 (floor max(1, N//10) → max(2, N//10)), documented for freqs=None
    from npqft.ident import default_max_lag, dft_frequencies

    np.testing.assert_allclose(dft_frequencies(2, 0.1), [np.pi / 0.1], rtol=1e-15)
    with pytest.raises(ValueError, match="n"):
        dft_frequencies(1, 0.1)
    assert [default_max_lag(n, 0.1) for n in (2, 15, 19, 20, 35)] == [1, 1, 1, 2, 3]


def test_blackman_tukey_smallest_max_lag():
    # _blackman_tukey#34 (minimum max_lag 1 → 2): M = 1 is a valid lag window (Bartlett
    # weights 1/2, 1, 1/2), checked against the hand sum on the default DFT grid;
    # #30 (no minimum): M = 0 must be rejected (the windows divide by M)
    rng = np.random.default_rng(8)
    u = rng.standard_normal(64)
    y = np.convolve(u, [1.0, 0.5])[:64]
    u, y = u - u.mean(), y - y.mean()
    g = blackman_tukey(u, y, DT, lag_window="bartlett", max_lag=1, remove_mean=False)
    want = _bt_by_hand(u, y, DT, g.freqs, np.array([0.5, 1.0, 0.5]))
    np.testing.assert_allclose(g.response, want, rtol=1e-10)
    with pytest.raises(ValueError, match="max_lag"):
        blackman_tukey(u, y, DT, max_lag=0)


def test_plant_set_mixed_rows_and_templates_is_a_type_error():
    # _plant_set#47 (the `.points` test dropped: a list of a number row and a Template was
    # taken for an array and failed as "not rectangular"); _plant_set is the private
    # normaliser shared by bounds, prefilter and plot
    from npqft.ident._frf import _plant_set
    from npqft.templates import Template

    with pytest.raises(TypeError, match="must be Template objects"):
        _plant_set([[1.0 + 0j, 2.0 + 0j], Template(1.0, [1.0 + 0j], 1.0)])


# --------------------------------------------------------------------------- bounds


def _forbidden_by_brute_force(A, B, C, m):
    """Whether ``A m² + B m + C < 0`` (the spec violated) at each m > 0, and where it is
    clearly decided (away from the roots)."""
    q = A[:, None] * m * m + B[:, None] * m + C[:, None]
    scale = np.abs(A[:, None]) * m * m + np.abs(B[:, None]) * m + np.abs(C[:, None])
    return q < 0, np.abs(q) > 1e-9 * scale


@pytest.mark.parametrize("all_positive_a", [False, True])
def test_forbidden_from_quadratic_degenerate_cases_against_brute_force(all_positive_a):
    # _forbidden_from_quadratic#147 (the stable root formula's sign for B < 0: with C = 0,
    # q = 0 and the interval (0, −B/A) is lost), #327, #329 (A = 0, B in (0, 1] or the root
    # in (0, 1]), #357, #366 (A = 0, B < 0 overwrote the other cases' lower ends), #377
    # (B == 0 and C < 0 made every C < 0 forbidden everywhere). Mixed cases in one call.
    from npqft.bounds._geometry import _forbidden_from_quadratic

    cases = [  # (A, B, C)
        (1.0, -3.0, 0.0),  # C = 0, B < 0: forbidden (0, 3)
        (1.0, -3.0, 2.0),  # roots 1, 2
        (1.0, 1.0, -2.0),  # roots -2, 1: forbidden (0, 1)
        (2.0, 5.0, 1.0),  # both roots negative: nothing
        (1.0, 0.0, 1.0),  # no real roots: nothing
    ]
    if not all_positive_a:
        cases += [
            (0.0, 0.5, -1.0),  # linear, B in (0, 1): forbidden (0, 2)
            (0.0, 1.0, -0.5),  # linear, root in (0, 1): forbidden (0, 0.5)
            (0.0, -1.0, 2.0),  # linear, B < 0: forbidden (2, inf)
            (0.0, -1.0, -2.0),  # linear, B < 0, root < 0: forbidden everywhere
            (0.0, 2.0, 3.0),  # linear, nothing
            (0.0, 0.0, -1.0),  # constant < 0: everywhere
            (0.0, 0.0, 1.0),  # constant > 0: nothing
            (-1.0, 3.0, -2.0),  # A < 0, roots 1, 2: forbidden (0, 1) and (2, inf)
            (-1.0, 0.0, -1.0),  # A < 0, no real roots: everywhere
        ]
    A, B, C = (np.array(c) for c in zip(*cases, strict=True))
    lo, hi = _forbidden_from_quadratic(A, B, C)
    m = np.logspace(-3, 3, 2001)
    truth, decided = _forbidden_by_brute_force(A, B, C, m)
    with np.errstate(invalid="ignore"):
        got = ((m[None, :, None] > lo[:, None, :]) & (m[None, :, None] < hi[:, None, :])).any(-1)
    np.testing.assert_array_equal(got[decided], truth[decided])


def test_allows_on_grid_includes_the_bound_itself():
    # _intervals_allow#12 (the upper end's tolerance `hi + tol` → `hi − tol`). One-point
    # template P = P_0 = 1 at −180°: |L/(1+L)| = m/|1 − m| ≤ γ = 1.2 holds up to m = 6/11 and
    # from m = 6, with equality there: both ends are allowed (the spec is "≤").
    from npqft.bounds import stability
    from npqft.templates import Template

    b = stability(Template(1.0, [1.0 + 0j], 1.0), 1.2, phase_deg=[-180.0], points="all")
    ends = 20 * np.log10([6.0 / 11.0, 6.0])
    assert b.allows_on_grid(ends).tolist() == [[True, True]]
    assert b.allows_on_grid(ends + [1e-6, -1e-6]).tolist() == [[False, False]]


def test_edges_db_and_floor_intervals_against_analytic_ends():
    # Bound.edges_db#2 (lower edges replaced by the upper ones): the stability bound above
    # has allowed [-inf, 20 log10(6/11)] and [20 log10 6, inf]; lower = [NaN, 20 log10 6],
    # upper = [20 log10(6/11), NaN]. loop_magnitude_floor#32 (intervals (n, 1, 3)): the
    # documented intervals_db is [[level, inf]] of shape (n_phase, 1, 2), level =
    # L_D − min 20 log10|P_i/P_0| = 10 + 20 log10 2 dB for P = P_0, P_0/2.
    from npqft.bounds import loop_magnitude_floor, stability
    from npqft.templates import Template

    b = stability(Template(1.0, [1.0 + 0j], 1.0), 1.2, phase_deg=[-180.0], points="all")
    lower, upper = b.edges_db()
    np.testing.assert_allclose(lower, [[np.nan, 20 * np.log10(6.0)]], rtol=1e-12)
    np.testing.assert_allclose(upper, [[20 * np.log10(6.0 / 11.0), np.nan]], rtol=1e-12)
    f = loop_magnitude_floor(Template(1.0, [1.0 + 0j, 0.5 + 0j], 1.0), 10.0, phase_deg=[-180, -90])
    level = 10.0 + 20 * np.log10(2.0)
    assert f.intervals_db.shape == (2, 1, 2)
    np.testing.assert_allclose(f.intervals_db, [[[level, np.inf]]] * 2, rtol=1e-12)


def _nichols_template(corners):
    from npqft.templates import Template

    pts = [10 ** (g / 20) * np.exp(1j * np.radians(p)) for p, g in corners]
    return Template(1.0, pts, 1.0)


def test_hull_bound_is_infinite_only_where_the_hull_covers_minus_one():
    # _covers_critical#21 (`-mag_db < ghi` → `+mag_db < ghi`). Template: the rectangle
    # −20..20° × −2..8 dB around P_0 = 1. At φ = −180° the shifted hull covers −1 (0 dB at
    # −180°) iff −8 < |L_0| < 2 dB: there some plant of the region has L = −1, |T| = ∞.
    # Outside, the excess is the maximum of 20 log10|T| − 20 log10 γ over the region
    # (brute force on a dense grid; the bound samples the boundary, maximum principle).
    from npqft.bounds import stability

    t = _nichols_template([(-20, -2), (20, -2), (20, 8), (-20, 8)])
    gamma = 1.2
    b = stability(t, gamma, phase_deg=[-180.0], points="hull", step_deg=0.5, step_db=0.1)
    for m_db in (-7.0, 1.0):
        assert np.isposinf(b.excess_db(-180.0, m_db))
    pg, gg = np.meshgrid(np.linspace(-20, 20, 401), np.linspace(-2, 8, 401))
    for m_db in (-9.0, -12.0, 3.0):
        L = 10 ** ((gg + m_db) / 20) * np.exp(1j * np.radians(pg - 180.0))
        worst = np.max(20 * np.log10(np.abs(L / (1 + L)))) - 20 * np.log10(gamma)
        got = float(b.excess_db(-180.0, m_db))
        assert np.isfinite(got)
        assert worst - 0.05 <= got <= worst + 1e-9


def test_hull_bound_of_a_triangle_template_covers_minus_one():
    # _eval_points#28 (`poly.shape[0] < 3` → `< 4`: a three-vertex hull lost its enclosure
    # check). Triangle (−30°, −3 dB), (30°, −3 dB), (0°, 9 dB) around P_0 = 1: at φ = −180°,
    # |L_0| = −1 dB puts −1 at (0°, 1 dB) relative, inside the triangle, away from its
    # edges and vertices; some plant of the region then has L = −1.
    from npqft.bounds import stability

    t = _nichols_template([(-30, -3), (30, -3), (0, 9)])
    b = stability(t, 1.2, phase_deg=[-180.0], points="hull")
    assert np.isposinf(b.excess_db(-180.0, -1.0))
    assert not b.allows(-180.0, -1.0)


# --------------------------------------------------------------------------- templates


def test_family_is_evaluated_vectorised_over_s():
    # _family_response#11 (`r = None`: every family evaluated one frequency at a time);
    # documented: "evaluated at s = jω, vectorised over s when the function allows it"
    from npqft.templates import templates_from_family

    seen = []

    def family(s, k):
        seen.append(np.shape(s))
        return k / (s + 1.0)

    freqs = np.array([0.5, 1.0, 2.0])
    ts = templates_from_family(freqs, family, {"k": [1.0, 2.0]})
    assert seen == [(3,), (3,)]
    np.testing.assert_allclose(ts.response[:2], [1 / (1j * freqs + 1), 2 / (1j * freqs + 1)])


def test_plant_models_rejects_an_empty_parameter_list():
    # _param_sets#29 (`and params` → `or params`: an empty list gave no plants silently)
    from npqft.templates import plant_models

    with pytest.raises(TypeError, match="non-empty list of dicts"):
        plant_models(lambda k: None, [])


def test_two_point_template_boundary_samples_the_segment():
    # Template.boundary#15 (`ph.size <= 2` → `<= 3`: a two-point template's boundary was its
    # two points). The hull of two points is the segment between them in Nichols coordinates
    # (0°, 0 dB)-(10°, 5 dB); cut into pieces of at most 2° and 0.5 dB: 10 pieces.
    t = _nichols_template([(0, 0), (10, 5)])
    z = t.boundary(step_deg=2.0, step_db=0.5)
    ph, mg = np.degrees(np.angle(z)), 20 * np.log10(np.abs(z))
    assert z.size >= 10
    np.testing.assert_allclose(mg, ph / 2, atol=1e-9)  # on the segment
    s = np.sort(ph)
    assert s[0] == pytest.approx(0, abs=1e-9) and s[-1] == pytest.approx(10, abs=1e-9)
    assert np.max(np.diff(np.unique(np.round(s, 9)))) <= 2.0 + 1e-9


def _box_vertices(box):
    # every coefficient vector at a corner of the box (a polynomial is linear in its
    # coefficients, so Re p(jω) and Im p(jω) take their extremes at these corners)
    import itertools

    rows = [(c, c) if np.ndim(c) == 0 else tuple(c) for c in box]
    return np.array(list(itertools.product(*rows)), float)


NUM_BOX = [0.5, (1.0, 2.0)]  # 0.5 s + c
DEN_BOX = [1.0, (2.0, 4.0), (0.5, 1.5), (3.0, 5.0), (1.0, 2.0)]  # degree 4: every kk % 4
DEG7_BOX = [(1.0, 2.0), 0.3, (0.5, 1.0), 2.0, (1.0, 1.5), 0.2, (3.0, 4.0), (-1.0, 1.0)]


def test_interval_rectangles_against_the_box_corners():
    from npqft.templates import interval_rectangles

    freqs = np.array([0.3, 1.0, 1.7, 4.0])
    for box in (NUM_BOX, DEN_BOX, DEG7_BOX):
        vals = np.array([np.polyval(v, 1j * freqs) for v in _box_vertices(box)])
        re, im = interval_rectangles(freqs, box)
        np.testing.assert_allclose(re[:, 0], vals.real.min(0), atol=1e-12)
        np.testing.assert_allclose(re[:, 1], vals.real.max(0), atol=1e-12)
        np.testing.assert_allclose(im[:, 0], vals.imag.min(0), atol=1e-12)
        np.testing.assert_allclose(im[:, 1], vals.imag.max(0), atol=1e-12)


def _rect_corners(freqs, box):
    vals = np.array([np.polyval(v, 1j * freqs) for v in _box_vertices(box)])
    rl, rh = vals.real.min(0), vals.real.max(0)
    il, ih = vals.imag.min(0), vals.imag.max(0)
    return np.stack([rl + 1j * il, rh + 1j * il, rh + 1j * ih, rl + 1j * ih], axis=1)


@pytest.mark.parametrize("edges", [0, 3])
def test_templates_from_interval_are_the_kharitonov_segment_plants(edges):
    # the points: N corners over samples of D's sides and N's side samples over D corners
    # (Chapellat, Dahleh & Bhattacharyya 1990), built here from the box corners; the
    # nominal: the plant of mid-interval coefficients, appended last
    from npqft.templates import templates_from_interval

    freqs = np.array([0.3, 1.0, 4.0])
    ts = templates_from_interval(freqs, NUM_BOX, DEN_BOX, edges=edges)
    nc, dc = _rect_corners(freqs, NUM_BOX), _rect_corners(freqs, DEN_BOX)
    t = np.arange(edges + 1) / (edges + 1)

    def sides(c):
        return [c[i] + tt * (c[(i + 1) % 4] - c[i]) for i in range(4) for tt in t]

    mid_n = np.polyval([0.5, 1.5], 1j * freqs)
    mid_d = np.polyval([1.0, 3.0, 1.0, 4.0, 1.5], 1j * freqs)
    for f, tmpl in enumerate(ts):
        want = [a / b for a in nc[f] for b in sides(dc[f])]
        if edges:
            want += [a / b for a in sides(nc[f]) for b in dc[f]]
        want.append(mid_n[f] / mid_d[f])
        assert len(tmpl) == len(want)
        got = np.sort_complex(np.round(tmpl.points, 12))
        np.testing.assert_allclose(got, np.sort_complex(np.round(want, 12)), atol=1e-11)
        assert tmpl.nominal == pytest.approx(mid_n[f] / mid_d[f], rel=1e-12)
        assert tmpl.points[-1] == pytest.approx(mid_n[f] / mid_d[f], rel=1e-12)


def test_templates_from_interval_hull_covers_the_value_set():
    # random plants of the box lie inside the template hull (Nichols coordinates), up to
    # the sampling of the segments (edges = 8: a few 0.01 dB / degree at most here)
    from matplotlib.path import Path

    from npqft.templates import templates_from_interval

    rng = np.random.default_rng(2)
    freqs = np.array([0.3, 1.0, 4.0])
    ts = templates_from_interval(freqs, NUM_BOX, DEN_BOX)
    nb = np.array([(c, c) if np.ndim(c) == 0 else c for c in NUM_BOX], float)
    db = np.array([(c, c) if np.ndim(c) == 0 else c for c in DEN_BOX], float)
    cn = nb[:, 0] + (nb[:, 1] - nb[:, 0]) * rng.random((500, nb.shape[0]))
    cd = db[:, 0] + (db[:, 1] - db[:, 0]) * rng.random((500, db.shape[0]))
    for f, tmpl in enumerate(ts):
        s = 1j * freqs[f]
        p = np.array([np.polyval(a, s) / np.polyval(b, s) for a, b in zip(cn, cd, strict=True)])
        ph0 = tmpl.nominal_phase_deg
        pts = np.column_stack(
            [ph0 + np.degrees(np.angle(p / tmpl.nominal)), 20 * np.log10(np.abs(p))]
        )
        hph, hmg = tmpl.hull_polygon()
        assert Path(np.column_stack([hph, hmg])).contains_points(pts, radius=0.05).all()


def test_templates_from_interval_validation():
    from npqft.templates import interval_rectangles, templates_from_interval

    w = [1.0]
    # D = s² + a, a ∈ [0.5, 2], vanishes at ω = 1 (a = 1): a pole on the imaginary axis
    with pytest.raises(ValueError, match=r"den_box: D\(jω\) can vanish at 1 rad/s"):
        templates_from_interval(w, [1.0], [1.0, 0.0, (0.5, 2.0)])
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="edges must be"):
            templates_from_interval(w, [1.0], [1.0, 1.0], edges=bad)
    assert len(templates_from_interval(w, [1.0], [1.0, 1.0], edges=2.0)[0]) == 2 * 4 * (4 * 3) + 1
    for bad in ("ab", [], 3.0):
        with pytest.raises(TypeError, match="box must be a sequence"):
            interval_rectangles(w, bad)
    for bad, msg in (
        ([(2.0, 1.0)], r"box\[0\] must be finite with lo <= hi"),
        ([1.0, (0.0, np.inf)], r"box\[1\] must be finite with lo <= hi"),
        ([(1.0, 2.0, 3.0)], r"box\[0\] must be a number or a pair"),
    ):
        with pytest.raises(ValueError, match=msg):
            interval_rectangles(w, bad)
    re, im = interval_rectangles(w, [(1.0, 1.0)])  # a degenerate interval is a number
    assert re.tolist() == [[1.0, 1.0]] and im.tolist() == [[0.0, 0.0]]


def test_plant_models_grid_order_and_errors():
    import control

    from npqft.templates import plant_models

    ms = plant_models(lambda k, a: control.tf([k], [1.0, a]), {"k": [1.0, 10.0], "a": [1, 2, 3]})
    got = [(float(m.num[0][0][0]), float(m.den[0][0][1])) for m in ms]
    assert got == [(k, a) for k in (1.0, 10.0) for a in (1.0, 2.0, 3.0)]  # last fastest
    ms = plant_models(lambda k: control.tf([k], [1.0, 1.0]), [{"k": 2.0}, {"k": 3.0}])
    assert [float(m.num[0][0][0]) for m in ms] == [2.0, 3.0]
    with pytest.raises(TypeError, match="family must be a callable"):
        plant_models("tf", {"k": [1.0]})
    with pytest.raises(TypeError, match=r"failed for plant 0 with params \{'k': 1.0\}"):
        plant_models(lambda a: control.tf([a], [1.0, 1.0]), {"k": [1.0]})
    with pytest.raises(TypeError, match="must return a control.TransferFunction"):
        plant_models(lambda k: k, {"k": [1.0]})


def test_templates_from_interval_defaults_nominal_and_branch():
    # templates_from_interval#1 (default edges 8 → 9), #98 (`and` → `or`: every string
    # nominal took the "center" branch), #2 (default branch_deg 0 → 1), #131 (branch_deg
    # not passed on). N = 0.013 s + 1.5 (mid-interval) has the phase atan(0.013/1.5) =
    # 0.497° at 1 rad/s: on the default branch (−360, 0] that is −359.503°.
    from npqft.templates import templates_from_interval

    num, den = [(0.012, 0.014), (1.0, 2.0)], [1.0]
    t = templates_from_interval([1.0], num, den)[0]
    assert len(t) == 2 * 4 * (4 * 9) + 1  # edges = 8: 9 samples per side, plus the nominal
    phase = np.degrees(np.arctan2(0.013, 1.5))
    assert t.nominal == pytest.approx(1.5 + 0.013j, rel=1e-14)
    assert t.nominal_phase_deg == pytest.approx(phase - 360.0, abs=1e-9)
    t = templates_from_interval([1.0], num, den, branch_deg=360.0)[0]
    assert t.nominal_phase_deg == pytest.approx(phase, abs=1e-9)
    t = templates_from_interval([1.0], num, den, edges=1, nominal="centroid")[0]
    assert len(t) == 2 * 4 * (4 * 2)  # no appended centre plant


@pytest.mark.parametrize(
    ("den", "vanishes"),
    [
        ([1.0, 0.0, (1.0, 2.0)], True),  # Re D(j1) in [0, 1], Im = 0: zero at a corner
        ([1.0, 0.0, (0.5, 1.0)], True),  # Re in [-0.5, 0]
        ([1.0, 0.0, (0.5, 1.5)], True),  # Re in [-0.5, 0.5]
        ([(-1.0, 1.0), (-1.0, 1.0)], True),  # b s + a: Re, Im in [-1, 1]
        ([1.0, (-1.0, 1.0)], False),  # s + a: Im = 1 > 0, never zero
        ([(0.5, 0.9), (-1.0, 1.0)], False),  # Im in [0.5, 0.9]
    ],
)
def test_templates_from_interval_detects_a_vanishing_denominator(den, vanishes):
    # templates_from_interval#42, #45, #46, #47, #49: the rectangle-contains-0 test at
    # its edges. D(j1) = 0 for some coefficients iff 0 lies in the closed rectangle.
    from npqft.templates import templates_from_interval

    if vanishes:
        with pytest.raises(ValueError, match="can vanish"):
            templates_from_interval([1.0], [1.0], den, edges=0)
    else:
        assert len(templates_from_interval([1.0], [1.0], den, edges=0)[0]) == 17


# ------------------------------------------------- ident: the complete session-4 run (s5)


def test_records_dt_disagreeing_with_the_time_vector_is_an_error():
    # _from_records#96: the tolerance UNIFORM_RTOL * rec_dt written UNIFORM_RTOL / rec_dt
    # (1e-3 / 0.01 = 0.1 s: any dt within 0.1 s of the records' 0.01 s was accepted)
    from npqft.io import UNIFORM_RTOL

    rng = np.random.default_rng(21)
    n = 128
    t = DT * np.arange(n)
    u = rng.standard_normal(n)
    recs = [Record(t, u, 0.5 * u, name="r0")]
    off = DT * (1 + 10 * UNIFORM_RTOL)  # 1 % off: far above UNIFORM_RTOL = 0.1 %
    with pytest.raises(ValueError, match="disagrees with the records' sampling interval"):
        estimate_frfset(recs, dt=off, freqs=[5.0, 10.0], method="etfe")
    near = DT * (1 + 0.5 * UNIFORM_RTOL)  # within the tolerance: accepted
    s = estimate_frfset(recs, dt=near, freqs=[5.0, 10.0], method="etfe")
    np.testing.assert_allclose(s.response, 0.5, rtol=1e-12)


def test_input_peak_of_one_record_is_the_largest_block_mean_of_8_bins():
    # _dft._input_peak#50: the block size min(_PEAK_BINS, bins) read from the number of
    # records (p.shape[-2]) instead of the bins: one record gave blocks of 1 bin (the peak
    # of the -30 dB excitation check was the largest single bin). By hand (docstring):
    # P_uu = dt/N |U_k|^2, k >= 1, in blocks of 8, the largest block mean.
    from npqft.ident._dft import _input_peak

    rng = np.random.default_rng(4)
    n = 200
    u = rng.standard_normal((1, n))
    p = DT / n * np.abs(np.fft.rfft(u[0]))[1:] ** 2  # 100 bins
    m = p.size // 8 * 8
    expected = p[:m].reshape(-1, 8).mean(axis=1).max()
    assert _input_peak(u, DT)[0] == pytest.approx(expected, rel=1e-12)
    assert expected < 0.9 * p.max()  # the single-bin peak is another number


def test_nearly_constant_input_has_no_power_once_its_mean_is_removed():
    # _dft._records#126: the flatness threshold 1e-24 * power written 1e-24 / power. An
    # input constant to 1e-13 (relative) has Σ(u - ū)² / Σu² = 1e-26 <= 1e-24: no power.
    n = 64
    u = 1.0 + 1e-13 * (-1.0) ** np.arange(n)
    with pytest.raises(ValueError, match="no power once its mean is removed"):
        blackman_tukey(u, u, DT, [10.0], max_lag=8)


def test_blackman_tukey_resolution_meta_is_2pi_over_m_dt():
    # _blackman_tukey#239: meta["resolution"] = 2π/(M dt) written 2π/(M/dt)
    rng = np.random.default_rng(6)
    u = rng.standard_normal(512)
    g = blackman_tukey(u, u, DT, [100.0, 200.0], max_lag=25)
    assert g.meta["resolution"] == pytest.approx(2 * np.pi / (25 * DT), rel=1e-12)


def test_blackman_tukey_hamming_lag_window_against_hand_sum():
    # _lag_window#13: Hamming 0.54 + 0.46 cos(π τ/M) → 0.54 + 1.46 cos(π τ/M)
    rng = np.random.default_rng(7)
    n, m = 400, 12
    e = rng.standard_normal(n + 50)
    u = np.convolve(e, [1.0, 0.8, 0.4], mode="same")[:n]
    y = np.convolve(u, [0.5, -0.3, 0.2, 0.1])[:n] + 0.05 * rng.standard_normal(n)
    u, y = u - u.mean(), y - y.mean()
    freqs = np.linspace(60.0, 250.0, 9)
    lw = 0.54 + 0.46 * np.cos(np.pi * np.arange(-m, m + 1) / m)
    g = blackman_tukey(u, y, DT, freqs, lag_window="hamming", max_lag=m, remove_mean=False)
    np.testing.assert_allclose(g.response, _bt_by_hand(u, y, DT, freqs, lw), rtol=1e-10)


@pytest.mark.parametrize(("n", "n_frames", "overlap"), [(40, 5, 0.25), (42, 4, 0.6), (45, 3, 0.25)])
def test_direct_frame_length_is_the_longest_that_fits(n, n_frames, overlap):
    # _frame_layout#48: inside the shrinking loop hop = M (1 - overlap) written M (2 -
    # overlap), so a layout whose first guess did not fit shrank to about half. Truth:
    # the largest M with M + (F - 1) round(M (1 - overlap)) <= N, by brute force.
    best = max(
        m for m in range(1, n + 1) if m + (n_frames - 1) * max(1, round(m * (1 - overlap))) <= n
    )
    rng = np.random.default_rng(8)
    u = rng.standard_normal(n)
    g = direct(u, u, DT, [100.0], n_frames=n_frames, overlap=overlap)
    assert g.meta["frame_length"] == best


def test_frfset_record_coherence_is_its_row_or_nan():
    # FRFSet.record#17 (`coherence is None` ignored: a set without coherence raised) and
    # #18 (the coherence of every record replaced by NaN)
    w = np.array([1.0, 2.0])
    resp = np.array([[1.0 + 1j, 2.0], [3.0, 4.0 - 1j]])
    coh = np.array([[0.9, 0.8], [0.7, 0.6]])
    s = FRFSet(w, resp, coh)
    np.testing.assert_array_equal(s.record(1).coherence, coh[1])
    r = FRFSet(w, resp).record(0)
    assert np.all(np.isnan(r.coherence))
    np.testing.assert_array_equal(r.response, resp[0])


def _bin_sine(n=512, k0=40):
    # a cosine exactly on DFT bin k0: its periodogram is zero (to rounding) at every other bin
    return np.cos(2 * np.pi * k0 * np.arange(n) / n)


def test_local_smoothing_explicit_unexcited_frequency_is_an_error():
    # _local_smoothing#197 (freqs None in the check: a TypeError), #198 (explicit None:
    # dropped), #204 (`freqs is None`: dropped), #199 (the estimator's name None in the
    # message). Bin 40 of 512 at dt: ω = 2π 40/(512 dt) ≈ 49.1 rad/s; a window of half
    # width 2 rad/s at 150 rad/s holds no power of it.
    from npqft.ident import local_smoothing

    u = _bin_sine()
    w0 = 2 * np.pi * 40 / (512 * DT)
    with pytest.raises(ValueError, match=r"no power at freqs\[1\].*local smoothing"):
        local_smoothing(u, u, DT, [w0, 150.0], width=2.0)


def test_local_smoothing_weak_input_warning_names_the_estimator():
    # _local_smoothing#209: the estimator's name in the ExcitationWarning replaced by None
    from npqft.ident import ExcitationWarning, local_smoothing

    rng = np.random.default_rng(9)
    u = _bin_sine() + 1e-3 * rng.standard_normal(512)
    w0 = 2 * np.pi * 40 / (512 * DT)
    with pytest.warns(ExcitationWarning, match="for the local smoothing"):
        local_smoothing(u, u, DT, [w0, 150.0], width=2.0)


def test_local_smoothing_bins_per_window_is_the_count_inside_the_window():
    # _local_smoothing#301 (`wk >= 0`: every bin counted) and #302 (`wk > 1`: none):
    # meta["bins_per_window"] is the number of the N DFT bins 2π i/(N dt), i = 0..N-1,
    # with |ω_i − Ω| < ΔΩ (widths chosen off the bin lattice)
    from npqft.ident import local_smoothing

    rng = np.random.default_rng(10)
    n = 400
    u = rng.standard_normal(n)
    freqs = np.array([20.0, 60.0, 150.0, 310.0])
    width = np.array([1.3, 3.7, 5.1, 2.9])
    g = local_smoothing(u, u, DT, freqs, width=width)
    grid = 2 * np.pi * np.arange(n) / (n * DT)
    count = [int(np.sum(np.abs(grid - f) < d)) for f, d in zip(freqs, width, strict=True)]
    np.testing.assert_array_equal(g.meta["bins_per_window"], count)
    assert min(count) >= 2


def test_local_smoothing_resolution_warnings_point_at_the_caller():
    # _local_smoothing#260, #286 (stacklevel dropped: the warning pointed into
    # npqft/ident/_smoothing.py) and #265, #288 (stacklevel 4: past the caller). Under
    # mutmut every function of the mutated module runs through a trampoline, one frame
    # more, so the warning location cannot be checked there (mutmut's clean run would fail):
    # these four mutants are checked by planting them in a copy of the tree instead.
    import os

    if "MUTANT_UNDER_TEST" in os.environ:
        pytest.skip("warning stacklevel: not checkable through mutmut's trampolines")
    from npqft.ident import ResolutionWarning, local_smoothing

    rng = np.random.default_rng(12)
    u = rng.standard_normal(256)
    # a dense grid (spacing 0.5 rad/s, below the record's bin spacing 2π/(N dt) = 2.45
    # rad/s; zero padded so that each window holds a padded bin): few bins
    with pytest.warns(ResolutionWarning, match="fewer than 2 DFT bins") as rec:
        local_smoothing(u, u, DT, np.arange(10.0, 20.0, 0.5), n_fft=2048)
    assert all(r.filename == __file__ for r in rec)
    # Ω[2] > 2 Ω[1]: the first window extends below DC
    with pytest.warns(ResolutionWarning, match="extends below DC") as rec:
        local_smoothing(u, u, DT, [5.0, 15.0, 25.0])
    assert all(r.filename == __file__ for r in rec)


def _n_eff_by_hand(freqs, n, n_fft, dt):
    # (ΣW)²/ΣW² over the full n_fft-point grid, Eq. (7.4) widths, times N/n_fft
    freqs = np.asarray(freqs, float)
    dw = np.concatenate([np.diff(freqs)[:1], np.diff(freqs)])
    grid = 2 * np.pi * np.arange(n_fft) / (n_fft * dt)
    x = (freqs[:, None] - grid[None, :]) / dw[:, None]
    wk = np.where(np.abs(x) <= 1, np.cos(0.5 * np.pi * x), 0.0)
    return wk.sum(1) ** 2 / (wk**2).sum(1) * n / n_fft


@pytest.mark.parametrize("n_dense", [8, 9, 11])
def test_local_smoothing_resolution_warning_lists_the_few_bin_frequencies(n_dense):
    # _local_smoothing#244 (frequencies with n_eff < 3 named as "fewer than 2"), #247 (9
    # shown), #249, #251, #252 (the "(and k more)" tail for 8 / 9 / always), #253, #254
    # (k = size ± 8, size − 9): the message names the first 8 frequencies whose windows
    # average fewer than 2 record bins and counts the rest
    from npqft.ident import ResolutionWarning, local_smoothing

    rng = np.random.default_rng(13)
    n, n_fft = 256, 2048
    u = rng.standard_normal(n)
    dense = 10.0 + 0.5 * np.arange(n_dense)  # spacing 0.5 rad/s: n_eff about 0.3
    freqs = np.concatenate([dense, dense[-1] + 3.8 * np.arange(1, 4)])  # n_eff about 2.5
    n_eff = _n_eff_by_hand(freqs, n, n_fft, DT)
    few = freqs[n_eff < 2.0]
    assert few.size == n_dense and np.all(n_eff[n_dense:] < 3.0)
    with pytest.warns(ResolutionWarning, match="fewer than 2 DFT bins") as rec:
        local_smoothing(u, u, DT, freqs, n_fft=n_fft)
    msg = next(str(r.message) for r in rec if "fewer than 2" in str(r.message))
    shown = ", ".join(f"{x:.4g}" for x in few[:8])
    tail = "" if few.size <= 8 else f" (and {few.size - 8} more)"
    assert f"at freqs {shown}{tail} rad/s average" in msg


def test_local_smoothing_empty_window_error_names_the_frequency_and_spacing():
    # _local_smoothing#119 (the first window with ΣW <= 1, not <= 0, named) and #122-#125
    # (the bin spacing 2π/(N dt) in the message computed wrongly). Window 0 holds one bin
    # with weight cos(0.2π) = 0.81 < 1; window 1 holds none.
    from npqft.ident import local_smoothing

    rng = np.random.default_rng(14)
    n = 64
    u = rng.standard_normal(n)
    d = 2 * np.pi / (n * DT)
    freqs = np.array([1.2 * d, 2.5 * d])
    width = np.array([0.5 * d, 0.3 * d])
    with pytest.raises(ValueError, match=r"freqs\[1\]") as exc:
        local_smoothing(u, u, DT, freqs, width=width)
    assert f"2*pi/(N*dt) = {d:.6g} rad/s" in str(exc.value)


def test_local_smoothing_below_dc_warning_at_small_widths():
    # _local_smoothing#269: the rounding tolerance −1e-9 ΔΩ written −1e-9/ΔΩ: at ΔΩ = 1.05e-4
    # rad/s that is −9.5e-6 rad/s, so a first window reaching 5e-6 rad/s below DC was not
    # flagged. Ω = [1e-4, 2.05e-4] rad/s: Ω[1] − ΔΩ[1] = 2 Ω[1] − Ω[2] = −5e-6 < 0.
    from npqft.ident import ResolutionWarning, local_smoothing

    rng = np.random.default_rng(15)
    dt, n = 10.0, 16384  # bin spacing 2π/(N dt) = 3.8e-5 rad/s
    u = rng.standard_normal(n)
    with pytest.warns(ResolutionWarning, match="extends below DC"):
        local_smoothing(u, u, dt, [1e-4, 2.05e-4])
