"""Batch simulation of the nonlinear driveline (:func:`simulate`, Eq. 4.1-4.12) by the
mode-Newton SDIRK2 of ``npqft.plants._batch``."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..._validate import as_2d_float, check_int, check_positive
from .._batch import ModeNewtonSDIRK2
from ._laws import (
    aerodynamic_drag,
    backlash_torque,
    clutch_torque,
    torque_restriction,
)
from ._linear import _jacobian, steady_state
from ._params import N_STATES, STATE_NAMES, DrivelineParams, _params

# ---------------------------------------------------------------------------------------
# Batch simulation
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DrivelineResult:
    """Batch simulation result: every signal is records x samples (``t`` is samples).

    Attributes
    ----------
    t : sample times [s]
    wheel_speed, engine_speed, transmission_speed, coupling_speed : [rad/s]
    clutch_angle, backlash_angle, shaft_angle : twists [rad] (see ``STATE_NAMES``)
    clutch_torque : T_cl, spring plus friction (Eq. 4.2) [N m]
    transmission_torque : T_ts through the backlash (Eq. 4.7) [N m]
    shaft_torque : T_w in the drive shaft (Eq. 4.8) [N m]
    drag_torque : T_l (Eq. 4.11) [N m]
    engine_torque : T_e after delay and restriction, at the sample instants [N m]
    torque_demand : the demand before delay and restriction [N m]
    final_state : records x 7 state at the last sample
    reference : wheel-speed demand [rad/s] (closed loop only, else None)
    output : measured wheel speed = wheel_speed + output disturbance (closed loop only)
    meta : dt, substeps, delay_samples, Newton iterations, ...
    """

    t: np.ndarray
    wheel_speed: np.ndarray
    engine_speed: np.ndarray
    transmission_speed: np.ndarray
    coupling_speed: np.ndarray
    clutch_angle: np.ndarray
    backlash_angle: np.ndarray
    shaft_angle: np.ndarray
    clutch_torque: np.ndarray
    transmission_torque: np.ndarray
    shaft_torque: np.ndarray
    drag_torque: np.ndarray
    engine_torque: np.ndarray
    torque_demand: np.ndarray
    final_state: np.ndarray
    reference: np.ndarray | None = None
    output: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    @property
    def states(self) -> np.ndarray:
        """All states stacked: records x samples x 7 (order of ``STATE_NAMES``)."""
        return np.stack([getattr(self, n) for n in STATE_NAMES], axis=-1)

    @property
    def wheel_acceleration(self) -> np.ndarray:
        """d omega_w/dt from the equation of motion (Eq. 4.9) [rad/s^2]."""
        return self.meta["J_v_inverse"] * (
            self.shaft_torque - self.drag_torque - self.meta["b_eq"] * self.wheel_speed
        )


def _switches(p: DrivelineParams, x: np.ndarray, u: np.ndarray, restriction: bool):
    """Per-step context: demand, contact damping on (frozen), restriction possible.

    The restriction code is 0 (T_e = u: restriction off or a non-negative demand, which
    is never restricted) or 1 (negative demand: the branch is decided implicitly, at the
    stage values, by :func:`_restriction_branch`); codes 2 and 3 (branch 1 or 2 frozen)
    are set only by the stage fallback of :func:`_make_resolve`.
    """
    damp = np.abs(x[:, 1]) > p.alpha_bl
    if not restriction:
        return u, damp, np.zeros(u.shape, dtype=np.int8)
    return u, damp, (u < 0).view(np.int8)


def _restriction_branch(u: np.ndarray, minus_tf: np.ndarray, code: np.ndarray) -> np.ndarray:
    """Branch of T_e = max(u, min(-T_f, 0)) (Eq. 4.12): 0 at u, 1 at -T_f, 2 at 0.

    ``code`` (see :func:`_switches`): 0 branch 0, 1 implicit (then u < 0), 2 / 3 branch
    1 / 2 frozen.
    """
    # for u < 0: -T_f <= u -> 0; u < -T_f < 0 -> 1; -T_f >= 0 -> 2
    free = (minus_tf > u) * (1 + (minus_tf >= 0))
    if code.max() <= 1:
        return free * code
    return np.where(code == 1, free, np.maximum(code - 1, 0))


def _clutch_spring(p: DrivelineParams, dcl: np.ndarray) -> np.ndarray:
    """:func:`clutch_torque` without validation, for the hot path."""
    a = np.abs(dcl)
    mag = p.k_cl1 * np.minimum(a, p.alpha_cl1)
    mag += p.k_cl2 * np.maximum(np.minimum(a, p.alpha_cl2) - p.alpha_cl1, 0.0)
    mag += p.k_cl3 * np.maximum(a - p.alpha_cl2, 0.0)
    return np.copysign(mag, dcl)


def _friction_torque(p: DrivelineParams, x: np.ndarray) -> np.ndarray:
    """T_f = T_cl + b_e omega_e (clutch spring plus friction plus engine damping) [N m]."""
    return _clutch_spring(p, x[:, 0]) + p.c_cl * (x[:, 3] - x[:, 4]) + p.b_e * x[:, 3]


def _restriction_violation(u: np.ndarray, minus_tf: np.ndarray, branch: int) -> np.ndarray:
    """How far [N m] a state with -T_f is from the region of restriction ``branch``."""
    if branch == 0:  # T_e = u needs u >= min(-T_f, 0)
        return np.maximum(np.minimum(minus_tf, 0.0) - u, 0.0)
    if branch == 1:  # T_e = -T_f needs u <= -T_f <= 0
        return np.maximum(u - minus_tf, 0.0) + np.maximum(minus_tf, 0.0)
    return np.maximum(-minus_tf, 0.0) + np.maximum(u, 0.0)  # T_e = 0 needs -T_f >= 0 > u


def _make_resolve(p: DrivelineParams):
    """Stage fallback where Newton cycles around a corner of restriction and clutch stop.

    Where the restriction kink (T_f = -u or T_f = 0) meets the clutch-stop kink, Newton
    can alternate between (stop off, restricted) and (stop on, unrestricted) while the
    solution is (stop on, restricted). For the stuck records, each restriction branch
    is frozen in turn with the clutch stop still implicit, and the candidate whose
    solution lies in (or nearest to) its branch's region is kept.
    """

    def resolve(solve, base, y, ctx):
        u, damp, code = ctx
        best = np.array(y)
        best_v = np.full(y.shape[0], np.inf)
        for branch, frozen_code in ((0, 0), (1, 2), (2, 3)):
            cand_ctx = (u, damp, np.where(code == 1, frozen_code, code).astype(np.int8))
            cand = np.full_like(y, np.nan)
            try:
                cand = solve(base, y, cand_ctx)
            except RuntimeError:  # rare: solve the records one by one
                for i in range(y.shape[0]):
                    try:
                        cand[i] = solve(base[i : i + 1], y[i : i + 1], _take_ctx(cand_ctx, i))[0]
                    except RuntimeError:
                        pass
            v = _restriction_violation(u, -_friction_torque(p, cand), branch)
            v = np.where(np.isfinite(v), v, np.inf)
            take = v < best_v
            best[take], best_v[take] = cand[take], v[take]
        if not np.all(np.isfinite(best_v)):
            raise RuntimeError(
                "implicit stage did not converge on any branch of the torque restriction; "
                "reduce dt or raise substeps"
            )
        return best

    return resolve


def _take_ctx(ctx: tuple[np.ndarray, ...], i: int) -> tuple[np.ndarray, ...]:
    return tuple(c[i : i + 1] for c in ctx)


def _make_evaluate(p: DrivelineParams):
    """Batch right-hand side ``f(x, (u, damp, restr))`` and its mode index.

    ``u`` is the delayed demand held over the step; ``damp`` (bool) is frozen at the
    state at the start of each step and ``restr`` marks the records whose demand is
    negative (see :func:`_switches`):

    * ``damp``: whether the backlash contact damping c_bl acts. Eq. (4.7) switches the
      term c_bl dDelta/dt on discontinuously at contact; an implicit stage across that
      jump can have no solution (the damper reverses the approach within one step), so
      only the continuous spring k_bl (Delta -+ alpha_bl) is switched implicitly. The
      error of freezing it is confined to the steps in which it changes.
    * the torque restriction T_e = max(u, min(-T_f(x), 0)) is evaluated implicitly, at
      the stage values, with its branch (0: T_e = u; 1: T_e = -T_f; 2: T_e = 0) part of
      the mode. It must not be frozen: T_f contains the clutch-stop torque, which is
      impulsive in a step where the clutch hits its stop, and a branch 1 frozen over
      that step would feed the impulse into the engine torque unbounded by the demand
      (T_e far below u), an error that does not shrink with the step.

    Mode = clutch segment (0, 1, 2) + 3 * spring contact + 6 * damp + 12 * branch.
    """
    k1, k2, k3 = p.k_cl1, p.k_cl2, p.k_cl3
    a1, a2, abl = p.alpha_cl1, p.alpha_cl2, p.alpha_bl
    tr, kd, c_bl = p.t_r, p.drag_coefficient, p.c_bl
    inv_je, inv_jt, inv_jco, inv_jv = 1 / p.J_e, 1 / p.J_t, 1 / p.J_co, 1 / p.J_v

    def evaluate(x: np.ndarray, ctx: tuple[np.ndarray, np.ndarray, np.ndarray]):
        u, damp, restr = ctx
        dcl, dbl, ds, we, wt, wco, ww = x.T
        a = np.abs(dcl)
        # continuous odd clutch curve: k1 min(a, a1) + k2 (min(a, a2) - a1)_+ + k3 (a - a2)_+
        mag = k1 * np.minimum(a, a1)
        mag += k2 * np.maximum(np.minimum(a, a2) - a1, 0.0)
        mag += k3 * np.maximum(a - a2, 0.0)
        t_cl = np.copysign(mag, dcl)
        t_cl += p.c_cl * (we - wt)
        rate_bl = wt / tr - wco
        pen = np.abs(dbl) - abl
        contact = pen > 0
        t_ts = p.k_bl * np.copysign(np.maximum(pen, 0.0), dbl)
        t_ts += c_bl * damp * rate_bl
        t_w = p.k_s * ds
        if p.c_s:
            t_w += p.c_s * (wco - ww)
        mode = (a > a1).view(np.int8) + (a > a2) + 3 * contact + 6 * damp
        if restr.any():
            minus_tf = -(t_cl + p.b_e * we)
            branch = _restriction_branch(u, minus_tf, restr)
            t_e = np.where(branch == 0, u, np.where(branch == 1, minus_tf, 0.0))
            mode += 12 * branch
        else:
            t_e = u
        f = np.empty_like(x)
        f[:, 0] = we - wt
        f[:, 1] = rate_bl
        f[:, 2] = wco - ww
        f[:, 3] = (t_e - t_cl - p.b_e * we) * inv_je
        f[:, 4] = (t_cl - t_ts / tr - p.b_t * wt) * inv_jt
        f[:, 5] = (t_ts - t_w - p.b_co * wco) * inv_jco
        f[:, 6] = (t_w - (kd * np.abs(ww) + p.b_eq) * ww) * inv_jv
        return f, mode, (-2.0 * kd * inv_jv) * np.abs(ww)

    def mode_of(x: np.ndarray, ctx: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
        u, damp, restr = ctx
        a = np.abs(x[:, 0])
        contact = np.abs(x[:, 1]) > abl
        mode = (a > a1).view(np.int8) + (a > a2) + 3 * contact + 6 * damp
        if restr.any():
            mode += 12 * _restriction_branch(u, -_friction_torque(p, x), restr)
        return mode

    evaluate.mode_of = mode_of
    jacs = np.array(
        [
            _jacobian(p, k, bool(c), r, p.c_bl * dmp)
            for r in range(3)
            for dmp in range(2)
            for c in range(2)
            for k in (k1, k2, k3)
        ]
    )
    return evaluate, jacs


# Newton tolerance on the stage residual, per state (angles in rad, speeds in rad/s). The
# speed rows carry round-off of k_cl3 * eps * alpha_cl2 * h / J_t ~ 1e-8 rad/s.
_ATOL = np.array([1e-12, 1e-12, 1e-12, 1e-7, 1e-7, 1e-7, 1e-8])


def _outputs(p: DrivelineParams, states: np.ndarray, engine_demand: np.ndarray, restriction: bool):
    """Internal torques from stored states (records x samples x 7)."""
    dcl, dbl, ds, we, wt, wco, ww = np.moveaxis(states, -1, 0)
    t_cl = p.c_cl * (we - wt) + clutch_torque(dcl, p)
    t_ts = backlash_torque(dbl, wt / p.t_r - wco, p)
    t_w = p.c_s * (wco - ww) + p.k_s * ds
    t_e = torque_restriction(engine_demand, t_cl, we, p) if restriction else engine_demand
    return t_cl, t_ts, t_w, aerodynamic_drag(ww, p), t_e


def _initial_state(p: DrivelineParams, initial_state: Any, records: int) -> tuple[np.ndarray, Any]:
    """Initial states (records x 7) and the torque that held them before t = 0."""
    if initial_state is None:
        return np.zeros((records, N_STATES)), 0.0
    arr = np.asarray(initial_state, dtype=float)
    if arr.ndim == 0:
        if not np.isfinite(arr):
            raise ValueError(f"initial_state must be finite, got {initial_state!r}")
        return np.tile(steady_state(p, float(arr)), (records, 1)), float(arr)
    if arr.ndim == 1 and arr.shape[0] != N_STATES:
        raise ValueError(
            f"initial_state must be None, a torque (N m), a state of length {N_STATES} or "
            f"records x {N_STATES}, got shape {arr.shape}"
        )
    arr = np.broadcast_to(arr, (records, N_STATES)) if arr.ndim == 1 else arr
    if arr.shape != (records, N_STATES):
        raise ValueError(
            f"initial_state must have shape ({records}, {N_STATES}) to match the records, "
            f"got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError("initial_state must be finite")
    return np.array(arr, dtype=float), None


def _progress_bar(progress: bool | None, total: int, work: int, desc: str):
    if progress is None:
        progress = work >= 5_000_000
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="sample")


def _run(
    p: DrivelineParams,
    x0: np.ndarray,
    n_samples: int,
    dt: float,
    substeps: int,
    restriction: bool,
    demand_at,
    progress: bool | None,
    desc: str,
):
    """Integrate the batch; ``demand_at(k, x)`` gives the engine demand over step k."""
    evaluate, jacs = _make_evaluate(p)
    stepper = ModeNewtonSDIRK2(
        evaluate,
        jacs,
        dt / substeps,
        _ATOL,
        smooth_index=6,
        mode_of=evaluate.mode_of,
        resolve=_make_resolve(p),
    )
    records = x0.shape[0]
    states = np.empty((records, n_samples, N_STATES))
    applied = np.empty((records, n_samples))
    x = x0.copy()
    states[:, 0] = x
    bar = _progress_bar(progress, n_samples, records * n_samples * substeps, desc)
    for k in range(n_samples):
        u = demand_at(k, x)
        applied[:, k] = u
        if k == n_samples - 1:
            break
        for _ in range(substeps):
            x = stepper.step(x, _switches(p, x, u, restriction))
        states[:, k + 1] = x
        if bar is not None and (k + 1) % 64 == 0:
            bar.update(64)
    if bar is not None:
        bar.update(n_samples - bar.n)
        bar.close()
    return states, applied, (stepper.iterations, stepper.resolved)


def _result(
    p, states, applied, demand, dt, substeps, restriction, n_delay, iters, outputs=None,
    **extra,
):  # fmt: skip
    """The :class:`DrivelineResult`; ``states`` is records x samples x 7, or 7 x records x
    samples with ``outputs`` (the torques) already computed (the numba engine)."""
    if outputs is None:
        t_cl, t_ts, t_w, t_l, t_e = _outputs(p, states, applied, restriction)
        sig = {name: np.ascontiguousarray(states[..., i]) for i, name in enumerate(STATE_NAMES)}
        final = states[:, -1].copy()
    else:
        t_cl, t_ts, t_w, t_l, t_e = outputs
        sig = dict(zip(STATE_NAMES, states, strict=True))
        final = np.ascontiguousarray(states[:, :, -1].T)
    meta = {
        "dt": dt,
        "substeps": substeps,
        "delay_samples": n_delay,
        "delay": n_delay * dt,
        "torque_restriction": restriction,
        "newton_iterations": iters[0],
        "corner_resolves": iters[1],
        "J_v_inverse": 1.0 / p.J_v,
        "b_eq": p.b_eq,
        "integrator": "L-stable SDIRK2 (Alexander 1977), mode-exact Newton",
    }
    meta.update(extra.pop("meta", {}))
    return DrivelineResult(
        t=np.arange(applied.shape[1]) * dt,
        clutch_torque=t_cl,
        transmission_torque=t_ts,
        shaft_torque=t_w,
        drag_torque=t_l,
        engine_torque=t_e,
        torque_demand=demand,
        final_state=final,
        meta=meta,
        **sig,
        **extra,
    )


def _check_common(params, dt, substeps):
    p = _params(params)
    dt = check_positive(dt, "dt")
    substeps = check_int(substeps, "substeps", minimum=1)
    return p, dt, substeps


def simulate(
    params: DrivelineParams | None,
    torque: Any,
    dt: float,
    *,
    initial_state: Any = None,
    torque_restriction: bool = True,
    substeps: int = 1,
    progress: bool | None = None,
) -> DrivelineResult:
    """Simulate the nonlinear driveline (Eq. 4.1-4.12) for a batch of torque demands.

    The demand ``torque[:, k]`` is held over ``[t_k, t_k + dt)``, delayed by
    ``round(tau_d / dt)`` samples and passed through the negative torque restriction
    (Eq. 4.12) before it drives the engine. All records are integrated together by an
    L-stable second-order SDIRK method with Newton iterations that use the exact Jacobian
    of the active piecewise-linear segment (``npqft.plants._batch``); the clutch stop
    (k_cl3 = 1e10 N m/rad, an eigenvalue near 1e6 rad/s) is handled stably at any step.

    Parameters
    ----------
    params : DrivelineParams or None
        Table 7.1 values when None.
    torque : array_like, shape (records, samples) or (samples,)
        Engine torque demand [N m]; 1-D means one record. At least 2 samples.
    dt : float
        Sample interval [s].
    initial_state : None, float or array_like, optional
        None: at rest with the backlash in the middle of its gap and zero demand before
        t = 0. A float T0: the steady state under T0 N m (:func:`steady_state`), with the
        demand before t = 0 equal to T0. An array (7,) or (records, 7): those states, with
        the demand before t = 0 equal to ``torque[:, 0]``.
    torque_restriction : bool
        Apply the negative torque restriction of Sect. 4.2.6 (default True).
    substeps : int
        Integrator steps per sample (step ``dt / substeps``). With 1 at dt = 0.01 s the
        wheel speed of tip-in / tip-out launches, with and without the restriction
        acting, agrees with a Radau solution of the model with an inelastic clutch stop
        to 0.03-0.05 % of its range (tests/test_driveline.py); against the stop as
        printed, which Radau resolves as rattling, restricted tip-outs differ by
        0.14-0.36 % (see the module docstring).
    progress : bool or None
        tqdm progress bar (``tqdm.auto``, on stderr); None shows it only for batches of
        more than 5e6 record-steps, i.e. not for the 525 x 4096 set of Chapter 7. Pass
        False in notebooks.

    Returns
    -------
    DrivelineResult
        States and internal torques, records x samples.

    Raises
    ------
    ValueError
        Non-finite or badly shaped ``torque``, ``dt <= 0``, bad ``initial_state``.

    Examples
    --------
    >>> res = simulate(None, np.full(500, 50.0), 0.01)
    >>> res.wheel_speed.shape
    (1, 500)
    """
    p, dt, substeps = _check_common(params, dt, substeps)
    demand = as_2d_float(torque, "torque")
    records, n = demand.shape
    if n < 2:
        raise ValueError(f"torque must have at least 2 samples per record, got {n}")
    x0, hold = _initial_state(p, initial_state, records)
    n_delay = int(round(p.tau_d / dt))
    before = demand[:, :1] if hold is None else np.full((records, 1), hold)
    delayed = np.concatenate([np.repeat(before, n_delay, axis=1), demand], axis=1)[:, :n]
    delayed = np.ascontiguousarray(delayed)

    states, applied, iters = _run(
        p,
        x0,
        n,
        dt,
        substeps,
        bool(torque_restriction),
        lambda k, x: delayed[:, k],
        progress,
        "driveline",
    )
    return _result(
        p, states, applied, demand, dt, substeps, bool(torque_restriction), n_delay, iters
    )
