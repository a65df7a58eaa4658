"""Closed loop around the nonlinear driveline (:func:`simulate_closed_loop`): the controller
and prefilter discretised by Tustin (:func:`_discrete_ss`) and the sample-by-sample loop."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..._validate import as_2d_float, describe
from .._fields import batch_signal as _signal
from ._kernel import check_engine
from ._kernel import run as run_kernel
from ._linear import steady_state
from ._params import N_STATES, DrivelineParams
from ._simulate import _ATOL, DrivelineResult, _check_common, _make_evaluate, _result, _run


def _discrete_ss(sys: Any, name: str, dt: float):
    """(A, B, C, D) arrays of a SISO LTI system discretised by Tustin at dt."""
    import control

    if sys is None:
        return None
    if not isinstance(sys, control.TransferFunction | control.StateSpace):
        raise TypeError(
            f"{name} must be a control.TransferFunction (or StateSpace), got {describe(sys)}"
        )
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO, got {sys.ninputs} inputs, {sys.noutputs} outputs")
    if isinstance(sys, control.TransferFunction):
        num = np.trim_zeros(np.atleast_1d(np.squeeze(sys.num[0][0])), "f")
        den = np.trim_zeros(np.atleast_1d(np.squeeze(sys.den[0][0])), "f")
        if num.size > den.size:
            raise ValueError(f"{name} must be proper (numerator degree <= denominator), got {sys}")
    if sys.isdtime(strict=True):
        if not np.isclose(sys.dt, dt):
            raise ValueError(f"{name} is discrete with dt={sys.dt}, expected the loop's dt={dt}")
        d = sys
    else:
        d = control.sample_system(sys, dt, method="tustin")
    s = control.ss(d)
    return (
        np.asarray(s.A, float),
        np.asarray(s.B, float)[:, 0],
        np.asarray(s.C, float)[0],
        float(np.asarray(s.D, float)[0, 0]),
    )


def simulate_closed_loop(
    params: DrivelineParams | None,
    controller: Any,
    reference: Any,
    dt: float,
    *,
    prefilter: Any = None,
    output_disturbance: Any = None,
    input_disturbance: Any = None,
    operating_point: float | None = None,
    torque_restriction: bool = True,
    substeps: int = 1,
    progress: bool | None = None,
    engine: str = "auto",
    threads: int | None = None,
    output_only: bool = False,
) -> DrivelineResult | np.ndarray:
    """Two-degree-of-freedom QFT loop around the nonlinear driveline (Fig. 7.1, Sect. 7.9).

    At each sample t_k::

        y_k = wheel_speed(t_k) + d_o[k]                     measured output
        e_k = F{r - w0}[k] - (y_k - w0)                     prefiltered error
        u_k = T0 + G{e}[k] + d_i[k]                         torque demand
        engine torque = restriction(u_{k - round(tau_d/dt)}) held over [t_k, t_k+1)

    ``F`` and ``G`` are continuous transfer functions discretised by Tustin at ``dt``.

    Operating point: the thesis identifies the LTIE set from torque demand (N m) to
    wheel speed (rad/s) around launch manoeuvres of 50-150 N m (Sect. 7.3), i.e. for
    deviations about a moving operating point; its frequency responses carry no DC
    information. ``operating_point=T0`` starts the plant in the steady state under T0 N m
    (wheel speed w0) and lets the controller act on deviations about it, with T0 as the
    feed-forward torque: ``u = T0 + G e``. ``operating_point=None`` (default) is the
    absolute loop from rest (T0 = 0, w0 = 0). With an integrating G both give the same
    steady state; with a non-integrating G only the first removes the offset at T0.

    Parameters
    ----------
    params : DrivelineParams or None
        Table 7.1 values when None.
    controller : control.TransferFunction
        G(s), proper, SISO, continuous (or discrete with the same dt), N m per rad/s.
    reference : array_like, (records, samples) or (samples,)
        Wheel-speed demand r [rad/s], absolute.
    dt : float
        Sample interval of the loop [s].
    prefilter : control.TransferFunction, optional
        F(s); identity when None.
    output_disturbance, input_disturbance : array_like, optional
        d_o added to the measured wheel speed [rad/s]; d_i added to the torque demand
        before the delay [N m]. Broadcast to the reference's shape.
    operating_point : float or None
        Steady engine torque T0 [N m] (see above).
    torque_restriction, substeps, progress, engine
        As in :func:`simulate`.
    threads : int or None
        Threads of the compiled kernel (``engine="numba"``), each integrating its own blocks
        of records (records are independent, so the result does not depend on it, bit for
        bit). None uses every core for batches of at least 16 records per core; pass 1 where
        the caller already runs in parallel (the Monte-Carlo workers do).
    output_only : bool
        Return only the measured output ``y`` (records x samples ndarray, the same numbers
        as ``result.output``). With the compiled engine the states and torques are then
        not stored (about a quarter of the memory written: faster for large batches such
        as the Monte-Carlo chunks of :func:`npqft.verify.monte_carlo`).

    Returns
    -------
    DrivelineResult or ndarray
        With ``reference`` and ``output`` set, and ``torque_demand`` = u (before delay);
        the ``output`` array alone with ``output_only=True``.

    Examples
    --------
    >>> import control, numpy as np
    >>> G = control.tf([10.0, 10.0], [1.0, 0.0])
    >>> r = np.full((2, 200), 5.0)
    >>> res = simulate_closed_loop(None, G, r, 0.01, progress=False)
    >>> y = simulate_closed_loop(None, G, r, 0.01, progress=False, output_only=True)
    >>> y.shape, bool(np.array_equal(y, res.output))
    ((2, 200), True)
    """
    p, dt, substeps = _check_common(params, dt, substeps)
    r = as_2d_float(reference, "reference")
    records, n = r.shape
    if n < 2:
        raise ValueError(f"reference must have at least 2 samples per record, got {n}")
    g = _discrete_ss(controller, "controller", dt)
    if g is None:
        raise TypeError("controller must be a control.TransferFunction, got None")
    f = _discrete_ss(prefilter, "prefilter", dt)
    d_o = _signal(output_disturbance, "output_disturbance", (records, n))
    d_i = _signal(input_disturbance, "input_disturbance", (records, n))
    if operating_point is None:
        t0, w0 = 0.0, 0.0
        x0 = np.zeros((records, N_STATES))
    else:
        t0 = float(operating_point)
        if not np.isfinite(t0):
            raise ValueError(
                f"operating_point must be a finite torque in N m, got {operating_point!r}"
            )
        x_ss = steady_state(p, t0)
        x0 = np.tile(x_ss, (records, 1))
        w0 = float(x_ss[6])
    n_delay = int(round(p.tau_d / dt))
    demand = np.empty((records, n))
    output = np.empty((records, n))
    xg = np.zeros((records, g[0].shape[0]))
    xf = np.zeros((records, f[0].shape[0])) if f is not None else None
    rd = r - w0
    if check_engine(engine) == "numba":
        _, jacs = _make_evaluate(p)
        closed = {"n_delay": n_delay, "t0": t0, "w0": w0, "g": g, "f": f,
                  "d_o": np.ascontiguousarray(d_o), "d_i": np.ascontiguousarray(d_i)}  # fmt: skip
        states, applied, iters, demand, output, outputs = run_kernel(
            p, x0, n, dt, substeps, bool(torque_restriction), jacobians=jacs, atol=_ATOL,
            drive=np.ascontiguousarray(rd), closed=closed, progress=progress, threads=threads,
            keep=not output_only,
        )  # fmt: skip
        if output_only:
            return output
        return _result(
            p, states, applied, demand, dt, substeps, bool(torque_restriction), n_delay,
            iters, outputs=outputs, reference=r, output=output,
            meta={"operating_point": t0, "operating_wheel_speed": w0, "engine": "numba"},
        )  # fmt: skip

    def demand_at(k: int, x: np.ndarray) -> np.ndarray:
        nonlocal xg, xf
        y = x[:, 6] + d_o[:, k]
        output[:, k] = y
        if f is not None:
            rf = xf @ f[2] + f[3] * rd[:, k]
            xf = xf @ f[0].T + np.outer(rd[:, k], f[1])
        else:
            rf = rd[:, k]
        e = rf - (y - w0)
        u = t0 + xg @ g[2] + g[3] * e + d_i[:, k]
        xg = xg @ g[0].T + np.outer(e, g[1])
        demand[:, k] = u
        return demand[:, k - n_delay] if k >= n_delay else np.full(records, t0)

    states, applied, iters = _run(
        p, x0, n, dt, substeps, bool(torque_restriction), demand_at, progress, "closed loop"
    )
    if output_only:
        return output
    return _result(
        p,
        states,
        applied,
        demand,
        dt,
        substeps,
        bool(torque_restriction),
        n_delay,
        iters,
        reference=r,
        output=output,
        meta={"operating_point": t0, "operating_wheel_speed": w0, "engine": "numpy"},
    )
