"""Chapter 10 (electronic throttle control by NP QFT): schema, printed numbers, helpers.

======================================  ===================================================
Name                                    Notebook step (thesis section)
======================================  ===================================================
:data:`SCHEMA`, :func:`settings`        parameters and their derived values
``EQ_10_4_TU`` ... ``SECTION_10_4``     Chapter 10's printed numbers (:class:`Printed`)
:func:`stand_in_records`,               the 14 PRBS records (§10.3.1, Fig. 10.3-10.4), or
:func:`load_user_records`               a user's records (``data_file``)
:func:`qft_specs`, :func:`spec_table`   Eq. 10.1-10.6 and their derived table (Fig. 10.6)
:func:`design_bounds`                   bounds of §10.3.4 (Fig. 10.7)
:func:`design`                          loop shaping, G(z) by invfreqz, F(z) (Eq. 10.7-10.8)
:func:`discretise`                      G(e^{jωT}) = L_o/P_o at Ω fitted as G(z) (invfreqz)
:func:`thesis_controllers`              Eq. 10.7 as printed / integrator on z = 1, Eq. 10.8
:func:`bench_tests`, :func:`step_metrics`  §10.4 demands on the nonlinear throttle
:func:`gamma_sweep`                     Fig. 10.13: OS, rise and settling time over γ
:func:`summary`, :func:`tf_str`         ``ch10_summary.json``; a transfer function as text
:data:`FIGURES`                         the thesis' figures and what the page does with them
======================================  ===================================================

The bench tests and the γ sweep live in ``_ch10_bench.py``, the summary and the figure
table in ``_ch10_report.py``; both are re-exported here.

The PRBS "amplitudes ranged from 2.5 to 4.5 V" (§10.3.1) are read as closed-loop position
demands in sensor volts: with the stand-in's parameters a 2.5-4.5 V motor voltage drives
the plate to the wide-open stop (the facts file, Chapter 10 §6). Record k switches between
``prbs_low`` and the k-th of ``prbs_levels``; a PI identification controller closes the
loop, and the FRF is estimated from its PWM duty to the sensor voltage.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ._ch10_bench import bench_tests, gamma_sweep, step_metrics
from ._ch10_report import FIGURES, summary, tf_str
from ._params import Param, Schema, data_params, grid3, increasing, pair, run_params
from ._rig_diagrams import throttle_loop_diagram
from .thesis import Printed

__all__ = [
    "SCHEMA",
    "Settings",
    "settings",
    "EQ_10_4_TU",
    "EQ_10_5_TL",
    "EQ_10_6_TD",
    "EQ_10_7_G",
    "EQ_10_8_F",
    "SECTION_10_3_1",
    "SECTION_10_3_2",
    "SECTION_10_4",
    "DERIVED_SPEC_TABLE",
    "Records",
    "stand_in_records",
    "load_user_records",
    "prepare",
    "qft_specs",
    "spec_table",
    "design_bounds",
    "discretise",
    "Design",
    "design",
    "thesis_controllers",
    "step_metrics",
    "bench_tests",
    "gamma_sweep",
    "summary",
    "tf_str",
    "FIGURES",
    "throttle_loop_diagram",
]

# --- Chapter 10's printed numbers ------------------------------------------------------
EQ_10_4_TU = Printed(([1931.0], [1.0, 80.0, 1931.0]), "Eq. (10.4)")
EQ_10_5_TL = Printed(([506.3], [1.0, 40.5, 506.3]), "Eq. (10.5)")
EQ_10_6_TD = Printed(([1.0, 30.0, 0.0], [1.0, 60.0, 981.0]), "Eq. (10.6)")
EQ_10_7_G = Printed(
    ([14.82, -27.73, 12.16, 0.761], [1.0, -1.719, 0.6893, 0.02958]),
    "Eq. (10.7)",
    note="discrete, T = 1 ms implied (§8.10); outputs PWM duty; pole at z = 1.00048 (rounding)",
)
EQ_10_8_F = Printed(([0.009009, 0.009009], [1.0, -0.982]), "Eq. (10.8)", note="discrete, 1 ms")
SECTION_10_3_1 = Printed({"records": 14, "levels_V": (2.5, 4.5)}, "§10.3.1", unit="V")
SECTION_10_3_2 = Printed((1.0, 6.0, 12.0, 18.0, 24.0, 30.0, 36.0, 42.0), "§10.3.2", "rad/s")
SECTION_10_4 = Printed(
    {
        "overshoot_percent": 0.09,
        "rise_closing_s": 0.08,
        "rise_opening_s": 0.09,
        "settling_closing_s": 0.1,
        "settling_opening_s": 0.28,
        "settling_spec_s": 0.2,
    },
    "§10.4, Fig. 10.13 text",
    note='"OS of 0.09%" (perhaps a fraction, 9 %); the second pair, printed as rise '
    "times, read as settling times (facts file)",
)
# Not printed: derived in the facts file from Eq. 10.4-10.6 (|T_RU|, |T_RL|, δT_R, |T_D|,
# L_D = 20 log10(1/|T_D| - 1), dB) at Ω.
DERIVED_SPEC_TABLE = Printed(
    (
        (-0.0030, -0.0106, 0.0077, -30.2935, 30.0238),
        (-0.1066, -0.3870, 0.2804, -14.8214, 13.0815),
        (-0.4280, -1.5639, 1.1359, -9.0893, 5.3317),
        (-0.9645, -3.4298, 2.4653, -6.0526, 0.0640),
        (-1.7057, -5.6874, 3.9818, -4.2028, -4.1196),
        (-2.6241, -8.0370, 5.4129, -3.0191, -7.6256),
        (-3.6784, -10.3042, 6.6258, -2.2381, -10.6356),
        (-4.8219, -12.4200, 7.5981, -1.7079, -13.2589),
    ),
    "facts file, Chapter 10 §3 (derived from Eq. 10.4-10.6, not printed)",
    unit="dB",
)


# --- schema ----------------------------------------------------------------------------
def _pos(name: str, default: float, help: str) -> Param:
    return Param(name, "float", default, help, low=0, strict=True)


def _structure(v: list) -> str | None:
    return None if v else "a non-empty list of loop-shaping elements"


def _across(v: dict[str, Any]) -> tuple[str, str] | None:
    dt = v["dt"] or 1e-3
    if v["freqs"] is not None and v["freqs"][-1] >= np.pi / dt:
        return "freqs", f"below the Nyquist frequency {np.pi / dt:.4g} rad/s"
    if not v["prbs_low"] < v["prbs_levels"][0]:
        return "prbs_low", "below the lowest PRBS level"
    return None


SCHEMA = Schema(
    "ch10",
    [
        *run_params("small, quick run (4 records, short tests; CI)"),
        *data_params(dt=0.001, freqs=list(SECTION_10_3_2.value), input="duty", output="sensor"),
        Param("n_fft_exp", "int", 14, "log2 of the samples per stand-in record (1 ms)", low=10),
        Param(
            "prbs_levels",
            "list",
            [2.5, 4.5, 14],
            "high levels of the stand-in PRBS demands [min V, max V, records] (§10.3.1)",
            check=grid3(),
        ),
        _pos("prbs_low", 1.5, "low level of every stand-in PRBS demand, sensor V"),
        _pos("prbs_hold", 0.1, "PRBS bit time, s"),
        Param(
            "id_controller",
            "list",
            [0.4, 5.0],
            "PI of the identification loop [k_p duty/V, integral corner rad/s]",
            check=pair(),
        ),
        _pos("settle_skip", 2.0, "initial seconds of each record left out of the FRF"),
        Param("gamma", "float", 1.3, "stability bound M_L on |L/(1+L)| (Eq. 10.1)", low=1),
        Param(
            "gamma_sweep",
            "list",
            [1.1, 1.3, 1.6, 2.2],
            "γ values of the Fig. 10.13 trade-off",
            items="float",
            check=increasing(),
        ),
        _pos("tracking_from", 6.0, "lowest Ω with a tracking bound in the shaping, rad/s"),
        Param(
            "controller_structure",
            "list",
            ["integrator", "real_zero", "real_zero", "real_pole", "real_pole"],
            "elements of G(s) (npqft.loopshape.shape_loop); 3 poles for a 3/3 G(z)",
            check=_structure,
        ),
        Param("corner_range", "list", [0.5, 400.0], "corner search range, rad/s", check=pair()),
        Param("nominal_orders", "list", [0, 3], "[nb, na] of the rational nominal", items="int"),
        Param(
            "shape_maxiter", "int", 60, "differential-evolution generations of shape_loop", low=1
        ),
        Param("step_levels", "list", [0.6, 4.4], "closed / open demand, sensor V", check=pair()),
        _pos("sine_freq", 0.5, "sinusoidal demand, rad/s (Fig. 10.11)"),
        Param("disturbance_torque", "float", -1.0, "torque pulse at the plate, N m (opening +)"),
        _pos("disturbance_duration", 0.1, "length of the torque pulse, s"),
        Param("seed", "int", 0, "seed of the PRBS, the random demand and the optimisers"),
    ],
    checks=[_across],
)


class Settings(NamedTuple):
    freqs: np.ndarray
    dt: float
    n_samples: int
    levels: np.ndarray
    gammas: list
    maxiter: int
    t_test: float
    out: Path


def settings(params: Any) -> Settings:
    """Derived values of the checked parameters (``fast`` shrinks the run)."""
    p = params
    freqs = np.asarray(p.freqs if p.freqs is not None else SECTION_10_3_2.value, float)
    lo, hi, n = p.prbs_levels
    levels = np.linspace(lo, hi, int(n))
    n_samples, gammas, maxiter, t_test = 2**p.n_fft_exp, list(p.gamma_sweep), p.shape_maxiter, 1.0
    if p.fast:
        levels = levels[np.linspace(0, levels.size - 1, min(4, levels.size)).astype(int)]
        n_samples, maxiter, t_test = min(n_samples, 2**13), min(maxiter, 12), 0.6
        gammas = sorted({gammas[0], float(p.gamma)})  # the design at gamma is reused
    out = Path(p.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    return Settings(freqs, float(p.dt or 1e-3), n_samples, levels, gammas, maxiter, t_test, out)


# --- data ------------------------------------------------------------------------------
class Records(NamedTuple):
    t: np.ndarray
    u: np.ndarray  # PWM duty (records x samples)
    y: np.ndarray  # sensor voltage
    reference: np.ndarray | None
    names: list


def identification_controller(gains: Any, dt: float):
    """Discrete PI ``k_p (1 + w_i/s)`` (Tustin) of the identification loop, duty per V."""
    import control

    kp, wi = (float(g) for g in gains)
    return control.sample_system(control.tf([kp, kp * wi], [1.0, 0.0]), dt, "tustin")


def stand_in_records(s: Settings, params: Any, plant: Any = None) -> Records:
    """The stand-in PRBS records: closed-loop demands on the nonlinear throttle.

    Record k's demand switches between ``prbs_low`` and ``s.levels[k]`` (sensor V) with
    bit time ``prbs_hold``; the PI of ``id_controller`` closes the loop at ``dt`` with the
    PWM duty (-1..1, 12 V H-bridge) as its output. Returns duty and sensor voltage.
    """
    from ..plants import throttle
    from ..signals import prbs

    rng = np.random.default_rng(params.seed)
    ref = np.array(
        [prbs(s.n_samples, s.dt, params.prbs_low, h, params.prbs_hold, rng=rng) for h in s.levels]
    )
    C = identification_controller(params.id_controller, s.dt)
    res = throttle.simulate_closed_loop(plant, C, ref, s.dt, actuator_gain=12.0)
    names = [f"PRBS {params.prbs_low:g}-{h:.2f} V" for h in s.levels]
    return Records(res.t, res.voltage / 12.0, res.sensor_voltage, ref, names)


def load_user_records(params: Any) -> Records:
    """The user's records of ``data_file``, read by :func:`npqft.chapters.load_data`.

    The loader every chapter shares: time column or ``dt``, a relative path looked up in
    the project's ``data/``, records cut to the shortest and split into ``segments``.
    ``detrend`` is left to :func:`prepare` (applied after the settling samples are cut).
    A ``time`` column wins over ``dt`` (whose default, 1 ms, is the stand-in's).
    """
    from . import load_data

    dt = None if params.time is not None else params.dt
    d = load_data({**params.as_dict(), "dt": dt, "detrend": None}, "ch10")
    u, y = d.arrays()
    t = d.records[0].t[: u.shape[1]]
    return Records(t - t[0], u, y, None, d.names)


def prepare(u: Any, y: Any, detrend: str | None) -> tuple[np.ndarray, np.ndarray]:
    """``detrend`` ("mean", "linear" or None) applied to each record of u and y."""
    from ..preprocess import detrend as _detrend

    if detrend is None:
        return np.asarray(u, float), np.asarray(y, float)
    order = {"mean": 0, "linear": 1}[detrend]
    return _detrend(u, order), _detrend(y, order)


# --- specifications and bounds ---------------------------------------------------------
def qft_specs(gamma: float, freqs: Any):
    """:class:`npqft.specs.QFTSpecs` of Eq. 10.1-10.6 at ``freqs``."""
    from .. import specs
    from .thesis import tf

    return specs.QFTSpecs(
        gamma=gamma,
        tracking_upper=tf(EQ_10_4_TU),
        tracking_lower=tf(EQ_10_5_TL),
        output_disturbance=tf(EQ_10_6_TD),
        freqs=np.asarray(freqs, float),
    )


def spec_table(freqs: Any):
    """|T_RU|, |T_RL|, δT_R, |T_D|, L_D in dB at ``freqs``, beside the facts-file table."""
    import pandas as pd

    from .. import specs
    from .thesis import tf

    W = np.asarray(freqs, float)
    tu, tl = specs.magnitude_db(tf(EQ_10_4_TU), W), specs.magnitude_db(tf(EQ_10_5_TL), W)
    td = specs.magnitude_db(tf(EQ_10_6_TD), W)
    table = pd.DataFrame(
        {
            "ω [rad/s]": W,
            "|T_RU| [dB]": tu,
            "|T_RL| [dB]": tl,
            "δT_R [dB]": tu - tl,
            "|T_D| [dB]": td,
            "L_D [dB]": specs.disturbance_loop_db(tf(EQ_10_6_TD), W),
        }
    )
    if np.array_equal(W, SECTION_10_3_2.value):
        ref = np.array(DERIVED_SPEC_TABLE.value)
        table["max |diff| to facts table [dB]"] = np.abs(table.iloc[:, 1:6].to_numpy() - ref).max(1)
    return table


def design_bounds(templates: Any, qspecs: Any, tracking_from: float):
    """Bounds of the shaping: stability (10.1), tracking (10.2) from ``tracking_from`` on,
    and the thesis' disturbance floor ``|L| >= L_D = 1/|T_D| - 1`` (10.3, facts §0).

    Returns the shaping :class:`BoundSet` and the full one (tracking at every Ω, exact
    disturbance bound) for the report.
    """
    from .. import bounds, specs

    full = bounds.compute_bounds(templates, qspecs)
    W = np.asarray(templates.freqs, float)
    LD = specs.disturbance_loop_db(qspecs.output_disturbance, W)
    floors = [bounds.loop_magnitude_floor(t, ld) for t, ld in zip(templates, LD, strict=True)]
    shaping = full.replace("output_disturbance", floors)
    shaping = shaping.replace("tracking", [None] * W.size, where=W < tracking_from)
    return shaping, full


# --- controller ------------------------------------------------------------------------
def discretise(G: Any, freqs: Any, dt: float, orders: tuple[int, int] = (3, 3)):
    """Fit G(z) to ``G(jΩ)`` at Ω by invfreqz (Eq. 10.7), stable, Gauss-Newton refined.

    Returns
    -------
    G_z : control.TransferFunction (dt)
    rel_err : ndarray, |G(e^{jΩT}) / G(jΩ) - 1| at Ω
    """
    import control

    from .. import fit, lti

    W = np.asarray(freqs, float)
    h = lti.freqresp(G, W)
    b, a = fit.invfreqz(h, W * dt, orders[0], orders[1], stable=True, n_iter=30)
    Gz = control.tf(b, a, dt)
    return Gz, np.abs(lti.freqresp(Gz, W) / h - 1.0)


class Design(NamedTuple):
    gamma: float
    shape: Any  # npqft.loopshape.LoopShape
    G_s: Any
    G_z: Any
    fit_err: np.ndarray
    prefilter: Any  # npqft.prefilter.PrefilterDesign
    F_z: Any
    margin_db: np.ndarray  # bound margin of L0 = G_s P0 at Ω (shaping bounds)


def design(templates: Any, gamma: float, params: Any, nominal_tf: Any, dt: float, maxiter: int):
    """Shape L0 = G P0 within the bounds (§10.3.4), G(z) by invfreqz, F(s) and F(z) (Tustin)."""
    import control

    from .. import loopshape, prefilter

    qspecs = qft_specs(gamma, templates.freqs)
    shaping, _ = design_bounds(templates, qspecs, params.tracking_from)
    shape = loopshape.shape_loop(
        [tuple(e) if isinstance(e, list) else e for e in params.controller_structure],
        templates,
        shaping,
        nominal_tf=nominal_tf,
        corner_range=tuple(params.corner_range),
        maxiter=maxiter,
        popsize=12,
        rng=params.seed,
    )
    G_z, err = discretise(shape.controller, templates.freqs, dt)
    pf = prefilter.design_prefilter(shape.controller, templates, qspecs, "pole", rng=params.seed)
    F_z = control.sample_system(pf.prefilter, dt, "tustin")
    margin = np.asarray(shape.check.bound_margin_db, float)
    return Design(gamma, shape, shape.controller, G_z, err, pf, F_z, margin)


def thesis_controllers(dt: float = 1e-3) -> dict:
    """Eq. 10.7 as printed, Eq. 10.7 with a3 = -(1 + a1 + a2) (integrator at z = 1), Eq. 10.8.

    Examples
    --------
    >>> c = thesis_controllers()
    >>> round(float(max(abs(c["G printed"].poles()))), 5)
    1.00048
    >>> round(float(c["G integrator"].den[0][0][-1]), 5)
    0.0297
    """
    import control

    b, a = (np.array(v) for v in EQ_10_7_G.value)
    a_fix = a.copy()
    a_fix[-1] = -a[:-1].sum()
    fb, fa = EQ_10_8_F.value
    return {
        "G printed": control.tf(b, a, dt),
        "G integrator": control.tf(b, a_fix, dt),
        "F": control.tf(list(fb), list(fa), dt),
    }
