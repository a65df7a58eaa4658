"""Chapter 7 page helpers: the headline from the summary, the causes of Fig. 7.7, the figures.

Numbers are checked against independent computations (the linearised model's DC gain, the
delay's phase -ωτ, counts typed into a synthetic summary), never against earlier output.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import control
import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")

from npqft import report  # noqa: E402
from npqft.chapters import _ch07_explain as explain  # noqa: E402
from npqft.chapters import _ch07_figs as figs  # noqa: E402
from npqft.chapters import _ch07_page as page  # noqa: E402
from npqft.chapters import _ch07_report as rep  # noqa: E402
from npqft.plants import driveline  # noqa: E402


def _summary(n=5, m=2, all_out=True):
    det = {}
    for key, worst in (("ours", 1.2), ("ours_time_F", 0.6), ("thesis", 1.0)):
        for kind, cnt in (("driver", n), ("step", m)):
            det[f"{key}_{kind}"] = {
                "worst_excursion": worst + (0.1 if kind == "step" else 0.0),
                "n_violating": cnt if all_out else cnt - 1,
                "n_records": cnt,
            }
    diag = []
    for kind, rec in (("driver", "T=150"), ("step", "step to 12 rad/s")):
        for window in ("step up", "step down"):
            for case, v in (("as verified", 1.3), ("none of the three", 0.4), ("F = 1", 0.5)):
                diag.append(
                    {"design": "ours", "record": rec, "window": window, "case": case,
                     "excursion [rad/s]": v + (0.1 if kind == "step" else 0.0)}
                )  # fmt: skip
    return {
        "records": n,
        "prefilter_design": "frequency",
        "envelope_violation_detail": det,
        "tracking_diagnostics": diag,
        "design_check_ok": False,
        "design_check_message": "check_design: FAILED — output_disturbance fails by 6 dB",
        "envelope_violation": {"tracking": 1.3, "disturbance": 0.012},
        "thesis_envelope_violation": {"tracking": 1.1, "disturbance": 0.004},
    }


def test_headline_says_what_the_numbers_show():
    text = page.headline(_summary())
    assert text.startswith("**The thesis' closed-loop result is not reproduced on our model.**")
    assert "**all 5 driver runs and all 2 plain steps leave the tracking envelope" in text
    # the worst of driver and step per design
    assert "5/5 driver runs and 2/2 steps outside, worst 1.30 rad/s" in text
    assert "worst 0.70 rad/s" in text and "worst 1.10 rad/s" in text
    assert "**The linear loop fails too**" in text and "up to 0.50 rad/s" in text
    assert "**no prefilter at all ($F = 1$) beats the designed $F$**" in text
    assert "0.50 against 1.30 rad/s on the worst driver run" in text
    assert "output_disturbance fails by 6 dB" in text
    assert "0.0120 rad/s with our $G$ and 0.0040 rad/s" in text
    json.dumps(text)


def test_headline_without_every_run_outside_and_without_diagnosis():
    s = _summary(all_out=False)
    s["tracking_diagnostics"] = []
    s["design_check_ok"] = True
    text = page.headline(s)
    assert "counts per design below" in text and "4/5 driver runs" in text
    assert "linear loop" not in text and "F = 1" not in text and "misses" not in text


def test_figure_table_covers_every_thesis_figure():
    numbers = [f[0] for f in page.FIGURES]
    assert numbers == [f"7.{i}" for i in range(1, 12)] + ["7.12–7.19"] + ["7.20", "7.21", "7.22"]
    assert all(f[2] in report.FIGURE_STATUSES for f in page.FIGURES)
    md = report.figure_table(page.FIGURES)
    assert md.count("\n") >= 15


def test_tf_markdown_has_no_control_repr():
    text = page.tf_markdown("G", control.tf([2.0, 1.0], [1.0, 0.0]))
    assert text.startswith("$G(s)$ = `(") and "sys[" not in text and "Inputs" not in text


def test_linear_wheel_speed_settles_at_the_dc_gain_after_the_delay():
    dt, n = 0.01, 4000
    y = explain.linear_wheel_speed(np.full((2, n), [[50.0], [100.0]]), dt)
    gain = float(driveline.linearise(None, 100.0).dcgain())
    assert y[:, -1] == pytest.approx([50 * gain, 100 * gain], rel=1e-3)
    k = int(round(driveline.DrivelineParams().tau_d / dt))
    assert np.all(y[:, : k + 1] == 0.0) and np.all(y[:, k + 2] > 0)


def test_input_power_is_relative_to_the_peak():
    dt, n = 0.01, 2048
    t = np.arange(n) * dt
    w0 = 2 * np.pi * 64 / (n * dt)  # on a DFT bin
    p = explain.input_power_db(np.sin(w0 * t)[None, :], dt, [w0, 3 * w0], n)
    assert p[0] == pytest.approx(0.0, abs=1e-9) and p[1] < -100


def _causes_table(no_backlash_bode, delay=-57.0):
    cases = [
        ("as simulated", -215.0, -187.0),
        ("no backlash gap (α_bl = 0)", no_backlash_bode, -110.0),
        ("no torque restriction", -187.0, -180.0),
        ("linearised model + delay, estimated", -55.0, -91.0),
        ("linearised model, exact, dense grid (0.2–12 rad/s)", -50.0, np.nan),
        ("linearised model, exact, 0.02–1000 rad/s", -57.0, np.nan),
    ]
    rows = [
        {"case": c, "|P0(6.6)| [dB]": -30.0, "∠P0(6.6) [deg]": -170.0,
         "∠A fit route [deg]": f, "∠A Bode route [deg]": b, "delay alone [deg]": delay,
         "highest MP phase [deg]": 5.0, "RHP zeros of the fit": 4,
         "largest fit error in the band [%]": 4.0, "at [rad/s]": 0.3}
        for c, b, f in cases
    ]  # fmt: skip
    return explain.AllpassCauses(pd.DataFrame(rows), {}, 8, 1)


def test_allpass_text_names_the_backlash_only_when_removing_it_helps():
    kw = dict(main_allpass_fit=-187.0, main_allpass_bode=-215.0, main_mp_max=20.0)
    yes = explain.allpass_text(_causes_table(-100.0), [6.6], **kw)
    assert "finds the **backlash** responsible" in yes and "is not the cause" in yes
    no = explain.allpass_text(_causes_table(-200.0), [6.6], **kw)
    assert "does not single out the backlash" in no


def test_nominal_split_of_a_linear_delayed_plant_gives_the_delay():
    """The estimator + Bode route on the linearised model returns about -ωτ (the model is
    minimum phase apart from the delay), independently of the nonlinear model."""
    from npqft.signals import driver_demands

    dt, n = 0.01, 4096
    d = driver_demands([60.0, 140.0], [0.8], [3.0], dt=dt, n_samples=n, t_step_up=1.0,
                       t_step_down=21.0)  # fmt: skip
    y = explain.linear_wheel_speed(d.torque, dt)
    W = np.array([1.0, 2.0, 4.0])
    dense = np.geomspace(0.2, 40.0, 120)  # wide: the Bode route needs the magnitude beyond W
    s = explain.nominal_split(d.torque, y, dt, W, dense, n, 7)
    tau = driveline.DrivelineParams().tau_d
    assert np.degrees(s["allpass_bode"]) == pytest.approx(-np.degrees(tau * W), abs=3.0)


def test_summary_has_no_wall_clock_keys_and_timings_is_deprecated(tmp_path):
    G = control.tf([1.0, 1.0], [1.0, 1.0, 0.0])
    F = control.tf([1.0], [0.25, 1.0])
    chk = SimpleNamespace(worst_margin_db=np.array([1.0]), is_design=np.array([True]),
                          nominal_stable=True)  # fmt: skip
    run = SimpleNamespace(summary=lambda: {"worst_excursion": 0.1, "time_s": 21.5})
    kw = dict(
        n_records=1, W=[0.5], ours_margin=[1.0], design_check=chk, thesis_check=chk,
        thesis_margin=[0.0], worst=lambda label, kind: 0.1, d_worst={"thesis": 0.0},
        prefilter_design="frequency", F_freq=F, F_time=F,
        tuning=SimpleNamespace(summary=lambda: {"ok": True}),
        diag_table=pd.DataFrame([{"case": "x", "excursion [rad/s]": 0.1}]),
        runs={("ours", "driver"): run}, shaped=SimpleNamespace(ok=True, message=""), G=G, F=F,
        thesis_G=G, thesis_F=F,
    )  # fmt: skip
    out = rep.summary(**kw)
    assert out["envelope_violation_detail"]["ours_driver"]["worst_at_s"] == 21.5
    assert "timings_s" not in out
    report.write_summary(out, tmp_path, "ch07", timings={"total": 1.0})  # no wall-clock key
    with pytest.warns(DeprecationWarning, match="timings"):
        rep.summary(**kw, timings={"total": 1.0})


def _run(n_rec=3, n=400, dt=0.05):
    t = np.arange(n) * dt
    step = ((t >= 1.0) & (t < 10.0)).astype(float)
    resp = np.vstack([k * step for k in range(1, n_rec + 1)])
    env = SimpleNamespace(upper=resp + 0.2, lower=resp - 0.2)
    resp = resp.copy()
    resp[-1, 50:60] += 0.5  # the last record leaves its envelope by 0.3
    viol = SimpleNamespace(worst_record=n_rec - 1, worst_time=float(t[55]), n_violating=1)
    return SimpleNamespace(t=t, response=resp, envelope=env, violation=viol, worst=0.3)


def test_fig7_21_panels_and_legend():
    runs = {("ours", "driver"): _run(), ("thesis", "driver"): _run()}
    fig = figs.fig7_21(runs, ["ours", "thesis"], {"ours": "A", "thesis": "B"},
                       ["r0", "r1", "r2"], 1.0, 10.0, n_show=3, span=4.0)  # fmt: skip
    axes = fig.get_axes()
    assert len(axes) == 4 and axes[1].get_xlim() == (9.5, 14.0)
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert texts[0] == "r2 (worst in its row)" and "its envelope (dashed, same colour)" in texts
    marks = [a.get_text() for a in axes[0].texts]
    assert "0.30 rad/s" in marks


def test_shaping_panel_inset_and_bound_labels_apart():
    import npqft.plot as nplot
    from npqft.bounds import compute_bounds
    from npqft.specs import QFTSpecs
    from npqft.templates import templates_from_responses

    w = np.array([1.0, 2.0])
    p = np.array([1 / (1j * w + 1), 1.02 / (1j * w + 1)])  # a template 0.17 dB tall
    ts = templates_from_responses(w, p, nominal=0)
    bs = compute_bounds(ts, QFTSpecs(gamma=1.2))
    fig, ax = nplot.new_figure()
    nplot.plot_shaping_panel(bs[0], ts[0], [(2.0 * ts[0].nominal, "L", "k", "o")], ax)
    assert len(ax.child_axes) == 1  # the zoomed inset
    fig, ax = nplot.new_figure()
    nplot.plot_bounds(bs, ax, labels="ends", phase_range=(-540.0, 0.0))
    labels = [t.get_text() for t in ax.texts]
    assert sorted(labels) == ["1 rad/s", "2 rad/s"]  # one kind, its two ends
    ax.figure.canvas.draw()
    boxes = [t.get_window_extent() for t in ax.texts]
    assert not boxes[0].overlaps(boxes[1])


# ----------------------------------------------------------------------------------------
# §7.7 loop shaping with margin relaxation, side by side (ch07.shape_relaxed)
# ----------------------------------------------------------------------------------------


def _gain_only_problem():
    """L0 = -k against one stability bound (γ = 1.2): |L0| must stay below -5.26 dB at
    180° minus the margin, so with k >= 0.01 (-40 dB) margins above ~34.7 dB cannot be
    met and smaller ones can."""
    from npqft.bounds import stability
    from npqft.templates import Template, TemplateSet

    t = Template(1.0, [-1.0 + 0j], -1.0 + 0j)
    frame = (TemplateSet([t]), [stability(t, 1.2)])
    return frame, dict(maxiter=5, rng=0, gain_range=(0.01, 10.0))


@pytest.mark.parametrize(
    ("margins", "kept", "n_failed"), [([50.0, 40.0, 20.0, 10.0], 20.0, 2), ([50.0, 45.0], 45.0, 2)]
)
def test_shape_relaxed_keeps_what_the_sequential_loop_keeps(margins, kept, n_failed):
    from concurrent.futures import ThreadPoolExecutor

    from npqft.chapters import ch07

    frame, kw = _gain_only_problem()
    seq = ch07.shape_relaxed([], frame, frame, margins, **kw)
    assert seq.margin == kept and len(seq.failures) == n_failed
    assert [m for m, _ in seq.failures] == margins[:n_failed]
    assert seq.shaped.ok == (kept < 34.0)
    assert all("bounds not met" in msg for _, msg in seq.failures)
    # the direct design is shaped with the kept margin (here the same frame: the same design)
    assert seq.direct.gain == seq.shaped.gain
    with ThreadPoolExecutor(2) as pool:
        par = ch07.shape_relaxed([], frame, frame, margins, client=pool, **kw)
    assert par.margin == seq.margin and par.failures == seq.failures
    for a, b in ((par.shaped, seq.shaped), (par.direct, seq.direct)):
        assert a.gain == b.gain and a.ok == b.ok and a.message == b.message
    with pytest.raises(ValueError, match="at least one margin"):
        ch07.shape_relaxed([], frame, frame, [], **kw)


def test_side_job_here_runs_when_asked_and_on_an_executor():
    from concurrent.futures import ThreadPoolExecutor

    from npqft.chapters import ch07

    calls = []

    def f(a, b=0):
        calls.append((a, b))
        return a + b

    job = ch07.side_job(None, f, 2, b=3)
    assert calls == []  # without a cluster: run here, when the result is asked for
    assert job.result() == 5 and calls == [(2, 3)]
    with ThreadPoolExecutor(1) as pool:
        assert ch07.side_job(pool, f, 4, b=1).result() == 5
    assert ch07.start_cluster(0) == (None, None)
    ch07.stop_cluster(None, None)  # nothing to close


def test_monte_carlo_started_early_gives_the_section_s_numbers(tmp_path):
    from npqft.chapters import ch07

    p = SimpleNamespace(mc_parameter_sets=2, mc_workers=0, mc_chunk_size=3, mc_spread=0.2,
                        mc_delay_range=[0.1, 0.2], seed=0, dt=0.01, fast=True)  # fmt: skip
    t = np.arange(300) * 0.01
    design = {
        "G": control.tf([10.0, 10.0], [1.0, 0.0]), "F": control.tf([1.0], [0.2, 1.0]),
        "reference": np.vstack([a * (t >= 0.1) for a in (2.0, 3.0, 4.0, 5.0)]),
        "tracking_upper": control.tf([1], [0.05, 1]), "tracking_lower": control.tf([1], [3.0, 1]),
    }  # fmt: skip
    job = ch07.start_monte_carlo(p, design)
    early = ch07.monte_carlo_section(p, None, tmp_path, started=job)
    here = ch07.monte_carlo_section(p, design, tmp_path)
    assert early[0] == here[0] and early[2] == here[2]
    assert early[0]["runs"] == 8 and early[0]["executor"] == "serial"
    for fig in (*early[1].values(), *here[1].values()):
        matplotlib.pyplot.close(fig)
