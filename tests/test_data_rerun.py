"""Re-running chapters on other data (issue 9): data parameters, ch03 and design on files."""

import json
import re
from pathlib import Path

import numpy as np
import papermill as pm
import pytest
from scipy import signal

from npqft import chapters
from npqft.chapters import ch03, design
from npqft.cli import main, run_chapter
from npqft.lti import freqresp

REPO = Path(__file__).resolve().parents[1]
# ../shared/data/daisy relative to the repository root (../../shared from a git worktree)
_CANDIDATES = [r / "shared" / "data" / "daisy" / "exchanger_dat.mat" for r in REPO.parents[:2]]
EXCHANGER = next((p for p in _CANDIDATES if p.exists()), _CANDIDATES[0])
needs_exchanger = pytest.mark.skipif(
    not EXCHANGER.exists(),
    reason=f"DaISy heat exchanger file not found at {EXCHANGER} (../shared/data/daisy "
    "relative to the repository root; it is not copied into the project)",
)
EXCHANGER_PARAMS = {"data_file": str(EXCHANGER), "input": 1, "output": 2, "dt": 1.0}

# a known system: zero-order-hold 2nd-order plant, wn = 2 rad/s, zeta = 0.2, dt = 0.05 s
DT, WN, ZETA = 0.05, 2.0, 0.2
BD, AD, _ = signal.cont2discrete(([WN**2], [1, 2 * ZETA * WN, WN**2]), DT, method="zoh")
BD = np.ravel(BD)


def truth(w):
    return signal.freqz(BD, AD, worN=np.asarray(w) * DT)[1]


@pytest.fixture(scope="module")
def synthetic_csv(tmp_path_factory):
    """Four records of a known linear system plus noise, with unusual column names."""
    rng = np.random.default_rng(1)
    n, runs, rows = 4096, 4, []
    for k in range(runs):
        u = rng.standard_normal(n)
        y = signal.lfilter(BD, AD, u) + 0.02 * rng.standard_normal(n)
        t = np.arange(n) * DT
        rows.append(np.column_stack([t, u, y, np.full(n, k)]))
    path = tmp_path_factory.mktemp("synthetic") / "bench_log.csv"
    np.savetxt(
        path, np.vstack(rows), delimiter=",", header="secs,force [N],pos [m],trial", comments=""
    )
    return path


def test_load_data_synthetic_columns_records_and_units(synthetic_csv):
    p = {
        "data_file": str(synthetic_csv),
        "input": "force",
        "output": "pos [m]",
        "time": "secs",
        "record": "trial",
        "segments": 2,
    }
    d = chapters.load_data(p, "ch03")
    assert d.n_records == 8 and d.n_samples == 2048
    assert d.dt == pytest.approx(DT) and d.freq_unit == "rad/s" and not d.normalised
    by_index = chapters.load_data({**p, "input": 1, "output": 2, "segments": None})
    assert by_index.n_records == 4 and by_index.input_name == "force [N]"


def test_load_data_without_time_is_normalised(synthetic_csv):
    d = chapters.load_data({"data_file": str(synthetic_csv), "input": 1, "output": 2})
    assert d.normalised and d.dt == 1.0 and d.freq_unit == "rad/sample"
    assert "rad/sample" in d.description


@pytest.mark.parametrize("kind", ["csv", "npz"])
def test_a_time_column_not_named_is_an_error_not_rad_per_sample(tmp_path, kind):
    # review R6: the file says it was sampled every 0.05 s; reading it in rad/sample without
    # a word would put every frequency of the page off by a factor 1/0.05 = 20
    n = 64
    t, u = np.arange(n) * DT, np.sin(np.arange(n))
    if kind == "csv":
        path = tmp_path / "log.csv"
        np.savetxt(
            path, np.column_stack([t, u, 2 * u]), delimiter=",", header="Time [s],u,y", comments=""
        )
        name = "Time [s]"
    else:
        path = tmp_path / "log.npz"
        np.savez(path, t=t, u=u, y=2 * u)
        name = "t"
    p = {"data_file": str(path), "input": "u", "output": "y"}
    with pytest.raises(chapters.ParameterError, match=rf"time .*{re.escape(repr(name))}.*-p time"):
        chapters.load_data(p, "ch03")
    d = chapters.load_data({**p, "time": name.split(" ")[0] if kind == "csv" else "t"}, "ch03")
    assert d.dt == pytest.approx(DT) and d.freq_unit == "rad/s"
    assert chapters.load_data({**p, "dt": 1.0}, "ch03").dt == 1.0


def test_load_data_missing_column_names_the_chapter_parameters(synthetic_csv):
    with pytest.raises(chapters.ParameterError, match="Pass -p time, -p input, -p output"):
        chapters.load_data(
            {"data_file": str(synthetic_csv), "input": "forse", "output": 2, "dt": DT}, "ch03"
        )


def test_load_data_messages_name_the_problem(synthetic_csv):
    with pytest.raises(chapters.ParameterError, match="data_file must be an existing file"):
        chapters.load_data({"data_file": "no/such/file.csv"}, "ch03")
    with pytest.raises(chapters.ParameterError, match=r"'forse'.*columns.*force \[N\]"):
        chapters.load_data({"data_file": str(synthetic_csv), "input": "forse", "output": 2})
    with pytest.raises(chapters.ParameterError, match="input must be a column index 0..3"):
        chapters.load_data({"data_file": str(synthetic_csv), "input": 7, "output": 2})
    with pytest.raises(chapters.ParameterError, match="segments must be at most"):
        chapters.load_data(
            {"data_file": str(synthetic_csv), "input": 1, "output": 2, "segments": 10_000}
        )


def test_ch03_estimates_on_synthetic_file_match_the_truth(synthetic_csv):
    freqs = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0]
    p = ch03.SCHEMA.check(
        {
            "data_file": str(synthetic_csv),
            "input": "force",
            "output": "pos",
            "time": "secs",
            "record": "trial",
            "freqs": freqs,
            "data_max_lag": 1024,
            "data_n_frames": 4,
        }
    )
    est = ch03.data_estimates(chapters.load_data(p, "ch03"), p)
    g0 = truth(freqs)
    s = est.summary()
    for key in ("direct", "blackman_tukey", "local_smoothing"):
        mag_err = np.abs(np.asarray(s[key]["magnitude_db"]) - 20 * np.log10(np.abs(g0)))
        # smoothing over the thesis' ΔΩ (the spacing of freqs) flattens the 2 rad/s peak
        assert np.max(mag_err) < 2.5, (key, mag_err)
        assert np.median(mag_err) < 0.6, (key, mag_err)
        assert np.min(s[key]["coherence"]) > 0.8
        assert np.max(s[key]["input_spectrum_db"]) <= 1e-9
    ref = est.reference  # ETFE at the excited bins: white input excites all of them
    band = ref.freqs <= 3  # above, |G| falls towards the output noise
    rel = np.abs(ref.response[band] - truth(ref.freqs[band])) / np.abs(truth(ref.freqs[band]))
    assert np.median(rel) < 0.1


def test_design_recipe_on_synthetic_file_recovers_the_plant(synthetic_csv):
    p = design.SCHEMA.check(
        {
            "data_file": str(synthetic_csv),
            "input": "force",
            "output": "pos",
            "time": "secs",
            "record": "trial",
            "freqs": [0.25, 0.5, 0.75, 1.0, 1.25],
            "fit_orders": [0, 2],
            "fast": True,
            "settling_time": 4.0,
            "lower_settling_time": 12.0,
        }
    )
    run = design.start(p)
    design.identify(run)
    design.nominal_model(run)
    assert run.fit is not None and run.fit.ok
    assert abs(run.fit.delay) < 2 * DT  # the ZOH adds half a sample
    w = np.asarray(p.freqs, float)
    rel = np.abs(run.frfset.response - truth(w)) / np.abs(truth(w))
    assert np.max(rel) < 0.1
    wd = run.dense.freqs  # the fitted nominal against the truth over the dense band
    fitted = freqresp(run.fit.tf, wd) * np.exp(-1j * wd * run.fit.delay)
    assert np.median(np.abs(fitted - truth(wd)) / np.abs(truth(wd))) < 0.1
    assert max(design.template_size_db(run)) < 1.0  # four records of the same plant


def test_design_failures_become_a_verdict_not_a_crash(tmp_path):
    p = design.SCHEMA.check({"data_file": str(tmp_path / "missing.csv"), "fast": True})
    run = design.start(p)
    for step in (
        design.identify,
        design.qft_specs,
        design.bounds,
        design.nominal_model,
        design.shape,
        design.prefilter,
        design.check,
        design.steps,
    ):
        step(run)
    text = design.verdict(run)
    assert text.startswith("**Verdict: no design.**") and "data_file" in text
    s = design.summary(run)
    assert s["controller"] is None and s["check"] is None and "data" in s["failures"]


def test_cli_and_notebook_check_give_the_same_message(capsys):
    with pytest.raises(chapters.ParameterError) as nb_err:
        chapters.check("design", {"segments": 2.5})
    assert main(["run", "design", "-p", "segments", "2.5"]) == 2
    err = capsys.readouterr().err
    assert str(nb_err.value) in err
    assert "parameter segments must be an integer" in err


@pytest.mark.notebook
def test_plain_papermill_unknown_parameter_fails_naming_it(tmp_path):
    src = REPO / "notebooks" / "design_from_data.ipynb"
    with pytest.raises(pm.PapermillExecutionError) as exc:
        pm.execute_notebook(
            str(src),
            str(tmp_path / "out.ipynb"),
            parameters={"data_fil": "x.csv", "output_dir": str(tmp_path)},
            kernel_name="python3",
            cwd=str(tmp_path),
            progress_bar=False,
        )
    assert "unknown parameter 'data_fil'" in exc.value.evalue
    assert "data_file" in exc.value.evalue


@needs_exchanger
@pytest.mark.notebook
def test_ch03_runs_on_the_heat_exchanger(tmp_path, monkeypatch):
    monkeypatch.delenv("MPLBACKEND", raising=False)
    out = run_chapter(
        "ch03", {**EXCHANGER_PARAMS, "fast": True}, tmp_path / "ch03.ipynb", progress=False
    )
    s = json.loads((out.parent / "ch03_summary.json").read_text())["data"]
    assert "exchanger_dat.mat" in s["description"] and s["freq_unit"] == "rad/s"
    for key in ("etfe", "direct", "blackman_tukey", "local_smoothing"):
        assert len(s[key]["freqs"]) == len(s[key]["magnitude_db"]) == len(s[key]["coherence"])
    # negative gain: the low-frequency phase is near -180 deg (mod 360)
    ph = np.asarray(s["local_smoothing"]["phase_deg"][:3])
    assert np.all(np.abs(((ph + 180) % 360) - 180) > 120)


@needs_exchanger
@pytest.mark.notebook
def test_design_runs_on_the_heat_exchanger(tmp_path, monkeypatch):
    monkeypatch.delenv("MPLBACKEND", raising=False)
    params = {
        **EXCHANGER_PARAMS,
        "fast": True,
        "freqs": None,
        "settling_time": 600.0,
        "lower_settling_time": 1500.0,
        "decay_time": 600.0,
        "disturbance_below": 0.005,
        "segments": 4,
    }
    out = run_chapter("design", params, tmp_path / "design.ipynb", progress=False)
    s = json.loads((out.parent / "design_summary.json").read_text())
    assert len(s["records"]) == 4 and len(s["freqs"]) == len(s["template_size_db"]) == 8
    assert max(s["template_size_db"]) > 0  # four segments of one record differ by noise
    assert s["verdict"].startswith("**Verdict:")
    assert isinstance(s["warnings"], list)
    assert s["fit"] is not None and set(s["fit"]) >= {"ok", "relative_error"}


@pytest.mark.notebook
def test_notebook_and_cli_same_message_for_a_bad_value(tmp_path, capsys):
    src = REPO / "notebooks" / "design_from_data.ipynb"
    with pytest.raises(pm.PapermillExecutionError) as exc:
        pm.execute_notebook(
            str(src),
            str(tmp_path / "out.ipynb"),
            parameters={"segments": 2.5, "output_dir": str(tmp_path)},
            kernel_name="python3",
            cwd=str(tmp_path),
            progress_bar=False,
        )
    assert main(["run", "design", "-p", "segments", "2.5"]) == 2
    assert exc.value.evalue in capsys.readouterr().err


def test_load_data_column_index_on_a_semicolon_csv(tmp_path):
    # review R10: a European export (';', decimal commas) by column index, as by name
    path = tmp_path / "eu.csv"
    rows = ["t;u;y"] + [f"{k / 10:.1f};{k:.1f};{2 * k:.1f}".replace(".", ",") for k in range(40)]
    path.write_text("\n".join(rows) + "\n")
    d = chapters.load_data({"data_file": str(path), "input": 1, "output": 2, "time": "t"})
    assert d.input_name == "u" and d.output_name == "y" and d.dt == pytest.approx(0.1)
    u, y = d.arrays()
    np.testing.assert_allclose(y, 2 * u)
