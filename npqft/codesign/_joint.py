"""The joint floor of the tracking-envelope excursion: both borders at once (issue 13).

:func:`npqft.codesign.envelope_floor` bounds each border on its own (the delay after the step
up, full braking after the step down); full braking takes the wheel speed far below the lower
border, so no single run is at both borders' floor at once. This module computes the floor
of the *joint* problem by trajectory optimisation: the smallest worst excursion outside
``[T_L r, T_U r]`` over every torque-demand sequence after the step.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
import pandas as pd

from .._validate import as_2d_float, check_int, check_positive, describe

__all__ = ["JointFloor", "joint_floor"]


@dataclass(frozen=True)
class JointFloor:
    """The smallest worst excursion on both borders together, per record.

    Attributes
    ----------
    records : tuple of str
    excursion : ndarray (records,)
        The joint floor: the worst excursion outside ``[T_L r, T_U r]`` after the step of the
        best demand found, output units.
    side : tuple of str
        Where that worst excursion is: ``"above"`` (``T_U``) or ``"below"`` (``T_L``).
    time_after : ndarray (records,)
        Its time after the step, s.
    demand : ndarray (records, samples)
        The best demand found, at every sample from the step on (piecewise constant on
        the last grid), N m.
    start_excursion : dict of str -> ndarray (records,)
        The worst excursion of each starting demand (``"full braking"`` and the caller's
        starts, projected on the grid) before optimisation.
    grid : float
        Length of each piece of the demand, s.
    step_time : float
    iterations : ndarray (records,)
        SLSQP iterations, summed over the starts and the constraint exchanges.
    converged : ndarray (records,) of bool
        SLSQP reported success on the best start and no sample outside the final
        constraint set exceeds the epigraph level.
    tolerance : float
        Convergence tolerance of the epigraph level (output units); the grid adds its own
        error (see :func:`joint_floor`).
    unit : str
    seconds : float
        CPU seconds.
    """

    records: tuple[str, ...]
    excursion: np.ndarray
    side: tuple[str, ...]
    time_after: np.ndarray
    demand: np.ndarray = field(repr=False)
    start_excursion: dict = field(repr=False)
    grid: float
    step_time: float
    iterations: np.ndarray
    converged: np.ndarray
    tolerance: float
    unit: str = "rad/s"
    seconds: float = field(default=0.0, compare=False)

    @property
    def worst(self) -> float:
        """The largest per-record joint floor of these records."""
        return float(np.max(self.excursion)) if self.excursion.size else 0.0

    @property
    def worst_record(self) -> int:
        return int(np.argmax(self.excursion))

    @property
    def ok(self) -> bool:
        """True: every record's optimisation converged to a finite floor."""
        return bool(np.all(np.isfinite(self.excursion)) and np.all(self.converged))

    @property
    def message(self) -> str:
        k = self.worst_record
        head = (
            f"joint floor {self.worst:.4g} {self.unit} (record {self.records[k]}, "
            f"{self.side[k]} the envelope {self.time_after[k]:.2f} s after the step)"
        )
        if self.ok:
            return head + ": no causal controller keeps these records closer to both borders"
        bad = [r for r, c in zip(self.records, self.converged, strict=True) if not c]
        return head + f"; not converged on {', '.join(bad)}: raise maxiter or try more starts"

    def table(self) -> pd.DataFrame:
        """One row per record: the joint floor, where, and each start's excursion."""
        cols = {
            "record": self.records,
            f"joint floor [{self.unit}]": self.excursion,
            "side": self.side,
            "after the step [s]": self.time_after,
        }
        for name, v in self.start_excursion.items():
            cols[f"start: {name} [{self.unit}]"] = v
        cols["converged"] = self.converged
        return pd.DataFrame(cols)

    def summary(self) -> dict:
        k = self.worst_record
        return {
            "joint_floor": self.worst,
            "worst_record": self.records[k],
            "side": self.side[k],
            "time_after": float(self.time_after[k]),
            "per_record": {r: float(e) for r, e in zip(self.records, self.excursion, strict=True)},
            "starts": {
                n: {r: float(e) for r, e in zip(self.records, v, strict=True)}
                for n, v in self.start_excursion.items()
            },  # fmt: skip
            "grid": self.grid,
            "tolerance": self.tolerance,
            "converged": bool(np.all(self.converged)),
            "iterations": int(np.sum(self.iterations)),
        }


class _Problem:
    """One record: demand on the grid -> excursions after the step, and their Jacobian."""

    def __init__(self, sim, hold, lower, upper, knots, scale, fd_step):
        self.sim, self.hold, self.lower, self.upper = sim, hold, lower, upper
        self.knots, self.scale, self.h = knots, scale, fd_step  # knots: start index per piece
        self.m = lower.size + 1  # simulated samples: one before the step, then the window
        self._key, self._val = None, None

    def expand(self, v: np.ndarray) -> np.ndarray:
        """Demands (batch, knots) in N m -> samples (batch, m), the first the hold."""
        v = np.atleast_2d(v)
        u = np.empty((v.shape[0], self.m))
        u[:, 0] = self.hold
        u[:, 1:] = np.repeat(v, np.diff(np.r_[self.knots, self.m - 1]), axis=1)
        return u

    def outputs(self, v: np.ndarray) -> np.ndarray:
        return self.sim(self.expand(v), self.hold)[:, 1:]

    def distances(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(y - T_U r, T_L r - y) per sample for demand ``v`` (knots,)."""
        y = self.outputs(v)[0]
        return y - self.upper, self.lower - y

    def worst(self, v: np.ndarray) -> tuple[float, int, str]:
        up, down = self.distances(v)
        k_up, k_dn = int(np.argmax(up)), int(np.argmax(down))
        if up[k_up] >= down[k_dn]:
            return max(float(up[k_up]), 0.0), k_up, "above"
        return max(float(down[k_dn]), 0.0), k_dn, "below"

    def values(self, v: np.ndarray, lo: np.ndarray, hi: np.ndarray):
        """Outputs and forward (backward at the upper bound) differences, cached per ``v``."""
        key = v.tobytes()
        if key != self._key:
            n = v.size
            step = np.where(v + self.h <= hi, self.h, -self.h)
            batch = np.repeat(v[None, :], n + 1, axis=0)
            batch[1 + np.arange(n), np.arange(n)] += step
            y = self.outputs(batch)
            self._key, self._val = key, (y[0], (y[1:] - y[0]) / step[:, None])
        return self._val


def _solve(prob: _Problem, v0, lo, hi, maxiter, tol, rounds=6):
    """Epigraph SLSQP (min s, s >= distance_k on both borders) with constraint exchange.

    The constraint set starts at the samples within ``band`` of the start's worst and
    every 10th sample; after each solve the samples whose distance exceeds ``s`` are added
    and the solve restarts from its result, until none does.
    """
    from scipy.optimize import minimize

    sc = prob.scale
    n = v0.size
    up, dn = prob.distances(v0)
    s0 = max(float(up.max()), float(dn.max()))
    band = max(0.5 * abs(s0), 10 * tol)
    idx = np.arange(up.size)
    act_up = set(idx[(up >= s0 - band)].tolist()) | set(idx[::10].tolist())
    act_dn = set(idx[(dn >= s0 - band)].tolist()) | set(idx[::10].tolist())
    z = np.r_[v0 / sc, s0]
    iters, success = 0, False
    for _ in range(rounds):
        a_up, a_dn = np.array(sorted(act_up)), np.array(sorted(act_dn))

        def cons(z, a_up=a_up, a_dn=a_dn):
            y, _ = prob.values(z[:n] * sc, lo, hi)
            return np.r_[z[n] - (y[a_up] - prob.upper[a_up]), z[n] - (prob.lower[a_dn] - y[a_dn])]

        def cons_jac(z, a_up=a_up, a_dn=a_dn):
            _, dy = prob.values(z[:n] * sc, lo, hi)
            j = np.empty((a_up.size + a_dn.size, n + 1))
            j[: a_up.size, :n] = -dy[:, a_up].T * sc
            j[a_up.size :, :n] = dy[:, a_dn].T * sc
            j[:, n] = 1.0
            return j

        res = minimize(
            lambda z: z[n], z, jac=lambda z: np.r_[np.zeros(n), 1.0], method="SLSQP",
            bounds=[(a / sc, b / sc) for a, b in zip(lo, hi, strict=True)] + [(None, None)],
            constraints=[{"type": "ineq", "fun": cons, "jac": cons_jac}],
            options={"maxiter": maxiter, "ftol": tol},
        )  # fmt: skip
        iters += int(res.nit)
        z = np.r_[np.clip(res.x[:n] * sc, lo, hi) / sc, res.x[n]]
        up, dn = prob.distances(z[:n] * sc)
        s = max(float(up.max()), float(dn.max()))
        new_up = set(idx[up > z[n] + tol].tolist()) - act_up
        new_dn = set(idx[dn > z[n] + tol].tolist()) - act_dn
        success = bool(res.success)
        if not new_up and not new_dn:
            break
        act_up |= new_up | set(idx[up >= s - band].tolist())
        act_dn |= new_dn | set(idx[dn >= s - band].tolist())
        z[n] = s
        success = False
    return z[:n] * sc, iters, success


def _driveline_sim(params: Any, dt: float) -> Callable:
    """The nominal driveline from the steady state under ``hold``: ``sim(u, hold) -> y``.

    ``simulate_closed_loop`` with G = 0 runs the compiled kernel: ``u = T0 + d_i`` with
    ``T0 = hold`` (also the demand before t = 0), delayed and cut by Eq. 4.12.
    """
    from ..plants.driveline import simulate_closed_loop

    zero = control.ss([], [], [], [[0.0]])

    def sim(u: np.ndarray, hold: float) -> np.ndarray:
        return simulate_closed_loop(params, zero, np.zeros_like(u), dt,
                                    operating_point=hold, input_disturbance=u - hold,
                                    output_only=True, threads=1, progress=False)  # fmt: skip

    return sim


def _applied_braking(params: Any, dt: float, hold: np.ndarray, braking: np.ndarray) -> np.ndarray:
    """Full braking as the torque Eq. 4.12 lets through, one delay earlier.

    A demand below :math:`-T_f` is cut to it, so the optimiser's differences would see no
    change there; the run's own engine torque, advanced by the delay, is the same run with
    every demand on the edge of the restriction, where a forward difference sees it.
    """
    from ..plants import driveline

    p = params if params is not None else driveline.DrivelineParams()
    nd = int(round(p.tau_d / dt))
    out = np.empty_like(braking)
    for i, h in enumerate(hold):
        u = np.c_[np.full(1, h), braking[i : i + 1]]
        x0 = driveline.steady_state(p, h)[None, :]
        te = driveline.simulate(p, u, dt, initial_state=x0, progress=False).engine_torque[0, 1:]
        out[i] = np.r_[te[nd:], np.full(nd, te[-1])]
    return out


def joint_floor(
    params: Any,
    reference: Any,
    dt: float,
    tracking_upper: control.TransferFunction,
    tracking_lower: control.TransferFunction,
    *,
    step_time: float,
    hold_torque: Any,
    until: float | None = None,
    grid: float = 0.05,
    peak_torque: float = 250.0,
    brake_torque: float = -400.0,
    starts: Mapping[str, Any] | None = None,
    simulate: Callable[[np.ndarray, float], np.ndarray] | None = None,
    names: Sequence[str] | None = None,
    maxiter: int = 200,
    tol: float = 1e-5,
    fd_step: float = 0.5,
    unit: str = "rad/s",
) -> JointFloor:
    r"""The smallest worst excursion on both borders after a step, by trajectory optimisation.

    For each record, over every torque-demand sequence :math:`u` after ``step_time``
    (piecewise constant on pieces of ``grid`` s, within ``[brake_torque, peak_torque]``; the
    demand before the step is ``hold_torque``, which holds the pre-step steady state the
    plant starts in), minimise

    .. math::

        J(u) = \max_{t_k \ge t_s} \max\big(y_k(u) - (T_U r)_k,\; (T_L r)_k - y_k(u)\big)

    on the nominal plant (the nonlinear driveline of Eq. 4.1-4.12 by default, with its
    delay and the restriction of Eq. 4.12 applied by the model) as the epigraph problem
    :math:`\min s` s.t. :math:`s \ge` each sample's distance on both borders (SLSQP,
    Kraft 1988, with forward-difference Jacobians from one batch run and a constraint
    exchange: samples that exceed :math:`s` are added and the solve restarts) from several
    starts: full braking (the run of :func:`npqft.codesign.envelope_floor`) and each of
    ``starts`` (for example a design's own demand); with several records, the best
    optimum (per N m of hold) scaled to each other record's hold is one more start. The
    result is the best of the starts.

    **Why this is a floor for every causal controller.** On a record, a controller (any G,
    F, generator, of any structure) produces *some* demand sequence within the torque
    limits, and the plant's response to it is that of the open-loop model to the same
    sequence. The optimiser chooses that sequence knowing everything: the whole future of
    the reference and of the envelope. A causal controller knows less (the reference up
    to now; here the reference after the step is the driver's filtered step,
    :func:`npqft.signals.driver_demands`, fixed by the step and the filter's
    :math:`\zeta_0, \omega_0` and level, which a controller could at best infer), so its
    excursion is at least :math:`\min_u J(u)`. Knowing more only helps the optimiser, so
    the bound holds whether or not the future is knowable.

    **Tolerance.** The true floor is the global minimum over *all* sample-by-sample
    demands. This function returns the best local minimum it finds over demands that are
    constant over ``grid``: both make the returned number an *upper* estimate of the
    true floor (a local optimum is above the global one; a coarser demand set can only do
    worse). The epigraph level converges to ``tol``; the grid's effect is measured by
    halving ``grid`` (see the tests and the ch11 page), the starts' spread shows the
    local-minimum effect. The plant is also assumed to be in the steady state under
    ``hold_torque`` at the step (the envelope closes on the reference before it).

    Parameters
    ----------
    params : DrivelineParams or None
        The nominal driveline (Table 7.1 when None); unused with ``simulate``.
    reference : array_like (records, samples)
        Absolute references, 0 before the first step.
    dt : float
        Sample time, s.
    tracking_upper, tracking_lower : control.TransferFunction
        :math:`T_U`, :math:`T_L` (Eq. 7.11, 7.12); the envelope is that of
        :func:`npqft.specs.tracking_envelope` on the whole record.
    step_time : float
        Time of the step the demand is optimised after, s.
    hold_torque : float or array_like (records,)
        The demand before the step, N m (the plant starts in its steady state).
    until : float, optional
        End of the window, s (the record's end when None).
    grid : float or sequence of float
        Length of each piece of the demand, s (rounded to a multiple of ``dt``). A sequence
        (coarse to fine, each a multiple of the next, e.g. ``(0.2, 0.1, 0.05)``) solves on
        each grid in turn from the best demand of the previous one, which the finer grid
        contains: the result can only improve from one grid to the next.
    peak_torque, brake_torque : float
        Limits of the demand, N m; the default brake (-400 N m) is below any friction
        torque the restriction (Eq. 4.12) lets through on the Table 7.1 driveline, so it
        stands for full braking.
    starts : mapping of str -> array_like (records, samples after the step), optional
        Further starting demands on the sample grid from ``step_time`` (averaged over each
        piece, clipped to the limits).
    simulate : callable ``(u, hold) -> y``, optional
        Another plant: ``u`` is (batch, m) demands from one sample before the step
        (``u[:, 0] = hold``), ``y`` the outputs at the same samples. None: the driveline.
    names : sequence of str, optional
    maxiter : int
        SLSQP iterations per solve.
    tol : float
        Convergence tolerance of SLSQP and of the constraint exchange, output units.
    fd_step : float
        Step of the forward differences, N m.
    unit : str

    Returns
    -------
    JointFloor

    Examples
    --------
    A first-order plant with a 0.1 s delay, from 1 to 0 at 1 s: during the delay the output
    stays at 1 while the upper border falls to ``exp(-0.1/0.5)``, so the floor is
    ``1 - exp(-0.2) = 0.181`` and the fast plant then follows the envelope.

    >>> import control
    >>> dt, a = 0.01, np.exp(-0.01 / 0.05)
    >>> def sim(u, hold):                     # y' = (u(t - 0.1) - y) / 0.05, ZOH
    ...     ud = np.concatenate([np.full((u.shape[0], 10), hold), u], axis=1)
    ...     y = np.empty_like(u); y[:, 0] = hold
    ...     for k in range(1, u.shape[1]):
    ...         y[:, k] = a * y[:, k - 1] + (1 - a) * ud[:, k - 1]
    ...     return y
    >>> r = np.r_[np.ones(100), np.zeros(200)][None, :]
    >>> tu, tl = control.tf([1.0], [0.5, 1.0]), control.tf([1.0], [0.2, 1.0])
    >>> jf = joint_floor(None, r, dt, tu, tl, step_time=1.0, hold_torque=1.0, simulate=sim,
    ...                  peak_torque=2.0, brake_torque=-1.0, grid=0.1)
    >>> round(jf.worst, 3)
    0.181
    """
    from ..specs import tracking_envelope

    t_cpu = time.process_time()
    dt = check_positive(dt, "dt")
    ref = as_2d_float(reference, "reference")
    n_rec, n = ref.shape
    k_s = int(round(check_positive(step_time, "step_time") / dt))
    k_e = n if until is None else int(round(check_positive(until, "until") / dt))
    if not 0 < k_s < min(k_e, n) - 1:
        raise ValueError(
            f"need 0 < step_time < until <= record length, got step_time={step_time!r}, "
            f"until={until!r} (record {n * dt:g} s)"
        )
    k_e = min(k_e, n)
    grids = np.atleast_1d(np.asarray(grid, dtype=float))
    if grids.ndim != 1 or grids.size == 0 or np.any(~np.isfinite(grids)) or np.any(grids <= 0):
        raise ValueError(f"grid must be a positive length in s or a sequence of them, got {grid!r}")
    pieces = [max(int(round(g / dt)), 1) for g in grids]
    if not (np.isfinite(peak_torque) and np.isfinite(brake_torque) and brake_torque < peak_torque):
        raise ValueError(
            f"need finite brake_torque < peak_torque, got {brake_torque!r}, {peak_torque!r}"
        )
    maxiter = check_int(maxiter, "maxiter", minimum=1)
    tol, fd_step = check_positive(tol, "tol"), check_positive(fd_step, "fd_step")
    hold = np.broadcast_to(np.asarray(hold_torque, dtype=float), (n_rec,))
    rec = tuple(names) if names is not None else tuple(str(i) for i in range(n_rec))
    if len(rec) != n_rec:
        raise ValueError(f"names must have {n_rec} entries, got {len(rec)}")
    if simulate is None:
        sim = _driveline_sim(params, dt)
    elif callable(simulate):
        sim = simulate
    else:
        raise TypeError(f"simulate must be a callable (u, hold) -> y or None, got "
                        f"{describe(simulate)}")  # fmt: skip
    w = k_e - k_s
    braking = np.full((n_rec, w), float(brake_torque))
    if simulate is None:
        braking = _applied_braking(params, dt, hold, braking)
    start_list: dict[str, np.ndarray] = {"full braking": braking}
    for name, u in (starts or {}).items():
        u = as_2d_float(u, f"starts[{name!r}]")
        if u.shape[0] != n_rec or u.shape[1] < w:
            raise ValueError(
                f"starts[{name!r}] must be ({n_rec}, >= {w}) demands from step_time on, got "
                f"{u.shape}"
            )
        start_list[str(name)] = u[:, :w]
    env = tracking_envelope(ref, dt, tracking_upper, tracking_lower, initial=ref[:, 0])
    exc, side, after = np.zeros(n_rec), [], np.zeros(n_rec)
    demand, its, conv = np.zeros((n_rec, w)), np.zeros(n_rec, int), np.zeros(n_rec, bool)
    start_exc = {name: np.zeros(n_rec) for name in start_list}
    scale = max(abs(brake_torque), abs(peak_torque)) / 10.0
    for i in range(n_rec):
        best = None
        for g, piece in enumerate(pieces):
            knots = np.arange(0, w, piece)
            lo = np.full(knots.size, float(brake_torque))
            hi = np.full(knots.size, float(peak_torque))
            prob = _Problem(sim, float(hold[i]), env.lower[i, k_s:k_e], env.upper[i, k_s:k_e],
                            knots, scale, fd_step)  # fmt: skip
            todo = start_list.items() if g == 0 else [("refined", best[1])]
            for name, u in todo:
                v0 = np.clip(np.add.reduceat(u[i] if u.ndim == 2 else u, knots)
                             / np.diff(np.r_[knots, w]), lo, hi)  # fmt: skip
                if g == 0:
                    start_exc[name][i] = prob.worst(v0)[0]
                v, it, ok = _solve(prob, v0, lo, hi, maxiter, tol)
                its[i] += it
                e = prob.worst(v)
                if best is None or e[0] <= best[0][0] + tol:
                    best = (e, prob.expand(v)[0, 1:], ok)
        (e, k, sd), v, ok = best
        exc[i], after[i], demand[i], conv[i] = e, k * dt, v, ok
        side.append(sd)
    if n_rec > 1:  # the best optimum per N m of hold, scaled, as one more start for the others
        j = int(np.argmin(exc / np.maximum(np.abs(hold), 1e-9)))
        knots = np.arange(0, w, pieces[-1])
        lo = np.full(knots.size, float(brake_torque))
        hi = np.full(knots.size, float(peak_torque))
        for i in range(n_rec):
            if i == j or hold[j] == 0:
                continue
            prob = _Problem(sim, float(hold[i]), env.lower[i, k_s:k_e], env.upper[i, k_s:k_e],
                            knots, scale, fd_step)  # fmt: skip
            u = demand[j] * hold[i] / hold[j]
            v0 = np.clip(np.add.reduceat(u, knots) / np.diff(np.r_[knots, w]), lo, hi)
            v, it, ok = _solve(prob, v0, lo, hi, maxiter, tol)
            its[i] += it
            e, k, sd = prob.worst(v)
            if e < exc[i] - tol:
                exc[i], after[i], demand[i], conv[i] = e, k * dt, prob.expand(v)[0, 1:], ok
                side[i] = sd
    return JointFloor(rec, exc, tuple(side), after, demand, start_exc, pieces[-1] * dt,
                      k_s * dt, its, conv, tol, unit, time.process_time() - t_cpu)  # fmt: skip
