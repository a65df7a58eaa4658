"""Tests of npqft.plants.driveline (Chapter 4 model) against independent computations."""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from npqft.plants import driveline as dl
from npqft.plants.driveline import (
    DrivelineParams,
    backlash_torque,
    clutch_angle,
    clutch_energy,
    clutch_torque,
    linearise,
    series_stiffness,
    simulate,
    simulate_closed_loop,
    steady_state,
    stored_energy,
    torque_restriction,
)
from npqft.plants.driveline import _kernel as dl_kernel

P = DrivelineParams()
DT = 0.01

# ----------------------------------------------------------------------------------------
# An independent right-hand side, typed from the thesis equations (4.1)-(4.12) with the
# Table 7.1 numbers written out, for the solve_ivp reference.
# ----------------------------------------------------------------------------------------
T71 = dict(
    A=3.0, b_e=0.05, b_t=0.8, b_eq=5.6, b_co=0.1, c_cl=10.0, c_bl=1.0, c_s=0.0, C_d=0.4,
    J_e=0.3, J_t=0.01, J_co=0.01, J_v=140.0, k1=10.0, k2=527.12, k3=1e10, k_bl=1e4,
    k_s=1e4, r_w=0.304, t_r=13.873, a1=0.0087, a2=0.0175, abl=0.0646, rho=1.2,
)  # fmt: skip


#: Critical damping of the clutch stop: 2 sqrt(k_cl3 J_e J_t / (J_e + J_t)) [N m s/rad].
STOP_CRITICAL = 2 * np.sqrt(T71["k3"] * T71["J_e"] * T71["J_t"] / (T71["J_e"] + T71["J_t"]))


def _clutch_ref(x: float, v: float = 0.0, c_stop: float = 0.0) -> float:
    """Clutch spring torque; on the stop, max(k3 pen + c_stop v, 0) (a stop only pushes)."""
    q = T71
    a, s = abs(x), np.sign(x)
    if a <= q["a1"]:
        return q["k1"] * x
    if a <= q["a2"]:
        return s * (q["k1"] * q["a1"] + q["k2"] * (a - q["a1"]))
    stop = max(q["k3"] * (a - q["a2"]) + c_stop * s * v, 0.0)
    return s * (q["k1"] * q["a1"] + q["k2"] * (q["a2"] - q["a1"]) + stop)


def _rhs_ref(t, x, demand, c_stop=0.0):
    q = T71
    th_cl, th_bl, th_s, we, wt, wco, ww = x
    t_cl = q["c_cl"] * (we - wt) + _clutch_ref(th_cl, we - wt, c_stop)
    rate = wt / q["t_r"] - wco
    if abs(th_bl) > q["abl"]:
        t_ts = q["k_bl"] * (th_bl - np.sign(th_bl) * q["abl"]) + q["c_bl"] * rate
    else:
        t_ts = 0.0
    t_w = q["c_s"] * (wco - ww) + q["k_s"] * th_s
    t_l = 0.5 * q["C_d"] * q["rho"] * q["A"] * q["r_w"] ** 3 * ww * abs(ww)
    t_e = max(demand, -max(t_cl + q["b_e"] * we, 0.0))
    return [
        we - wt,
        rate,
        wco - ww,
        (t_e - t_cl - q["b_e"] * we) / q["J_e"],
        (t_cl - t_ts / q["t_r"] - q["b_t"] * wt) / q["J_t"],
        (t_ts - t_w - q["b_co"] * wco) / q["J_co"],
        (t_w - t_l - q["b_eq"] * ww) / q["J_v"],
    ]


def reference_solution(
    torque: np.ndarray,
    dt: float,
    delay: int = 15,
    stop_damping_ratio: float = 0.0,
    x0: np.ndarray | None = None,
) -> np.ndarray:
    """Radau (rtol 1e-7) over each interval where the delayed, held demand is constant.

    The demand is delayed by ``delay`` samples (zero before t = 0) and held over each
    sample interval, exactly as ``simulate`` applies it; the restriction (Eq. 4.12) is
    evaluated continuously from the current clutch torque and engine speed.

    ``stop_damping_ratio``: damping ratio of an extra damper that acts only on the clutch
    stop, in units of :data:`STOP_CRITICAL`. 0 is the model as printed; there the stop
    (k_cl3 = 1e10 N m/rad with only c_cl = 10 N m s/rad across it) has a damping ratio of
    5.1e-4, an impact restitution of 0.998, and Radau, which resolves the 1e6 rad/s stop
    mode, finds the clutch rattling on the stop after each hard impact: in the 150 ->
    -20 N m tip-out, an impact at 2.098 s with relative speed 2.16 rad/s is followed by
    >1000 bounces of ~1e-8 rad over >10 ms. While the restriction acts, T_e = -T_f
    follows the clutch torque, so the rattle (T_f spikes clipped at -u) shifts the engine
    torque, and the wheel speed moves by 0.14 % of its range (0.35 % in a 100 -> -50 N m
    tip-out); with the restriction off, or in tip-ins, the rattle changes nothing
    (< 0.001 %). A bounce of 1e-8 rad on an idealised rigid stop is not physics the
    thesis models, and its restitution is not a thesis parameter. The fixed-step L-stable
    ``simulate`` (step ~1e4 stop periods) treats the stop as rigid and inelastic, and the
    accuracy tests compare with a reference that has a critically damped stop
    (``stop_damping_ratio=1``), i.e. the same model with an inelastic stop. That
    reference is insensitive to the choice: ratios 0.5 and 2 move the tip-out's wheel
    speed by < 0.005 % of its range, and rtol 1e-10 by < 1e-4 %.
    """
    n = torque.size
    d = np.concatenate([np.zeros(delay), torque])[:n]
    x = np.zeros(7) if x0 is None else np.asarray(x0, dtype=float)
    c_stop = stop_damping_ratio * STOP_CRITICAL
    out = np.zeros((n, 7))
    k = 0
    while k < n - 1:
        j = k
        while j + 1 < n - 1 and d[j + 1] == d[k]:
            j += 1
        te = np.arange(k, j + 2) * dt
        sol = solve_ivp(
            _rhs_ref, (te[0], te[-1]), x, method="Radau", t_eval=te, args=(d[k], c_stop),
            rtol=1e-7, atol=1e-10,
        )  # fmt: skip
        out[k : j + 2] = sol.y.T
        x = sol.y[:, -1]
        k = j + 1
    return out


# ----------------------------------------------------------------------------------------
# Parameters
# ----------------------------------------------------------------------------------------


def test_defaults_are_table_7_1():
    for name, value in [
        ("A", 3.0), ("b_e", 0.05), ("b_t", 0.8), ("b_eq", 5.6), ("b_co", 0.1),
        ("c_cl", 10.0), ("c_bl", 1.0), ("c_s", 0.0), ("C_d", 0.4), ("J_e", 0.3),
        ("J_t", 0.01), ("J_co", 0.01), ("J_v", 140.0), ("J_w", 1.2), ("k_cl", 527.12),
        ("k_cl1", 10.0), ("k_cl2", 527.12), ("k_cl3", 1e10), ("k_bl", 1e4), ("k_s", 1e4),
        ("m_v", 1200.0), ("m_w", 68.0), ("r_w", 0.304), ("t_r", 13.873),
        ("alpha_cl1", 0.0087), ("alpha_cl2", 0.0175), ("alpha_bl", 0.0646),
        ("rho", 1.2), ("tau_d", 0.15),
    ]:  # fmt: skip
        assert getattr(P, name) == value, name
    table = dl.parameter_table()
    assert table.loc["J_v", "unit"] == "kg m^2" and table.loc["k_s", "value"] == 1e4


def test_inertia_readings():
    assert P.J_eq == pytest.approx(1.2 + 1268 * 0.304**2)  # Eq. (4.10) as printed
    assert P.J_eq == pytest.approx(118.38, abs=0.01)
    assert P.J_eq_four_wheels == pytest.approx(140.84, abs=0.01)  # reproduces J_v = 140


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("k_s", -1.0, r"DrivelineParams\.k_s .*must be finite and > 0, got -1\.0"),
        ("J_v", 0.0, r"DrivelineParams\.J_v .*> 0, got 0\.0"),
        ("b_e", -0.1, r"DrivelineParams\.b_e .*>= 0, got -0\.1"),
        ("tau_d", float("nan"), r"DrivelineParams\.tau_d .*finite"),
        ("alpha_cl1", 0.02, r"alpha_cl1 must be < alpha_cl2"),
        ("k_cl2", 5.0, r"graded, k_cl1 <= k_cl2 <= k_cl3"),
    ],
)
def test_params_reject_nonphysical(field, value, match):
    with pytest.raises(ValueError, match=match):
        DrivelineParams(**{field: value})


def test_params_reject_non_numbers():
    with pytest.raises(TypeError, match=r"DrivelineParams\.r_w must be a number"):
        DrivelineParams(r_w="big")


# ----------------------------------------------------------------------------------------
# Characteristic curves
# ----------------------------------------------------------------------------------------


def test_clutch_curve_continuous_and_graded():
    eps = 1e-13
    for a, k_right in ((P.alpha_cl1, 527.12), (P.alpha_cl2, 1e10)):
        left, at, right = clutch_torque([a - eps, a, a + eps])
        assert abs(at - left) < 1e-9 and abs(right - at) <= 1.01 * k_right * eps
    assert clutch_torque(P.alpha_cl1) == pytest.approx(10 * 0.0087)
    assert clutch_torque(P.alpha_cl2) == pytest.approx(10 * 0.0087 + 527.12 * 0.0088)
    x = np.array([0.004, 0.012, 0.02])
    h = 1e-7
    slopes = (clutch_torque(x + h) - clutch_torque(x - h)) / (2 * h)
    np.testing.assert_allclose(slopes, [10, 527.12, 1e10], rtol=1e-5)


@given(st.floats(-0.05, 0.05, allow_nan=False))
def test_clutch_odd_and_invertible(x):
    assert clutch_torque(-x) == -clutch_torque(x)
    assert clutch_angle(clutch_torque(x)) == pytest.approx(x, abs=1e-12)


def test_clutch_energy_is_integral_of_torque():
    x = np.concatenate([np.linspace(0, 0.0087, 2001), np.linspace(0.0087, 0.0175, 2001)[1:],
                        np.linspace(0.0175, 0.0176, 2001)[1:]])  # fmt: skip
    integral = np.concatenate(
        [[0], np.cumsum(np.diff(x) * 0.5 * (clutch_torque(x[1:]) + clutch_torque(x[:-1])))]
    )
    np.testing.assert_allclose(clutch_energy(x), integral, rtol=1e-6, atol=1e-12)


def test_backlash_dead_zone():
    inside = np.linspace(-P.alpha_bl, P.alpha_bl, 101)
    assert np.all(backlash_torque(inside, rate=5.0) == 0.0)
    assert backlash_torque(0.0746, 0.0) == pytest.approx(1e4 * 0.01)
    assert backlash_torque(-0.0746, 2.0) == pytest.approx(-1e4 * 0.01 + 2.0)


def test_series_stiffness_readings():
    assert series_stiffness(10, 527.12) == pytest.approx(9.8138, abs=1e-4)  # Eq. (4.15)
    assert series_stiffness(527.12, 1e10) == pytest.approx(527.12, abs=1e-4)  # Table 7.1 K_cl


def test_restriction_function():
    out = torque_restriction([50.0, -5.0, -50.0, -50.0], [20.0, 20.0, 20.0, -3.0], 100.0)
    out0 = torque_restriction(-50.0, -8.0, 100.0)  # T_f = -8 + 5 < 0: limit is 0
    np.testing.assert_allclose(out, [50.0, -5.0, -25.0, -2.0])  # T_f = -3 + 0.05*100
    assert out0 == 0.0


# ----------------------------------------------------------------------------------------
# Physics of the simulation
# ----------------------------------------------------------------------------------------


def test_steady_state_under_constant_torque():
    torque = 100.0
    res = simulate(None, np.full(2000, torque), DT, progress=False)
    # analytic: t_r T = [(b_e + b_t) t_r^2 + b_co + b_eq] w + 0.5 C_d rho A r_w^3 w^2
    b = (0.05 + 0.8) * 13.873**2 + 0.1 + 5.6
    kd = 0.5 * 0.4 * 1.2 * 3.0 * 0.304**3
    w = (-b + np.sqrt(b * b + 4 * kd * 13.873 * torque)) / (2 * kd)
    assert res.wheel_speed[0, -1] == pytest.approx(w, rel=1e-6)
    assert res.engine_speed[0, -1] == pytest.approx(13.873 * w, rel=1e-6)
    assert res.shaft_torque[0, -1] == pytest.approx(5.6 * w + kd * w * w, rel=1e-5)
    assert res.clutch_torque[0, -1] == pytest.approx(torque - 0.05 * 13.873 * w, rel=1e-6)
    np.testing.assert_allclose(res.final_state[0], steady_state(None, torque), rtol=1e-5)


def test_energy_decreases_with_zero_input():
    x0 = np.array([[0.018, 0.09, 0.004, 60.0, 50.0, 2.0, 3.0], [-0.01, -0.1, -0.01, 0, 20, 0, 5]])
    res = simulate(None, np.zeros((2, 600)), DT, initial_state=x0, progress=False)
    # independent energy bookkeeping (kinetic + springs), clutch spring by quadrature
    s = res.states
    kin = 0.5 * (
        0.3 * s[..., 3] ** 2 + 0.01 * s[..., 4] ** 2 + 0.01 * s[..., 5] ** 2 + 140 * s[..., 6] ** 2
    )
    gap = np.maximum(np.abs(s[..., 1]) - 0.0646, 0)
    e = kin + clutch_energy(s[..., 0]) + 0.5e4 * gap**2 + 0.5e4 * s[..., 2] ** 2
    np.testing.assert_allclose(e, stored_energy(None, s), rtol=1e-12)
    assert np.all(np.diff(e, axis=1) <= 1e-9 * e[:, :1])
    assert np.all(e[:, -1] < 0.2 * e[:, 0])


def test_no_torque_through_open_backlash():
    torque = np.zeros(300)
    torque[10:] = 50.0
    res = simulate(None, torque, DT, progress=False)
    open_ = np.abs(res.backlash_angle[0]) <= P.alpha_bl
    assert open_[:26].all() and not open_.all()
    assert np.all(res.transmission_torque[0][open_] == 0.0)
    first_contact = int(np.argmin(open_))
    # the wheels cannot move before the gap closes (they start at rest, no load torque)
    assert np.all(res.wheel_speed[0, :first_contact] == 0.0)
    # meanwhile engine + transmission spin up as one free body: J = J_e + J_t, b = b_e + b_t
    k = first_contact - 1
    t_free = (k - 25) * DT  # demand reaches the engine at sample 10 + 15
    free = 50.0 / 0.85 * (1 - np.exp(-0.85 / 0.31 * t_free))
    assert res.engine_speed[0, k] == pytest.approx(free, rel=0.03)


def test_torque_delay_and_restriction_only_when_needed():
    n = 600
    torque = np.zeros(n)
    torque[10:] = 120.0
    torque[300:] = -1000.0  # far below what engine friction can absorb
    res = simulate(None, torque, DT, progress=False)
    delayed = np.concatenate([np.zeros(15), torque])[:n]
    pos = delayed >= 0
    # positive demands pass unchanged, 15 samples (0.15 s) late
    np.testing.assert_array_equal(res.engine_torque[0][pos], delayed[pos])
    assert res.meta["delay_samples"] == 15
    # the negative demand is limited to -max(T_cl + b_e w_e, 0), never below
    neg = ~pos
    limit = -np.maximum(res.clutch_torque[0] + 0.05 * res.engine_speed[0], 0.0)
    np.testing.assert_allclose(res.engine_torque[0][neg], limit[neg])
    assert np.all(res.engine_torque[0][neg] > -1000.0)
    off = simulate(None, torque, DT, torque_restriction=False, progress=False)
    np.testing.assert_array_equal(off.engine_torque[0], delayed)


def test_linear_and_nonlinear_agree_for_small_perturbation():
    t0, dtq, n = 100.0, 2.0, 400
    torque = np.full(n, t0)
    torque[20:] += dtq
    res = simulate(None, torque, DT, initial_state=t0, progress=False)
    w0 = steady_state(None, t0)[6]
    assert np.all(np.abs(res.backlash_angle) > P.alpha_bl)  # backlash stays closed
    sys = linearise(None, t0, clutch="tangent")
    ad, bd, cd, dd, _ = cont2discrete((sys.A, sys.B, sys.C, sys.D), DT, method="zoh")
    u = np.concatenate([np.zeros(15), torque - t0])[:n]
    x = np.zeros(7)
    y = np.empty(n)
    for k in range(n):
        y[k] = (cd @ x)[0]
        x = ad @ x + bd[:, 0] * u[k]
    dev = res.wheel_speed[0] - w0
    assert np.max(np.abs(dev - y)) < 0.01 * np.max(np.abs(y))
    # thesis linearisation (Eq. 4.13-4.15): DC gain from the steady-state balance
    b = (0.05 + 0.8) * 13.873**2 + 0.1 + 5.6 + 2 * P.drag_coefficient * w0
    assert float(linearise(None, t0).dcgain()) == pytest.approx(13.873 / b, rel=1e-9)


def _wheel_error(torque: np.ndarray, ref: np.ndarray, substeps: int = 1) -> float:
    """Max wheel-speed error of ``simulate`` against ``ref``, as a fraction of its range."""
    res = simulate(None, torque, DT, substeps=substeps, progress=False)
    return float(np.max(np.abs(res.wheel_speed[0] - ref[:, 6])) / np.ptp(ref[:, 6]))


def test_accuracy_against_radau_light_tipin():
    """Wheel speed within 0.1 % of its range (reference: inelastic stop, see above)."""
    torque = np.zeros(200)
    torque[10:] = 50.0
    ref = reference_solution(torque, DT, stop_damping_ratio=1.0)
    assert _wheel_error(torque, ref) < 1e-3
    assert _wheel_error(torque, ref, substeps=4) < 0.2 * _wheel_error(torque, ref)  # 2nd order


def test_accuracy_against_radau_tipout_with_restriction():
    """150 -> -20 N m tip-out, where the negative torque restriction (Eq. 4.12) acts.

    Reference with an inelastic (critically damped) clutch stop, see
    :func:`reference_solution` for why; against the model as printed the difference is
    the rattle on the stop (0.14 %, ``test_stop_rattle_matters_only_under_restriction``).
    With substeps the error must shrink (measured: 0.048 %, 0.009 %, 0.006 % at substeps
    1, 2, 4): a restriction branch frozen over a step in which the clutch hits its stop
    let the impulsive stop torque into the engine torque unbounded by the demand, an
    error that did not shrink with the step (0.069 %, 0.016 %, 0.104 %).
    """
    torque = np.zeros(300)
    torque[5:] = 150.0
    torque[150:] = -20.0
    ref = reference_solution(torque, DT, stop_damping_ratio=1.0)
    res = simulate(None, torque, DT, progress=False)
    delayed = np.concatenate([np.zeros(15), torque])[:300]
    assert np.sum(res.engine_torque[0] > delayed + 1.0) > 20  # the restriction acts
    assert _wheel_error(torque, ref) < 1e-3
    for substeps in (2, 4):
        assert _wheel_error(torque, ref, substeps) < 3e-4, substeps


def test_restriction_at_clutch_stop_corner():
    """A step where Newton cycles between (stop off, restricted) and (stop on, not
    restricted) around the corner of the two kinks, while the solution is (stop on,
    restricted); found in the Chapter 7 benchmark set. The stage fallback resolves it."""
    x0 = np.array([0.014482250236095536, -0.08309478152483366, -0.018494950268387225,
                   26.02249676975967, 25.6548743110311, 1.7018191908625957,
                   1.5542917866700867])  # fmt: skip
    torque = np.full(40, -24.664098573186212)
    res = simulate(None, torque, DT, initial_state=x0, progress=False)
    assert res.meta["corner_resolves"] >= 1
    ref = reference_solution(torque, DT, delay=0, stop_damping_ratio=1.0, x0=x0)
    for i, name in ((3, "engine_speed"), (6, "wheel_speed")):
        err = np.max(np.abs(getattr(res, name)[0] - ref[:, i]))
        assert err < 1e-3 * np.ptp(ref[:, i]), name


@pytest.mark.slow  # ~40 s; `make test-slow` (pytest -m slow) runs it
def test_accuracy_against_radau_heavy_tipin_and_tipout():
    """Against the model as printed (elastic stop): no restriction acts here."""
    torque = np.zeros(300)
    torque[5:] = 150.0
    torque[150:] = 40.0
    assert _wheel_error(torque, reference_solution(torque, DT)) < 1e-3


@pytest.mark.slow  # ~90 s; `make test-slow` (pytest -m slow) runs it
def test_stop_rattle_matters_only_under_restriction():
    """Evidence for the reference of the accuracy tests (see reference_solution)."""
    tipin = np.zeros(200)
    tipin[10:] = 50.0
    elastic, inelastic = (reference_solution(tipin, DT, stop_damping_ratio=z) for z in (0, 1))
    assert np.max(np.abs(elastic[:, 6] - inelastic[:, 6])) < 1e-5 * np.ptp(elastic[:, 6])
    tipout = np.zeros(300)
    tipout[5:] = 100.0
    tipout[120:] = -50.0
    elastic, inelastic = (reference_solution(tipout, DT, stop_damping_ratio=z) for z in (0, 1))
    assert np.max(np.abs(elastic[:, 6] - inelastic[:, 6])) > 2e-3 * np.ptp(elastic[:, 6])
    assert _wheel_error(tipout, inelastic) < 1e-3


# ----------------------------------------------------------------------------------------
# Closed loop
# ----------------------------------------------------------------------------------------

PI = control.tf([10.0, 10.0], [1.0, 0.0])  # a PI controller, N m per rad/s


def test_closed_loop_tracks_with_integral_action():
    n = 2000
    r = np.full(n, 5.0)
    res = simulate_closed_loop(None, PI, r, DT, prefilter=control.tf([1], [0.2, 1]), progress=False)
    assert res.reference.shape == res.wheel_speed.shape == res.torque_demand.shape == (1, n)
    assert res.wheel_speed[0, -1] == pytest.approx(5.0, abs=1e-3)
    # steady torque is the one that holds 5 rad/s (independent balance)
    b = (0.05 + 0.8) * 13.873**2 + 0.1 + 5.6
    t_ss = (b * 5.0 + P.drag_coefficient * 25.0) / 13.873
    assert res.torque_demand[0, -1] == pytest.approx(t_ss, rel=1e-3)


def test_closed_loop_operating_point_and_output_disturbance():
    n = 2000
    t0 = 100.0
    w0 = steady_state(None, t0)[6]
    r = np.full((2, n), w0)
    d = np.zeros((2, n))
    d[1, 200:] = 1.0
    res = simulate_closed_loop(
        None, PI, r, DT, output_disturbance=d, operating_point=t0, progress=False
    )
    # undisturbed record stays exactly at the operating point with u = T0
    np.testing.assert_allclose(res.torque_demand[0], t0, atol=1e-6)
    np.testing.assert_allclose(res.wheel_speed[0], w0, atol=1e-6)
    # the disturbed one: measured output returns to the reference (integral action)
    assert res.output[1, -1] == pytest.approx(w0, abs=1e-3)
    assert res.wheel_speed[1, -1] == pytest.approx(w0 - 1.0, abs=1e-3)


# ----------------------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------------------


def test_simulate_validation_messages():
    with pytest.raises(ValueError, match=r"torque must be finite, found 1 non-finite"):
        simulate(None, [0.0, np.nan, 1.0], DT)
    with pytest.raises(ValueError, match=r"torque must be 2-D \(records x samples\)"):
        simulate(None, np.zeros((2, 3, 4)), DT)
    with pytest.raises(ValueError, match=r"at least 2 samples"):
        simulate(None, [1.0], DT)
    with pytest.raises(ValueError, match=r"dt must be a finite number > 0, got -0\.01"):
        simulate(None, np.zeros(5), -0.01)
    with pytest.raises(ValueError, match=r"dt must be a finite number > 0, got nan"):
        simulate(None, np.zeros(5), float("nan"))
    with pytest.raises(ValueError, match=r"substeps must be an integer >= 1"):
        simulate(None, np.zeros(5), DT, substeps=0)
    with pytest.raises(ValueError, match=r"initial_state must have shape \(2, 7\)"):
        simulate(None, np.zeros((2, 5)), DT, initial_state=np.zeros((3, 7)))
    with pytest.raises(ValueError, match=r"initial_state must be None, a torque"):
        simulate(None, np.zeros(5), DT, initial_state=np.zeros(4))
    with pytest.raises(TypeError, match=r"params must be a DrivelineParams"):
        simulate({"J_v": 1}, np.zeros(5), DT)


def test_closed_loop_validation_messages():
    r = np.zeros(10)
    with pytest.raises(TypeError, match=r"controller must be a control.TransferFunction"):
        simulate_closed_loop(None, 3.0, r, DT)
    with pytest.raises(ValueError, match=r"controller must be proper"):
        simulate_closed_loop(None, control.tf([1, 0, 0], [1, 1]), r, DT)
    with pytest.raises(ValueError, match=r"output_disturbance must have shape \(1, 10\)"):
        simulate_closed_loop(None, PI, r, DT, output_disturbance=np.zeros(7))
    with pytest.raises(ValueError, match=r"reference must be finite"):
        simulate_closed_loop(None, PI, [0.0, np.inf], DT)
    with pytest.raises(ValueError, match=r"operating_point must be a finite torque"):
        simulate_closed_loop(None, PI, r, DT, operating_point=float("nan"))


def test_linearise_validation():
    with pytest.raises(ValueError, match=r"clutch must be 'thesis' or 'tangent', got 'x'"):
        linearise(None, 0.0, clutch="x")


@settings(max_examples=10, deadline=None)
@given(st.floats(20.0, 200.0))
def test_steady_state_is_equilibrium(torque):
    """The steady state is a fixed point of the simulation (independent of the solver)."""
    res = simulate(None, np.full(20, torque), DT, initial_state=torque, progress=False)
    np.testing.assert_allclose(res.final_state[0], steady_state(None, torque), rtol=1e-7, atol=1e-9)


# ----------------------------------------------------------------------------------------
# Shuffle mode and plots
# ----------------------------------------------------------------------------------------


@settings(max_examples=15, deadline=None)
@given(st.floats(5.0, 20.0), st.floats(0.03, 0.2), st.floats(-5.0, 5.0))
def test_log_decrement_recovers_damped_sinusoid(wn, zeta, trend):
    t = np.arange(0, 4, 0.01)
    wd = wn * np.sqrt(1 - zeta**2)
    y = 3 + trend * t + 20 * np.exp(-zeta * wn * t) * np.cos(wd * t + 0.3)
    w_est, z_est = dl.log_decrement(t, y)
    assert w_est == pytest.approx(wn, rel=1e-3)
    assert z_est == pytest.approx(zeta, rel=1e-2)


def test_log_decrement_validation():
    with pytest.raises(ValueError, match=r"y must have 10 samples like t, got 9"):
        dl.log_decrement(np.arange(10.0), np.zeros(9))
    with pytest.raises(ValueError, match=r"at least three extrema"):
        dl.log_decrement(np.arange(10.0), np.arange(10.0))


def test_shuffle_eigenvalues_match_two_mass_estimate():
    # rigid clutch, closed backlash: engine side J1 = (J_e + J_t) t_r^2 against J_v through
    # k_bl and k_s in series (J_co negligible) -> omega^2 = k (1/J1 + 1/J_v)
    j1 = (0.3 + 0.01) * 13.873**2
    k = 1e4 * 1e4 / 2e4
    wn, zeta = dl.shuffle_eigenvalues(linearise(None, 100.0, clutch="tangent"))
    assert wn == pytest.approx(np.sqrt(k * (1 / j1 + 1 / 140)), rel=0.02)
    assert 0 < zeta < 0.2


def test_plant_plots_take_values():
    import matplotlib.pyplot as plt

    from npqft import plot

    x = np.linspace(-0.03, 0.03, 301)
    fig, ax = plot.plot_characteristic(x, clutch_torque(x), breakpoints=(0.0087, 0.0175))
    assert len(ax.lines) >= 1
    res = simulate(None, np.r_[np.zeros(5), np.full(95, 80.0)], DT, progress=False)
    plot.plot_backlash_traverse(res.t, res.backlash_angle[0], res.transmission_torque[0], 0.0646)
    plot.plot_model_comparison(res.t, {"w [rad/s]": {"a": res.wheel_speed, "b": res.wheel_speed}})
    plot.plot_torque_restriction(res.t, res.torque_demand[0], res.engine_torque[0], -res.t)
    with pytest.raises(ValueError, match=r"torque must have 301 samples like t, got 3"):
        plot.plot_characteristic(x, [1, 2, 3])
    with pytest.raises(ValueError, match=r"panels must hold at least one panel"):
        plot.plot_model_comparison(res.t, {})
    plt.close("all")


# ----------------------------------------------------------------------------------------
# The batch integrator on problems with known solutions
# ----------------------------------------------------------------------------------------


def _linear_stepper(lam: np.ndarray, h: float):
    from npqft.plants._batch import ModeNewtonSDIRK2

    def evaluate(x, u):
        return lam * x, np.zeros(x.shape[0], dtype=np.intp), None

    return ModeNewtonSDIRK2(evaluate, np.diag(lam)[None], h, np.full(lam.size, 1e-14))


def test_sdirk2_is_second_order():
    lam = np.array([-1.0, -3.0])
    errors = []
    for n in (20, 40, 80):
        st_ = _linear_stepper(lam, 1.0 / n)
        x = np.ones((1, 2))
        for _ in range(n):
            x = st_.step(x, None)
        errors.append(np.max(np.abs(x[0] - np.exp(lam))))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(orders, 2.0, atol=0.1)


def test_sdirk2_is_l_stable():
    # a mode like the clutch stop (1e6 rad/s) is damped in one step, not left ringing
    st_ = _linear_stepper(np.array([-1e6, -1e9]), 0.01)
    x = st_.step(np.ones((1, 2)), None)
    assert np.all(np.abs(x) < 1e-3)


def test_speed_reference_scales_demand_to_steady_speed():
    from types import SimpleNamespace

    from npqft.plants.driveline import speed_reference

    torque = np.array([[0.0, 25.0, 50.0, 50.0], [0.0, 60.0, 120.0, 120.0]])
    d = SimpleNamespace(torque=torque, level=np.array([50.0, 120.0]))
    r = speed_reference(d)
    w = steady_state(P, np.array([50.0, 120.0]))[:, 6]
    assert np.allclose(r[:, -1], w) and np.allclose(r[:, 0], 0.0)
    assert np.allclose(r[:, 1], w / 2)  # the demand's shape is the reference's shape
    # the open-loop model held at each level reaches the same speed (independent path)
    sim = simulate(P, np.full((2, 3000), [[50.0], [120.0]]), DT, progress=False)
    assert np.allclose(sim.wheel_speed[:, -1], r[:, -1], rtol=2e-3)
    with pytest.raises(ValueError, match="nonzero"):
        speed_reference(SimpleNamespace(torque=torque, level=np.array([0.0, 1.0])))
    with pytest.raises(ValueError, match=r"level \(records,\)"):
        speed_reference(SimpleNamespace(torque=torque, level=np.array([1.0])))


# ----------------------------------------------------------------------------------------
# Compiled engine (numba) against the numpy reference
# ----------------------------------------------------------------------------------------


def _launch_references(records: int, n: int) -> np.ndarray:
    """Tip-in / tip-out speed demands (negative torque demands: restriction acts)."""
    t = np.arange(n) * DT
    up = np.linspace(5.0, 15.0, records)[:, None]
    r = up * (1.0 - np.exp(-np.maximum(t - 0.2, 0.0) / 0.3))
    down = t >= 0.5 * n * DT
    return np.where(down, r * np.exp(-np.maximum(t - 0.5 * n * DT, 0.0) / 0.2), r)


@pytest.mark.skipif(not dl_kernel.HAVE_NUMBA, reason="numba not installed")
@pytest.mark.parametrize("prefilter", [None, control.tf([1], [0.2, 1])])
def test_closed_loop_numba_matches_numpy(prefilter):
    """Same method, record by record: agreement to the Newton tolerance (wheel speed
    1e-7 rad/s on a range of ~15 rad/s; the torques to 1e-5 N m)."""
    r = _launch_references(6, 600)
    g = control.tf([15.01, 17.05, 305.7, 257.1], [0.1667, 1.051, 3.656, 20.1, -0.01156])
    kw = dict(prefilter=prefilter, progress=False, operating_point=None)
    a = simulate_closed_loop(None, g, r, DT, engine="numba", **kw)
    b = simulate_closed_loop(None, g, r, DT, engine="numpy", **kw)
    assert a.meta["engine"] == "numba" and b.meta["engine"] == "numpy"
    assert np.any(b.torque_demand < 0) and np.any(b.engine_torque > b.torque_demand)
    np.testing.assert_allclose(a.wheel_speed, b.wheel_speed, atol=1e-7, rtol=0)
    np.testing.assert_allclose(a.states, b.states, atol=1e-6, rtol=0)
    for name in ("torque_demand", "engine_torque", "shaft_torque", "transmission_torque",
                 "drag_torque", "output"):  # fmt: skip
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), atol=1e-5, rtol=0)
    np.testing.assert_allclose(a.final_state, b.final_state, atol=1e-6, rtol=0)
    # the clutch torque carries k_cl3 = 1e10 times round-off of the stop angle
    np.testing.assert_allclose(a.clutch_torque, b.clutch_torque, atol=1e-3, rtol=0)


@pytest.mark.skipif(not dl_kernel.HAVE_NUMBA, reason="numba not installed")
def test_closed_loop_numba_chunking_independent_and_operating_point():
    """Record by record: a record's result does not depend on its batch (bit for bit)."""
    r = _launch_references(5, 300) + 10.0
    d = np.zeros_like(r)
    d[:, 100:] = 0.5
    kw = dict(progress=False, operating_point=80.0, input_disturbance=d, engine="numba")
    whole = simulate_closed_loop(None, PI, r, DT, **kw)
    parts = [simulate_closed_loop(None, PI, r[i : i + 2], DT, **{**kw, "input_disturbance": d[i : i + 2]})
             for i in (0, 2, 4)]  # fmt: skip
    np.testing.assert_array_equal(whole.wheel_speed, np.vstack([p.wheel_speed for p in parts]))
    ref = simulate_closed_loop(None, PI, r, DT, **{**kw, "engine": "numpy"})
    np.testing.assert_allclose(whole.wheel_speed, ref.wheel_speed, atol=1e-7, rtol=0)


def test_closed_loop_engine_validation():
    with pytest.raises(ValueError, match=r"engine must be one of \('auto', 'numpy', 'numba'\)"):
        simulate_closed_loop(None, PI, np.zeros(10), DT, engine="fortran")


@pytest.mark.skipif(not dl_kernel.HAVE_NUMBA, reason="numba not installed")
def test_closed_loop_numba_one_compiled_signature():
    """Read-only (broadcast) and Fortran-ordered inputs reuse the one compiled kernel."""
    r = np.broadcast_to(np.linspace(0.0, 5.0, 50), (2, 50))
    d = np.asfortranarray(np.zeros((2, 50)))
    simulate_closed_loop(None, PI, r, DT, output_disturbance=d, progress=False, engine="numba")
    simulate_closed_loop(None, PI, np.ones(50), DT, prefilter=control.tf([1], [0.2, 1]),
                         operating_point=50.0, progress=False, engine="numba")  # fmt: skip
    assert len(dl_kernel._kernel.signatures) == 1


def test_closed_loop_threads_do_not_change_the_result():
    # records are independent: blocks of records on two threads give the same numbers,
    # bit for bit, as one thread (and the iteration counters add up the same)
    pytest.importorskip("numba")
    G = control.tf([15.01, 17.05, 305.7, 257.1], [0.1667, 1.051, 3.656, 20.1, -0.01156])
    rng = np.random.default_rng(3)
    ref = np.cumsum(rng.normal(0, 0.02, (40, 200)), axis=1)
    one = dl.simulate_closed_loop(None, G, ref, 0.01, engine="numba", threads=1)
    two = dl.simulate_closed_loop(None, G, ref, 0.01, engine="numba", threads=2)
    np.testing.assert_array_equal(one.wheel_speed, two.wheel_speed)
    np.testing.assert_array_equal(one.torque_demand, two.torque_demand)
    with pytest.raises(ValueError, match="threads must be an integer >= 1"):
        dl.simulate_closed_loop(None, G, ref, 0.01, engine="numba", threads=0)
