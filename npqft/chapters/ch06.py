"""Chapter 6 (idle-speed control by the nonparametric parameter-space method).

The notebook ``ch06_idle_speed_parameter_space.ipynb``: its parameter schema
(:data:`SCHEMA`), the numbers Chapter 6 prints (:data:`PRINTED`, as
:class:`npqft.chapters.thesis.Printed`) and the chapter helpers:

==============================  ========================================================
:func:`excitation`              bounded random-walk ABV duty records (Fig. 6.2)
:func:`identification_data`     the records: simulated stand-ins, or ``data_file``
:func:`identify`                local smoothing at Ω with detrending (Fig. 6.3)
:func:`step_metrics`            overshoot, rise and settling time of a demand step
:func:`load_step_metrics`       max deviation and recovery time after a load step
:func:`describe_margins`        one line: the margins of a PI beside the printed ones
:func:`closed_loop_runs`        demand and load steps of several controllers, batched
:data:`FIGURES`                 the thesis' figures and what the page does with them
``plot_*``                      Fig. 6.2 (excitation), 6.3 (Nyquist), 6.4 (parameter
                                space), 6.5/6.6 (closed loop), anti-windup, from
                                ``_ch06_plots.py``
==============================  ========================================================

A ``data_file`` is read with :func:`npqft.chapters.load_data`, the loader every chapter
shares (time-column detection, a relative path looked up in the project's ``data/``,
``segments`` and ``detrend`` with one meaning everywhere).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import preprocess, signals
from ..ident import FRFSet, estimate_frfset
from ._ch06_plots import (
    plot_anti_windup,
    plot_closed_loop,
    plot_excitation,
    plot_nyquist,
    plot_parameter_space,
)
from ._params import Param, Schema, data_params, pair, run_params
from ._rig_diagrams import idle_speed_diagram
from .thesis import Printed

__all__ = [
    "SCHEMA",
    "PRINTED",
    "FIGURES",
    "IdentData",
    "excitation",
    "identification_data",
    "identify",
    "step_metrics",
    "load_step_metrics",
    "describe_margins",
    "closed_loop_runs",
    "plot_excitation",
    "plot_nyquist",
    "plot_parameter_space",
    "plot_closed_loop",
    "plot_anti_windup",
    "idle_speed_diagram",
]

#: Ω of §6.3 (13 values, rad/s).
OMEGA = [0.1, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0]

#: Numbers printed in Chapter 6.
PRINTED = {
    "freqs": Printed(OMEGA, "§6.3 (Fig. 6.3)", "rad/s"),
    "gm_db": Printed(34.0, "§6.4 (Fig. 6.4)", "dB"),
    "pm_deg": Printed(76.0, "§6.4 (Fig. 6.4)", "deg"),
    "kp": Printed(2.53e-5, "§6.4, Eq. (6.3)", "duty/RPM"),
    "ki": Printed(6.32e-5, "§6.4, Eq. (6.3)", "duty/(RPM s)"),
    "idle_rpm": Printed(880.0, "§6.5", "RPM"),
    "abv_max_rpm": Printed(3000.0, "§6.2", "RPM", "ABV alone, unloaded: 'up to 3000 RPM'"),
    "spark_deg": Printed(28.0, "§6.2", "deg BTDC"),
}

#: The thesis' figures of Chapter 6 and what the page does with each
#: (rows of :func:`npqft.report.figure_table`).
FIGURES = [
    ("6.1", "The block diagram of the idle speed control structure", "redrawn", "§6.2"),
    ("6.2", "ABV duty to engine speed identification signals", "stand-in", "§6.3"),
    ("6.3", "Nyquist plot of the NP IC engine model [RPM]", "stand-in", "§6.3"),
    ("6.4", "PI controller selection from parameter space", "stand-in", "§6.4"),
    ("6.5", "Controlled system response to speed demand", "stand-in", "§6.5"),
    ("6.6", "Controlled system response to disturbance torque", "stand-in", "§6.5"),
]


def _pos(name: str, default: float, help: str) -> Param:
    return Param(name, "float", default, help, low=0, strict=True)


def _duty_bounds(v: list) -> str | None:
    bad = pair(positive=False)(v)
    if bad or v[0] < 0 or v[1] > 1:
        return "[low, high] with 0 <= low < high <= 1 (ABV duty)"
    return None


SCHEMA = Schema(
    "ch06",
    [
        *run_params(),
        *data_params(dt=0.02, freqs=list(OMEGA), detrend="linear"),
        Param("n_records", "int", 4, "stand-in records (data_file None)", low=1),
        _pos("record_length", 150.0, "length of a stand-in record, s; at least 60 for 0.1 rad/s"),
        _pos("hold_time", 0.2, "hold of each random-walk level, s"),
        Param(
            "duty_bounds",
            "list",
            [0.15, 0.25],
            "bounds of the random-walk ABV duty (idle duty 0.196)",
            items="float",
            check=_duty_bounds,
        ),
        _pos("step_std", 0.02, "standard deviation of a random-walk step (duty)"),
        _pos("gm_db", 34.0, "required gain margin, dB (§6.4)"),
        Param("pm_deg", "float", 76.0, "required phase margin, deg (§6.4)", low=0, high=180),
        _pos("lowest_freq", 0.005, "extend the FRF flat down to this frequency, rad/s"),
        Param("kd_ratio", "float", 0.05, "Kd/Ki of the PID variant, s^2", low=0),
        _pos("speed_step", 50.0, "speed-demand step above idle, RPM (Fig. 6.5)"),
        _pos("load_step", 5.0, "load-torque step on and off, N m (Fig. 6.6)"),
        Param(
            "duty_limits",
            "list",
            [0.0, 1.0],
            "saturation of the ABV duty",
            items="float",
            check=_duty_bounds,
        ),
        Param("anti_windup", "bool", True, "conditional integration in the PI(D)"),
        Param("seed", "int", 0, "seed of the random-walk records"),
    ],
)


# ---------------------------------------------------------------------------------------
# identification records
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IdentData:
    """Identification records (records x samples): ABV duty ``u``, speed ``y`` [RPM]."""

    u: np.ndarray
    y: np.ndarray
    dt: float
    names: list[str]
    simulated: bool
    source: str
    meta: dict = field(default_factory=dict)


def excitation(
    n_records: int,
    samples: int,
    dt: float,
    bounds: tuple[float, float],
    step_std: float,
    hold_time: float,
    *,
    start: float | None = None,
    rng: Any = 0,
) -> np.ndarray:
    """Bounded random-walk ABV duty records (§6.3, Fig. 6.2), records x samples.

    Each record is :func:`npqft.signals.random_walk` (reflected at ``bounds``, a Gaussian
    step every ``hold_time``), with its own stream of ``rng``.

    Examples
    --------
    >>> u = excitation(2, 100, 0.02, (0.15, 0.25), 0.02, 0.2, rng=1)
    >>> u.shape, bool(u.min() >= 0.15 and u.max() <= 0.25)
    ((2, 100), True)
    """
    seeds = np.random.default_rng(rng).spawn(int(n_records))
    rows = [
        signals.random_walk(
            samples, dt, bounds[0], bounds[1], step_std, hold_time, start=start, rng=g
        )
        for g in seeds
    ]
    return np.vstack(rows)


def _read_file(params: Any) -> IdentData:
    from . import load_data

    # a time column wins over dt (whose default, 20 ms, is the stand-in's)
    dt = None if params.time is not None else params.dt
    d = load_data({**params.as_dict(), "dt": dt}, "ch06")
    u, y = d.arrays()
    return IdentData(u, y, d.dt, d.names, False, str(d.source), {"samples": u.shape[1]})


def identification_data(
    params: Any,
    engine_params: Any = None,
    *,
    n_records: int | None = None,
    record_length: float | None = None,
) -> IdentData:
    """The identification records: ``params.data_file``, or simulated stand-ins.

    Stand-ins: :func:`excitation` records (``n_records`` of ``record_length`` s at
    ``dt``) started at the idle duty, run through :func:`npqft.plants.engine.simulate`
    under the idle load (``n_records``, ``record_length`` override the parameters, e.g.
    for a fast run). A file is read with :func:`npqft.chapters.load_data` (records cut to
    the shortest, split into ``segments``, ``detrend`` removed).
    """
    if params.data_file is not None:
        return _read_file(params)
    from ..plants import engine

    p = engine_params or engine.EngineParams()
    dt = float(params.dt)
    length = params.record_length if record_length is None else float(record_length)
    samples = int(round(length / dt))
    idle = engine.duty_for_speed(p)
    lo, hi = params.duty_bounds
    start = float(np.clip(idle.duty, lo, hi))
    u = excitation(
        params.n_records if n_records is None else int(n_records),
        samples,
        dt,
        (lo, hi),
        params.step_std,
        params.hold_time,
        start=start,
        rng=params.seed,
    )
    res = engine.simulate(p, u, idle.load, dt)
    names = [f"random_walk_{i}" for i in range(u.shape[0])]
    meta = {"load": idle.load, "idle_duty": idle.duty, "samples": samples}
    return IdentData(u, res.speed_rpm, dt, names, True, "npqft.plants.engine stand-in", meta)


def identify(data: IdentData, freqs: Any, detrend: str | None) -> tuple[FRFSet, np.ndarray, list]:
    """Local smoothing (§3.5.3, Eq. 7.4-7.8) of every record at ``freqs``.

    ``detrend``: ``"linear"`` or ``"mean"`` is removed from u and y of each record first
    (the lowest window takes in DC: with Ω₁ = 0.1 and ΔΩ₁ = 0.4 rad/s the DC weight is
    0.92, so an offset or drift would dominate it).

    Returns
    -------
    frfset : FRFSet
    response : ndarray
        The mean over records of the complex FRF (RPM per unit duty).
    notes : list of str
        The estimator's warnings, caught to be printed as text (the lowest window
        reaching below DC is expected here: it is the thesis' own window).
    """
    u, y = data.u, data.y
    if detrend is not None:
        order = {"mean": 0, "linear": 1}[detrend]
        u, y = preprocess.detrend(u, order), preprocess.detrend(y, order)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fs = estimate_frfset(u, y, data.dt, freqs=freqs, names=data.names, remove_mean=False)
    notes = list(dict.fromkeys(str(w.message) for w in caught))
    return fs, fs.response.mean(axis=0), notes


# ---------------------------------------------------------------------------------------
# figures of merit
# ---------------------------------------------------------------------------------------


def _first(mask: np.ndarray) -> int | None:
    idx = np.flatnonzero(mask)
    return int(idx[0]) if idx.size else None


def step_metrics(t: Any, y: Any, t_step: float, y0: float, y1: float) -> dict:
    """Figures of merit of a step of the speed from ``y0`` to ``y1`` at ``t_step``.

    ``overshoot_pct`` (peak beyond ``y1`` in % of the step), ``rise_time_s`` (10 % to
    90 %), ``settling_time_s`` (last time outside ±2 % of the step, from ``t_step``;
    None if it never settles in the record) and ``final_error_rpm`` (``y1`` minus the
    mean of the last 2 % of the record).

    Examples
    --------
    >>> t = np.linspace(0, 10, 1001)
    >>> y = np.where(t < 1, 0.0, 1 - np.exp(-(t - 1)))
    >>> m = step_metrics(t, y, 1.0, 0.0, 1.0)
    >>> round(m["rise_time_s"], 2), m["overshoot_pct"]
    (2.2, 0.0)
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    a = t >= t_step
    tt, x = t[a] - t_step, (y[a] - y0) / (y1 - y0)
    k10, k90 = _first(x >= 0.1), _first(x >= 0.9)
    rise = None if k10 is None or k90 is None else float(tt[k90] - tt[k10])
    outside = np.flatnonzero(np.abs(x - 1.0) > 0.02)
    settled = outside.size == 0 or outside[-1] < x.size - 1
    settle = float(tt[outside[-1] + 1]) if outside.size and settled else (0.0 if settled else None)
    tail = y[-max(1, y.size // 50) :].mean()
    return {
        "overshoot_pct": float(max(0.0, 100.0 * (x.max() - 1.0))),
        "rise_time_s": rise,
        "settling_time_s": settle,
        "final_error_rpm": float(y1 - tail),
    }


def load_step_metrics(t: Any, y: Any, t_on: float, y_ref: float, band: float = 5.0) -> dict:
    """Figures of merit of a load-torque step at ``t_on`` on a speed held at ``y_ref``.

    ``max_deviation_rpm`` (largest ``|y - y_ref|`` after ``t_on``), ``recovery_time_s``
    (from ``t_on`` until the speed is back within ``band`` RPM for good; None if not
    within the record) and ``band_rpm``.

    Examples
    --------
    >>> t = np.linspace(0, 10, 1001)
    >>> y = 880 - np.where(t < 2, 0.0, 40 * (t - 2) * np.exp(-(t - 2)))
    >>> m = load_step_metrics(t, y, 2.0, 880.0)
    >>> round(m["max_deviation_rpm"], 1), m["recovery_time_s"] is not None
    (14.7, True)
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    a = t >= t_on
    tt, dev = t[a] - t_on, np.abs(y[a] - y_ref)
    out = np.flatnonzero(dev > band)
    if out.size and out[-1] == dev.size - 1:
        rec = None
    else:
        rec = float(tt[out[-1] + 1]) if out.size else 0.0
    return {"max_deviation_rpm": float(dev.max()), "recovery_time_s": rec, "band_rpm": band}


def describe_margins(name: str, gm_db: float, pm_deg: float, gm_spec: float, pm_spec: float) -> str:
    """One line: a PI's margins against the required ones.

    Examples
    --------
    >>> describe_margins("thesis PI", 22.04, 91.05, 34.0, 76.0)
    'thesis PI: GM 22.04 dB (required 34, short by 11.96 dB), PM 91.05 deg (required 76, met)'
    """

    def part(v: float, spec: float, unit: str, what: str) -> str:
        if not np.isfinite(v):
            return f"{what} undecided (no crossover in the FRF)"
        verdict = "met" if v >= spec - 1e-6 else f"short by {spec - v:.2f} {unit}"
        return f"{what} {v:.2f} {unit} (required {spec:g}, {verdict})"

    return f"{name}: {part(gm_db, gm_spec, 'dB', 'GM')}, {part(pm_deg, pm_spec, 'deg', 'PM')}"


# ---------------------------------------------------------------------------------------
# closed-loop runs (Fig. 6.5, 6.6)
# ---------------------------------------------------------------------------------------


def closed_loop_runs(
    params: Any, controllers: dict, duration: float, kind: str, engine_params: Any = None
):
    """Demand-step (``kind="step"``) or load-step (``"load"``) runs of several controllers.

    ``controllers`` maps a name to ``(kp, ki, kd)``. Demand steps: 880 RPM, then
    ``speed_step`` RPM more at 10 % of ``duration``. Load steps: ``load_step`` N m on at
    10 % and off at 55 % of ``duration``, speed demand 880 RPM. One batched call of
    :func:`npqft.plants.engine.simulate_closed_loop` at ``dt`` with ``duty_limits`` and
    ``anti_windup``.

    Returns
    -------
    result : ClosedLoopResult
    metrics : dict
        name -> figures of merit (:func:`step_metrics` or :func:`load_step_metrics`;
        for loads, ``on`` and ``off``), plus ``saturated_s`` (time the duty was clipped).
    """
    from ..plants import engine

    p = engine_params or engine.EngineParams()
    dt = float(params.dt)
    n = int(round(duration / dt))
    t = np.arange(n) * dt
    idle = p.idle_speed_rpm
    k1, k2 = int(0.1 * n), int(0.55 * n)
    ref, load = np.full(n, idle), np.full(n, p.idle_load)
    if kind == "step":
        ref[k1:] = idle + params.speed_step
    elif kind == "load":
        load[k1:k2] += params.load_step
    else:
        raise ValueError(f"kind must be 'step' or 'load', got {kind!r}")
    kp, ki, kd = (np.array([c[i] for c in controllers.values()]) for i in range(3))
    res = engine.simulate_closed_loop(
        p,
        kp,
        ki,
        ref,
        dt,
        kd=kd,
        load=load,
        duty_limits=tuple(params.duty_limits),
        anti_windup=params.anti_windup,
    )
    metrics = {}
    for i, name in enumerate(controllers):
        y = res.speed_rpm[i]
        if kind == "step":
            m = step_metrics(t, y, t[k1], idle, idle + params.speed_step)
        else:
            m = {
                "on": load_step_metrics(t[:k2], y[:k2], t[k1], idle),
                "off": load_step_metrics(t[k2:], y[k2:], t[k2], idle),
            }
        m["saturated_s"] = float(res.saturated[i].sum() * dt)
        metrics[name] = m
    return res, metrics
