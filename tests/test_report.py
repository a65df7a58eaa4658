"""Tests of npqft.report: agreement wording, compare rows, formatting, margin summaries."""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import control
import numpy as np
import pytest

from npqft import report
from npqft.prefilter import Prefilter, PrefilterBounds, PrefilterCheck


@pytest.mark.parametrize(
    ("thesis", "ours", "atol", "expected"),
    [
        (None, 1.0, None, "thesis prints no value"),
        (2.0, 2.0, None, "identical"),
        (0.0, 3e-7, 1e-6, "agrees (|difference| 3e-07 <= 1e-06)"),
        (0.0, 0.5, None, "DIFFERS by +0.5"),
        (0.0, -0.5, 1e-3, "DIFFERS by -0.5"),
        # relative difference 1e-3 exactly -> 3 digits
        (1000.0, 1001.0, None, "agrees to 3 significant digits (relative difference 1.0e-03)"),
        (0.9, 1.0, None, "DIFFERS: ours is 11.1 % higher"),
        (2.0, 1.0, None, "DIFFERS: ours is 50 % lower"),
        # 1.5 % is one digit only: still "DIFFERS"; 1 % exactly is two digits
        (100.0, 101.5, None, "DIFFERS: ours is 1.5 % higher"),
        (100.0, 101.0, None, "agrees to 2 significant digits (relative difference 1.0e-02)"),
    ],
)
def test_describe_agreement_cases(thesis, ours, atol, expected):
    assert report.describe_agreement(thesis, ours, atol=atol) == expected


def test_describe_agreement_digits_match_log10():
    # independent count: r in [10^-(n+1), 10^-n) -> n digits
    for n in range(2, 9):
        r = 3.0 * 10.0 ** -(n + 1)
        words = report.describe_agreement(1.0, 1.0 + r)
        assert words.startswith(f"agrees to {n} significant digits"), words


def test_compare_note_unchanged_by_default():
    row = report.compare("x", 1.0, 1.5, "m", "why")
    assert row["note"] == "why"
    assert row["difference"] == 0.5 and row["difference_%"] == 50.0


def test_compare_uses_describe_agreement():
    row = report.compare("x", 0.9, 1.0, note=None)
    assert row["note"] == "DIFFERS: ours is 11.1 % higher"
    row = report.compare("x", 0.9, 1.0, note="because", describe=True)
    assert row["note"] == "DIFFERS: ours is 11.1 % higher; because"
    row = report.compare("x", 0.0, 1e-9, describe=True, atol=1e-6, rel=False)
    assert row["note"].startswith("agrees (|difference|")
    assert math.isnan(row["difference_%"])
    row = report.compare("x", None, 3.0, describe=True)
    assert row["note"] == "thesis prints no value" and math.isnan(row["difference"])


def test_format_polynomial_and_tf():
    assert report.format_polynomial([1.0, 9.838, 23.59]) == "s^2 + 9.838 s + 23.59"
    assert report.format_polynomial([2.0, -3.0, 0.0]) == "2 s^2 - 3 s + 0"
    assert report.format_polynomial([1.0]) == "1"
    assert report.format_polynomial([0.5, 1.0]) == "0.5 s + 1"
    tf = control.tf([4.0, 12.0], [0.005, 1.0])
    assert report.format_tf(tf) == "(4 s + 12) / (0.005 s + 1)"


def test_worst_margins():
    freqs = np.array([0.1, 0.5, 1.0, 2.0])
    design = np.array([True, False, True, True])
    m = {"stability": [3.0, 2.0, 1.0, 4.0], "tracking": [0.5, -0.2, 0.1, -0.2]}
    out = report.worst_margins(m, freqs, design)
    assert list(out) == ["stability", "tracking"]
    assert out["stability"] == {"margin_db": 1.0, "freq_rad_s": 1.0, "at_design_frequency": True}
    # ties: the first minimum (0.5 rad/s, not a design frequency)
    assert out["tracking"] == {"margin_db": -0.2, "freq_rad_s": 0.5, "at_design_frequency": False}
    json.dumps(out)  # plain types only


def test_worst_margins_bad_input():
    with pytest.raises(ValueError, match="is_design must have one entry per frequency"):
        report.worst_margins({"a": [1.0, 2.0]}, [1.0, 2.0], [True])
    with pytest.raises(ValueError, match=r"margins_db\['a'\] must have one entry per frequency"):
        report.worst_margins({"a": [1.0]}, [1.0, 2.0], [True, True])


def _check(ok, nominal_stable, margins, freqs, is_design):
    from types import SimpleNamespace

    return SimpleNamespace(
        ok=ok, nominal_stable=nominal_stable, margins_db=margins, freqs=freqs, is_design=is_design
    )


def test_describe_design_check_ok():
    chk = _check(
        True, True, {"stability": [2.0, 1.5], "tracking": [0.25, 3.0]}, [1.0, 2.0], [True, True]
    )
    lines = report.describe_design_check(chk, [1.0, 2.0]).splitlines()
    assert lines[0] == (
        "check_design: OK — every spec met on every plant; worst margin 0.250 dB "
        "(tracking at 1 rad/s, a design frequency)"
    )
    assert lines[1] == "         stability: worst margin    1.500 dB at 2 rad/s"
    assert lines[2] == "          tracking: worst margin    0.250 dB at 1 rad/s"


def test_describe_design_check_failed_between_design_freqs():
    freqs = [1.0, 1.5, 2.0, 3.0]
    chk = _check(
        False, True, {"stability": [2.0, -0.5, 1.0, 1.0]}, freqs, [True, False, True, True]
    )
    lines = report.describe_design_check(chk, [1.0, 2.0, 3.0]).splitlines()
    assert lines[0].startswith("check_design: FAILED — worst margin -0.500 dB (stability at 1.5")
    assert "between design frequencies); nominal closed loop stable: True." in lines[0]
    assert "between the design frequencies 1 and 2 rad/s" in lines[1]
    assert lines[2].endswith("<- violated")


def test_design_verdict():
    w = {
        "stability": {"margin_db": 0.5, "freq_rad_s": 3.0, "at_design_frequency": True},
        "tracking": {"margin_db": -0.1, "freq_rad_s": 7.0, "at_design_frequency": False},
    }
    v = report.design_verdict(False, w, True, 0.25, True)
    assert v.startswith("DESIGN NOT VERIFIED: check_design FAILED (worst -0.100 dB, tracking at 7")
    assert v.endswith("prefilter verification passed (worst 0.250 dB), shape_loop succeeded")
    v = report.design_verdict(True, w, False, -1.0, False)
    assert v.startswith("DESIGN NOT VERIFIED: check_design ok")
    assert "prefilter verification FAILED (worst -1.000 dB), shape_loop FAILED" in v
    assert report.design_verdict(True, w, True, 0.0, True).startswith("DESIGN VERIFIED:")
    with pytest.raises(ValueError, match="worst must hold at least one specification"):
        report.design_verdict(True, {}, True, 0.0, True)


def test_monic_coefficients():
    num, den = report.monic_coefficients(control.tf([3.0, 6.0], [3.0, 12.0, 59.25]))
    np.testing.assert_allclose(num, [1.0, 2.0])
    np.testing.assert_allclose(den, [1.0, 4.0, 19.75])
    # the same system: equal frequency response
    w = 1j * np.array([0.3, 2.0])
    np.testing.assert_allclose(
        np.polyval(num, w) / np.polyval(den, w),
        control.tf([3.0, 6.0], [3.0, 12.0, 59.25])(w),
    )


def test_compare_polynomial():
    rows = report.compare_polynomial(
        "T_RL denominator",
        [62.4, 671.2, 2630.0, 3520.0],
        [62.4, 671.0, 2630.0, 3000.0],
        source="Eq. 5.25",
        note="why",
    )
    assert [r["quantity"] for r in rows] == [f"T_RL denominator s{p} (Eq. 5.25)" for p in "³²¹⁰"]
    assert rows[0]["note"] == "identical; why"
    assert rows[1]["difference"] == pytest.approx(-0.2)
    assert rows[1]["note"].startswith("agrees to 3 significant digits")
    assert rows[3]["note"].startswith("DIFFERS: ours is 14.8 % lower")
    assert report.compare_polynomial("p", [1.0], [1.0])[0]["quantity"] == "p s⁰"
    with pytest.raises(ValueError, match="same number of coefficients, got 2 and 1"):
        report.compare_polynomial("p", [1.0, 2.0], [1.0])


def test_tf_to_json_and_design_summary():
    from types import SimpleNamespace

    G = control.tf([4.0, 12.0], [0.005, 1.0])
    F = control.tf([25.0], [1.0, 7.0, 25.0])
    assert report.tf_to_json(G) == {"num": [4.0, 12.0], "den": [0.005, 1.0]}
    chk = _check(
        True, True, {"stability": [1.0, 0.5], "tracking": [2.0, 0.75]}, [1.0, 2.0], [True, False]
    )
    shaped = SimpleNamespace(controller=G, success=True, message="ok", high_frequency_gain=800.0)
    pre = SimpleNamespace(tf=F, success=True)
    pcheck = SimpleNamespace(
        upper_margin_db=np.array([0.3, 0.2]), lower_margin_db=np.array([0.1, 0.4]), all_passed=True
    )
    # the excursions of y = [0, 1, 1] against y_U = [0, 1.1, 1], y_L = [0, 0.9, 0.95]
    steps = SimpleNamespace(above=0.0, above_running_max=0.0, below=0.0)
    out = report.design_summary(chk, shaped, pre, pcheck, steps)
    assert list(out)[:4] == ["verdict", "check_design_ok", "nominal_stable", "worst_margins_db"]
    assert out["verdict"].startswith("DESIGN VERIFIED: check_design ok (worst 0.500 dB, stability")
    assert out["prefilter_worst_margin_db"] == pytest.approx(0.1)
    assert out["worst_margins_db"]["tracking"]["at_design_frequency"] is False
    assert out["controller"] == {"num": [4.0, 12.0], "den": [0.005, 1.0]}
    assert out["prefilter"]["den"] == [1.0, 7.0, 25.0]
    assert out["step_excursion_above"] == pytest.approx(0.0)
    assert out["step_excursion_below"] == pytest.approx(0.0)
    json.dumps(report.to_jsonable(out))
    pcheck_bad = SimpleNamespace(
        upper_margin_db=np.array([0.3, -0.2]),
        lower_margin_db=np.array([0.1, 0.4]),
        all_passed=False,
    )
    bad = report.design_summary(chk, shaped, pre, pcheck_bad, steps)
    assert bad["verdict"].startswith("DESIGN NOT VERIFIED")
    assert bad["prefilter_worst_margin_db"] == pytest.approx(-0.2)


# --- describe_* texts moved from prefilter and loopshape ---------------------------------


def _bounds(m_max, tu, upper, lower):
    n = len(m_max)
    z = np.zeros(n)
    return PrefilterBounds(
        np.logspace(0, 1, n),
        np.asarray(m_max, float),
        z,
        np.asarray(tu, float),
        z,
        np.asarray(upper, float),
        np.asarray(lower, float),
    )


def test_describe_prefilter_bounds():
    ok = _bounds([0.0, 1.0, 0.2], [0.0, 0.0, 0.0], [0.0, 1.0, 2.0], [-1.0, 0.0, 1.0])
    l1, l2 = report.describe_prefilter_bounds(ok).splitlines()
    assert l1 == "M_max − M_min ≤ δ_R (F_L ≤ F_U) at every prefilter frequency: True "
    assert (
        l2
        == "unfiltered closed loop more than 0.5 dB above |T_RU|: at 1 of 3 frequencies, 3.16 … 3.16 rad/s"
    )
    bad = _bounds([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, -1.0, 2.0], [-1.0, 0.0, 1.0])
    l1, l2 = report.describe_prefilter_bounds(bad).splitlines()
    assert l1.endswith(
        "False — violated at 1 frequencies, e.g. 3.16 rad/s: no prefilter can fix that"
    )
    assert l2.endswith("|T_RU|: nowhere")
    with pytest.raises(TypeError, match="bounds must be a PrefilterBounds"):
        report.describe_prefilter_bounds({})


def test_describe_prefilter():
    b = _bounds([0.0, 0.0], [0.0, 0.0], [0.5, 3.0], [-0.5, -1.0])
    F = control.tf([2 * 25.0], [2.0, 2 * 7.0, 2 * 25.0])  # 25/(s^2 + 7 s + 25): wn 5, zeta 0.7
    pre = Prefilter(
        F, "second_order", (5.0, 0.7), b.freqs, np.zeros(2), np.ones(2), np.ones(2), True
    )
    chk = PrefilterCheck(
        b.freqs, np.zeros(2), np.zeros(2), np.array([0.2, 0.1]), np.array([0.3, 0.4])
    )
    l1, l2, l3 = report.describe_prefilter(pre, chk, b).splitlines()
    assert l1 == "F(s) = (25) / (s^2 + 7 s + 25) (ω_n = 5 rad/s, ζ = 0.7)"
    assert l2 == (
        "F inside F_L … F_U: True | every template point inside T_RL ≤ |F L/(1+L)| ≤ T_RU: True"
        " | worst margin 0.100 dB"
    )
    assert l3 == "band F_U − F_L: 1 dB (narrowest, at 1 rad/s) … 4 dB (widest, at 10 rad/s)"
    first = Prefilter(
        control.tf([3.0], [1.0, 3.0]),
        "first_order",
        (3.0,),
        b.freqs,
        np.zeros(2),
        np.ones(2),
        np.ones(2),
        True,
    )
    assert report.describe_prefilter(first, chk, b).splitlines()[0] == "F(s) = (3) / (s + 3) "


def test_describe_step_envelope_check():
    upper = np.array([0.0, 0.8, 1.2, 0.95, 1.0])
    lower = np.array([0.0, 0.3, 0.7, 0.9, 0.95])
    ys = np.array([[0.0, 0.5, 1.0, 1.05, 1.0], [0.0, 0.4, 0.6, 0.93, 0.96]])
    # the excursions of step_envelope_check, computed here from their definitions
    chk = SimpleNamespace(
        above=float(np.max(ys - upper)),
        above_running_max=float(np.max(ys - np.maximum.accumulate(upper))),
        below=float(np.max(lower - ys)),
        overshoot=ys.max(axis=1) - 1.0,
        tol=0.01,
    )
    chk.peak_ok, chk.lower_ok = chk.above_running_max <= chk.tol, chk.below <= chk.tol
    l1, l2, l3 = report.describe_step_envelope_check(chk, upper).splitlines()
    assert l1 == "overshoot of the plants: -4.0 … 5.0 % (T_RU step: 20.0 %, then down to 0.950)"
    assert l2 == (
        "largest excursion above the T_RU step: 0.1000; above its running maximum: 0.0000 "
        "(no plant rises above the T_RU peak envelope)"
    )
    assert l3 == (
        "largest dip below the T_RL step: 0.1000 (the T_RL envelope is NOT met, beyond the "
        "0.01 tolerance)"
    )
    with pytest.raises(TypeError, match="check must be a StepEnvelopeCheck"):
        report.describe_step_envelope_check({}, upper)


def test_describe_loop_check_and_elements():
    from npqft.loopshape import LoopCheck

    chk = LoopCheck(
        np.array([1.0, 2.0]),
        np.ones(2, complex),
        np.zeros(2),
        np.zeros(2),
        np.array([0.4, 3.0]),
        ("tracking", "stability"),
        ({}, {}),
    )
    assert report.describe_loop_check(chk) == (
        "design frequencies passed: 2 of 2; smallest loop-to-bound margin 0.40 dB; within 1 dB "
        "of its bound at 1 rad/s (tracking, 0.40 dB)"
    )
    with pytest.raises(TypeError, match="check must be a LoopCheck"):
        report.describe_loop_check({})
    assert report.describe_elements([("real_pole", (80.0,))]) == "real_pole 80"


def test_agreement_verdict_follows_the_one_percent_rule():
    from npqft.report import agreement_verdict, compare

    # 0.5 % off agrees (two significant digits), 2 % off differs: independent of the note.
    assert agreement_verdict(100.0, 100.5) == "agrees"
    assert agreement_verdict(100.0, 102.0) == "differs"
    assert compare("x", 100.0, 102.0, note="looks fine")["verdict"] == "differs"
    assert compare("x", None, 1.0)["verdict"] == "no thesis value"
    assert compare("x", 0.0, 1e-9, atol=1e-6)["verdict"] == "agrees"


def test_write_summary_keeps_timings_out_and_records_comparisons(tmp_path):
    import json

    from npqft.report import compare, write_summary

    rows = [compare("a", 1.0, 1.001), compare("b", 2.0, 3.0)]
    path = write_summary({"k": 1}, tmp_path, "chx", comparisons=rows, timings={"total": 1.5})
    data = json.loads(path.read_text())
    assert [r["verdict"] for r in data["comparisons"]] == ["agrees", "differs"]
    assert json.loads((tmp_path / "chx_timings.json").read_text()) == {"total": 1.5}
    with pytest.raises(ValueError, match=r"monte_carlo\.seconds"):
        write_summary({"monte_carlo": {"seconds": 2.0}}, tmp_path, "chx")
    with pytest.raises(ValueError, match="appears twice"):
        write_summary({}, tmp_path, "chx", comparisons=[rows[0], rows[0]])
