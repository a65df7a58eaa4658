"""Estimator uncertainty (Chapter 11): confidence discs of local-smoothing estimates.

The Monte-Carlo test draws many independent records of a known plant with white output
noise and counts how often the stated disc holds the true response; the count is
compared with the binomial distribution of the stated level (two-sided 99.9 %).
"""

import numpy as np
import pytest
from scipy import signal, stats

from npqft.ident import FRFSet, estimate_frfset
from npqft.templates import confidence_radius, inflate_templates, templates_from_frfset

DT = 0.01
B, A = [0.05, 0.05], [1.0, -0.8]  # smooth first-order discrete plant
FREQS = np.array([2.0, 6.0, 10.0, 14.0, 18.0, 22.0])  # windows of 1.5 rad/s do not overlap


def true_response(w):
    return signal.freqz(B, A, worN=w * DT)[1]


def records(n_rec, n, noise, rng):
    u = rng.standard_normal((n_rec, n))
    y = signal.lfilter(B, A, u, axis=-1) + noise * rng.standard_normal((n_rec, n))
    return u, y


@pytest.mark.parametrize("level", [0.9, 0.5])
def test_inflated_templates_hold_the_true_plant_at_the_stated_rate(level):
    rng = np.random.default_rng(11)
    u, y = records(150, 4096, 0.3, rng)
    s = estimate_frfset(u, y, DT, FREQS, width=1.5)
    r = confidence_radius(s, level)
    assert np.all(s.meta["effective_bins"] > 10)
    inside = np.abs(s.response - true_response(FREQS)[None, :]) <= r
    n, k = inside.size, int(inside.sum())
    lo, hi = stats.binom.ppf([0.0005, 0.9995], n, level)
    assert lo <= k <= hi, f"{k}/{n} = {k / n:.3f} inside, stated {level}"


def test_radius_grows_with_noise_and_shrinks_with_averages():
    rng = np.random.default_rng(3)
    u, y = records(40, 4096, 0.1, rng)
    u2, y2 = records(40, 4096, 0.4, rng)
    r_lo = confidence_radius(estimate_frfset(u, y, DT, FREQS, width=1.5))
    r_hi = confidence_radius(estimate_frfset(u2, y2, DT, FREQS, width=1.5))
    assert np.median(r_hi / r_lo) > 3.0  # ≈ 4 from the noise ratio
    s = estimate_frfset(u, y, DT, FREQS, width=1.5)
    wide = confidence_radius(s, effective_bins=4 * s.meta["effective_bins"])
    n = s.meta["effective_bins"]
    f1, f4 = stats.f.ppf(0.95, 2, 2 * n - 2), stats.f.ppf(0.95, 2, 8 * n - 2)
    expect = np.sqrt(f1 / (n - 1) / (f4 / (4 * n - 1)))  # -> 2 as n -> inf
    np.testing.assert_allclose(confidence_radius(s)[0] / wide[0], expect, rtol=1e-9)
    assert np.all((expect > 2.0) & (expect < 2.3))


def test_large_sample_limit_is_the_gaussian_disc():
    w = np.array([1.0])
    s = FRFSet(w, np.array([[2.0 + 1j]]), np.array([[0.8]]), np.zeros((1, 1)),
               meta={"effective_bins": np.array([1e6])})  # fmt: skip
    sigma2 = abs(2 + 1j) ** 2 * (1 - 0.8) / (0.8 * 1e6)
    expect = np.sqrt(sigma2 * -np.log(1 - 0.95))
    np.testing.assert_allclose(confidence_radius(s, 0.95)[0, 0], expect, rtol=1e-4)


def test_inflated_templates_contain_every_disc():
    rng = np.random.default_rng(5)
    u, y = records(10, 4096, 0.3, rng)
    s = estimate_frfset(u, y, DT, FREQS, width=1.5)
    ts = templates_from_frfset(s)
    big = inflate_templates(ts, s, 0.9, n_points=16)
    r = confidence_radius(s, 0.9)
    for k, (t0, t1) in enumerate(zip(ts, big, strict=True)):
        assert t1.nominal == t0.nominal and len(t1) == 17 * len(t0)
        ring = t1.points[len(t0) :].reshape(len(t0), 16)
        d = np.abs(ring - s.response[:, k, None])
        assert np.all(d >= r[:, k, None] - 1e-12)  # the polygon circumscribes the disc


def test_errors_name_the_argument():
    s = FRFSet(np.array([1.0]), np.array([[1.0 + 0j]]), np.array([[0.5]]), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="effective_bins"):
        confidence_radius(s)
    with pytest.raises(ValueError, match="level must lie in"):
        confidence_radius(s, 1.5, effective_bins=10)
    with pytest.raises(TypeError, match="frfset must be"):
        confidence_radius([1, 2])
