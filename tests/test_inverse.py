"""NP inverse compensation (§11.3.1): the swapped estimate and a realisable Λ."""

import control
import numpy as np
import pytest
from scipy import signal

from npqft.ident import (
    estimate_frfset,
    inverse_compensator,
    inverse_estimate,
    inverse_frfset,
    local_smoothing,
)
from npqft.lti import freqresp, is_stable

DT = 0.01
W = np.array([1.0, 3.0, 6.0, 10.0, 20.0])


def data(rng, n=8192, noise=0.2, n_rec=None):
    shape = (n,) if n_rec is None else (n_rec, n)
    u = rng.standard_normal(shape)
    y = signal.lfilter([0.02], [1.0, -0.98], u, axis=-1) + noise * rng.standard_normal(shape)
    return u, y


def test_swapped_estimate_times_h1_is_the_coherence():
    u, y = data(np.random.default_rng(0))
    lam = inverse_estimate(u, y, DT, W, width=1.0)
    p = local_smoothing(u, y, DT, W, width=1.0)
    np.testing.assert_allclose(lam.response * p.response, p.coherence, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(lam.coherence, p.coherence, rtol=1e-12)
    assert lam.method == "local_smoothing_inverse" and lam.meta["swapped"]
    # hence 1/Λ̂ is the H2 estimator Φ_yy/Φ_yu, larger than H1 by 1/γ² under output noise
    h2 = 1 / lam.response
    np.testing.assert_allclose(np.abs(p.response / h2), p.coherence, rtol=1e-10)
    assert np.all(p.coherence < 0.999)


def test_swapped_set_matches_one_record_estimates():
    u, y = data(np.random.default_rng(1), n=4096, n_rec=3)
    s = inverse_frfset(u, y, DT, W, width=1.0)
    f = estimate_frfset(u, y, DT, W, width=1.0)
    np.testing.assert_allclose(s.response * f.response, f.coherence, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(
        s.response[1], inverse_estimate(u[1], y[1], DT, W, width=1.0).response
    )


def test_compensator_is_stable_proper_and_inverts_the_mp_part():
    P = control.tf([3.0, -6.0], np.polymul([1.0, 1.0], [1.0, 0.4, 4.0]))  # RHP zero at 2
    inv = inverse_compensator(P, 200.0)
    assert inv.ok and inv.reflected_zeros == 1 and inv.rolloff_order == 2
    assert is_stable(inv.model)
    num, den = control.tfdata(inv.model)
    assert len(np.trim_zeros(num[0][0], "f")) <= len(np.trim_zeros(den[0][0], "f"))
    w = np.geomspace(0.01, 10, 50)
    pl = freqresp(P, w) * freqresp(inv.model, w)
    np.testing.assert_allclose(np.abs(pl), np.abs(1 / (1 + 1j * w / 200.0) ** 2), rtol=1e-9)
    # P Λ is the all-pass (2 - s)/(2 + s) (1 at s = 0) times the roll-off
    ap = (2 - 1j * w) / (2 + 1j * w) / (1 + 1j * w / 200.0) ** 2
    np.testing.assert_allclose(pl, ap, rtol=1e-8)


def test_compensator_errors():
    with pytest.raises(TypeError, match="plant must be"):
        inverse_compensator("P", 10.0)
    with pytest.raises(ValueError, match="order must be"):
        inverse_compensator(control.tf([1.0], [1.0, 1.0, 1.0]), 10.0, order=1)
    with pytest.raises(ValueError, match="rolloff"):
        inverse_compensator(control.tf([1.0], [1.0, 1.0]), -1.0)


def test_far_rhp_zero_keeps_the_dc_sign():
    # a fit's -1e-8 s + 1: zero at +1e8, P(0) = +1; P Λ must be +1 at low frequency
    inv = inverse_compensator(control.tf([-1e-8, 1.0], [1.0, 1.0]), 10.0)
    assert inv.reflected_zeros == 1
    pl = freqresp(control.tf([-1e-8, 1.0], [1.0, 1.0]) * inv.model, np.array([0.01]))
    np.testing.assert_allclose(pl, [1.0], atol=1e-3)


def test_far_zero_of_a_fit_acts_as_a_gain():
    # 1e-8 s + 1 has its zero at -1e8: Λ must not get a pole there
    P = control.tf([1e-8, 1.0], [1.0, 1.0])
    inv = inverse_compensator(P, 10.0)
    assert inv.ok and inv.rolloff_order == 1 and "treated as gains" in inv.message
    assert np.all(np.abs(inv.model.poles()) < 1e3)
    w = np.array([0.1, 1.0])
    np.testing.assert_allclose(np.abs(freqresp(P * inv.model, w)), 1 / np.abs(1 + 1j * w / 10),
                               rtol=1e-6)  # fmt: skip
