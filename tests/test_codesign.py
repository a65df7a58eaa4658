"""npqft.codesign: the physical floor of the envelope excursion and the joint G, F design."""

import control
import numpy as np
import pytest

from npqft import bounds as qbounds
from npqft import specs, templates, verify
from npqft.codesign import BodeForm, CoDesign, codesign, envelope_floor
from npqft.lti import freqresp
from npqft.plants import driveline
from npqft.signals import driver_demands

DT = 0.01
ZETA, WN = 0.9, 2 * 0.9 / 1.4  # T_L of §7.5 (Eq. 7.12)
TL = control.tf([WN**2], [1.0, 2 * ZETA * WN, WN**2])
TU = control.tf([1.0], [0.3, 1.0])


def _step_refs(levels, n=1500, k_up=100, k_down=800):
    w = driveline.steady_state(None, np.asarray(levels, float))[:, 6]
    r = np.zeros((len(levels), n))
    r[:, k_up:k_down] = w[:, None]
    return r, w


def test_floor_step_up_is_the_lower_model_over_the_delay():
    # plain steps: the output cannot leave 0 before t_up + tau_d, so the floor is the step
    # response of T_L at tau_d times the step (the analytic second-order step response)
    r, w = _step_refs([60.0, 140.0])
    fl = envelope_floor(None, r, DT, TU, TL, step_up_time=1.0, step_down_time=8.0,
                        hold_torque=[60.0, 140.0])  # fmt: skip
    tau = driveline.DrivelineParams().tau_d
    wd = WN * np.sqrt(1 - ZETA**2)
    s_l = 1 - np.exp(-ZETA * WN * tau) * (
        np.cos(wd * tau) + ZETA / np.sqrt(1 - ZETA**2) * np.sin(wd * tau)
    )
    np.testing.assert_allclose(fl.excursion[:, 0], w * s_l, rtol=0.02)
    assert fl.ok and fl.worst == pytest.approx(fl.excursion.max())


def test_floor_grows_with_the_delay_and_vanishes_without_delay_and_backlash():
    r, _ = _step_refs([150.0])
    kw = dict(step_up_time=1.0, step_down_time=8.0, hold_torque=[150.0])
    p = driveline.DrivelineParams()
    base = envelope_floor(p, r, DT, TU, TL, **kw)
    longer = envelope_floor(p.replace(tau_d=0.3), r, DT, TU, TL, **kw)
    none = envelope_floor(p.replace(tau_d=0.0), r, DT, TU, TL, **kw)
    assert longer.excursion[0, 0] > base.excursion[0, 0] > 0
    assert longer.excursion[0, 1] >= base.excursion[0, 1]
    assert none.excursion[0, 0] == 0.0


def test_no_design_beats_the_floor():
    # the floor is a lower bound: every record of a closed-loop run (thesis G, F) is at
    # least as far outside its envelope as the floor says, on the side the floor measures
    from npqft.chapters import thesis

    d = driver_demands([50.0, 150.0], [0.5912, 1.2], [2.6667], dt=DT, n_samples=1500,
                       t_step_up=1.0, t_step_down=8.0)  # fmt: skip
    w = driveline.steady_state(None, d.level)[:, 6]
    ref = w[:, None] * d.torque / d.level[:, None]
    fl = envelope_floor(None, ref, DT, TU, TL, step_up_time=1.0, step_down_time=8.0,
                        hold_torque=d.level)  # fmt: skip
    v = verify.verify_tracking(None, thesis.tf(thesis.EQ_7_21_G), ref, DT, TU, TL,
                               prefilter=thesis.tf(thesis.EQ_7_28_F))  # fmt: skip
    win = verify.window_excursions(v.response, v.envelope,
                                   [("up", 1.0, 8.0, 1.0), ("down", 8.0, None, 8.0)])[0]  # fmt: skip
    assert np.all(win >= fl.excursion - 1e-9)


def test_floor_validates_its_arguments():
    r, _ = _step_refs([100.0])
    with pytest.raises(ValueError, match="step_up_time"):
        envelope_floor(None, r, DT, TU, TL, step_up_time=9.0, step_down_time=8.0,
                       hold_torque=100.0)  # fmt: skip
    with pytest.raises(ValueError, match="names"):
        envelope_floor(None, r, DT, TU, TL, step_up_time=1.0, step_down_time=8.0,
                       hold_torque=100.0, names=["a", "b"])  # fmt: skip


def test_bode_form_round_trip_with_a_complex_pair():
    g = control.tf([3.0, 6.0], np.polymul([1.0, 0.0], [1.0, 2.0, 25.0]))
    form = BodeForm.of(g)
    h = form.build(form.vector())
    w = np.geomspace(0.1, 100, 30)
    np.testing.assert_allclose(freqresp(h, w), freqresp(g, w), rtol=1e-10)
    lo, hi = form.box(0.5)
    assert np.all(lo <= form.vector()) and np.all(form.vector() <= hi)
    f = BodeForm.of(control.tf([0.5, 1.0], [2.0, 1.0]), fixed_gain=True)
    assert f.size() == 2 and float(f.build(f.vector()).dcgain()) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="right half-plane"):
        BodeForm.of(control.tf([1.0, -1.0], [1.0, 1.0]))
    with pytest.raises(TypeError, match="continuous"):
        BodeForm.of(np.ones(3))


@pytest.fixture(scope="module")
def small_problem():
    """Templates of the linearised driveline at three torques (with the delay), §7.5 specs."""
    W = np.array([0.5, 1.0, 2.0, 4.0])
    delay = control.tf(*control.pade(0.15, 4))
    plants = [control.tf(control.ss2tf(driveline.linearise(None, T))) for T in (50, 100, 150)]
    resp = np.array([freqresp(p, W) * np.exp(-0.15j * W) for p in plants])
    tpls = templates.templates_from_responses(W, resp, nominal=1)
    q = specs.QFTSpecs(gamma=1.17, tracking_upper=TU, tracking_lower=TL, freqs=W)
    bset = qbounds.compute_bounds(tpls, q)
    G0 = control.tf([0.2641, 16.24, 23.42], [0.004822, 0.1397, 1.0, 0.0])  # ch07's G
    return dict(tpls=tpls, specs=q, bounds=bset, G0=G0, plant_tf=plants[1] * delay)


def test_codesign_keeps_the_bounds_and_does_not_get_worse(small_problem):
    sp = small_problem
    r, _ = _step_refs([150.0], n=900, k_up=50, k_down=450)
    F0 = control.tf([0.19, 1.0], [0.56, 1.0])
    v0 = verify.verify_tracking(None, sp["G0"], r, DT, TU, TL, prefilter=F0)
    res = codesign(None, sp["G0"], F0, r, DT, sp["specs"], templates=sp["tpls"],
                   bounds=sp["bounds"], nominal_tf=sp["plant_tf"], maxiter=0, polish_maxfev=6,
                   penalty=100.0)  # fmt: skip
    assert isinstance(res, CoDesign)
    assert res.worst <= v0.worst + 1e-12
    assert res.evaluations >= 1 and res.history.size == res.evaluations
    assert res.ok == (res.bounds_ok and res.worst <= res.target)
    assert isinstance(res.message, str) and res.message
    s = res.summary()
    assert set(s["G"]) == {"num", "den"} and s["min_prefilter_margin_db"] is not None


@pytest.mark.slow
def test_time_domain_design_verified_on_every_driver_input(tmp_path):
    # the joint design is verified on all 525 inputs (not only its tuning subset): the
    # summary's worst excursion is the worst of a fresh verification of its G and F
    from npqft.chapters import _ch11_time as td

    summary, timings, figs, md = td.time_domain_design({"fast": False}, tmp_path)
    assert summary["n_inputs"] == 525
    G = control.tf(summary["G"]["num"], summary["G"]["den"])
    F = control.tf(summary["F"]["num"], summary["F"]["den"])
    d = driver_demands(np.linspace(50, 150, 21), np.linspace(0.5912, 1.2, 5),
                       np.linspace(2.6667, 3.3832, 5), dt=DT, n_samples=4096, t_step_up=1.0,
                       t_step_down=21.0)  # fmt: skip
    w = driveline.steady_state(None, d.level)[:, 6]
    ref = w[:, None] * d.torque / d.level[:, None]
    q, _ = td._specs()
    v = verify.verify_tracking(None, G, ref, DT, q.tracking_upper, q.tracking_lower, prefilter=F)
    assert v.worst == pytest.approx(summary["worst_excursion"], rel=1e-6)
    assert v.worst >= summary["physical_floor"]
    joint = summary["designs"][-1]
    assert joint["min_bound_margin_db"] >= 0
    assert joint["worst_excursion"] <= min(e["worst_excursion"] for e in summary["designs"][:2])
    assert set(figs) == {"td_responses", "td_search"} and "physical floor" in md
    assert "seconds" in timings["joint G, F design"]
