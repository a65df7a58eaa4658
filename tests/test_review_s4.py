"""Findings of the session-4 user review (REVIEW-s4.md), each against independent truth."""

from __future__ import annotations

import re

import control
import numpy as np
import pytest

from npqft.ident import FRFSet
from npqft.specs import QFTSpecs
from npqft.verify import check_design


def _peak_T_db(G, P, w):
    """max_w 20 log10 |GP/(1+GP)| on a grid, by numpy alone."""
    L = np.array([complex(G(1j * x) * P(1j * x)) for x in w])
    return float(20 * np.log10(np.abs(L / (1 + L)).max()))


def test_check_design_says_the_sweep_saw_only_the_nominal():
    """R1: data + plant_model: the |T| <= gamma sweep above the band sees the nominal only.

    Plants k e^{-0.1s}/(s(s+1)), k = 1, 2, 3, G = 0.6, gamma = 1.3 (2.28 dB), design band
    0.1-0.5 rad/s. Every margin at the design frequencies is met, but the k = 3 loop peaks
    at 4.73 dB near 1.2 rad/s (computed here on a grid, independently): the spec is missed
    above the band on a plant the data hold. The check cannot see that from the nominal
    model; it must say so instead of a bare "OK".
    """
    w = np.array([0.1, 0.2, 0.5])
    pade = control.tf(*control.pade(0.1, 8))
    models = [control.tf([k], [1.0, 1.0, 0.0]) * pade for k in (1.0, 2.0, 3.0)]
    G = control.tf([0.6], [1.0])
    dense = np.geomspace(0.01, 100, 4000)
    assert _peak_T_db(G, models[2], dense) > 20 * np.log10(1.3) + 2.0  # the truth: missed
    assert _peak_T_db(G, models[0], dense) < 20 * np.log10(1.3)  # the nominal meets it
    fr = np.array([[complex(m(1j * x)) for x in w] for m in models])
    specs = QFTSpecs(gamma=1.3, freqs=w)
    on_data = check_design(G, FRFSet(w, fr), specs, plant_model=models[0])
    assert on_data.sweep_nominal_only
    assert "plant_model only, not every plant" in on_data.message
    assert on_data.summary()["sweep_nominal_only"] is True
    on_models = check_design(G, models, specs)
    assert not on_models.ok and "stability sweep" in on_models.message
    assert not on_models.sweep_nominal_only
    assert on_models.summary()["sweep_nominal_only"] is False


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__, "-q"])


def test_one_matrix_file_without_dt_says_the_time_column_cannot_be_named(tmp_path):
    """R5: a DaISy-style one-matrix MAT file (time, u, y columns), no dt: the message must not
    send the user to ``t=`` (a matrix column cannot be named), it must ask for dt."""
    from scipy.io import savemat

    from npqft.io import load_records

    t = np.arange(64.0)
    savemat(tmp_path / "m.mat", {"m": np.column_stack([t, np.sin(t), np.cos(t)])})
    with pytest.raises(ValueError, match=r"pass dt .*matrix 'm' cannot be named") as err:
        load_records(tmp_path / "m.mat", columns=(1, 2))
    assert "t= to name it" not in str(err.value)


def test_design_page_says_when_records_are_cut_to_the_shortest(tmp_path):
    """R7: records of 300 and 400 samples: the design page uses 300 of each and must say that
    100 of 700 samples (14 %) are left out."""
    import pandas as pd

    from npqft.chapters import design

    rng = np.random.default_rng(0)
    rows = [
        pd.DataFrame({"t": 0.1 * np.arange(n), "u": rng.standard_normal(n), "y": 0.0, "run": k})
        for k, n in ((0, 300), (1, 400))
    ]
    for df in rows:
        df["y"] = np.convolve(df["u"], [0.0, 0.5, 0.25])[: len(df)]
    pd.concat(rows).to_csv(tmp_path / "two.csv", index=False)
    params = design.SCHEMA.check(
        {"data_file": str(tmp_path / "two.csv"), "input": "u", "output": "y", "time": "t",
         "record": "run", "freqs": [0.5, 1.0, 2.0], "fast": True}
    )  # fmt: skip
    run = design.start(params)
    design.identify(run)
    assert run.frfset is not None and run.frfset.response.shape == (2, 3)
    note = " ".join(run.notes)
    assert "cut to the shortest (300 samples)" in note and "100 samples (14 %)" in note


def test_cli_run_hides_papermills_false_unknown_parameter_warning(tmp_path, monkeypatch):
    """R9: papermill cannot read ``str|None`` annotations and logs "Passed unknown parameter:
    data_file" for parameters the chapter uses; ``npqft run`` (names already checked against
    the schema) must not show that, while papermill's other messages still get through."""
    import logging

    import nbformat
    import papermill as pm

    from npqft import cli

    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.metadata["language_info"] = {"name": "python"}
    cell = nbformat.v4.new_code_cell("label: str|None = None  # a data-style parameter\n")
    cell.metadata["tags"] = ["parameters"]
    nb.cells = [cell, nbformat.v4.new_code_cell("print(label)")]
    path = tmp_path / "ch12_demo.ipynb"
    nbformat.write(nb, path)
    assert "label" not in pm.inspect_notebook(str(path))  # papermill's own blind spot
    seen: list[str] = []

    class Grab(logging.Handler):
        def emit(self, record):
            seen.append(record.getMessage())

    grab = Grab()
    logging.getLogger("papermill").addHandler(grab)
    monkeypatch.setattr(cli, "chapter_parameters", lambda p: {"label": {"default": None}})
    monkeypatch.setattr(cli, "chapter_schema", lambda p: None)
    monkeypatch.setattr(cli, "resolve_chapter", lambda name, folder=None: path)
    try:
        cli.run_chapter("ch12", {"label": "x"}, tmp_path / "out" / "r.ipynb", progress=False)
        logging.getLogger("papermill").warning("another papermill warning")
    finally:
        logging.getLogger("papermill").removeHandler(grab)
    assert not [m for m in seen if "unknown parameter" in m], seen
    assert "another papermill warning" in seen


def test_cli_run_prints_the_verdict_of_a_run_that_ran_to_the_end(tmp_path, monkeypatch, capsys):
    """R8: the design page runs to the end on a wrong column name (exit 0, "executed
    notebook"); the command must also print the verdict saying the recipe stopped."""
    import nbformat

    from npqft import cli

    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.metadata["language_info"] = {"name": "python"}
    cell = nbformat.v4.new_code_cell('output_dir: str = "."  # where results go\n')
    cell.metadata["tags"] = ["parameters"]
    body = nbformat.v4.new_code_cell(
        "import json, pathlib\n"
        "v = '**Verdict: no design.** The recipe stopped at the data step: column torq\\n- more'\n"
        "pathlib.Path(output_dir, 'ch12_summary.json').write_text(json.dumps({'verdict': v}))\n"
    )
    nb.cells = [cell, body]
    nbformat.write(nb, tmp_path / "ch12_demo.ipynb")
    monkeypatch.setenv("NPQFT_NOTEBOOKS", str(tmp_path))
    out = tmp_path / "res" / "r.ipynb"
    assert cli.main(["run", "12", "-q", "--output", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "\nVerdict: no design. The recipe stopped at the data step: column torq" in printed
    assert "- more" not in printed


def test_semicolon_csv_with_decimal_commas_is_read(tmp_path):
    """R10: a spreadsheet export with ';' separators and decimal commas (the European
    default) was reported as "column(s) ['t', 'u', 'y'] not found"; it is read, values exact."""
    from npqft.io import load_records

    t = 0.1 * np.arange(10)
    u = np.round(np.sin(t), 4)
    lines = ["t;u;y"] + [
        f"{a:.1f};{b:.4f};{2 * b:.4f}".replace(".", ",") for a, b in zip(t, u, strict=True)
    ]
    (tmp_path / "eu.csv").write_text("\n".join(lines) + "\n")
    (rec,) = load_records(tmp_path / "eu.csv")
    np.testing.assert_allclose(rec.t, t, atol=1e-12)
    np.testing.assert_allclose(rec.u, u, atol=1e-12)
    np.testing.assert_allclose(rec.y, 2 * u, atol=1e-12)
    assert rec.dt == pytest.approx(0.1)


def test_text_in_a_csv_column_is_named_not_called_non_finite(tmp_path):
    """R10: a cell "1,6" (decimal comma in a ',' file, quoted) became NaN and was reported
    as "1 non-finite value(s) (value nan)"; the message must quote the text and its sample."""
    from npqft.io import RecordError, load_records

    rows = ["t,u,y"] + [f"{0.1 * k:.1f},1.5,2.0" for k in range(10)]
    rows[2] = '0.1,"1,6",2.1'
    (tmp_path / "text.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(RecordError, match=r"u \(column 'u'\) holds text .*'1,6' at sample 1"):
        load_records(tmp_path / "text.csv")


def test_check_design_does_not_ignore_f_or_design_freqs_silently():
    """R11: an array F, an F with no tracking spec to check, and design_freqs with data were
    all accepted and silently ignored (the verdict looked as if they had been used)."""
    w = np.array([0.5, 1.0, 2.0])
    fr = np.array([[k / (1j * x * (1j * x + 1)) for x in w] for k in (1.0, 2.0)])
    data, G, specs = FRFSet(w, fr), control.tf([0.5], [1.0]), QFTSpecs(1.3)
    with pytest.raises(TypeError, match="F must be a control.TransferFunction"):
        check_design(G, data, specs, F=np.ones(3))
    with pytest.warns(UserWarning, match="F is not checked, specs have no tracking"):
        check_design(G, data, specs, F=control.tf([1.0], [1.0, 1.0]))
    with pytest.warns(UserWarning, match="design_freqs is ignored, the plants are data"):
        c = check_design(G, data, specs, design_freqs=[0.1, 10.0])
    assert c.freqs[0] == 0.5 and c.freqs[-1] == 2.0  # the data's own frequencies were used


def test_check_design_says_when_the_estimates_do_not_decide_a_spec():
    """R12: on an estimate 10 % above the true plant, with coherence 0.8 and 10 averages,
    the output-disturbance spec is met on the estimate and missed by the truth; the check
    must say that the data do not decide it (the 95 % disc covers the truth).

    P = 2 at 1 rad/s, G = 1, |S| <= 0.32: the estimate 2.2 gives 20 log10(0.32 · 3.2) =
    +0.21 dB, the truth 20 log10(0.32 · 3) = -0.35 dB. Disc radius (Jenkins & Watts):
    sqrt(2/18 · F_{2,18}(0.95) · 0.25) · 2.2 = 0.69 > |2.2 - 2| = 0.2.
    """
    from scipy import stats

    w = np.array([1.0])
    est = FRFSet(w, np.array([[2.2 + 0j]]), np.array([[0.8]]), np.array([[1.0]]),
                 meta={"effective_bins": np.array([10.0])})  # fmt: skip
    specs = QFTSpecs(gamma=100.0, output_disturbance=0.32)
    G = control.tf([1.0], [1.0])
    on_est = check_design(G, est, specs, dense=0)
    on_truth = check_design(G, FRFSet(w, np.array([[2.0 + 0j]])), specs, dense=0)
    assert on_est.margins_db["output_disturbance"][0] == pytest.approx(
        20 * np.log10(0.32 * 3.2), abs=1e-9
    )
    assert on_truth.margins_db["output_disturbance"][0] == pytest.approx(
        20 * np.log10(0.32 * 3.0), abs=1e-9
    )
    assert on_est.ok and not on_truth.ok  # the estimate alone would pass a missed spec
    r = np.sqrt(2 / 18 * stats.f.ppf(0.95, 2, 18) * 0.25) * 2.2
    assert r > 0.2
    inner = 2.2 - r / np.cos(np.pi / 12)  # the disc polygon's nearest point to 0
    expect = 20 * np.log10(0.32 * (1 + inner))
    assert on_est.disc_worst_margin_db[0] == pytest.approx(expect, abs=1e-6)
    assert on_est.disc_worst_margin_db[0] <= on_truth.margins_db["output_disturbance"][0]
    assert "not decided by the data" in on_est.message and "95 % confidence" in on_est.message
    assert on_est.summary()["disc_worst_margin_db"] == pytest.approx(expect, abs=1e-6)
    assert "disc_worst_margin_db" in on_est.table().columns
    off = check_design(G, est, specs, dense=0, confidence=None)
    assert off.disc_margins_db is None and "not decided by the data" not in off.message


def test_stability_sweep_finds_a_resonance_narrower_than_its_grid():
    """R13: the DaISy heat-exchanger design of the design page (its fitted nominal and G,
    coefficients as printed): a closed-loop pair at zeta = 2.3e-4 next to lightly damped
    plant zeros peaks at 28.0 dB at 0.0277 rad/s (numpy, 4e6 points), 26.4 dB above
    gamma = 1.2; the 80-a-decade sweep missed it and check_design said OK (worst margin
    1.85 dB), on data with plant_model and on the plant model alike."""
    P = control.tf([-21.08, -0.008817, -0.01634], [1, 3.736, 1.174, 0.00316, 0.000894])
    G = control.tf([-3.183e-05, -0.001], [24.87, 9.974, 1.0, 0.0])
    w = np.geomspace(0.001, 100, 4_000_001)
    x = 1j * w
    L = np.polyval(G.num[0][0], x) / np.polyval(G.den[0][0], x)
    L = L * np.polyval(P.num[0][0], x) / np.polyval(P.den[0][0], x)
    peak = float(20 * np.log10(np.abs(L / (1 + L)).max()))
    assert peak == pytest.approx(28.0, abs=0.05)
    wd = np.geomspace(0.00628, 0.314, 8)
    data = FRFSet(wd, np.array([[complex(P(1j * f)) for f in wd]]))
    for check in (
        check_design(G, data, QFTSpecs(1.2), plant_model=P),
        check_design(G, [P], QFTSpecs(1.2), design_freqs=wd),
    ):
        assert not check.ok and "stability sweep" in check.message
        assert -np.nanmin(check.sweep_margin_db) == pytest.approx(
            peak - 20 * np.log10(1.2), abs=0.05
        )


def test_design_verdict_in_normalised_frequency_says_rad_per_sample():
    """R14: without time or dt the page works in rad/sample, but the loop-shaping and check
    messages quoted in the verdict said "rad/s" (e.g. "peaks at 2.25 dB at 0.5368 rad/s" on
    the DaISy robot arm)."""
    from types import SimpleNamespace

    from npqft.chapters import design

    run = design.DesignRun(design.SCHEMA.check({"data_file": "daisy/robot_arm_dat.mat"}))
    run.data = SimpleNamespace(normalised=True, freq_unit="rad/sample", time_unit="samples")
    run.failures["loop shaping"] = "bounds not met at 0.5368 rad/s"
    run.failures["data"] = "x"
    text = design.verdict(run)
    assert not re.search(r"rad/s\b", text) and "0.5368 rad/sample" in text


def test_design_steps_below_the_lower_tracking_step_are_not_usable():
    """R15: the default design page (fast) called a design usable whose steps dip 2.05 %
    below the T_L step (peak and final value were all steps_ok looked at). Steps 0.98 · the
    T_L step (2 % below it, peak 0.98, final 0.98) must fail, and the verdict say so."""
    from npqft.chapters import design
    from npqft.specs import lower_tracking_model, step_envelope, upper_tracking_model

    run = design.DesignRun(design.SCHEMA.check({"data_file": "testdrive/testdrive.csv"}))
    tu, tl = upper_tracking_model(0.17, 5.0), lower_tracking_model(0.9, 1.4)
    run.specs = QFTSpecs(1.2, tracking_upper=tu, tracking_lower=tl)
    t = np.linspace(0, 30, 600)
    y = 0.98 * step_envelope(tl, t)
    run.steps = {"t": t, "y": y[None, :], "records": ["r0"]}
    assert np.max(y) <= 1.17 and abs(y[-1] - 1) <= 0.05  # the old rule passed it
    assert design.steps_ok(run) is False
    env = design.step_envelopes(run)
    assert env.below == pytest.approx(0.02 * float(step_envelope(tl, t).max()), abs=1e-9)
    inside = {"t": t, "y": step_envelope(tl, t)[None, :] + 0.005, "records": ["r0"]}
    run.steps = inside
    assert design.steps_ok(run) is True


def test_robust_stability_message_gives_the_damping_of_the_worst_pair():
    """R13: "robustly stable ... worst closed-loop pole -6.4e-06+0.0277j" hid that the pair
    has zeta = 2.3e-4 (a 28 dB resonance); the message gives the damping, -Re p / |p|."""
    from npqft.verify import robust_stability

    P = control.tf([-21.08, -0.008817, -0.01634], [1, 3.736, 1.174, 0.00316, 0.000894])
    G = control.tf([-3.183e-05, -0.001], [24.87, 9.974, 1.0, 0.0])
    rs = robust_stability(G, [P])
    p = rs.worst_pole
    zeta = -p.real / abs(p)
    assert rs.ok and zeta < 1e-3
    assert f"ζ = {zeta:.3g}" in rs.message
