"""Chapters 1 and 2: the page mapping, the identities and the worked examples."""

import numpy as np
import pytest

from npqft import chapters
from npqft.chapters import ch01, ch02


def test_schemas_are_registered_and_check():
    for key in ("ch01", "ch02"):
        s = chapters.schema(key)
        assert s is not None and s.chapter == key
        p = s.check({"fast": True, "output_dir": "."})
        assert p.fast is True
    with pytest.raises(chapters.ParameterError, match="plant_delay"):
        chapters.schema("ch02").check({"plant_delay": -1.0})


def test_ch01_maps_every_item_to_an_existing_page():
    from pathlib import Path

    notebooks = Path(__file__).resolve().parents[1] / "notebooks"
    for items in (ch01.OBJECTIVES, ch01.CONTRIBUTIONS, ch01.PUBLICATIONS):
        for _, keys in items:
            assert keys and all(k in ch01.PAGES for k in keys)
    s = ch01.summary()
    assert (s["n_objectives"], s["n_contributions"], s["n_publications"]) == (4, 5, 5)
    assert all(r.verdict == "agrees" if hasattr(r, "verdict") else r["verdict"] == "agrees"
               for r in ch01.comparison_rows())  # fmt: skip
    # every page but the chapter 11 one (built by another engineer) exists as a notebook
    for key, (_, page, _) in ch01.PAGES.items():
        if key not in ("ch11",):
            assert (notebooks / f"{page}.ipynb").exists() or key in ("ch01", "ch02"), page
    fig = ch01.strategy_figure()
    assert fig.axes


def test_sensitivity_identities_and_bode_integral():
    w = np.geomspace(1e-3, 1e3, 500)
    ex = ch02.sensitivity_example(2.0, 3.0, 0.5, 0.5, w)
    assert ex["identity_S_plus_T"] < 1e-13 and ex["identity_SK_Su"] < 1e-13
    # IMC-PI of a FOPDT: K_c = tau / (K (lambda + theta)) = 3 / (2 * 1.0)
    assert ex["kc"] == pytest.approx(1.5) and ex["ti"] == pytest.approx(3.0)
    # Bode (1945): the integral of ln|S| vanishes for a stable loop of relative degree 2
    assert abs(ex["bode_integral"]) < 0.01
    # |S| at low frequency ~ |s| tau_I / (K_c K) (integral action), an independent check
    S_low = np.abs(ex["S"][0])
    assert S_low == pytest.approx(w[0] * 3.0 / (1.5 * 2.0), rel=1e-2)


def test_imc_relations_hold_with_exact_and_mismatched_models():
    ex = ch02.imc_example(2.0, 3.0, 0.5, 0.5, 1.3, np.geomspace(1e-2, 1e2, 100))
    assert ex["exact_T_vs_PQ"] < 1e-12
    assert ex["exact_S_vs_1_minus_PQ"] < 1e-12
    assert ex["mismatch_vs_eq_2_33"] < 1e-12
    y = np.squeeze(ex["steps"]["IMC, model exact"])
    assert y[-1] == pytest.approx(1.0, abs=1e-3)  # Q P has unit DC gain


def test_identification_example_parametric_beats_np_on_its_true_structure():
    ex = ch02.identification_example(2555, 0.1, 0, np.linspace(0.1, 3.0, 15))
    e = ex["errors"]
    assert e["BJ(2,1,1,1,2), BJ data"] < 0.05 and e["ARMAX(1,2,1,2), ARMAX data"] < 0.05
    assert e["ARMAX(1,2,1,2), ARMAX data"] < e["ARX(1,2,2), ARMAX data"]
    assert e["NP local smoothing, BJ data"] < 0.3
    assert all(m.ok for m in ex["fits"].values())
    rows, summary = ch02.rows_and_summary(ex_s := ch02.sensitivity_example(
        1.0, 1.0, 0.2, 0.2, np.geomspace(0.01, 100, 100)), ch02.imc_example(
        1.0, 1.0, 0.2, 0.2, 1.5, np.geomspace(0.01, 100, 50)), ex, {"n_samples": 2555})  # fmt: skip
    assert ex_s["kc"] == pytest.approx(2.5)
    assert len({r.quantity if hasattr(r, "quantity") else r["quantity"] for r in rows}) == len(rows)
    assert summary["identification"]["n_samples"] == 2555
    assert "Compared with the thesis" in ch02.identification_verdict(e)


def test_prbs_is_seeded_and_two_level():
    a, b = ch02.prbs(100, 3), ch02.prbs(100, 3)
    assert np.array_equal(a, b) and set(np.unique(a)) == {-1.0, 1.0}
