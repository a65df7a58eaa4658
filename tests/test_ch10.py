"""Chapter 10 helpers: invfreqz, the discrete loop, the enclosing circle, specs, metrics."""

from __future__ import annotations

import itertools

import control
import numpy as np
import pytest

from npqft import chapters, fit, lti, templates
from npqft.chapters import ch10

OMEGA = np.array(ch10.SECTION_10_3_2.value)
DT = 1e-3


def test_invfreqz_recovers_a_third_order_discrete_system_from_8_points():
    # a G(z) like Eq. 10.7 (integrator-like pole, a slow pole, one near z = 0), all stable
    poles, zeros, k = [0.995, 0.75, -0.04], [0.98, 0.93, -0.05], 14.8
    b, a = k * np.poly(zeros), np.poly(poles)
    h = lti.freqresp(control.tf(b, a, DT), OMEGA)
    b_fit, a_fit = fit.invfreqz(h, OMEGA * DT, 3, 3)
    np.testing.assert_allclose(a_fit, a, rtol=0, atol=1e-6)
    np.testing.assert_allclose(b_fit, b, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(np.sort(np.roots(a_fit)), np.sort(poles), atol=1e-6)


def test_discrete_loop_agrees_with_the_continuous_loop_at_the_design_frequencies():
    # a shaped controller of the notebook's structure (integrator, 2 zeros, 2 poles)
    G = control.tf(
        1500.0 * np.poly([-12.0, -60.0]), np.polymul([1.0, 0.0], np.poly([-250.0, -800.0]))
    )
    P0 = lti.freqresp(control.tf([80.0], [0.02, 1.0, 1.0]), OMEGA)  # any nominal: L0 = G P0
    G_z, err = ch10.discretise(G, OMEGA, DT)
    assert G_z.isdtime(strict=True) and G_z.dt == DT
    L_c = lti.freqresp(G, OMEGA) * P0
    L_d = lti.freqresp(G_z, OMEGA) * P0  # G(z) at z = e^{jωT}
    # tolerance: 1 % in |L| and 0.6 deg in phase at each of the 8 design frequencies
    rel = np.abs(L_d / L_c - 1.0)
    assert rel.max() < 0.01
    assert np.degrees(np.abs(np.angle(L_d / L_c))).max() < 0.6
    np.testing.assert_allclose(err, rel, atol=1e-12)
    assert np.all(np.abs(G_z.poles()) <= 1.0 + 1e-9)  # stable=True: no pole outside


def _brute_force_circle(pts):
    """Smallest of all circles through 2 (diameter) or 3 points that contain every point."""
    best = np.inf, None
    for i, j in itertools.combinations(range(pts.size), 2):
        c = 0.5 * (pts[i] + pts[j])
        r = abs(pts[i] - c)
        if np.all(np.abs(pts - c) <= r * (1 + 1e-12) + 1e-15) and r < best[0]:
            best = r, c
    for i, j, k in itertools.combinations(range(pts.size), 3):
        a, b, c = pts[i], pts[j], pts[k]
        d = 2 * (
            a.real * (b.imag - c.imag) + b.real * (c.imag - a.imag) + c.real * (a.imag - b.imag)
        )
        if abs(d) < 1e-14:
            continue
        ux = (abs(a) ** 2 * (b.imag - c.imag) + abs(b) ** 2 * (c.imag - a.imag)
              + abs(c) ** 2 * (a.imag - b.imag)) / d  # fmt: skip
        uy = (abs(a) ** 2 * (c.real - b.real) + abs(b) ** 2 * (a.real - c.real)
              + abs(c) ** 2 * (b.real - a.real)) / d  # fmt: skip
        centre = ux + 1j * uy
        r = abs(a - centre)
        if np.all(np.abs(pts - centre) <= r * (1 + 1e-12) + 1e-15) and r < best[0]:
            best = r, centre
    return best[1], best[0]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_minimum_enclosing_circle_agrees_with_brute_force(seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=14) + 1j * rng.normal(size=14) * (0.3 + seed)  # 14 records
    centre, radius = templates.min_enclosing_circle(pts)
    c_bf, r_bf = _brute_force_circle(pts)
    assert radius == pytest.approx(r_bf, rel=1e-9)
    assert abs(centre - c_bf) < 1e-9 * (1 + abs(c_bf))
    assert np.all(np.abs(pts - centre) <= radius * (1 + 1e-9))


def test_templates_use_the_circle_centre_as_nominal():
    from npqft.ident import FRFSet

    rng = np.random.default_rng(5)
    resp = (rng.normal(size=(14, 3)) + 1j * rng.normal(size=(14, 3))) * 0.2 + (2 - 1j)
    tpls = templates.templates_from_frfset(FRFSet(np.array([1.0, 6.0, 12.0]), resp), "circle")
    for k, t in enumerate(tpls):
        c_bf, _ = _brute_force_circle(resp[:, k])
        assert abs(t.nominal - c_bf) < 1e-9


def test_spec_table_matches_the_derived_table():
    table = ch10.spec_table(OMEGA)
    assert table["max |diff| to facts table [dB]"].max() < 1e-4
    # by hand at 1 rad/s: |T_RU| = 1931 / |1930 + 80j|, L_D = 20 log10(1/|T_D| - 1)
    tu = 20 * np.log10(1931 / abs(1930 + 80j))
    td = abs(-1 + 30j) / abs(980 + 60j)
    assert table["|T_RU| [dB]"].iloc[0] == pytest.approx(tu, abs=1e-12)
    assert table["L_D [dB]"].iloc[0] == pytest.approx(20 * np.log10(1 / td - 1), abs=1e-9)


def test_design_bounds_floor_and_tracking_range():
    from npqft.ident import FRFSet

    P = control.tf([80.0], [0.02, 1.0, 1.0])
    rng = np.random.default_rng(1)
    resp = lti.freqresp(P, OMEGA)[None, :] * (1 + 0.05 * rng.normal(size=(6, OMEGA.size)))
    tpls = templates.templates_from_frfset(FRFSet(OMEGA, resp), "circle")
    shaping, full = ch10.design_bounds(tpls, ch10.qft_specs(1.3, OMEGA), tracking_from=6.0)
    assert "tracking" not in shaping[0] and "tracking" in shaping[1] and "tracking" in full[0]
    assert full[0]["output_disturbance"] is not shaping[0]["output_disturbance"]


def test_thesis_controllers():
    c = ch10.thesis_controllers(DT)
    assert max(abs(c["G printed"].poles())) == pytest.approx(1.00048, abs=1e-5)
    den = np.asarray(c["G integrator"].den[0][0])
    assert den.sum() == pytest.approx(0.0, abs=1e-12)  # integrator on z = 1
    assert float(c["F"].dcgain()) == pytest.approx(1.001, abs=1e-3)  # facts: DC gain 1.001
    # Eq. 10.8 is the Tustin transform of 1/(0.05506 s + 1) at 1 ms
    tustin = control.sample_system(control.tf([1.0], [0.05506, 1.0]), DT, "tustin")
    np.testing.assert_allclose(np.squeeze(tustin.den), [1.0, -0.982], atol=1e-4)


def test_step_metrics_against_analytic_responses():
    t = np.linspace(0, 10, 100001)
    m = ch10.step_metrics(t, 2.0 + 3.0 * (1 - np.exp(-t)), 2.0, 5.0)
    assert m["rise_s"] == pytest.approx(np.log(9), abs=1e-3)
    assert m["settling_s"] == pytest.approx(np.log(50), abs=1e-3)
    zeta, wn = 0.5, 4.0
    y = control.step_response(control.tf([wn**2], [1, 2 * zeta * wn, wn**2]), t).y[0, 0]
    m = ch10.step_metrics(t, 1.0 - y, 1.0, 0.0)  # a closing step
    assert m["overshoot_percent"] == pytest.approx(
        100 * np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), rel=1e-3
    )
    assert np.isnan(ch10.step_metrics(t[:10], np.zeros(10), 0.0, 1.0)["settling_s"])


def test_schema_defaults_and_checks():
    p = chapters.check("ch10", ch10.SCHEMA.defaults())
    assert p.freqs == list(ch10.SECTION_10_3_2.value) and p.dt == 0.001
    assert p.prbs_levels[2] == ch10.SECTION_10_3_1.value["records"]
    with pytest.raises(chapters.ParameterError, match="prbs_low"):
        chapters.check("ch10", {**ch10.SCHEMA.defaults(), "prbs_low": 3.0})
    with pytest.raises(chapters.ParameterError, match="freqs"):
        chapters.check("ch10", {**ch10.SCHEMA.defaults(), "freqs": [1.0, 5000.0]})


def test_user_records_are_read_detrended_and_segmented(tmp_path):
    import pandas as pd

    t = np.arange(400) * DT
    frames = [
        pd.DataFrame({"t": t, "duty": np.sin(7 * t) + k, "sensor": 2 * t + k, "rec": f"r{k}"})
        for k in range(2)
    ]
    path = tmp_path / "throttle.csv"
    pd.concat(frames).to_csv(path, index=False)
    ns = {**ch10.SCHEMA.defaults(), "data_file": str(path), "time": "t", "record": "rec"}
    ns["segments"] = 2
    rec = ch10.load_user_records(chapters.check("ch10", ns))
    assert rec.u.shape == (4, 200) and len(rec.names) == 4
    np.testing.assert_allclose(rec.y[1], 2 * t[200:] + 0, atol=1e-12)
    u, y = ch10.prepare(rec.u, rec.y, "linear")
    np.testing.assert_allclose(y, 0.0, atol=1e-9)  # a pure ramp detrends to zero
    assert np.allclose(ch10.prepare(rec.u, rec.y, "mean")[0].mean(axis=1), 0.0)


def test_chapters_6_9_10_read_a_user_file_like_the_shared_loader(tmp_path, monkeypatch):
    """ch06, ch09 and ch10 read data_file through npqft.chapters.load_data: the same
    records, the same time-column handling, a relative path found in the project's data/."""
    import pandas as pd

    from npqft.chapters import ch06, ch09

    t = np.arange(600) * 0.02
    frames = [
        pd.DataFrame({"secs": t, "duty": np.sin(3 * t) + k, "rpm": 5 * t + k, "run": k})
        for k in range(3)
    ]
    path = tmp_path / "idle.csv"
    pd.concat(frames).to_csv(path, index=False)
    user = {"data_file": str(path), "input": "duty", "output": "rpm", "time": "secs"}
    ref = chapters.load_data({**user, "record": "run", "segments": 2, "detrend": None})
    ref_u, ref_y = ref.arrays()
    assert ref_u.shape == (6, 300)

    p10 = chapters.check("ch10", {**ch10.SCHEMA.defaults(), **user, "record": "run", "segments": 2})
    rec = ch10.load_user_records(p10)
    np.testing.assert_array_equal(rec.u, ref_u)
    np.testing.assert_array_equal(rec.y, ref_y)  # detrend is left to ch10.prepare
    assert rec.names == ref.names and rec.t[1] == pytest.approx(0.02)

    p09 = chapters.check("ch09", {**ch09.SCHEMA.defaults(), **user, "record": "run", "segments": 2})
    recs9 = ch09.load(p09)
    assert [r.name for r in recs9] == ref.names
    np.testing.assert_array_equal(np.stack([r.y[:300] for r in recs9]), ref_y)

    p06 = chapters.check("ch06", {**ch06.SCHEMA.defaults(), **user, "record": "run"})
    data = ch06.identification_data(p06)
    assert not data.simulated and data.u.shape == (3, 600) and data.dt == pytest.approx(0.02)
    # ch06 detrends as its parameters say (linear): a ramp output becomes zero
    np.testing.assert_allclose(data.y, 0.0, atol=1e-9)

    # a relative path is looked up in the project's data/ folder, from any directory
    monkeypatch.chdir(tmp_path)
    mat = {"data_file": "daisy/robot_arm_dat.mat", "input": 0, "output": 1, "time": None}
    rel = ch10.load_user_records(chapters.check("ch10", {**ch10.SCHEMA.defaults(), **mat}))
    assert rel.u.shape == (1, 1024)
    with pytest.raises(
        chapters.ParameterError, match="ch06: parameter data_file must be an existing file"
    ):
        ch06.identification_data(
            chapters.check("ch06", {**ch06.SCHEMA.defaults(), "data_file": "no/such.csv"})
        )


@pytest.mark.parametrize("name", ["ch06", "ch08", "ch09", "ch10", "design"])
def test_figure_tables_and_block_diagrams(name):
    """Each chapter's FIGURES rows are valid figure_table rows, and its diagrams draw."""
    import importlib

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from npqft import report

    mod = importlib.import_module(f"npqft.chapters.{name}")
    table = report.figure_table(mod.FIGURES)
    assert table.count("\n") == len(mod.FIGURES) + 1
    for fn in [n for n in mod.__all__ if n.endswith("_diagram")]:
        fig, ax = getattr(mod, fn)()
        assert ax.texts and fig.get_figwidth() <= 6.4 + 1e-9
        plt.close(fig)


def test_a_time_column_wins_over_the_default_dt(tmp_path):
    """ch06 and ch10 have a stand-in dt by default; a user's time column must not be
    overridden by it."""
    import pandas as pd

    from npqft.chapters import ch06

    t = np.arange(500) * 0.005
    pd.DataFrame({"secs": t, "u": np.sin(9 * t), "y": np.cos(9 * t)}).to_csv(
        tmp_path / "f.csv", index=False
    )
    user = {"data_file": str(tmp_path / "f.csv"), "input": "u", "output": "y", "time": "secs"}
    rec = ch10.load_user_records(chapters.check("ch10", {**ch10.SCHEMA.defaults(), **user}))
    assert rec.t[1] == pytest.approx(0.005)
    data = ch06.identification_data(chapters.check("ch06", {**ch06.SCHEMA.defaults(), **user}))
    assert data.dt == pytest.approx(0.005)
