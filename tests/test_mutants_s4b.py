"""Tests that kill the last ident mutants of the inverse and parametric estimators (issue 17).

Each test checks a documented contract or an analytic value, never the code's own output.
"""

from types import SimpleNamespace

import control
import numpy as np
import pytest
from scipy import signal

from npqft.ident import FRFSet, bj, inverse_compensator, inverse_frfset, oe
from npqft.ident._frf import _plant_set


def test_inverse_frfset_method_name():
    # _inverse.x_inverse_frfset__mutmut_16: the set is labelled as the inverse estimate
    u = np.random.default_rng(1).standard_normal((2, 1024))
    s = inverse_frfset(u, 2.0 * u, 0.01, [1.0, 2.0], width=0.5)
    assert s.method == "local_smoothing_inverse"
    assert np.allclose(s.response, 0.5)


def test_inverse_compensator_accepts_fit_result():
    # x_inverse_compensator__mutmut_9: an object with .tf and .delay (a FitResult) is accepted
    P = control.tf([1.0], [1.0, 1.0])
    inv = inverse_compensator(SimpleNamespace(tf=P, delay=0.5), 100.0)
    assert inv.ok
    assert "delay 0.5 s" in inv.message
    # 1/P_mo with one roll-off pole: (s + 1)/(s/100 + 1)
    w = np.array([0.1, 1.0, 10.0])
    expect = (1j * w + 1.0) / (1j * w / 100.0 + 1.0)
    got = np.array([inv.model(1j * x) for x in w])
    assert np.allclose(got, expect, rtol=1e-9)


def test_inverse_compensator_zero_at_origin():
    # mutants 35 (trailing zero of num trimmed) and 90 (origin zero not moved): P = s/(s+1)^2
    wr = 100.0
    inv = inverse_compensator(control.tf([1.0, 0.0], [1.0, 2.0, 1.0]), wr)
    assert inv.ok and inv.rolloff_order == 1  # relative degree 1
    # documented: the zero at s = 0 moves to -wr/1000, so Λ = (s+1)^2 / ((s + 0.1)(s/wr + 1))
    poles = np.sort(np.roots(inv.model.den[0][0]).real)
    assert np.allclose(poles, [-wr, -wr / 1000.0], rtol=1e-9)
    s = 1j * 3.0
    expect = (s + 1.0) ** 2 / ((s + wr / 1000.0) * (s / wr + 1.0))
    assert np.isclose(inv.model(s), expect, rtol=1e-9)


def test_inverse_compensator_numerically_zero_scales_with_rolloff():
    # mutant 98: a zero within 1e-12 * max(1, wr) of the origin counts as at the origin
    wr = 100.0
    inv = inverse_compensator(control.tf([1.0, 1e-11], [1.0, 2.0, 1.0]), wr)
    poles = np.sort(np.roots(inv.model.den[0][0]).real)
    assert np.allclose(poles, [-wr, -wr / 1000.0], rtol=1e-9)


def test_inverse_compensator_summary():
    # xǁInverseCompensatorǁsummary__mutmut_2: the summary holds Λ's own coefficients
    inv = inverse_compensator(control.tf([1.0], [1.0, 1.0]), 10.0)
    d = inv.summary()
    num, den = np.array(d["num"]), np.array(d["den"])
    # Λ = (s + 1)/(s/10 + 1), up to a common scale
    assert np.allclose(np.r_[num, den] / den[-1], [1.0, 1.0, 0.1, 1.0])
    assert d["ok"] is True and d["rolloff_order"] == 1 and d["reflected_zeros"] == 0


def test_pem_fit_percent_and_converged():
    # _parametric.x__pem__mutmut_98: noise-free OE data are fitted exactly (fit 100 %)
    u = np.random.default_rng(5).standard_normal(800)
    y = signal.lfilter([0.0, 0.5], [1.0, -0.9], u)
    m = oe(u, y, 0.1, nb=1, nf=1)
    assert m.converged is True
    assert m.fit_percent > 99.9
    assert abs(m.F[1] + 0.9) < 1e-6 and abs(m.B[-1] - 0.5) < 1e-6


def test_bj_with_delay():
    # _parametric.x_bj__mutmut_23: the OE start uses the delay nk
    u = np.random.default_rng(6).standard_normal(800)
    y = signal.lfilter([0.0, 0.0, 0.0, 0.5, 0.3], [1.0, -1.5, 0.7], u)
    m = bj(u, y, 0.1, nb=2, nc=0, nd=0, nf=2, nk=3)
    assert m.fit_percent > 99.9
    assert np.allclose(m.F, [1.0, -1.5, 0.7], atol=1e-5)


def test_same_freqs_message():
    # _frf.x__same_freqs__mutmut_17, 19: a mismatch is a ValueError naming both grids
    w = np.array([1.0, 2.0])
    plants = FRFSet(w, np.ones((2, 2), complex))
    with pytest.raises(ValueError, match=r"frequencies of plants \(\[1\. 2\.\]\), got \[1\. 3\.\]"):
        _plant_set(plants, [1.0, 3.0])
