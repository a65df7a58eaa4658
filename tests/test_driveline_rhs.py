"""The driveline's right-hand side against the thesis equations, at random states (fast).

The batch right-hand side of ``npqft.plants.driveline._simulate`` (``_make_evaluate``:
the state derivative, the mode index, the drag derivative and the per-mode Jacobians),
the stored-state torques (``_outputs``) and the characteristic curves of ``_laws.py``,
each checked against Eq. (4.1)-(4.12) written out here term by term from the fields of
:class:`DrivelineParams`, with scalar ``if`` branches instead of the library's
``min``/``max`` forms, and against central differences, brute-force integrals and
hand arithmetic. Milliseconds per test: the selection that ``tests/mutation/run.py``
runs on every driveline mutant (the Radau references of tests/test_driveline.py take
20-90 s each).

The parameters differ from Table 7.1 in every field (each by its own factor) so that a
swapped or dropped parameter changes a result, and the shaft damping ``c_s`` is
nonzero (Table 7.1 has none).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate

from npqft.plants.driveline import (
    DrivelineParams,
    aerodynamic_drag,
    backlash_torque,
    clutch_angle,
    clutch_energy,
    clutch_stiffness,
    clutch_torque,
    series_stiffness,
    torque_restriction,
)
from npqft.plants.driveline._simulate import (
    _clutch_spring,
    _friction_torque,
    _make_evaluate,
    _outputs,
    _restriction_branch,
    _restriction_violation,
    _switches,
)

#: every field of Table 7.1 changed by a different factor (c_s and c_bl made nonzero/larger)
P = DrivelineParams(
    A=2.9,
    b_e=0.07,
    b_t=0.9,
    b_eq=6.1,
    b_co=0.15,
    c_cl=11.0,
    c_bl=3.0,
    c_s=25.0,
    C_d=0.35,
    J_e=0.31,
    J_t=0.011,
    J_co=0.012,
    J_v=141.0,
    k_cl1=9.0,
    k_cl2=520.0,
    k_cl3=1e9,
    k_bl=1.1e4,
    k_s=0.9e4,
    r_w=0.31,
    t_r=13.0,
    alpha_cl1=0.009,
    alpha_cl2=0.018,
    alpha_bl=0.06,
    rho=1.25,
)


# --------------------------------------------------------------------------------------
# the thesis equations, written out
# --------------------------------------------------------------------------------------
def spring(x: float, p: DrivelineParams) -> float:
    """Eq. (4.3) / Fig. 4.1: the two-stage clutch spring with a stop, odd in x."""
    a = abs(x)
    if a <= p.alpha_cl1:
        t = p.k_cl1 * a
    elif a <= p.alpha_cl2:
        t = p.k_cl1 * p.alpha_cl1 + p.k_cl2 * (a - p.alpha_cl1)
    else:
        t = p.k_cl1 * p.alpha_cl1 + p.k_cl2 * (p.alpha_cl2 - p.alpha_cl1)
        t += p.k_cl3 * (a - p.alpha_cl2)
    return t if x >= 0 else -t


def torques(x, u, damp, restriction, p):
    """(T_cl, T_ts, T_w, T_l, T_e) of Eq. (4.2), (4.7), (4.8), (4.11), (4.12).

    ``damp``: whether the contact damping c_bl acts (frozen at the step start in the
    integrator; ``None`` = in contact now, Eq. (4.7) itself).
    """
    th_cl, th_bl, th_s, we, wt, wco, ww = (float(v) for v in x)
    t_cl = spring(th_cl, p) + p.c_cl * (we - wt)  # Eq. (4.2)
    rate = wt / p.t_r - wco
    contact = abs(th_bl) > p.alpha_bl
    t_ts = 0.0
    if contact:  # Eq. (4.7)
        t_ts = p.k_bl * (th_bl - p.alpha_bl if th_bl > 0 else th_bl + p.alpha_bl)
    if contact if damp is None else damp:
        t_ts += p.c_bl * rate
    t_w = p.k_s * th_s + p.c_s * (wco - ww)  # Eq. (4.8)
    t_l = 0.5 * p.C_d * p.rho * p.A * p.r_w**3 * ww * abs(ww)  # Eq. (4.11)
    t_f = t_cl + p.b_e * we  # engine friction and damping
    t_e = max(u, min(-t_f, 0.0)) if restriction else u  # Eq. (4.12)
    return t_cl, t_ts, t_w, t_l, t_e


def rhs(x, u, damp, restriction, p=P) -> np.ndarray:
    """Eq. (4.1)-(4.9): the state derivative (states in the order of STATE_NAMES)."""
    th_cl, th_bl, th_s, we, wt, wco, ww = (float(v) for v in x)
    t_cl, t_ts, t_w, t_l, t_e = torques(x, u, damp, restriction, p)
    return np.array(
        [
            we - wt,
            wt / p.t_r - wco,
            wco - ww,
            (t_e - t_cl - p.b_e * we) / p.J_e,
            (t_cl - t_ts / p.t_r - p.b_t * wt) / p.J_t,
            (t_ts - t_w - p.b_co * wco) / p.J_co,
            (t_w - t_l - p.b_eq * ww) / p.J_v,
        ]
    )


def branch_of(x, u, restriction, p=P) -> int:
    """0: T_e = u, 1: T_e = -T_f, 2: T_e = 0 (Eq. 4.12)."""
    t_e = torques(x, u, None, restriction, p)[4]
    t_f = spring(x[0], p) + p.c_cl * (x[3] - x[4]) + p.b_e * x[3]
    if t_e == u:
        return 0
    return 1 if t_e == -t_f else 2


def random_states(n: int, seed: int, p=P) -> np.ndarray:
    """States in every clutch segment (both signs), backlash open and closed (both signs),
    speeds of both signs, all away from the kinks."""
    rng = np.random.default_rng(seed)
    a1, a2, abl = p.alpha_cl1, p.alpha_cl2, p.alpha_bl
    cl = rng.choice([0.3 * a1, 0.8 * a1, 1.2 * a1, 0.5 * (a1 + a2), a2 + 3e-7, a2 + 2e-6], n)
    bl = rng.choice([0.2 * abl, 0.9 * abl, abl + 1e-3, abl + 0.02], n)
    return np.column_stack(
        [
            cl * rng.choice([-1.0, 1.0], n),
            bl * rng.choice([-1.0, 1.0], n),
            rng.uniform(-0.03, 0.03, n),
            we := rng.uniform(-20.0, 80.0, n),
            we + rng.uniform(-6.0, 6.0, n),  # clutch slip: c_cl times up to 6 rad/s
            rng.uniform(-6.0, 6.0, n),
            rng.uniform(-6.0, 6.0, n),
        ]
    )


def segment(x: float, p=P) -> int:
    a = abs(x)
    return 0 if a <= p.alpha_cl1 else (1 if a <= p.alpha_cl2 else 2)


# --------------------------------------------------------------------------------------
# _make_evaluate: f, mode, drag derivative
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("restriction", [True, False])
def test_rhs_equals_the_thesis_equations_at_random_states(restriction):
    evaluate, _ = _make_evaluate(P)
    x = random_states(64, 1)
    rng = np.random.default_rng(2)
    u = rng.uniform(-150.0, 150.0, 64)
    damp = rng.random(64) < 0.5  # frozen: independent of the present contact
    code = (u < 0).astype(np.int8) if restriction else np.zeros(64, np.int8)
    f, mode, dfdw = evaluate(x, (u, damp, code))
    ref = np.array([rhs(x[i], u[i], bool(damp[i]), restriction) for i in range(64)])
    scale = np.maximum(np.abs(ref), 1.0)
    np.testing.assert_allclose(f / scale, ref / scale, rtol=0, atol=1e-12)
    # the restriction acts on some records and not on others, on both branches
    br = [branch_of(x[i], u[i], restriction) for i in range(64)]
    assert (set(br) == {0, 1, 2}) if restriction else (set(br) == {0})
    expect = [
        segment(x[i, 0]) + 3 * (abs(x[i, 1]) > P.alpha_bl) + 6 * damp[i] + 12 * br[i]
        for i in range(64)
    ]
    np.testing.assert_array_equal(mode, expect)
    np.testing.assert_array_equal(evaluate.mode_of(x, (u, damp, code)), expect)
    # d f_6 / d omega_w of the drag term: -2 k_d |omega_w| / J_v
    kd = 0.5 * P.C_d * P.rho * P.A * P.r_w**3
    np.testing.assert_allclose(dfdw, -2 * kd * np.abs(x[:, 6]) / P.J_v, rtol=1e-13)


def test_rhs_without_restriction_codes_passes_the_demand():
    """Code 0 everywhere (``_switches`` with the restriction off): T_e = u, also u < 0."""
    evaluate, _ = _make_evaluate(P)
    x = random_states(16, 5)
    u = np.full(16, -400.0)
    damp = np.abs(x[:, 1]) > P.alpha_bl
    f, mode, _ = evaluate(x, (u, damp, np.zeros(16, np.int8)))
    ref = np.array([rhs(xi, -400.0, None, False) for xi in x])
    np.testing.assert_allclose(f[:, 3], ref[:, 3], rtol=1e-12)
    assert np.all(mode < 12)


def _mode_state(seg: int, contact: int, damp: int, branch: int) -> tuple[np.ndarray, float]:
    """A state and demand in the given mode, away from every kink."""
    a1, a2, abl = P.alpha_cl1, P.alpha_cl2, P.alpha_bl
    sign = -1.0 if branch == 2 else 1.0  # branch 2 needs T_f < 0, the others T_f > 0
    x = np.array(
        [
            sign * [0.5 * a1, 0.5 * (a1 + a2), a2 + 2e-6][seg],
            -[0.5 * abl, abl + 0.01][contact],
            0.004,
            3.0,
            3.0,  # no clutch slip: T_f is the spring plus b_e omega_e
            0.2,
            0.25,
        ]
    )
    t_f = spring(x[0], P) + P.b_e * x[3]
    u = {0: -0.5 * abs(t_f), 1: -2.0 * abs(t_f) - 1.0, 2: -5.0}[branch]
    if seg == 0 and branch == 2:  # b_e omega_e must not outweigh the small spring
        x[3] = x[4] = -3.0
    return x, u


def test_mode_jacobians_are_the_derivatives_of_the_thesis_equations():
    """``jacs[mode]`` (plus the drag derivative on the wheel row) against central
    differences of Eq. (4.1)-(4.12), in each of the 36 modes, damping frozen."""
    evaluate, jacs = _make_evaluate(P)
    assert jacs.shape == (36, 7, 7)
    h = np.array([1e-9, 1e-8, 1e-8, 1e-6, 1e-6, 1e-6, 1e-6])
    for seg in range(3):
        for contact in range(2):
            for damp in range(2):
                for branch in range(3):
                    m = seg + 3 * contact + 6 * damp + 12 * branch
                    x, u = _mode_state(seg, contact, damp, branch)
                    ctx = (np.array([u]), np.array([bool(damp)]), np.array([1], np.int8))
                    f, mode, dfdw = evaluate(x[None], ctx)
                    assert mode[0] == m, (seg, contact, damp, branch, mode[0])
                    fd = np.column_stack(
                        [
                            (
                                rhs(x + h[j] * np.eye(7)[j], u, bool(damp), True)
                                - rhs(x - h[j] * np.eye(7)[j], u, bool(damp), True)
                            )
                            / (2 * h[j])
                            for j in range(7)
                        ]
                    )
                    jac = jacs[m].copy()
                    jac[6, 6] += dfdw[0]
                    scale = np.maximum(np.abs(fd).max(axis=0), 1.0)
                    np.testing.assert_allclose(jac / scale, fd / scale, atol=1e-6, err_msg=f"{m}")


# --------------------------------------------------------------------------------------
# helpers of the right-hand side
# --------------------------------------------------------------------------------------
def test_clutch_spring_and_friction_torque():
    x = random_states(40, 7)
    np.testing.assert_allclose(
        _clutch_spring(P, x[:, 0]), [spring(v, P) for v in x[:, 0]], rtol=1e-13
    )
    t_f = [spring(xi[0], P) + P.c_cl * (xi[3] - xi[4]) + P.b_e * xi[3] for xi in x]
    np.testing.assert_allclose(_friction_torque(P, x), t_f, rtol=1e-12, atol=1e-9)


def test_switches():
    x = random_states(30, 8)
    u = np.linspace(-50.0, 50.0, 30)
    uu, damp, code = _switches(P, x, u, True)
    np.testing.assert_array_equal(uu, u)
    np.testing.assert_array_equal(damp, np.abs(x[:, 1]) > P.alpha_bl)
    np.testing.assert_array_equal(code, (u < 0).astype(np.int8))
    assert code.dtype == np.int8
    _, damp0, code0 = _switches(P, x, u, False)
    np.testing.assert_array_equal(damp0, damp)
    assert code0.dtype == np.int8 and not code0.any()


def test_restriction_branch_free_and_frozen():
    u = np.array([-5.0, -5.0, -5.0, 3.0, -5.0, -5.0, -5.0, -5.0])
    minus_tf = np.array([-8.0, -2.0, 1.0, -8.0, -8.0, -2.0, 1.0, -2.0])
    # implicit (code 1): -T_f <= u -> 0; u < -T_f < 0 -> 1; -T_f >= 0 -> 2
    np.testing.assert_array_equal(
        _restriction_branch(u[:3], minus_tf[:3], np.ones(3, int)), [0, 1, 2]
    )
    assert _restriction_branch(np.array([-5.0]), np.array([0.0]), np.ones(1, int))[0] == 2
    np.testing.assert_array_equal(_restriction_branch(u, minus_tf, np.zeros(8, int)), 0)
    # frozen codes 2 / 3 are branches 1 / 2 whatever the state; code 0 stays 0
    code = np.array([1, 1, 1, 0, 2, 2, 3, 0])
    np.testing.assert_array_equal(_restriction_branch(u, minus_tf, code), [0, 1, 2, 0, 1, 1, 2, 0])


def test_restriction_violation_is_the_distance_to_each_region():
    u = np.array([-5.0, -5.0, -5.0, 2.0])
    mtf = np.array([-8.0, -2.0, 1.0, -3.0])
    # branch 0 (T_e = u) needs u >= min(-T_f, 0)
    np.testing.assert_allclose(_restriction_violation(u, mtf, 0), [0.0, 3.0, 5.0, 0.0])
    # branch 1 (T_e = -T_f) needs u <= -T_f <= 0
    np.testing.assert_allclose(_restriction_violation(u, mtf, 1), [3.0, 0.0, 1.0, 5.0])
    # branch 2 (T_e = 0) needs -T_f >= 0 > u
    np.testing.assert_allclose(_restriction_violation(u, mtf, 2), [8.0, 2.0, 0.0, 5.0])


# --------------------------------------------------------------------------------------
# _outputs: the torques of stored states
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("restriction", [True, False])
def test_outputs_are_the_thesis_torques(restriction):
    x = random_states(48, 11).reshape(4, 12, 7)
    demand = np.random.default_rng(12).uniform(-150.0, 150.0, (4, 12))
    t_cl, t_ts, t_w, t_l, t_e = _outputs(P, x, demand, restriction)
    ref = np.array(
        [
            [torques(x[i, k], demand[i, k], None, restriction, P) for k in range(12)]
            for i in range(4)
        ]
    )
    for got, j in zip((t_cl, t_ts, t_w, t_l, t_e), range(5), strict=True):
        assert got.shape == (4, 12)
        np.testing.assert_allclose(got, ref[..., j], rtol=1e-12, atol=1e-9)
    if restriction:
        assert np.any(t_e != demand) and np.any((demand < 0) & (t_e == demand))


# --------------------------------------------------------------------------------------
# _laws.py: the characteristic curves
# --------------------------------------------------------------------------------------
def test_clutch_curve_stiffness_inverse_and_energy():
    x = np.array([-0.03, -0.018 - 1e-6, -0.012, -0.004, 0.0, 0.002, 0.0085, 0.0135, 0.0185])
    np.testing.assert_allclose(clutch_torque(x, P), [spring(v, P) for v in x], rtol=1e-13)
    # continuous at the kinks, odd
    for a in (P.alpha_cl1, P.alpha_cl2):
        lo, hi = clutch_torque([a * (1 - 1e-14), a * (1 + 1e-14)], P)
        assert hi == pytest.approx(lo, rel=1e-6)
    np.testing.assert_allclose(clutch_torque(-x, P), -clutch_torque(x, P))
    # the local slope, against central differences
    h = 1e-9
    fd = (clutch_torque(x + h, P) - clutch_torque(x - h, P)) / (2 * h)
    np.testing.assert_allclose(clutch_stiffness(x, P), fd, rtol=1e-5)
    np.testing.assert_array_equal(
        clutch_stiffness([0.005, -0.012, 0.02], P), [P.k_cl1, P.k_cl2, P.k_cl3]
    )
    # the inverse
    np.testing.assert_allclose(clutch_angle(clutch_torque(x, P), P), x, rtol=1e-9, atol=1e-15)
    # the stored energy is the integral of the torque
    for v in (0.005, 0.0135, 0.0181, -0.0135):
        ref = scipy.integrate.quad(lambda s: spring(s, P), 0.0, v, limit=200, epsabs=0)[0]
        assert float(clutch_energy(v, P)) == pytest.approx(ref, rel=1e-7)
    # Table 7.1 by hand: 10 * 0.0087 + 527.12 * (0.0175 - 0.0087) at the stop
    assert float(clutch_torque(0.0175)) == pytest.approx(4.725656, rel=1e-12)
    assert DrivelineParams().clutch_stop_torque == pytest.approx(4.725656, rel=1e-12)


def test_backlash_drag_and_restriction_laws():
    x = np.array([-0.1, -0.06 - 1e-9, -0.03, 0.0, 0.05, 0.0601, 0.09])
    rate = np.linspace(-2.0, 2.0, x.size)
    ref = []
    for xi, ri in zip(x, rate, strict=True):
        if abs(xi) > P.alpha_bl:
            ref.append(P.k_bl * (xi - np.copysign(P.alpha_bl, xi)) + P.c_bl * ri)
        else:
            ref.append(0.0)
    np.testing.assert_allclose(backlash_torque(x, rate, P), ref, rtol=1e-12, atol=1e-12)
    assert float(backlash_torque(0.0746)) == pytest.approx(1e4 * 0.01, rel=1e-9)  # Table 7.1
    w = np.array([-30.0, -1.0, 0.0, 2.0, 40.0])
    kd = 0.5 * P.C_d * P.rho * P.A * P.r_w**3
    np.testing.assert_allclose(aerodynamic_drag(w, P), kd * w * np.abs(w), rtol=1e-13)
    assert P.drag_coefficient == pytest.approx(kd, rel=1e-13)
    # Eq. (4.12): max(u, -max(T_f, 0)), T_f = T_cl + b_e omega_e
    u = np.array([50.0, -50.0, -50.0, -50.0, -5.0])
    tcl = np.array([10.0, 10.0, 100.0, -10.0, 10.0])
    we = np.array([100.0, 100.0, 100.0, 100.0, -300.0])
    tf = tcl + P.b_e * we
    ref = [max(ui, -max(t, 0.0)) for ui, t in zip(u, tf, strict=True)]
    np.testing.assert_allclose(torque_restriction(u, tcl, we, P), ref, rtol=1e-13)
    assert ref[1] == -tf[1] and ref[2] == -50.0 and ref[3] == 0.0  # all three branches
    # Eq. (4.15): series stiffness; Table 7.1's (k_cl2, k_cl3) give its K_cl = 527.12
    assert series_stiffness(3.0, 6.0) == pytest.approx(2.0, rel=1e-15)
    assert series_stiffness(10.0, 527.12) == pytest.approx(5271.2 / 537.12, rel=1e-14)  # 9.81
    assert series_stiffness(527.12, 1e10) == pytest.approx(527.12, rel=1e-7)
    with pytest.raises(ValueError, match="k1"):
        series_stiffness(0.0, 1.0)
    with pytest.raises(ValueError, match="k2"):
        series_stiffness(1.0, -1.0)


# --------------------------------------------------------------------------------------
# the boundaries of the segments, as documented
# --------------------------------------------------------------------------------------
def test_boundary_states_belong_to_the_documented_segments():
    """Eq. (4.3) as documented: |x| <= a1 is stage 1, a1 < |x| <= a2 stage 2; Eq. (4.7):
    the dead zone |Delta| <= alpha_bl, so at the edge itself no contact, no damping."""
    a1, a2, abl = P.alpha_cl1, P.alpha_cl2, P.alpha_bl
    x = np.zeros((4, 7))
    x[:, 0] = [a1, -a2, 0.5 * a1, a2]
    x[:, 1] = [abl, -abl, 0.5 * abl, abl]
    x[:, 4] = 1.0  # rate of the backlash angle 1/t_r: damping would show
    u = np.array([10.0, 0.0, 0.5, 20.0])
    uu, damp, code = _switches(P, x, u, True)
    np.testing.assert_array_equal(damp, False)  # at the edge of the gap: not in contact
    np.testing.assert_array_equal(code, 0)  # u >= 0: never restricted (code 0)
    evaluate, _ = _make_evaluate(P)
    _, mode, _ = evaluate(x, (u, damp, code))
    np.testing.assert_array_equal(mode, [0, 1, 0, 1])  # a1 in stage 1, a2 in stage 2
    np.testing.assert_array_equal(evaluate.mode_of(x, (u, damp, code)), [0, 1, 0, 1])
    np.testing.assert_array_equal(clutch_stiffness([a1, -a2], P), [P.k_cl1, P.k_cl2])
    np.testing.assert_array_equal(backlash_torque([abl, -abl], [2.0, -3.0], P), 0.0)
    # and a small positive demand passes unrestricted through the right-hand side
    f, _, _ = evaluate(x, (u, damp, code))
    ref = [rhs(x[i], u[i], False, True) for i in range(4)]
    np.testing.assert_allclose(f[:, 3], np.array(ref)[:, 3], rtol=1e-12)


def test_restriction_branch_with_frozen_branch_one_only():
    """Codes 0, 1, 2 only (no 3): code 2 is branch 1 frozen, whatever the state."""
    u = np.array([-5.0, -5.0, -5.0, -5.0])
    minus_tf = np.array([-8.0, -2.0, 1.0, 1.0])
    code = np.array([1, 1, 1, 2], np.int8)
    np.testing.assert_array_equal(_restriction_branch(u, minus_tf, code), [0, 1, 2, 1])


# --------------------------------------------------------------------------------------
# the stage fallback at a corner of restriction and clutch stop (_make_resolve)
# --------------------------------------------------------------------------------------
def test_resolve_keeps_the_candidate_of_the_branch_it_satisfies():
    """``_make_resolve``: each branch frozen in turn (codes 0, 2, 3 for the implicit
    records), the candidate whose state satisfies its own branch (smallest
    :func:`_restriction_violation`) kept per record. A stand-in solver returns states
    whose friction torque T_f = b_e omega_e is tabulated per record and frozen code."""
    from npqft.plants.driveline._simulate import _make_resolve

    # record -> {frozen code: T_f}; u = -50 (implicit, code 1) for records 0-2
    table = {
        0: {0: 80.0, 2: 80.0, 3: 80.0},  # branch 0 holds (u >= -T_f): violation 0, 30, 80
        1: {0: 20.0, 2: 40.0, 3: 40.0},  # branch 1 holds: 30, 0, 40
        2: {0: -10.0, 2: -10.0, 3: -10.0},  # branch 2 holds: 50, 10, 0
        3: {0: 7.0},  # code 0 (u = 20 >= 0): never frozen otherwise
    }
    calls = []

    def solve(base, y, ctx, raise_batch_for=None):
        u, damp, code = ctx
        assert code.dtype == np.int8 and base.shape == y.shape
        calls.append(tuple(code))
        if raise_batch_for is not None and y.shape[0] > 1 and raise_batch_for in code:
            raise RuntimeError("stand-in: no batch convergence")
        out = base + y
        rows = [int(r) for r in y[:, 6]]
        out[:, 3] = [table[r][int(c)] / P.b_e for r, c in zip(rows, code, strict=True)]
        out[:, 4] = out[:, 3]  # no clutch slip, no spring: T_f = b_e omega_e
        out[:, 0] = 0.0
        out[:, 5] = code  # which candidate this is
        return out

    u = np.array([-50.0, -50.0, -50.0, 20.0])
    ctx = (u, np.zeros(4, bool), np.array([1, 1, 1, 0], np.int8))
    y = np.zeros((4, 7))
    y[:, 6] = np.arange(4)
    base = np.zeros((4, 7))
    resolve = _make_resolve(P)
    best = resolve(solve, base, y, ctx)
    np.testing.assert_array_equal(best[:, 5], [0, 2, 3, 0])
    np.testing.assert_allclose(best[:, 3] * P.b_e, [80.0, 40.0, -10.0, 7.0])
    assert calls == [(0, 0, 0, 0), (2, 2, 2, 0), (3, 3, 3, 0)]
    # a batch that fails on one branch is solved record by record
    calls.clear()
    best = resolve(lambda b, yy, c: solve(b, yy, c, raise_batch_for=2), base, y, ctx)
    np.testing.assert_array_equal(best[:, 5], [0, 2, 3, 0])
    assert calls[1] == (2, 2, 2, 0) and calls[2:6] == [(2,), (2,), (2,), (0,)]

    # no branch converges for a record: the error says what to do
    def never(b, yy, c):
        raise RuntimeError("stand-in")

    with pytest.raises(RuntimeError, match="reduce dt or raise substeps"):
        resolve(never, base, y, ctx)


# --------------------------------------------------------------------------------------
# the simulation driver around the right-hand side (short runs)
# --------------------------------------------------------------------------------------
def test_simulate_holds_a_steady_state_delays_and_restricts_the_demand():
    """A steady state under T0 stays put (every sample, the first included); a demand step
    reaches the engine tau_d = 0.15 s (15 samples) later, the torque before t = 0 being T0;
    a tip-out to a negative demand is restricted (Eq. 4.12) in ``engine_torque``."""
    from npqft.plants.driveline import simulate, steady_state

    p = DrivelineParams()
    x0 = steady_state(p, 100.0)
    res = simulate(p, np.full(70, 100.0), 0.01, initial_state=100.0, progress=False)
    assert res.states.shape == (1, 70, 7)
    np.testing.assert_allclose(res.states[0], np.tile(x0, (70, 1)), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(res.final_state, x0[None], rtol=1e-7, atol=1e-9)
    demand = np.full((2, 70), 100.0)
    demand[:, 5:] = [[60.0], [-300.0]]
    res = simulate(p, demand, 0.01, initial_state=100.0, progress=False)
    n = round(p.tau_d / 0.01)
    np.testing.assert_array_equal(res.engine_torque[0, : 5 + n], 100.0)
    np.testing.assert_array_equal(res.engine_torque[0, 5 + n :], 60.0)
    np.testing.assert_array_equal(res.torque_demand, demand)
    tf = res.clutch_torque[1] + p.b_e * res.engine_speed[1]
    np.testing.assert_allclose(
        res.engine_torque[1, 5 + n :], np.maximum(-300.0, -np.maximum(tf[5 + n :], 0.0))
    )
    assert np.all(res.engine_torque[1, 5 + n :] > -300.0)  # the restriction acts
    np.testing.assert_array_equal(res.final_state, res.states[:, -1])
    # at rest, no demand: nothing moves
    rest = simulate(p, np.zeros(3), 0.01, progress=False)
    np.testing.assert_array_equal(rest.states, 0.0)


def test_simulate_initial_state_arrays_and_bad_inputs():
    from npqft.plants.driveline import simulate, steady_state

    p = DrivelineParams()
    x0 = steady_state(p, 50.0)
    one = simulate(p, np.full((3, 4), 50.0), 0.01, initial_state=x0, progress=False)
    np.testing.assert_allclose(one.states[:, 0], np.tile(x0, (3, 1)))
    many = simulate(p, np.full((3, 4), 50.0), 0.01, initial_state=np.tile(x0, (3, 1)))
    np.testing.assert_allclose(many.states, one.states)
    with pytest.raises(ValueError, match=r"initial_state must have shape \(3, 7\)"):
        simulate(p, np.full((3, 4), 50.0), 0.01, initial_state=np.zeros((2, 7)))
    with pytest.raises(ValueError, match="a state of length 7"):
        simulate(p, np.full((3, 4), 50.0), 0.01, initial_state=np.zeros(6))
    with pytest.raises(ValueError, match="substeps"):
        simulate(p, np.full(4, 50.0), 0.01, substeps=0)
