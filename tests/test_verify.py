"""Tests of npqft.verify (nonlinear part) and the envelopes of npqft.specs.

Checked against hand-made signals with known violations, analytic step responses and
an independent linear simulation (scipy.signal.lsim), never against earlier output.
"""

from __future__ import annotations

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import signal

from npqft import specs, verify

DT = 0.01


def first_order(tau):
    return control.tf([1.0], [tau, 1.0])


# --------------------------------------------------------------------------- metric
def test_violation_known_spike_above_and_below():
    t = np.arange(200) * DT
    env = specs.Envelope(t, np.zeros((1, 200)), np.ones((1, 200)))
    y = np.full(200, 0.5)
    y[50] = 1.3  # 0.3 above at t = 0.5 s
    y[120] = -0.2  # 0.2 below at t = 1.2 s
    v = verify.envelope_violation(y, env)
    assert v.worst == pytest.approx(0.3)
    assert v.index[0] == 50
    assert v.worst_time == pytest.approx(0.5)
    assert v.side == ("above",)
    y[120] = -0.45
    v = verify.envelope_violation(y, env)
    assert v.worst == pytest.approx(0.45)
    assert v.worst_time == pytest.approx(1.2)
    assert v.side == ("below",)


def test_violation_inside_is_zero_with_margin():
    t = np.arange(100) * DT
    env = specs.Envelope(t, -np.ones((1, 100)), np.ones((1, 100)))
    y = 0.9 * np.sin(2 * np.pi * t)
    v = verify.envelope_violation(y, env)
    assert v.worst == 0.0
    assert v.ok
    assert v.side == ("inside",)
    assert v.margin[0] == pytest.approx(1 - np.max(np.abs(y)))


def test_violation_many_records_worst_and_table():
    n = 300
    t = np.arange(n) * DT
    env = specs.Envelope(t, np.zeros((1, n)), np.ones((1, n)))
    y = np.full((3, n), 0.5)
    y[1, 10] = 1.1
    y[2, 200] = 1.7
    v = verify.envelope_violation(y, env, names=["a", "b", "c"], kind="tracking")
    np.testing.assert_allclose(v.excursion, [0.0, 0.1, 0.7], atol=1e-12)
    assert v.worst_record == 2
    assert v.n_violating == 2
    s = v.summary()
    assert s["name"] == "c" and s["time_s"] == pytest.approx(2.0)
    tab = v.table()
    assert list(tab["name"]) == ["a", "b", "c"]
    assert tab.loc[1, "time_s"] == pytest.approx(0.1)
    assert set(tab["kind"]) == {"tracking"}


def test_violation_start_time_skips_initial_transient():
    t = np.arange(100) * DT
    env = specs.Envelope(t, np.zeros((1, 100)), np.ones((1, 100)))
    y = np.full(100, 0.5)
    y[5] = 3.0
    assert verify.envelope_violation(y, env).worst == pytest.approx(2.0)
    assert verify.envelope_violation(y, env, start_time=0.1).worst == 0.0
    y[80] = -1.0
    assert verify.envelope_violation(y, env, start_time=0.1).worst == pytest.approx(1.0)
    assert verify.envelope_violation(y, env, start_time=0.1, end_time=0.8).worst == 0.0
    v = verify.envelope_violation(y, env, end_time=0.81)
    assert v.worst == pytest.approx(2.0) and v.index[0] == 5
    with pytest.raises(ValueError, match="end_time .* must be later than start_time"):
        verify.envelope_violation(y, env, start_time=0.5, end_time=0.2)


@settings(max_examples=40, deadline=None)
@given(
    k=st.integers(0, 99),
    size=st.floats(0.01, 10.0),
    above=st.booleans(),
)
def test_violation_single_excursion_recovered(k, size, above):
    t = np.arange(100) * DT
    lo = np.sin(t)[None, :]
    hi = lo + 1.0
    y = lo[0] + 0.5
    y[k] = hi[0, k] + size if above else lo[0, k] - size
    v = verify.envelope_violation(y, specs.Envelope(t, lo, hi))
    assert v.worst == pytest.approx(size, rel=1e-9, abs=1e-12)
    assert v.index[0] == k
    assert v.side[0] == ("above" if above else "below")


def test_violation_bad_inputs():
    t = np.arange(10) * DT
    env = specs.Envelope(t, np.zeros((1, 10)), np.ones((1, 10)))
    with pytest.raises(ValueError, match="response must have 10 samples"):
        verify.envelope_violation(np.zeros(9), env)
    with pytest.raises(TypeError, match="envelope must be an Envelope"):
        verify.envelope_violation(np.zeros(10), (t, t))
    with pytest.raises(ValueError, match="names must have 1 entries"):
        verify.envelope_violation(np.zeros(10), env, names=["a", "b"])
    env2 = specs.Envelope(t, np.zeros((2, 10)), np.ones((2, 10)))
    with pytest.raises(ValueError, match="envelope has 2 records but response has 3"):
        verify.envelope_violation(np.zeros((3, 10)), env2)
    with pytest.raises(ValueError, match="no sample lies in"):
        verify.envelope_violation(np.zeros(10), env, start_time=5.0)
    with pytest.raises(ValueError, match="response must be finite"):
        verify.envelope_violation(np.r_[np.nan, np.zeros(9)], env)


# --------------------------------------------------------------------------- envelopes
def test_step_response_samples_first_order_analytic():
    s = specs.step_response_samples(first_order(0.5), 300, DT)
    t = np.arange(300) * DT
    np.testing.assert_allclose(s, 1 - np.exp(-t / 0.5), atol=1e-9)
    with pytest.raises(TypeError, match="sys must be a control.TransferFunction"):
        specs.step_response_samples([1, 2], 10, DT)


def test_tracking_envelope_single_step_is_scaled_step_responses():
    n, k0, r0, dr = 600, 100, 3.0, 2.5
    ref = np.full(n, r0)
    ref[k0:] += dr
    env = specs.tracking_envelope(ref, DT, first_order(0.5), first_order(2.0))
    tau = np.clip(np.arange(n) - k0, 0, None) * DT
    np.testing.assert_allclose(env.upper[0], r0 + dr * (1 - np.exp(-tau / 0.5)), atol=1e-8)
    np.testing.assert_allclose(env.lower[0], r0 + dr * (1 - np.exp(-tau / 2.0)), atol=1e-8)


def test_tracking_envelope_step_down_swaps_models():
    n, k0, r0, dr = 500, 50, 10.0, -4.0
    ref = np.full(n, r0)
    ref[k0:] += dr
    env = specs.tracking_envelope(ref, DT, first_order(0.5), first_order(2.0))
    tau = np.clip(np.arange(n) - k0, 0, None) * DT
    fast = r0 + dr * (1 - np.exp(-tau / 0.5))
    slow = r0 + dr * (1 - np.exp(-tau / 2.0))
    np.testing.assert_allclose(env.lower[0], fast, atol=1e-8)  # the fast fall bounds below
    np.testing.assert_allclose(env.upper[0], slow, atol=1e-8)
    assert np.all(env.lower <= env.upper + 1e-12)


def test_tracking_envelope_matches_lsim_for_rising_reference():
    # For a non-decreasing reference and s_U >= s_L, the envelope is exactly the linear
    # responses of T_U and T_L to the reference (independent computation by lsim).
    n = 800
    t = np.arange(n) * DT
    _, ref_shape = signal.step(signal.lti([9.0], [1.0, 6.0, 9.0]), T=t)  # ζ = 1, monotone
    ref = 5.0 * np.r_[0.0, ref_shape[:-1]]
    tu = control.tf([2.0], [1.0, 2.0])
    tl = control.tf([0.5], [1.0, 0.5])
    env = specs.tracking_envelope(ref, DT, tu, tl)
    _, yu, _ = signal.lsim(signal.lti([2.0], [1.0, 2.0]), ref, t, interp=False)
    _, yl, _ = signal.lsim(signal.lti([0.5], [1.0, 0.5]), ref, t, interp=False)
    np.testing.assert_allclose(env.upper[0], yu, atol=2e-3 * 5)
    np.testing.assert_allclose(env.lower[0], yl, atol=2e-3 * 5)


def test_tracking_envelope_thesis_models_overshoot():
    # Eq. 7.11: T_U gives a peak overshoot of about 0.17 (thesis: 0.17 at 1.36 s).
    tu = control.tf([21.0, 8.399], [2.128, 9.511, 21.87, 8.399])
    tl = control.tf([1.653], [1.0, 2.314, 1.653])
    ref = np.r_[0.0, np.ones(999)]
    env = specs.tracking_envelope(ref, DT, tu, tl)
    # independent: the continuous step response of T_U on a 50 us grid; the envelope is
    # sampled every DT (the ref steps at sample 1), so its peak is within max|y''| DT^2 / 2
    # of the continuous one (Taylor about the peak, where y' = 0, one step either way)
    t = np.linspace(0.0, 9.99, 199801)
    y = np.asarray(control.step_response(tu, T=t).outputs, dtype=float).ravel()
    ypp = float(np.abs(np.diff(y, 2)).max()) / (t[1] - t[0]) ** 2
    assert env.upper.max() == pytest.approx(y.max(), abs=0.5 * ypp * DT**2 + 1e-9)
    assert round(float(y.max()) - 1, 2) == 0.17  # the thesis prints 0.17 (two digits)
    # T_L (ζ = 0.9) overshoots by exp(-0.9π/sqrt(1-0.81)) = 0.15 %
    assert env.lower.max() == pytest.approx(1 + np.exp(-0.9 * np.pi / np.sqrt(0.19)), abs=2e-4)


def test_tracking_envelope_batch_and_initial():
    ref = np.zeros((2, 100))
    ref[0, 10:] = 1.0
    ref[1, 10:] = -1.0
    env = specs.tracking_envelope(ref, DT, first_order(0.1), first_order(1.0), initial=[5.0, 6.0])
    assert env.lower.shape == (2, 100)
    assert env.lower[0, 0] == 5.0 and env.upper[1, 0] == 6.0
    assert env.upper[0, -1] > env.lower[0, -1] > 5.0
    assert env.lower[1, -1] < env.upper[1, -1] < 6.0
    with pytest.raises(ValueError, match="dt must be"):
        specs.tracking_envelope(ref, 0.0, first_order(0.1), first_order(1.0))
    with pytest.raises(ValueError, match="reference must have at least 2 samples"):
        specs.tracking_envelope([1.0], DT, first_order(0.1), first_order(1.0))


def test_decay_shape_thesis_wording():
    t = np.array([0.0, 1.0, 3.99, 4.0, 8.0])
    np.testing.assert_array_equal(specs.decay_shape(t), [1, 1, 1, 0.03, 0.03])
    with pytest.raises(ValueError, match="fraction must not exceed peak"):
        specs.decay_shape(t, fraction=2.0)
    with pytest.raises(ValueError, match="decay_time must be"):
        specs.decay_shape(t, decay_time=-1.0)


def test_disturbance_step_shape_is_hull_of_exp_cos():
    # T_D of Eq. 7.13: its step response is exp(-1.5 t) cos(0.5 t) (Eq. 7.10, a=1.5, b=0.5).
    td = control.tf([1.0, 1.5, 0.0], [1.0, 3.0, 2.5])
    n = 1000
    t = np.arange(n) * DT
    shape = specs.disturbance_step_shape(td, n, DT)
    y = np.abs(np.exp(-1.5 * t) * np.cos(0.5 * t))
    hull = np.array([y[i:].max() for i in range(n)])
    np.testing.assert_allclose(shape, hull, atol=1e-6)
    assert np.all(np.diff(shape) <= 1e-12)
    held = specs.disturbance_step_shape(td, n, DT, hold=0.15)
    np.testing.assert_allclose(held[:15], 1.0, atol=1e-9)
    np.testing.assert_allclose(held[15:], shape[: n - 15])


def test_disturbance_envelope_two_steps():
    n = 1000
    t = np.arange(n) * DT
    d = np.zeros(n)
    d[100:] = 2.0  # +2 at 1 s
    d[600:] = -1.0  # -3 at 6 s
    shape = specs.decay_shape(t, decay_time=4.0, fraction=0.03)
    env = specs.disturbance_envelope(d, DT, shape)
    assert env.upper[0, 50] == pytest.approx(0.0, abs=1e-12)
    assert env.upper[0, 300] == pytest.approx(2.0)
    assert env.upper[0, 550] == pytest.approx(0.06)
    assert env.upper[0, 700] == pytest.approx(0.06 + 3.0)
    np.testing.assert_allclose(env.lower, -env.upper)
    with pytest.raises(ValueError, match="shape must have one value per disturbance sample"):
        specs.disturbance_envelope(d, DT, shape[:-1])
    with pytest.raises(ValueError, match="shape must be non-negative"):
        specs.disturbance_envelope(d, DT, -shape)


# --------------------------------------------------------------------------- batches
def _linear_loop_simulator(plant_gain=1.0, pole=2.0):
    """Independent stand-in simulator: y = T r + S d for L = k/s (first order loop)."""

    def simulate(params, controller, reference, dt, prefilter=None, output_disturbance=None):
        ref = np.atleast_2d(reference)
        t = np.arange(ref.shape[1]) * dt
        k = plant_gain * pole
        T = signal.lti([k], [1.0, k])
        S = signal.lti([1.0, 0.0], [1.0, k])
        y = np.empty_like(ref)
        for i in range(ref.shape[0]):
            y[i] = signal.lsim(T, ref[i], t, X0=None, interp=False)[1] + ref[i, 0] * 0
            if output_disturbance is not None:
                y[i] += signal.lsim(S, output_disturbance[i], t, interp=False)[1]

        class R:
            wheel_speed = y

        return R()

    return simulate


def test_verify_tracking_with_stand_in_simulator():
    n = 600
    ref = np.zeros((2, n))
    ref[:, 50:] = [[1.0], [2.0]]
    # loop T = 2/(s+2) lies between T_U = 1/(0.2 s + 1) and T_L = 1/(2 s + 1): inside
    ver = verify.verify_tracking(
        None,
        None,
        ref,
        DT,
        first_order(0.2),
        first_order(2.0),
        simulate=_linear_loop_simulator(),
    )
    assert ver.worst == 0.0
    # too slow a loop (T = 0.2/(s+0.2)) leaves below T_L
    slow = verify.verify_tracking(
        None,
        None,
        ref,
        DT,
        first_order(0.2),
        first_order(2.0),
        simulate=_linear_loop_simulator(pole=0.2),
    )
    assert slow.worst > 0.1
    assert slow.violation.side[1] == "below"
    assert slow.violation.excursion[1] == pytest.approx(2 * slow.violation.excursion[0], rel=1e-6)


def test_verify_disturbance_with_stand_in_simulator():
    n = 1000
    d = np.zeros((2, n))
    d[0, 100:] = 1.0
    d[1, 100:] = -2.0
    t = np.arange(n) * DT
    # S = s/(s+4): deviation exp(-4 t) per unit step, inside the hull of |exp(-1.5t)cos(0.5t)|
    td = control.tf([1.0, 1.5, 0.0], [1.0, 3.0, 2.5])
    shape = specs.disturbance_step_shape(td, n, DT)
    ver = verify.verify_disturbance(
        None, None, np.zeros(n), d, DT, shape, simulate=_linear_loop_simulator(pole=4.0)
    )
    assert ver.worst == 0.0
    np.testing.assert_allclose(ver.response[1, 100:], -2 * np.exp(-4 * t[:900]), atol=0.05)
    # a slow loop (S = s/(s+0.5)) violates the 3 %-in-4-s wording by a known amount
    shape2 = specs.decay_shape(t, 4.0, 0.03)
    slow = verify.verify_disturbance(
        None, None, np.zeros(n), d, DT, shape2, simulate=_linear_loop_simulator(pole=0.5)
    )
    expected = 2 * (np.exp(-0.5 * 4.0) - 0.03)
    assert slow.worst == pytest.approx(expected, rel=0.02)
    assert slow.violation.worst_record == 1
    assert slow.violation.worst_time == pytest.approx(5.0, abs=0.02)
    with pytest.raises(ValueError, match="must match"):
        verify.verify_disturbance(None, None, np.zeros((3, n)), d, DT, shape)


def test_verification_takes_specs_and_reports_ok_and_message():
    n = 600
    ref = np.zeros((2, n))
    ref[:, 50:] = [[1.0], [2.0]]
    sp = specs.QFTSpecs(1.2, first_order(0.2), first_order(2.0))
    sim = _linear_loop_simulator(pole=0.2)
    by_models = verify.verify_tracking(
        None, None, ref, DT, first_order(0.2), first_order(2.0), simulate=sim
    )
    by_specs = verify.verify_tracking(None, None, ref, DT, specs=sp, simulate=sim, names=["a", "b"])
    np.testing.assert_array_equal(by_specs.violation.excursion, by_models.violation.excursion)
    assert not by_specs.ok and by_specs.message.startswith("tracking: 2 of 2 records leave")
    assert "record b" in by_specs.message and "below" in by_specs.message
    with pytest.warns(DeprecationWarning, match="passed is deprecated"):
        assert by_specs.violation.passed is False
    good = verify.verify_tracking(None, None, ref, DT, specs=sp, simulate=_linear_loop_simulator())
    assert good.ok and "every record inside" in good.message
    with pytest.raises(TypeError, match="not both"):
        verify.verify_tracking(None, None, ref, DT, first_order(0.2), specs=sp, simulate=sim)
    with pytest.raises(TypeError, match="tracking_lower must be a control.TransferFunction"):
        verify.verify_tracking(None, None, ref, DT, first_order(0.2), simulate=sim)
    with pytest.raises(ValueError, match="specs has no tracking models"):
        verify.verify_tracking(None, None, ref, DT, specs=specs.QFTSpecs(1.2), simulate=sim)
    # disturbance: the shape comes from specs.output_disturbance (Eq. 7.13) when not given
    d = np.zeros((1, 1000))
    d[0, 100:] = 1.0
    td = control.tf([1.0, 1.5, 0.0], [1.0, 3.0, 2.5])
    shape = specs.disturbance_step_shape(td, 1000, DT)
    a = verify.verify_disturbance(
        None, None, np.zeros(1000), d, DT, shape, simulate=_linear_loop_simulator(pole=4.0)
    )
    b = verify.verify_disturbance(
        None,
        None,
        np.zeros(1000),
        d,
        DT,
        specs=specs.QFTSpecs(1.2, output_disturbance=td),
        simulate=_linear_loop_simulator(pole=4.0),
    )
    np.testing.assert_allclose(a.envelope.upper, b.envelope.upper)
    assert b.ok
    with pytest.raises(ValueError, match="give shape"):
        verify.verify_disturbance(None, None, np.zeros(1000), d, DT, simulate=sim)


def test_simulator_output_shape_is_checked():
    def bad(params, controller, reference, dt, prefilter=None):
        return np.zeros((1, 3))

    with pytest.raises(ValueError, match="simulator returned output of shape"):
        verify.verify_tracking(
            None, None, np.zeros((2, 10)), DT, first_order(0.2), first_order(2.0), simulate=bad
        )


# --------------------------------------------------------------------------- diagnostics
@pytest.mark.parametrize("k", [0.5, 2.0, 3.0])
def test_time_scaled_step_is_time_compressed(k):
    # F(s/k) for F = (s + 2)/(s^2 + 3 s + 2) has step response y_F(k t) (independent: lsim)
    f = control.tf([1.0, 2.0], [1.0, 3.0, 2.0])
    fk = verify.time_scaled(f, k)
    t = np.linspace(0, 5, 501)
    y_fast = np.asarray(control.step_response(fk, T=t).outputs).ravel()
    y_ref = signal.step(signal.lti([1.0, 2.0], [1.0, 3.0, 2.0]), T=k * t)[1]
    np.testing.assert_allclose(y_fast, y_ref, atol=1e-6)
    assert float(fk.dcgain()) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="k"):
        verify.time_scaled(f, 0.0)
    with pytest.raises(TypeError, match="model must be a control.TransferFunction"):
        verify.time_scaled([1.0], 2.0)


def test_window_excursions_known_spikes():
    n, dt = 1000, 0.01
    t = np.arange(n) * dt
    env = specs.Envelope(t, np.zeros((2, n)), np.ones((2, n)))
    y = np.full((2, n), 0.5)
    y[0, 250] = 1.3  # 0.3 above at 2.5 s (window 1: 0-6 s, step at 2 s)
    y[0, 700] = -0.2  # 0.2 below at 7 s (window 2: 6 s to end, step at 6 s)
    y[1, 650] = 1.1  # record 1: inside in window 1, 0.1 above at 6.5 s
    wins = (("up", 0.0, 6.0, 2.0), ("down", 6.0, None, 6.0))
    exc, side, after = verify.window_excursions(y, env, wins)
    np.testing.assert_allclose(exc, [[0.3, 0.2], [0.0, 0.1]], atol=1e-12)
    assert side.tolist() == [["above", "below"], ["inside", "above"]]
    np.testing.assert_allclose(after[0], [0.5, 1.0], atol=1e-9)
    np.testing.assert_allclose(after[1, 1], 0.5, atol=1e-9)
    with pytest.raises(ValueError, match="windows must be \\(name, start_time"):
        verify.window_excursions(y, env, [("up", 0.0, 6.0)])
    with pytest.raises(ValueError, match="at least one window"):
        verify.window_excursions(y, env, [])


def _bump_simulator(tau, calls):
    """y = lsim(1/(tau s + 1), F r) + bumps: a above at 2.5 s, b below at 7 s, +c if F is None."""

    def simulate(params, controller, reference, dt, prefilter=None, extra=0.0):
        calls.append((params, prefilter, extra))
        ref = np.atleast_2d(reference)
        t = np.arange(ref.shape[1]) * dt
        y = np.vstack(
            [signal.lsim(signal.lti([1.0], [tau, 1.0]), r, t, interp=False)[1] for r in ref]
        )
        y[:, 250] += params["a"] + extra
        y[:, 700] -= params["b"]
        if prefilter is None:
            y[:, 720] += 10.0  # far above
        return y

    return simulate


def test_diagnose_excursions_case_overrides_reach_the_simulator():
    n, dt, tau = 1000, 0.01, 0.5
    ref = np.zeros((2, n))
    ref[:, 200:600] = [[1.0], [2.0]]  # step up at 2 s, down at 6 s
    calls = []
    tu = tl = control.tf([1.0], [tau, 1.0])  # zero-width envelope: the linear response itself
    cases = {
        "base": {},
        "no a": {"params": {"a": 0.0, "b": 0.2}},
        "extra": {"extra": 0.1},
        "F = 1": {"prefilter": None},
    }
    fx = control.tf([1.0], [1.0])
    wins = (("step up", 0.0, 6.0, 2.0), ("step down", 6.0, None, 6.0))
    d = verify.diagnose_excursions(
        {"a": 0.3, "b": 0.2}, None, ref, dt, tu, tl, cases=cases, windows=wins,
        prefilter=fx, names=["r0", "r1"], simulate=_bump_simulator(tau, calls),
    )  # fmt: skip
    assert [c[2] for c in calls] == [0.0, 0.0, 0.1, 0.0]
    assert calls[3][1] is None and calls[0][1] is fx
    assert d.cases == ("base", "no a", "extra", "F = 1") and d.records == ("r0", "r1")
    expect = np.array([[0.3, 0.2], [0.0, 0.2], [0.4, 0.2], [0.3, 10.0]])
    np.testing.assert_allclose(d.excursion, np.repeat(expect[:, None, :], 2, axis=1), atol=1e-6)
    assert d.side[0].tolist() == [["above", "below"]] * 2
    assert d.side[1, 0, 0] == "inside"
    np.testing.assert_allclose(d.time_after[0, :, 0], 0.5, atol=1e-9)
    tb = d.table()
    assert tb.shape == (4 * 2 * 2, 6)
    assert tb.columns.tolist() == [
        "record", "window", "case", "excursion [rad/s]", "side", "after the step [s]"
    ]  # fmt: skip
    assert tb.iloc[0].tolist()[:4] == ["r0", "step up", "base", pytest.approx(0.3, abs=1e-6)]
    assert d.verification.response.shape == (2, n) and set(d.responses) == set(cases)
    with pytest.raises(ValueError, match="cases must hold at least one case"):
        verify.diagnose_excursions(None, None, ref, dt, tu, tl, cases={}, windows=wins)
    with pytest.raises(ValueError, match="names must have 2 entries"):
        verify.diagnose_excursions(
            None, None, ref, dt, tu, tl, cases=cases, windows=wins, names=["x"]
        )


def _floor_case():
    n, dt = 1000, 0.01
    t = np.arange(n) * dt
    lower, upper = np.zeros((3, n)), np.full((3, n), 5.0)
    y = np.full((3, n), 1.0)
    # record 0: after the step up at 2 s the lower border rises 0.01 per sample; held at 1.0
    # the response is below it by 0.15 at the end of the 0.15 s delay
    lower[0, 200:] = 1.0 + 0.01 * np.arange(n - 200)
    y[0, 200:] = lower[0, 200:] + 0.5  # the verified run itself is inside
    upper[0, 600:] = 2.5  # step down at 6 s; the braking run sits at 3.0: 0.5 above
    # record 1: inside after the step up; a 0.05 dip below within the delay after the step
    # down and a larger one (not counted) after it
    y[1, 605] = -0.05
    y[1, 700] = -1.0
    # record 2: above after the step up (held value 1.0 vs upper 0.8); inside after the down
    upper[2, 200:600] = 0.8
    ctrl = np.full((3, n), 7.0)
    env = specs.Envelope(t, lower, upper)
    viol = verify.envelope_violation(y, env)
    ver = verify.Verification(viol, env, t, y, np.zeros((3, n)), ctrl)
    sides = [["below", "above"], ["inside", "below"], ["above", "inside"]]
    return ver, sides, dt


def test_physical_floor_hand_made():
    ver, sides, dt = _floor_case()
    seen = {}

    def simulate(params, torque, dt_):
        seen["u"] = torque.copy()

        class R:
            wheel_speed = np.full(torque.shape, 3.0)

        return R()

    fl = verify.physical_floor(
        "P", ver, dt, step_up_time=2.0, step_down_time=6.0, delay=0.15, sides=sides,
        names=["a", "b", "c"], simulate=simulate,
    )  # fmt: skip
    np.testing.assert_allclose(fl.excursion, [[0.15, 0.5], [0.0, 0.05], [0.2, 0.0]], atol=1e-12)
    # full braking from the step down on, the verified control before it
    assert np.all(seen["u"][:, 600:] == -1e4) and np.all(seen["u"][:, :600] == 7.0)
    tb = fl.table()
    assert tb.shape == (6, 6) and set(tb.case) == {"physical floor"}
    assert tb["after the step [s]"].isna().all()
    assert tb.side.tolist() == ["below", "above", "inside", "below", "above", "inside"]


def test_physical_floor_bad_inputs():
    ver, sides, dt = _floor_case()
    kw = dict(step_up_time=2.0, step_down_time=6.0, delay=0.15, simulate=lambda *a: None)
    with pytest.raises(ValueError, match="sides must have shape \\(3, 2\\)"):
        verify.physical_floor(None, ver, dt, sides=sides[:2], **kw)
    with pytest.raises(ValueError, match="need 0 < step_up_time < step_down_time"):
        verify.physical_floor(None, ver, dt, sides=sides, **{**kw, "step_down_time": 1.0})
    with pytest.raises(ValueError, match="delay"):
        verify.physical_floor(None, ver, dt, sides=sides, **{**kw, "delay": -1.0})
    no_ctrl = verify.Verification(ver.violation, ver.envelope, ver.t, ver.response, ver.reference)
    with pytest.raises(ValueError, match="must carry the control signal"):
        verify.physical_floor(None, no_ctrl, dt, sides=sides, **kw)


def test_verification_select_remeasures_the_subset():
    n = 50
    t = np.arange(n) * 0.1
    env = specs.Envelope(t, np.zeros((3, n)), np.ones((3, n)), kind="tracking")
    y = np.full((3, n), 0.5)
    y[0, 10] = 1.4  # 0.4 above at 1.0 s
    y[2, 30] = -0.25  # 0.25 below at 3.0 s
    ctrl = np.arange(3 * n, dtype=float).reshape(3, n)
    v = verify.Verification(
        verify.envelope_violation(y, env, names=["a", "b", "c"], kind="tracking"),
        env, t, y, np.zeros((3, n)), ctrl,
    )  # fmt: skip
    sub = v.select(slice(1, None))
    assert sub.violation.names == ("b", "c") and sub.violation.kind == "tracking"
    assert sub.worst == pytest.approx(0.25) and sub.violation.worst_time == pytest.approx(3.0)
    assert sub.violation.worst_record == 1 and sub.violation.side == ("inside", "below")
    np.testing.assert_array_equal(sub.control, ctrl[1:])
    only = v.select([0], ["first"])
    assert only.violation.names == ("first",) and only.worst == pytest.approx(0.4)
    assert v.select(np.array([False, True, False])).worst == 0.0
