"""npqft.chapters: parameter schemas, the notebooks' parameter cells, thesis numbers, ch07 helpers."""

import json
import math
import os
import shutil
import types
from types import SimpleNamespace

import control
import numpy as np
import pandas as pd
import pytest

from npqft import chapters, cli
from npqft.chapters import Param, ParameterError, Schema, ch03, ch04, ch05, ch07, thesis
from npqft.chapters.__main__ import parameters_cell_index, write_cells
from npqft.paths import notebooks_dir, repo_root
from npqft.plants.driveline import DrivelineParams
from npqft.specs import Envelope

SCHEMAS = {"ch03": ch03.SCHEMA, "ch04": ch04.SCHEMA, "ch05": ch05.SCHEMA, "ch07": ch07.SCHEMA}


# ---------------------------------------------------------------------------------------
# Param: types and bounds
# ---------------------------------------------------------------------------------------


def test_int_rejects_float_and_bool():
    p = Param("n", "int", 3, "count", low=1)
    assert p.validate("c", 4) == 4
    for bad in (2.5, 3.0, True, "3"):
        with pytest.raises(ParameterError, match=r"c: parameter n must be an integer >= 1"):
            p.validate("c", bad)
    with pytest.raises(ParameterError, match="got 0"):
        p.validate("c", 0)


def test_float_accepts_int_rejects_nonfinite_and_bool():
    p = Param("x", "float", 1.0, "x")
    v = p.validate("c", 2)
    assert v == 2.0 and isinstance(v, float)
    for bad in (math.inf, -math.inf, math.nan, True, "1"):
        with pytest.raises(ParameterError, match="must be a float"):
            p.validate("c", bad)
    assert math.isinf(Param("x", "float", 1.0, "x", finite=False).validate("c", math.inf))


def test_bounds_strict_and_inclusive():
    p = Param("o", "float", 0.5, "o", low=0, high=1, strict=True)
    assert p.validate("c", 0.5) == 0.5
    for bad in (0, 1, 1.5):
        with pytest.raises(ParameterError, match=r"a float in \(0, 1\)"):
            p.validate("c", bad)
    q = Param("o", "float", 0.5, "o", low=0, high=1)
    assert q.validate("c", 0) == 0.0 and q.validate("c", 1) == 1.0


def test_optional_choices_int_or_str_and_lists():
    assert Param("f", "str|None", None, "file").validate("c", None) is None
    with pytest.raises(ParameterError, match=r"a string \(or None\)"):
        Param("f", "str|None", None, "file").validate("c", 3)
    col = Param("col", "int|str", 0, "column")
    assert col.validate("c", "speed") == "speed" and col.validate("c", 2) == 2
    with pytest.raises(ParameterError):
        col.validate("c", 1.5)
    ch = Param("w", "str", "hann", "window", choices=("hann", "hamming"))
    with pytest.raises(ParameterError, match="one of 'hann', 'hamming', got 'box'"):
        ch.validate("c", "box")
    freqs = Param("freqs", "list", [1.0], "f", items="float", check=chapters._params.increasing())
    assert freqs.validate("c", (1, 2)) == [1.0, 2.0]
    with pytest.raises(ParameterError, match="increasing positive numbers"):
        freqs.validate("c", [2.0, 1.0])
    with pytest.raises(ParameterError, match="a list of floats"):
        freqs.validate("c", [1.0, "a"])
    with pytest.raises(ParameterError, match="a list of floats"):
        freqs.validate("c", 3.0)


def test_param_declaration_errors():
    with pytest.raises(ValueError, match="type must be one of"):
        Param("x", "double", 1.0, "x")
    with pytest.raises(ValueError, match="identifier"):
        Param("1x", "float", 1.0, "x")
    with pytest.raises(ValueError, match="duplicate"):
        Schema("c", [Param("x", "int", 1, "x"), Param("x", "int", 1, "x")])


def test_data_params_names_and_defaults():
    ps = chapters.data_params(data_file="daisy/robot_arm_dat.mat", dt=1.0)
    assert [p.name for p in ps] == list(chapters.DATA_PARAMS)
    by = {p.name: p for p in ps}
    assert by["dt"].default == 1.0 and by["detrend"].default == "mean"
    with pytest.raises(ParameterError):
        by["dt"].validate("c", 0.0)
    with pytest.raises(ValueError, match="unknown names"):
        chapters.data_params(nope=1)


# ---------------------------------------------------------------------------------------
# Schema.check: notebook globals, injected names, cross checks
# ---------------------------------------------------------------------------------------

DEMO = Schema(
    "demo",
    [Param("gain", "float", 1.5, "loop gain", low=0, strict=True), Param("n", "int", 2, "n")],
    checks=[lambda v: ("n", "less than 10 * gain") if v["n"] >= 10 * v["gain"] else None],
)


def test_check_notebook_globals_ignores_modules_functions_and_ipython():
    ns = {
        "gain": 2,
        "n": 3,
        "np": np,
        "Path": os.PathLike,
        "display": print,
        "In": [""],
        "Out": {},
        "get_ipython": lambda: None,
        "exit": None,
        "quit": None,
        "_": 1,
        "__name__": "__main__",
        "_i1": "x",
    }
    p = DEMO.check(ns)
    assert p.as_dict() == {"gain": 2.0, "n": 3}
    assert p.gain == 2.0
    with pytest.raises(AttributeError, match="read-only"):
        p.gain = 3.0


def test_check_injected_unknown_name_lists_known():
    with pytest.raises(
        ParameterError, match=r"demo: unknown parameter 'gian'; known parameters: gain, n"
    ):
        DEMO.check({"gain": 1.0, "n": 1, "gian": 3.0, "np": np})
    with pytest.raises(ParameterError, match=r"unknown parameters 'a', 'b'"):
        DEMO.check({"a": 1, "b": 2})


def test_check_defaults_and_cross_check():
    assert DEMO.check({}).as_dict() == DEMO.defaults()
    with pytest.raises(ParameterError, match="parameter n must be less than 10 \\* gain, got 20"):
        DEMO.check({"gain": 1.0, "n": 20})


def test_parameters_cell_text():
    s = Schema(
        "c",
        [
            Param("name", "str", 'a "b"', "quoted"),
            Param("xs", "list", [1.0, "pole", [2, 3]], "nested"),
            Param("f", "float|None", None, "optional"),
        ],
    )
    assert s.parameters_cell() == (
        "from typing import Optional  # for the annotations\n\n"
        'name: str = "a \\"b\\""  # quoted\n'
        'xs: list = [1.0, "pole", [2, 3]]  # nested\n'
        "f: Optional[float] = None  # optional"
    )
    ns = {}
    exec(s.parameters_cell(), ns)  # the cell is valid Python and gives the defaults back
    assert {k: ns[k] for k in s.names} == s.defaults()


def test_every_schema_default_passes_its_own_check():
    for s in SCHEMAS.values():
        assert s.check(s.defaults()).as_dict().keys() == set(s.names)


def test_schema_registry_missing_module_is_no_schema():
    assert chapters.schema("ch07") is ch07.SCHEMA
    assert chapters.schema("nope") is None
    for key in ("ch06", "ch09", "ch10", "design"):
        s = chapters.schema(key)
        assert s is None or isinstance(s, Schema)
    with pytest.raises(ValueError, match="no parameter schema"):
        chapters.check("nope", {})


# ---------------------------------------------------------------------------------------
# the notebooks: one declaration, write-cells, papermill
# ---------------------------------------------------------------------------------------


def _notebook(key):
    return next(notebooks_dir().glob(f"{key}_*.ipynb"))


@pytest.mark.parametrize("key", sorted(SCHEMAS))
def test_notebook_parameters_cell_is_the_schema(key):
    nb = json.loads(_notebook(key).read_text(encoding="utf-8"))
    i = parameters_cell_index(nb)
    assert "".join(nb["cells"][i]["source"]) == SCHEMAS[key].parameters_cell()
    after = "".join(nb["cells"][i + 1]["source"])
    assert f'chapters.check("{key}", globals())' in after


@pytest.mark.parametrize("key", sorted(chapters.REGISTRY))
def test_papermill_parses_every_line_of_the_cell(key):
    # papermill's inspector (papermill --help-notebook) skips, with an "Unable to parse line"
    # warning, any line with a second "=": a help comment must not contain one
    schema = chapters.schema(key)
    if schema is None:
        pytest.skip(f"{key} has no schema")
    bad = [line for line in schema.parameters_cell().splitlines() if line.count("=") > 1]
    assert bad == []
    # and it reads every parameter with its type (it cannot read `str|None`)
    from nbformat import NotebookNode
    from papermill.translators import PythonTranslator

    found = PythonTranslator.inspect(NotebookNode(source=schema.parameters_cell()))
    assert [p.name for p in found] == list(schema.names)
    assert all(p.inferred_type_name != "None" for p in found)


def test_write_cells_rewrites_a_changed_cell(tmp_path):
    src = _notebook("ch04")
    shutil.copy(src, tmp_path / src.name)
    assert write_cells(tmp_path, check=True) == []
    nb = json.loads((tmp_path / src.name).read_text(encoding="utf-8"))
    nb["cells"][parameters_cell_index(nb)]["source"] = ["dt: float = 0.02  # changed"]
    (tmp_path / src.name).write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n")
    assert write_cells(tmp_path, check=True) == [tmp_path / src.name]
    assert write_cells(tmp_path) == [tmp_path / src.name]
    assert (tmp_path / src.name).read_text(encoding="utf-8") == src.read_text(encoding="utf-8")


def test_plain_papermill_unknown_parameter_fails_naming_it(tmp_path, monkeypatch):
    pm = pytest.importorskip("papermill")
    monkeypatch.setenv("PYTHONPATH", str(repo_root()))
    monkeypatch.delenv("MPLBACKEND", raising=False)
    with pytest.raises(pm.PapermillExecutionError) as info:
        pm.execute_notebook(
            str(_notebook("ch04")),
            str(tmp_path / "out.ipynb"),
            parameters={"dtt": 0.02, "output_dir": str(tmp_path)},
            kernel_name="python3",
            cwd=str(tmp_path),
            progress_bar=False,
        )
    expected = chapters.unknown_names("ch04", ["dtt"], ch04.SCHEMA.names)
    assert info.value.evalue == expected


def test_cli_and_notebook_give_the_same_message(capsys):
    with pytest.raises(ParameterError) as nb_err:
        chapters.check("ch07", {"n_fft_exp": 2.5})
    path = _notebook("ch07")
    with pytest.raises(cli.CLIError) as cli_err:
        cli.parse_parameters([("n_fft_exp", "2.5")], {}, schema=cli.chapter_schema(path))
    assert str(cli_err.value) == str(nb_err.value)
    assert cli.main(["run", "ch07", "-p", "dt", "inf"]) == 2
    assert capsys.readouterr().err.strip() == (
        "npqft: error: " + chapters.bad_value("ch07", "dt", math.inf, "a float > 0")
    )
    got = cli.parse_parameters(
        [("fast", "yes"), ("nominal", "circle"), ("dt", "0.02")], {}, schema=ch07.SCHEMA
    )
    assert got == {"fast": True, "nominal": "circle", "dt": 0.02}
    with pytest.raises(cli.CLIError, match="unknown parameter 'dtt'"):
        cli.parse_parameters([("dtt", "1")], {}, schema=ch07.SCHEMA)


def test_cli_list_prints_schema(capsys):
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out
    assert "    " + ch07.SCHEMA["n_fft_exp"].cell_line() in out
    assert cli.chapter_parameters(_notebook("ch05"))["gamma"] == {
        "type": "float",
        "default": 1.2,
        "help": ch05.SCHEMA["gamma"].help,
    }


# ---------------------------------------------------------------------------------------
# chapter helpers on small synthetic input
# ---------------------------------------------------------------------------------------


def test_ch03_run_sizes_and_ch04_cross_check():
    assert ch03.run_sizes(ch03.SCHEMA.check({})) == (200, 2**15, [4, 8, 16, 32, 64])
    with pytest.raises(ParameterError, match="tipin_time must be in \\[0, duration/3\\] s"):
        ch04.SCHEMA.check({"duration": 6.0, "tipin_time": 2.5})


def test_ch07_settings_and_cross_checks(tmp_path):
    p = ch07.SCHEMA.check({"output_dir": str(tmp_path / "o"), "gamma": 0.0, "nominal": "3"})
    s = ch07.settings(p)
    assert s.N == 4096 and s.GAMMA == pytest.approx(1.17) and s.NOMINAL == 3
    assert s.LEVELS.size == 21 and s.LEVELS[0] == 50.0 and s.LEVELS[-1] == 150.0
    assert np.allclose(np.diff(np.log(s.DENSE)), np.log(12.0 / 0.2) / 159)
    assert s.EXACT_D.tolist() == [True] + [False] * 7 and (tmp_path / "o").is_dir()
    with pytest.raises(ParameterError, match="below the Nyquist frequency 31.42 rad/s"):
        ch07.SCHEMA.check({"dt": 0.1, "design_freqs": [1.0, 40.0], "n_fft_exp": 10})
    with pytest.raises(ParameterError, match="dense_grid must be a grid covering"):
        ch07.SCHEMA.check({"dense_grid": [1.0, 12.0, 10]})
    with pytest.raises(ParameterError, match=r"torque_levels must be \[min, max, count\]"):
        ch07.SCHEMA.check({"torque_levels": [150.0, 50.0, 3]})
    with pytest.raises(ParameterError, match="gamma must be 0"):
        ch07.SCHEMA.check({"gamma": 0.5})


def test_thesis_numbers_reproduce_table_7_2():
    """Table 7.2 from the printed Eq. (7.11)-(7.13) agrees to the rounding of the
    printed coefficients (independent of our models)."""
    W = np.array(sorted(thesis.TABLE_7_2.value))
    TU, TL, TD = (thesis.tf(x) for x in (thesis.EQ_7_11_TU, thesis.EQ_7_12_TL, thesis.EQ_7_13_TD))
    tab, msg = ch07.table72(W, TU, TL, TD)
    assert np.abs(tab["δT_R diff printed [dB]"]).max() < 0.02
    assert np.abs(tab["L_D diff printed [dB]"]).max() < 0.02
    assert "Largest difference from the printed models" in msg
    assert thesis.tf(thesis.EQ_7_28_F).poles() == pytest.approx([-5.0])
    # Eq. (7.21) has the unstable pole a4 / a3 ~ 0.01156 / 20.1 quoted in the comparison
    pos = max(np.real(thesis.tf(thesis.EQ_7_21_G).poles()))
    assert pos == pytest.approx(thesis.SECTION_7_4["G_unstable_pole"].value, rel=0.02)


def test_spec_rows_and_tf_str():
    TU, TL = thesis.tf(thesis.EQ_7_11_TU), thesis.tf(thesis.EQ_7_12_TL)
    fit = SimpleNamespace(overshoot=0.17, peak_time=1.36, zeta=0.69, wn=2.898)
    rows = ch07.spec_rows(fit, TU, TL, 1.17, 0.9, 1.4)
    assert len(rows) == 16
    by = {r["quantity"]: r for r in rows}
    # the printed Eq. (7.11): -12 dB bandwidth reproduced, peak at 1.40 s (not 1.36)
    assert by["printed Eq. 7.11: ω_h (-12 dB)"]["ours"] == pytest.approx(6.223, abs=0.01)
    assert by["printed Eq. 7.11: peak time"]["ours"] == pytest.approx(1.40, abs=0.01)
    assert by["T_L ω_n = 2ζ/e_ss"]["ours"] == pytest.approx(2 * 0.9 / 1.4)
    assert by["T_U DC coefficient 8.399/2.128"]["ours"] == pytest.approx(8.399 / 2.128)
    assert ch07.tf_str(control.tf([2.0, 0.0, -1.0], [1.0, 3.0])) == "(2 s^2 - 1) / (1 s + 3)"


def test_speed_and_tuning_references():
    t = np.arange(6) * 0.5
    torque = np.array([[0.0, 1.0, 2.0, 2.0, 2.0, 2.0], [0.0, 2.0, 4.0, 4.0, 4.0, 4.0]])
    d, s = ch07.speed_references(torque, [2.0, 4.0], [10.0, 30.0], t, 0.5, 2.0, 1)
    assert np.allclose(d, [[0, 5, 10, 10, 10, 10], [0, 15, 30, 30, 30, 30]])
    assert np.allclose(s, [[0, 10, 10, 10, 0, 0], [0, 30, 30, 30, 0, 0]])
    r = ch07.tuning_references(torque[:1], [2.0], [10.0], [1.0, 2.0], t, 0.5, 2.0)
    assert r.shape == (3, 6) and np.allclose(r[2], [0, 2, 2, 2, 0, 0])


def test_diagnostic_cases():
    P = DrivelineParams()
    F = control.tf([1.0], [0.2, 1.0])
    cases = ch07.diagnostic_cases(P, F)
    assert list(cases)[0] == "as verified" and len(cases) == 8
    assert cases["no torque restriction"] == {"torque_restriction": False}
    assert cases["no backlash gap (α_bl = 0)"]["params"].alpha_bl == 0.0
    assert cases["no delay (τ_d = 0)"]["params"].tau_d == 0.0
    slow = cases["F two times slower"]["prefilter"]
    assert slow.poles() == pytest.approx([-2.5])  # F(s/2): the pole halves
    assert cases["F = 1"]["prefilter"] is None


def _run(response, lower, upper, names):
    t = np.arange(response.shape[1]) * 1.0
    env = Envelope(t, np.asarray(lower, float), np.asarray(upper, float), "tracking")
    return SimpleNamespace(
        response=response,
        envelope=env,
        violation=SimpleNamespace(names=names),
        control=np.array([[1.0, -2.0, 3.0]]),
    )


def test_tracking_table_windows():
    y = np.array([[0.0, 0.0, 0.5, 0.0, 0.0, -0.2]])
    run = _run(y, np.zeros((1, 6)), np.full((1, 6), 0.1), ["r0"])
    tab = ch07.tracking_table({("ours", "driver"): run}, t_step_up=1.0, t_step_down=4.0)
    whole, up, down = (tab[tab.window == w].iloc[0] for w in ("whole run", "step up", "step down"))
    assert whole["worst excursion [rad/s]"] == pytest.approx(0.4)
    assert up["at [s]"] == 2.0 and up["after the step [s]"] == pytest.approx(1.0)
    assert up["side"] != down["side"]
    assert down["worst excursion [rad/s]"] == pytest.approx(0.2)
    assert tab["peak torque demand [N m]"].iloc[-1] == 3.0


def _synthetic_findings_input():
    track = pd.DataFrame(
        [
            {
                "design": d,
                "demands": k,
                "window": w,
                "records": 2,
                "worst excursion [rad/s]": 0.5 if w != "step down" else 0.25,
                "violating records": 1,
                "worst record": "r1",
                "at [s]": 22.0 if w == "step down" else 2.0,
                "after the step [s]": 1.0,
                "side": "below",
            }
            for d in ("ours", "ours, time F")
            for k in ("driver", "step")
            for w in ("whole run", "step up", "step down")
        ]
    )
    cases = {
        "as verified": 0.4,
        "physical floor": 0.1,
        "no torque restriction": 0.3,
        "no delay (τ_d = 0)": 0.2,
        "no backlash gap (α_bl = 0)": 0.35,
        "none of the three": 0.05,
        "F two times slower": 0.6,
        "F two times faster": 0.2,
        "F = 1": 0.1,
    }
    diag = pd.DataFrame(
        [
            {"design": "ours", "record": rec, "window": w, "case": c, "excursion [rad/s]": v}
            for rec in ("driver 7", "step to 30.00 rad/s (T=50)")
            for w in ("step up", "step down")
            for c, v in cases.items()
        ]
    )
    resp = np.zeros((2, 10))
    changed = resp.copy()
    changed[0, 7:] = 1.0
    diag_resp = {("ours", "as verified"): resp, ("ours", "no torque restriction"): changed}
    return track, diag, diag_resp


def test_findings_markdown_from_synthetic_tables():
    track, diag, diag_resp = _synthetic_findings_input()
    text = ch07.findings(
        track,
        diag,
        diag_resp,
        designs=["ours"],
        titles={"ours": "OUR", "ours, time F": "OURT"},
        diag_designs=["ours"],
        prefilter_design="frequency",
        time_prefilter_structure="lead_lag",
        t_step_down=21.0,
        k_down=5,
        dt=0.1,
        d_sizes=[2.0],
        d_torques=[150.0],
        decay_fraction=0.03,
        decay_time=4.0,
        d_worst={"ours": 0.01, "thesis": 0.02},
    )
    assert text.startswith("**Tracking in the time domain.**")
    assert "- **OUR** — driver demands, step up: 0.500 rad/s below the envelope 1.00 s" in text
    # floor / excursion = 0.1 / 0.4 = 25 %, the rest 75 %
    assert "Physical floor" in text and "= 25 % of the excursion; the other 75 %" in text
    # the restriction first differs at sample 7, k_down = 5, dt = 0.1: 0.20 s after the step down
    assert "changes the worst excursions by up to 0.100 rad/s, first acts 0.20 s after" in text
    assert "OUR 25–25 %" in text
    assert "from 0.500 (frequency-domain F) to 0.500 rad/s" in text
    assert "does not bring every response inside" in text
    assert "steps of ±2 rad/s at 150 N m" in text and "0.0100 rad/s (our G)" in text


def test_final_rows_and_summary():
    G = control.tf([1.0, 1.0], [1.0, 1.0, 0.0])
    F = control.tf([1.0], [0.25, 1.0])
    rows = ch07.final_rows(
        n_records=4,
        N=4096,
        G=G,
        F_freq=F,
        prefilter_structure="pole",
        prefilter_design="frequency",
        worst_ours=0.1,
        worst_thesis=0.2,
    )
    assert len(rows) == 7
    by = {r["quantity"]: r["ours"] for r in rows}
    assert by["F(s) pole (frequency-domain F)"] == pytest.approx(4.0)
    assert by["G(s) order (denominator)"] == 2
    assert by["G unstable pole (a4 = -0.01156)"] == pytest.approx(0.0)
    chk = SimpleNamespace(
        worst_margin_db=np.array([1.0, 2.0, 3.0]),
        is_design=np.array([True, False, True]),
        nominal_stable=True,
    )

    def worst(label, kind):
        return {"ours": 0.1, "thesis": 0.3}.get(label, 0.2)

    out = ch07.summary(
        n_records=4,
        W=[0.5, 1.0],
        ours_margin=[1.0, 2.0],
        design_check=chk,
        thesis_check=chk,
        thesis_margin=[0.0, -1.0],
        worst=worst,
        d_worst={"ours": 0.01, "thesis": 0.02},
        prefilter_design="frequency",
        F_freq=F,
        F_time=F,
        tuning=SimpleNamespace(summary=lambda: {"ok": True}),
        diag_table=pd.DataFrame([{"case": "x", "excursion [rad/s]": float("nan")}]),
        runs={("ours", "driver"): SimpleNamespace(summary=lambda: {"worst": 0.1})},
        shaped=SimpleNamespace(ok=True, message=""),
        G=G,
        F=F,
        thesis_G=G,
        thesis_F=F,
        timings={"total": 1.0},
    )
    assert out["bound_margin_exact_disturbance_db"] == {"0.5": 1.0, "1": 3.0}
    assert out["envelope_violation"] == {"tracking": 0.1, "disturbance": 0.01}
    assert out["envelope_violation_other_prefilter"]["tracking"] == 0.2
    assert out["tracking_diagnostics"] == [{"case": "x", "excursion [rad/s]": None}]
    assert out["envelope_violation_detail"] == {"ours_driver": {"worst": 0.1}}
    assert out["F"] == {"num": [1.0], "den": [0.25, 1.0]}
    json.dumps(out)


def test_params_namespace_type():
    p = DEMO.check({})
    assert isinstance(p, types.SimpleNamespace) and isinstance(p, chapters.Params)


def test_thesis_numbers_of_chapters_3_to_5():
    leak = thesis.SECTION_3_LEAKAGE
    # the printed bin frequencies are k/N fs rounded to two decimals (fs = 5 Hz, N = 45)
    assert leak["bin4_hz_n45"].value == round(4 / 45 * 5, 2)
    assert leak["bin5_hz_n45"].value == round(5 / 45 * 5, 2)
    # Table 7.1: K_cl is stage 2 in series with the stop (Eq. 4.15), 1/(1/k2 + 1/k3)
    p = DrivelineParams()
    k = 1 / (1 / p.k_cl2 + 1 / p.k_cl3)
    assert thesis.TABLE_7_1["K_cl"].value == pytest.approx(k, rel=1e-6)
    assert thesis.TABLE_7_1["tau_d"].value == p.tau_d
    # the ch05 defaults are the Eq. (5.25) parameters
    d = ch05.SCHEMA.defaults()
    assert {k: d[k] for k in thesis.EQ_5_25.value} == thesis.EQ_5_25.value
    assert ch04.SCHEMA["light_torque"].default == thesis.FIG_4_8_TORQUE.value
