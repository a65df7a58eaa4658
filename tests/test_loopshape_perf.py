"""The fast paths of the loop-shaping cost give the numbers of the plain numpy formulas.

``ShapingCost`` is evaluated tens of thousands of times by differential evolution, so a
change that moves its value by one rounding can change the search path. These tests hold
each fast path to the computation it replaces, bit for bit: ``polymul`` to
``np.polymul``, ``companion_roots`` to ``np.roots``, and the whole cost to the formulas
written out here with ``np.polymul``/``np.roots``/``np.polyval`` (the pre-optimisation
code of ``npqft/loopshape/_shaping.py``).
"""

import control
import numpy as np
import pytest

from npqft.bounds import stability, tracking
from npqft.loopshape import ControllerStructure, MarginTable, ShapingCost
from npqft.loopshape._poly import companion_roots, polymul
from npqft.templates import templates_from_responses


@pytest.mark.parametrize(
    ("a", "b"),
    [
        ([1.0, 2.0], [3.0, -1.0, 0.5]),
        ([0.0, 0.0, 2.0, 1.0], [1.0, 0.0]),
        ([0.0], [1.0, 2.0]),
        ([5.0], [0.0, 0.0]),
        ([1e-300, 1e300], [7.0, 1e-7, 3.0]),
    ],
)
def test_polymul_is_np_polymul(a, b):
    a, b = np.array(a), np.array(b)
    np.testing.assert_array_equal(polymul(a, b), np.polymul(a, b))


def test_companion_roots_is_np_roots():
    rng = np.random.default_rng(3)
    for n in range(2, 16):
        p = rng.normal(size=n)
        np.testing.assert_array_equal(companion_roots(p), np.roots(p))
    p = np.array([1.0, 3.0, 2.0, 0.0, 0.0])  # two roots at the origin
    np.testing.assert_array_equal(companion_roots(p), np.roots(p))
    assert sorted(companion_roots(np.array([1.0, 3.0, 2.0])).tolist()) == [-2.0, -1.0]


def _reference_cost(cost, x):
    """The cost with the plain numpy formulas (np.polymul, np.roots, per-element response)."""
    st = cost.structure
    if np.any(x < st.lo) or np.any(x > st.hi):
        return 1e9
    g = np.full(cost.s.shape, st.gain_of(x), complex)
    gn, gd = np.array([st.gain_of(x)]), np.array([1.0])
    k = 10.0 ** float(x[0])
    for e, p in zip(st.elements, st.params_of(x), strict=True):
        num, den = e.spec.polynomials(p)
        g = g * (np.polyval(num, cost.s) / np.polyval(den, cost.s))
        gn, gd = np.polymul(gn, num), np.polymul(gd, den)
        k *= abs(float(num[0] / den[0]))
    L = g * cost.p0
    m = cost.table.margins(np.degrees(np.angle(L)), 20 * np.log10(np.abs(L)))
    pen = float(np.sum(np.maximum(0.0, cost.slack - m) ** 2))
    bad = pen > 0
    pn, pd = cost.plant
    num = np.polymul(gn, pn)
    den = np.polyadd(np.polymul(gd, pd), num)
    r = np.roots(np.trim_zeros(den, "f"))
    excess = float(np.max(r.real / (np.abs(r) + cost.w_ref)))
    u = max(0.0, excess + 1e-4)
    pen += 1e2 * u
    bad = bad or u > 0
    if excess < 0:
        gnd = np.polysub(den, num)
        with np.errstate(divide="ignore", invalid="ignore"):
            sc = cost.s_coarse
            lc = np.abs(np.polyval(num, sc) / np.polyval(gnd, sc))
            above = np.flatnonzero(~(lc < 1.0))
            top = max(cost.w_top, 10.0 * float(sc[above[-1]].imag)) if above.size else cost.w_top
            s = 1j * np.geomspace(cost.w_ref, top, 400)
            t = np.abs(np.polyval(num, s) / np.polyval(den, s))
        t = np.where(np.isfinite(t), t, 1e12)
        pk = float(np.max(np.maximum(0.0, 20 * np.log10(np.maximum(t, 1e-300)) - cost.peak_db)))
        pk = min(pk, 60.0)
    else:
        pk = 60.0
    pen += pk**2
    bad = bad or pk > 0
    return float(np.log10(k)) + 1e3 * pen + (1e2 if bad else 0.0)


def test_shaping_cost_equals_the_plain_formulas_bit_for_bit():
    w = np.array([0.5, 1.0, 2.0, 5.0, 10.0])
    P = control.tf([2.0], [1.0, 1.5, 1.0, 0.0]) * control.tf(*control.pade(0.1, 2))
    pts = np.array([[k * 2.0 / ((1j * f) * ((1j * f) ** 2 + 1.5j * f + 1)) for f in w]
                    for k in (0.7, 1.0, 1.4)])  # fmt: skip
    ts = templates_from_responses(w, pts, nominal=1)
    bset = [{"stability": stability(t, 1.2), "tracking": tracking(t, 3.0)} for t in ts]
    struct = ControllerStructure.parse(
        ["integrator", "real_zero", "lead_lag", "real_pole", "complex_poles"],
        (0.05, 100.0), (1e-3, 1e3), (0.1, 2.0),
    )  # fmt: skip
    table = MarginTable(bset, 2.0, (-80.0, 80.0), 0.25)
    cost = ShapingCost(struct, w, ts.nominal, table, 0.35, P, 20 * np.log10(1.2))
    rng = np.random.default_rng(0)
    xs = struct.lo + (struct.hi - struct.lo) * rng.random((300, struct.lo.size))
    xs[0] = struct.hi + 1.0  # outside the box
    values = []
    for x in xs:
        got = cost(x)
        assert got == _reference_cost(cost, x)
        assert cost(x.copy()) == got  # the per-point cache gives the same answer again
        values.append(got)
    values = np.array(values)
    assert np.any(values < 1e2) or np.any((values > 1e2) & (values < 1e9))  # both regimes
    assert np.unique(values).size > 250


def test_margin_table_lookup_equals_the_plain_bilinear_formula():
    w = np.array([0.5, 2.0, 5.0])
    pts = np.array([[k / ((1j * f) * (1j * f + 1)) for f in w] for k in (0.5, 1.0, 3.0)])
    ts = templates_from_responses(w, pts, nominal=1)
    bset = [{"stability": stability(t, 1.2), "tracking": tracking(t, 2.0)} for t in ts]
    tab = MarginTable(bset, 2.0, (-40.0, 40.0), 0.5)
    rng = np.random.default_rng(5)
    for _ in range(50):
        ph = rng.uniform(-720.0, 360.0, w.size)
        mg = rng.uniform(-60.0, 60.0, w.size)  # also beyond the tabulated magnitudes
        p2, m2 = np.mod(ph[tab.freq_index_arr], 360.0) - 360.0, mg[tab.freq_index_arr]
        fi = (p2 - tab.phases[0]) / tab.phase_step
        i0 = np.clip(np.floor(fi).astype(int), 0, tab.phases.size - 2)
        tp = np.clip(fi - i0, 0.0, 1.0)
        mc = np.clip(m2, tab.mags[0], tab.mags[-1])
        fj = (mc - tab.mags[0]) / tab.mag_step
        j0 = np.clip(np.floor(fj).astype(int), 0, tab.mags.size - 2)
        tm = np.clip(fj - j0, 0.0, 1.0)
        b, t = np.arange(tab.table.shape[0]), tab.table
        v = (t[b, i0, j0] * (1 - tp) * (1 - tm) + t[b, i0 + 1, j0] * tp * (1 - tm)
             + t[b, i0, j0 + 1] * (1 - tp) * tm + t[b, i0 + 1, j0 + 1] * tp * tm)  # fmt: skip
        ref = v + np.sign(v) * np.abs(m2 - mc)
        np.testing.assert_array_equal(tab.margins(ph, mg), ref)


def test_one_horner_pass_over_stacked_columns_equals_one_polyval_each():
    from npqft.loopshape._poly import stacked_columns

    rng = np.random.default_rng(2)
    polys = [rng.normal(size=n) for n in (1, 2, 3, 3, 1, 2)]
    s = 1j * np.geomspace(0.1, 100.0, 20)
    v = np.polyval(stacked_columns(polys), s[:, None])
    for j, p in enumerate(polys):
        np.testing.assert_array_equal(v[:, j], np.polyval(p, s))
