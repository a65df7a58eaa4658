"""Chapter 10, §10.4 and Fig. 10.13: bench tests on the nonlinear throttle, the γ sweep.

Private: the public names are re-exported by :mod:`npqft.chapters.ch10`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["step_metrics", "bench_tests", "gamma_sweep"]


def step_metrics(t: Any, y: Any, y0: float, y1: float, band: float = 0.02) -> dict:
    """Overshoot [%], 10-90 % rise time and ``band`` settling time [s] of a step y0 -> y1.

    ``t`` starts at the step. Settling is the last exit from ``y1 ± band |y1 - y0|`` (NaN
    if the response is still outside at the end; rise NaN if 90 % is never reached).

    Examples
    --------
    >>> t = np.linspace(0, 5, 5001)
    >>> m = step_metrics(t, 1 - np.exp(-t), 0.0, 1.0)
    >>> round(m["rise_s"], 3), round(m["settling_s"], 3), m["overshoot_percent"]
    (2.197, 3.913, 0.0)
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    x = (y - y0) / (y1 - y0)
    os_ = max(0.0, float(x.max() - 1.0)) * 100.0
    i10, i90 = np.argmax(x >= 0.1), np.argmax(x >= 0.9)
    rise = float(t[i90] - t[i10]) if x[i90] >= 0.9 and x[i10] >= 0.1 else float("nan")
    out = np.flatnonzero(np.abs(x - 1.0) > band)
    if out.size == 0:
        settle = 0.0
    elif out[-1] == x.size - 1:
        settle = float("nan")
    else:
        settle = float(t[out[-1] + 1])
    return {"overshoot_percent": os_, "rise_s": rise, "settling_s": settle}


def _steps(levels, t_hold, dt):
    lo, hi = levels
    n = int(round(t_hold / dt))
    return np.r_[np.full(n // 2, lo), np.full(n, hi), np.full(n, lo)], n // 2, n


def bench_tests(
    G_z: Any,
    F_z: Any,
    params: Any,
    s: Any,
    plant: Any = None,
    which: tuple = ("step", "random", "sine", "disturbance"),
) -> dict:
    """The §10.4 demands on the nonlinear throttle (discrete G, F at dt, ZOH, 12 V PWM).

    Returns {"step", "random", "sine", "disturbance"} -> ThrottleResult and "metrics" ->
    {"opening", "closing"} -> :func:`step_metrics`. The step demand is ``step_levels[0]``
    for t_test/2, ``step_levels[1]`` for t_test, then ``step_levels[0]`` for t_test.
    """
    from ..plants import throttle

    dt, rng = s.dt, np.random.default_rng(params.seed + 1)
    run = lambda r, **kw: throttle.simulate_closed_loop(  # noqa: E731
        plant, G_z, r, dt, prefilter_z=F_z, actuator_gain=12.0, **kw
    )
    ref, k0, n = _steps(params.step_levels, s.t_test, dt)
    res = {"step": run(ref)}
    y, t = res["step"].sensor_voltage[0], res["step"].t
    lo, hi = params.step_levels
    res["metrics"] = {
        "opening": step_metrics(t[k0 : k0 + n] - t[k0], y[k0 : k0 + n], lo, hi),
        "closing": step_metrics(t[k0 + n :] - t[k0 + n], y[k0 + n :], hi, lo),
    }
    if "random" not in which:
        return res
    n_rand = 4 if params.fast else 12
    lv = rng.uniform(lo, hi, n_rand)
    res["random"] = run(np.repeat(lv, int(round(0.5 / dt))))
    t_sine = 2 * np.pi / params.sine_freq * (0.3 if params.fast else 1.25)
    ts = np.arange(int(round(t_sine / dt))) * dt
    mid, amp = 0.5 * (lo + hi), 0.4 * (hi - lo)
    res["sine"] = run(mid + amp * np.sin(params.sine_freq * ts))
    nd = int(round(2.0 / dt))
    td = np.zeros(nd)
    td[int(1.0 / dt) : int((1.0 + params.disturbance_duration) / dt)] = params.disturbance_torque
    res["disturbance"] = run(np.full(nd, mid), disturbance=td)
    return res


def gamma_sweep(
    templates: Any,
    params: Any,
    nominal_tf: Any,
    s: Any,
    plant: Any = None,
    known: dict | None = None,
):
    """Fig. 10.13: one design per γ in ``s.gammas``, step-tested on the nonlinear throttle.

    ``known`` maps γ to a :class:`Design` already made (reused, not shaped again); the
    others are shaped with half of ``s.maxiter`` generations (at least 8).

    Returns (DataFrame: γ, ok, worst bound margin, and OS / rise / settling for opening and
    closing; dict γ -> Design).
    """
    import pandas as pd

    from .ch10 import design

    rows, designs = [], {}
    for g in s.gammas:
        d = (known or {}).get(g) or design(
            templates, g, params, nominal_tf, s.dt, max(8, s.maxiter // 2)
        )
        m = bench_tests(d.G_z, d.F_z, params, s, plant, which=("step",))["metrics"]
        designs[g] = d
        row = {"γ": g, "γ [dB]": 20 * np.log10(g), "shaping ok": bool(d.shape.ok)}
        row["worst margin [dB]"] = float(np.min(d.margin_db))
        for side in ("opening", "closing"):
            for k, v in m[side].items():
                row[f"{side} {k.replace('_percent', ' [%]').replace('_s', ' [s]')}"] = v
        rows.append(row)
    return pd.DataFrame(rows), designs
