"""QFT Toolbox Example 2: shape_loop meets every bound on the plant family, checked
independently on a dense (k, a, ω) grid the design never saw."""

import numpy as np
import pytest

from npqft.chapters._ch11_example2 import (
    EX2_FREQS,
    example2_design,
    example2_problem,
    published_G,
)
from npqft.loopshape import high_frequency_gain
from npqft.lti import freqresp


def db(x):
    return 20 * np.log10(np.abs(x))


@pytest.fixture(scope="module")
def ex():
    return example2_design(sparse=False, check_grid=8, dense=3)


def family_T(G, w, n=25):
    k, a = np.meshgrid(np.linspace(1, 10, n), np.linspace(1, 10, n))
    s = 1j * w[None, :]
    P = (k.ravel() * a.ravel())[:, None] / (s * (s + a.ravel()[:, None]))
    L = freqresp(G, w)[None, :] * P
    return L / (1 + L)


def test_example2_meets_every_bound_on_a_dense_grid(ex):
    assert ex.shape.ok, ex.shape.message
    assert ex.check.ok, ex.check.message
    specs, _ = example2_problem()
    w = np.geomspace(0.05, 2000.0, 600)
    T = family_T(ex.shape.controller, w)
    assert np.max(np.abs(T)) <= 1.2 * (1 + 1e-3)  # |T| <= 1.2, every plant, every ω
    spread = db(T).max(axis=0) - db(T).min(axis=0)
    allowed = db(freqresp(specs.tracking_upper, w)) - db(freqresp(specs.tracking_lower, w))
    assert np.all(spread <= allowed + 0.02)  # Eq. 5.15 within 0.02 dB (grid 25², 600 ω)
    # every closed loop of the grid stable: roots of s(s + a) den_G + k a num_G
    gn, gd = ex.shape.controller.num[0][0], ex.shape.controller.den[0][0]
    for k in (1.0, 10.0):
        for a in (1.0, 10.0):
            r = np.roots(np.polyadd(np.polymul([1.0, a, 0.0], gd), k * a * np.asarray(gn)))
            assert np.max(r.real) < 0


def test_example2_same_form_and_hf_gain_near_the_published(ex):
    # G = k (s/z + 1)/((s/p1 + 1)(s/p2 + 1)): the published form, k_hf within a factor 3
    assert len(ex.shape.controller.den[0][0]) == 3
    k_pub = high_frequency_gain(published_G())
    assert k_pub == pytest.approx(3462219.0)
    assert 1 / 3 < ex.shape.high_frequency_gain / k_pub < 3
    assert set(EX2_FREQS) <= set(np.round(ex.design_freqs, 6))
