"""npqft.ident parametric models (ARX, ARMAX, OE, BJ) against known true systems."""

import numpy as np
import pytest
from scipy import signal

from npqft.ident import ParametricModel, armax, arx, bj, oe

DT = 0.05
B_TRUE, F_TRUE = [0.0, 0.3, 0.2], [1.0, -1.5, 0.7]  # G = (0.3 q^-1 + 0.2 q^-2) / F


def _data(n=3000, noise=0.0, noise_num=(1.0,), noise_den=(1.0,), seed=0):
    rng = np.random.default_rng(seed)
    u = rng.standard_normal(n)
    y0 = signal.lfilter(B_TRUE, F_TRUE, u)
    v = signal.lfilter(noise_num, noise_den, noise * rng.standard_normal(n))
    return u, y0 + v, y0


def _g_true(w):
    z = np.exp(1j * w * DT)
    return (0.3 / z + 0.2 / z**2) / (1 - 1.5 / z + 0.7 / z**2)


def test_arx_is_exact_on_noise_free_data_and_its_model_is_the_transfer_function():
    u, y, _ = _data()
    m = arx(u, y, DT, na=2, nb=2, nk=1)
    np.testing.assert_allclose(m.A, F_TRUE, atol=1e-10)
    np.testing.assert_allclose(m.B, B_TRUE[1:], atol=1e-10)
    w = np.array([0.1, 1.0, 10.0, 50.0])
    np.testing.assert_allclose(m.freqresp(w), _g_true(w), rtol=1e-8)
    assert m.ok and m.fit_percent == pytest.approx(100.0, abs=1e-6)
    assert isinstance(m, ParametricModel) and m.model.dt == DT


def test_oe_is_unbiased_under_coloured_noise_where_arx_is_not():
    # Ljung (1999) §8.3: ARX is biased when the noise is not 1/A-coloured; OE is not
    u, y, _ = _data(noise=0.5, noise_num=[1.0, 0.9], seed=1)
    w = np.array([0.5, 2.0, 8.0])
    m_oe = oe(u, y, DT, nb=2, nf=2)
    m_arx = arx(u, y, DT, na=2, nb=2)
    err_oe = np.max(np.abs(m_oe.freqresp(w) / _g_true(w) - 1))
    err_arx = np.max(np.abs(m_arx.freqresp(w) / _g_true(w) - 1))
    assert err_oe < 0.05 < err_arx
    np.testing.assert_allclose(m_oe.F, F_TRUE, atol=0.02)


def test_armax_and_bj_recover_their_noise_models():
    rng = np.random.default_rng(4)
    u, e = rng.standard_normal(4000), 0.4 * rng.standard_normal(4000)
    # ARMAX: A y = B u + C e with A = F_TRUE, C = 1 + 0.6 q^-1
    y = signal.lfilter(B_TRUE, F_TRUE, u) + signal.lfilter([1.0, 0.6], F_TRUE, e)
    m = armax(u, y, DT, na=2, nb=2, nc=1)
    np.testing.assert_allclose(m.A, F_TRUE, atol=0.02)
    assert m.C[1] == pytest.approx(0.6, abs=0.06)
    assert m.loss == pytest.approx(0.4**2, rel=0.1)  # the innovations variance
    # BJ: y = B/F u + 1/(1 - 0.8 q^-1) e
    y = signal.lfilter(B_TRUE, F_TRUE, u) + signal.lfilter([1.0], [1.0, -0.8], e)
    m = bj(u, y, DT, nb=2, nc=0, nd=1, nf=2)
    np.testing.assert_allclose(m.F, F_TRUE, atol=0.02)
    assert m.D[1] == pytest.approx(-0.8, abs=0.05)
    assert m.ok and "BJ fitted" in m.message
    s = m.summary()
    assert s["structure"] == "bj" and len(s["D"]) == 2
    h = m.noise_model
    assert h.dt == DT


def test_validation_names_the_argument():
    u, y, _ = _data(n=100)
    with pytest.raises(ValueError, match="same length"):
        arx(u, y[:-1], DT, 2, 2)
    with pytest.raises(ValueError, match="nb must be an integer >= 1"):
        oe(u, y, DT, nb=0, nf=1)
    with pytest.raises(ValueError, match="too few samples"):
        bj(u[:20], y[:20], DT, 2, 2, 2, 2)
    with pytest.raises(ValueError, match="dt"):
        arx(u, y, -1.0, 1, 1)
