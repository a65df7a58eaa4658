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
    # every design is verified on all 525 inputs (not only a tuning subset): the summary's
    # worst excursions are those of fresh verifications of its G and F, and of the
    # model-following design rebuilt from its summary (G, generator blend, peak torque)
    from npqft.chapters import _ch11_time as td
    from npqft.codesign import model_following, reference_generator

    summary, timings, figs, md = td.time_domain_design({"fast": False}, tmp_path)
    assert summary["n_inputs"] == 525
    d = driver_demands(np.linspace(50, 150, 21), np.linspace(0.5912, 1.2, 5),
                       np.linspace(2.6667, 3.3832, 5), dt=DT, n_samples=4096, t_step_up=1.0,
                       t_step_down=21.0)  # fmt: skip
    w = driveline.steady_state(None, d.level)[:, 6]
    ref = w[:, None] * d.torque / d.level[:, None]
    q, _ = td._specs()
    tu, tl = q.tracking_upper, q.tracking_lower
    joint = summary["designs"][2]
    G = control.tf(joint["G"]["num"], joint["G"]["den"])
    F = control.tf(joint["F"]["num"], joint["F"]["den"])
    v = verify.verify_tracking(None, G, ref, DT, tu, tl, prefilter=F)
    assert v.worst == pytest.approx(joint["worst_excursion"], rel=1e-6)
    gen = summary["generator"]
    mf = model_following(
        control.tf(summary["G"]["num"], summary["G"]["den"]),
        reference_generator(None, DT, tu, tl, blend=gen["blend"], peak_torque=gen["peak_torque"]),
    )
    np.testing.assert_allclose(mf.generator.gain, gen["internal_gain"], rtol=1e-9)
    v = verify.verify_tracking(None, mf.controller, ref, DT, tu, tl, simulate=mf.simulate)
    assert v.worst == pytest.approx(summary["worst_excursion"], rel=1e-6)
    np.testing.assert_allclose(v.response, mf.generate(ref).output, atol=1e-7)  # y = y_m
    jf = summary["joint_floor"]
    assert summary["meets_floor"] == (
        summary["worst_excursion"] <= summary["physical_floor"] + jf["meets_tolerance"]
    )
    # the joint floor is never above the design on its own inputs (after the step down)
    for r in jf["records"]:
        assert jf["per_record"][r] <= jf["design_excursion"][r] + 1e-6
    assert summary["physical_floor"] == pytest.approx(max(jf["per_record"].values()))
    assert len(jf["records"]) >= 4 and summary["full_braking_floor"] > 0
    assert summary["worst_excursion"] < min(e["worst_excursion"] for e in summary["designs"][:3])
    assert all(e["min_bound_margin_db"] >= 0 for e in summary["designs"][1:])
    assert set(figs) == {"td_responses", "td_search", "td_joint_floor"} and "joint floor" in md
    assert set(timings["verification"]) == {e["design"] for e in summary["designs"]}


# ------------------------------------------------------------ model-following design


def test_floor_counts_every_excursion_of_the_braking_run():
    # a plain step down: the upper border is the analytic T_L step response (Eq. 7.12,
    # 2nd order, ζ = 0.9: it overshoots, so the border dips below 0); the floor is the
    # largest excursion of an independently simulated full-braking run above it, at any
    # time after the step, and at least the excursion until the run first comes back
    r, w = _step_refs([150.0], n=2000, k_up=100, k_down=800)
    fl = envelope_floor(None, r, DT, TU, TL, step_up_time=1.0, step_down_time=8.0,
                        hold_torque=[150.0])  # fmt: skip
    m = 2000 - 800 + 1
    u = np.full((1, m), -1e4)
    u[0, 0] = 150.0
    y = driveline.simulate(None, u, DT, initial_state=150.0).wheel_speed[0, 1:]
    wd = WN * np.sqrt(1 - ZETA**2)

    def s_l(t):
        return 1 - np.exp(-ZETA * WN * t) * (np.cos(wd * t) + ZETA / np.sqrt(1 - ZETA**2)
                                             * np.sin(wd * t))  # fmt: skip

    def s_u(t):
        return 1 - np.exp(-t / 0.3)

    t = np.arange(m - 1) * DT  # after the step down; the step up was 7 s earlier
    # the step up bounds above with the faster model, the step down with the slower one
    upper = w[0] * (np.maximum(s_l(t + 7.0), s_u(t + 7.0)) - np.minimum(s_l(t), s_u(t)))
    exact = np.max(y - upper)
    assert fl.excursion[0, 1] == pytest.approx(exact, rel=1e-3, abs=1e-6)
    assert fl.excursion[0, 1] >= fl.first_excursion[0, 1]
    assert fl.summary()["step_down_first"] == pytest.approx(fl.first_excursion[:, 1].max())


def test_the_delay_part_of_the_floor_holds_for_any_demand_and_braking_can_be_beaten():
    # inside the delay nothing a controller does reaches the wheels: random demands give
    # the held speed exactly; beyond it full braking is not the slowest descent on this
    # model (pumping the Eq. 4.12 restriction brakes harder), which is why the floor is an
    # estimate there (the docstring says so)
    rng = np.random.default_rng(1)
    m, nd = 600, 15
    u = np.empty((12, m))
    u[:, 0] = 150.0
    blocks = rng.uniform(-300.0, 250.0, size=(12, m // 20 + 1))
    blocks[rng.random(blocks.shape) < 0.4] = -1e4
    u[:, 1:] = np.repeat(blocks, 20, axis=1)[:, : m - 1]
    brake = np.full((1, m), -1e4)
    brake[0, 0] = 150.0
    y = driveline.simulate(None, u, DT, initial_state=150.0).wheel_speed
    yb = driveline.simulate(None, brake, DT, initial_state=150.0).wheel_speed[0]
    w0 = driveline.steady_state(None, 150.0)[6]
    np.testing.assert_allclose(y[:, : nd + 1], w0, rtol=1e-9)
    assert np.min(y - yb) < -0.01  # some demand is below the braking run somewhere


@pytest.fixture(scope="module")
def follow_setup():
    from npqft.codesign import model_following, reference_generator

    d = driver_demands([60.0, 140.0], [0.5912, 1.2], [3.3832], dt=DT, n_samples=1500,
                       t_step_up=1.0, t_step_down=8.0)  # fmt: skip
    w = driveline.steady_state(None, d.level)[:, 6]
    ref = w[:, None] * d.torque / d.level[:, None]
    gen = reference_generator(None, DT, TU, TL, peak_torque=220.0)
    G = control.tf([0.2641, 16.24, 23.42], [0.004822, 0.1397, 1.0, 0.0])
    return dict(ref=ref, gen=gen, mf=model_following(G, gen))


def test_model_following_on_the_nominal_plant_is_the_generator_output(follow_setup):
    # u = u_ff + G (y_m - y): on the nominal plant the error stays 0, so the closed loop's
    # wheel speed is the generator's y_m to the integrator's tolerance, and it equals an
    # open-loop run of the delayed nominal model driven by u_ff
    s = follow_setup
    g = s["mf"].generate(s["ref"])
    res = s["mf"].simulate(None, s["mf"].controller, s["ref"], DT)
    np.testing.assert_allclose(res.output, g.output, atol=1e-8)
    ol = driveline.simulate(None, g.feedforward, DT).wheel_speed
    np.testing.assert_allclose(ol, g.output, atol=1e-8)
    np.testing.assert_array_equal(res.reference, s["ref"])  # the envelope's reference


def test_generator_obeys_the_torque_limits_and_brakes_through_the_restriction(follow_setup):
    s = follow_setup
    g = s["gen"].run(s["ref"])
    assert g.feedforward.max() <= 220.0 + 1e-12 and g.feedforward.min() >= -1e4
    assert g.engine_torque.max() <= 220.0 + 1e-9
    # after the step down the generator brakes: the demand is cut by Eq. 4.12 to -T_f
    k = int(8.0 / DT)
    assert g.feedforward[:, k:].min() < -100 and g.engine_torque[:, k:].min() > -200


def test_generator_target_is_the_blended_model_one_delay_ahead():
    # a unit step at sample 50 and first-order T_U, T_L: z_k = s_θ((k - 50 + n_d) dt) after
    # the step, with the step's own sample extrapolated over the delay
    from npqft.codesign import reference_generator

    tu, tl = control.tf([1.0], [0.3, 1.0]), control.tf([1.0], [1.0, 1.0])
    gen = reference_generator(None, DT, tu, tl, blend=0.25)
    r = np.r_[np.zeros(50), np.ones(150)][None, :]
    z = gen.target(r)[0]
    nd = gen.delay_samples
    t = (np.arange(200) - 50 + nd) * DT
    s = 0.75 * (1 - np.exp(-t)) + 0.25 * (1 - np.exp(-t / 0.3))
    np.testing.assert_allclose(z[51:], s[51:], rtol=1e-9)
    np.testing.assert_allclose(z[:50], 0.0, atol=1e-12)  # causal: nothing before the step


def test_generator_and_design_validate_their_arguments():
    from npqft.codesign import model_following, reference_generator

    with pytest.raises(ValueError, match="blend"):
        reference_generator(None, DT, TU, TL, blend=1.5)
    with pytest.raises(ValueError, match="brake_torque"):
        reference_generator(None, DT, TU, TL, brake_torque=5.0)
    with pytest.raises(TypeError, match="tracking_upper"):
        reference_generator(None, DT, None, TL)
    gen = reference_generator(None, DT, TU, TL)
    with pytest.raises(TypeError, match="controller"):
        model_following(np.ones(3), gen)
    mf = model_following(control.tf([1.0], [1.0, 0.0]), gen)
    with pytest.raises(ValueError, match="prefilter"):
        mf.simulate(None, mf.controller, np.zeros((1, 10)), DT, prefilter=TU)
    with pytest.raises(ValueError, match="dt"):
        mf.simulate(None, mf.controller, np.zeros((1, 10)), 0.02)


def _first_order_delay(tp, delay_samples):
    """y' = (u(t - delay) - y) / tp with a zero-order hold: ``sim(u, hold) -> y``."""
    a = np.exp(-DT / tp)

    def sim(u, hold):
        ud = np.concatenate([np.full((u.shape[0], delay_samples), hold), u], axis=1)
        y = np.empty_like(u)
        y[:, 0] = hold
        for k in range(1, u.shape[1]):
            y[:, k] = a * y[:, k - 1] + (1 - a) * ud[:, k - 1]
        return y

    return sim


def test_joint_floor_on_a_fast_first_order_plant_is_the_delay_closed_form():
    # the output cannot move during the delay while the upper border T_U{r} falls as
    # exp(-t/b): the floor is 1 - exp(-tau/b); the fast plant then keeps inside both borders
    from npqft.codesign import joint_floor

    b, tau = 0.5, 0.12
    r = np.r_[np.ones(100), np.zeros(250)][None, :]
    tu, tl = control.tf([1.0], [b, 1.0]), control.tf([1.0], [0.25, 1.0])
    jf = joint_floor(None, r, DT, tu, tl, step_time=1.0, hold_torque=1.0, grid=(0.1, 0.05),
                     simulate=_first_order_delay(0.04, 12), peak_torque=2.0,
                     brake_torque=-1.0)  # fmt: skip
    assert jf.worst == pytest.approx(1 - np.exp(-tau / b), abs=2e-3)
    assert jf.side[0] == "above" and jf.time_after[0] == pytest.approx(tau, abs=DT)
    # full braking would undershoot the lower border by far more
    assert jf.start_excursion["full braking"][0] > 5 * jf.worst


def test_joint_floor_matches_a_brute_force_grid_of_three_pieces():
    # a slow plant: braking hard enough to follow the upper border undershoots the lower
    # one, the optimum balances both; three pieces of 0.2 s brute-forced on a 41-level grid
    from npqft.codesign import joint_floor
    from npqft.specs import tracking_envelope

    r = np.r_[np.ones(20), np.zeros(60)][None, :]
    tu, tl = control.tf([1.0], [0.15, 1.0]), control.tf([1.0], [0.1, 1.0])
    sim = _first_order_delay(0.5, 5)
    jf = joint_floor(None, r, DT, tu, tl, step_time=0.2, hold_torque=1.0, grid=0.2,
                     simulate=sim, peak_torque=1.0, brake_torque=-1.0,
                     starts={"zero": np.zeros((1, 60))})  # fmt: skip
    levels = np.linspace(-1.0, 1.0, 41)
    v = np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), -1).reshape(-1, 3)
    u = np.c_[np.ones(len(v)), np.repeat(v, 20, axis=1)]
    y = sim(u, 1.0)[:, 1:]
    env = tracking_envelope(r, DT, tu, tl, initial=1.0)
    d = np.maximum(y - env.upper[0, 20:], env.lower[0, 20:] - y).max(axis=1)
    brute = float(d.min())
    assert jf.ok
    assert jf.worst <= brute + 1e-4  # the optimiser is at least as good as the grid
    assert jf.worst >= brute - 0.01  # and the 0.05-level grid is close to it
    # the slow plant is above the delay's own floor 1 - exp(-0.05/0.15), and the reported
    # demand reproduces the reported floor
    assert jf.worst > 1 - np.exp(-0.05 / 0.15) + 0.005
    yb = sim(np.c_[1.0, jf.demand], 1.0)[0, 1:]
    yd = np.maximum(yb - env.upper[0, 20:], env.lower[0, 20:] - yb)
    assert np.max(yd) == pytest.approx(jf.worst, abs=1e-12)


TL_NARROW = control.tf([1.0], [0.45, 1.0])  # with TU: a narrow band, the floor is positive


@pytest.fixture(scope="module")
def joint_setup(follow_setup):
    """The model-following design and the joint floor after the step down, 2 records."""
    from npqft.codesign import joint_floor

    s = follow_setup
    ref, mf = s["ref"][[0, 3], :1200], s["mf"]  # 60 and 140 N m; step down at 8 s, 4 s after
    g = mf.generate(ref)
    k = int(8.0 / DT)
    jf = joint_floor(None, ref, DT, TU, TL_NARROW, step_time=8.0, hold_torque=[60.0, 140.0],
                     grid=0.4, maxiter=30, starts={"model-following": g.feedforward[:, k:]})  # fmt: skip
    return dict(s, ref=ref, jf=jf, g=g, k=k)


def test_joint_floor_is_below_every_start_and_reproduced_by_the_driveline(joint_setup):
    from npqft.specs import tracking_envelope

    s = joint_setup
    jf, ref, k = s["jf"], s["ref"], s["k"]
    assert np.all(jf.excursion > 0.1)  # the narrow band: no demand stays inside
    for name, e in jf.start_excursion.items():
        assert np.all(jf.excursion <= e + 1e-9), name
    # the optimal demand, re-simulated independently (driveline.simulate, the numpy
    # integrator, from the steady state), gives the reported excursion
    env = tracking_envelope(ref, DT, TU, TL_NARROW, initial=ref[:, 0])
    for i, hold in enumerate((60.0, 140.0)):
        x0 = driveline.steady_state(None, hold)[None, :]
        u = np.r_[hold, jf.demand[i]][None, :]
        y = driveline.simulate(None, u, DT, initial_state=x0).wheel_speed[0, 1:]
        e = np.maximum(y - env.upper[i, k:], env.lower[i, k:] - y).max()
        assert e == pytest.approx(jf.excursion[i], abs=1e-6)
    assert jf.demand.min() >= -400.0 and jf.demand.max() <= 250.0
    assert set(jf.table().columns) >= {"record", "side", "converged"}
    assert jf.summary()["joint_floor"] == pytest.approx(jf.worst)


def test_joint_floor_is_never_above_the_design(joint_setup):
    # the model-following design's own excursion after the step down, on the nominal plant
    s = joint_setup
    v = verify.verify_tracking(None, s["mf"].controller, s["ref"], DT, TU, TL_NARROW,
                               simulate=s["mf"].simulate, progress=False)  # fmt: skip
    out = np.maximum(v.response - v.envelope.upper, v.envelope.lower - v.response)
    design = out[:, s["k"] :].max(axis=1)
    assert np.all(s["jf"].excursion <= design + 1e-6)


def test_joint_floor_validates_its_arguments():
    from npqft.codesign import joint_floor

    r = np.r_[np.ones(50), np.zeros(50)][None, :]
    with pytest.raises(ValueError, match="step_time"):
        joint_floor(None, r, DT, TU, TL, step_time=2.0, hold_torque=1.0)
    with pytest.raises(ValueError, match="grid"):
        joint_floor(None, r, DT, TU, TL, step_time=0.5, hold_torque=1.0, grid=-0.1)
    with pytest.raises(ValueError, match="brake_torque"):
        joint_floor(None, r, DT, TU, TL, step_time=0.5, hold_torque=1.0, brake_torque=300.0)
    with pytest.raises(TypeError, match="simulate"):
        joint_floor(None, r, DT, TU, TL, step_time=0.5, hold_torque=1.0, simulate=3)
    with pytest.raises(ValueError, match="starts"):
        joint_floor(None, r, DT, TU, TL, step_time=0.5, hold_torque=1.0,
                    starts={"x": np.zeros((1, 3))})  # fmt: skip
