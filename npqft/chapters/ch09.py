"""Chapter 9 (experimental driveline speed control by NP QFT): schema and helpers.

The thesis' chassis-dynamometer records are not available; by default the notebook reads
the stand-in records ``data/rig/rig_prbs.mat`` (made by ``data/rig/make_rig_records.py``
from :mod:`npqft.plants.rig`) through the data parameters, so that the same notebook runs
on a user's own rig file (``-p data_file my.csv -p input duty -p output rpm ...``).

=====================================  ==================================================
Function                               Notebook step
=====================================  ==================================================
:data:`SCHEMA`, :func:`settings`       parameters and their derived values
:func:`load`                           the records named by the data parameters
:func:`prepare`                        §2.2.3 preprocessing: outliers, anti-aliased
                                       decimation, offset removal
:func:`spec_models`, :func:`spec_table` Eq. (9.1)-(9.3) and the derived Fig. 9.4 table
:func:`spec_rows`                      printed spec numbers beside Eq. (9.1)-(9.3)
:func:`rig_tests`                      §9.9 steps and the roller disturbance on the rig
:func:`summary`                        ``ch09_summary.json`` (with :func:`tf_line`,
                                       :func:`final_rows`, :func:`findings`)
:func:`plot_records`                   Fig. 9.1, 9.2
:func:`plot_tracking_boundaries`       Fig. 9.5
:func:`plot_prefilter_nichols`         Fig. 9.12
:func:`plot_single_step`               Fig. 9.15
=====================================  ==================================================

The report helpers live in ``_ch09_report.py`` and the figures in ``_ch09_plots.py``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ._ch09_plots import (
    plot_prefilter_nichols,
    plot_records,
    plot_single_step,
    plot_tracking_boundaries,
)
from ._ch09_report import FIGURES, final_rows, findings, spec_rows, summary, tf_line
from ._params import Param, Schema, data_params, pair
from ._rig_diagrams import driveline_loop_diagram
from .thesis import Printed

__all__ = [
    "SCHEMA",
    "EQ_9_1_TU",
    "EQ_9_2_TL",
    "EQ_9_3_TD",
    "EQ_9_6_G",
    "EQ_9_12_F",
    "SECTION_9_4",
    "SECTION_9_7",
    "Settings",
    "settings",
    "load",
    "prepare",
    "spec_models",
    "spec_table",
    "spec_rows",
    "rig_tests",
    "summary",
    "tf_line",
    "final_rows",
    "findings",
    "plot_records",
    "plot_tracking_boundaries",
    "plot_prefilter_nichols",
    "plot_single_step",
    "driveline_loop_diagram",
    "FIGURES",
]

# ---- numbers printed in Chapter 9 (each with its source) -----------------------------
EQ_9_1_TU = Printed(([0.2417, 0.3601, 0.0841], [1.0, 0.377, 0.0841]), "Eq. (9.1)")
EQ_9_2_TL = Printed(
    (
        [0.05669, 0.53, 1.44, 0.9541, 0.1837],
        [0.5051, 6.584, 17.08, 18.37, 9.47, 2.25, 0.1837],
    ),
    "Eq. (9.2)",
)
EQ_9_3_TD = Printed(([1.0, 0.55, 0.0], [1.0, 1.1, 0.3025]), "Eq. (9.3)")
EQ_9_6_G = Printed(
    ([0.02522, 0.3029, 2.014, 4.576, 2.025], [0.3597, 5.543, 552.2, 1500.0, 0.0]),
    "Eq. (9.6)",
    "duty/RPM",
)
EQ_9_12_F = Printed(([0.1818, 1.109, 1.0], [0.125, 1.35, 1.0]), "Eq. (9.12)")
SECTION_9_4 = {
    "settling_time": Printed(20.0, "Sect. 9.4", "s"),
    "overshoot": Printed(16.0, "Sect. 9.4", "%"),
    "disturbance_time": Printed(14.0, "Sect. 9.4", "s"),
}
SECTION_9_7 = {
    "disturbance_torque": Printed(450.0, "Sect. 9.9", "N m"),
    "disturbance_speed": Printed(150.0, "Sect. 9.9", "RPM"),
    "recovery_band": Printed(5.0, "Sect. 9.9", "RPM"),
    "recovery_time": Printed(9.0, "Sect. 9.9 ('about 9 s')", "s"),
    "records": Printed(24, "Sect. 9.3: 8 ranges x 3 PP"),
    "dht_points": Printed(32768, "Sect. 9.6"),
}


def _pos(name: str, default: float, help: str) -> Param:
    return Param(name, "float", default, help, low=0, strict=True)


def _steps(v: list) -> str | None:
    ok = bool(v) and all(
        isinstance(s, list)
        and len(s) == 2
        and all(isinstance(x, int | float) for x in s)
        and 0 < s[0]
        and 0 < s[1]
        for s in v
    )
    return None if ok else "a non-empty list of [from RPM, to RPM] pairs of positive speeds"


def _non_empty(v: list) -> str | None:
    return None if v else "a non-empty list"


def _across(v: dict[str, Any]) -> tuple[str, str] | None:
    if not v["disturbance_on"] < v["disturbance_off"] < v["test_duration"]:
        return "disturbance_off", "a time after disturbance_on and before test_duration"
    if v["step_time"] >= v["test_duration"]:
        return "step_time", "a time before test_duration"
    return None


SCHEMA = Schema(
    "ch09",
    [
        *data_params(
            data_file="rig/rig_prbs.mat",
            input="ABV_duty",
            output="wheel_speed",
            time="t",
            freqs=[0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.5],
        ),
        Param(
            "low_freqs",
            "list",
            [0.1, 0.2],
            "extra design frequencies below Ω for our loop shaping, rad/s (the thesis' Ω "
            "starts above the T_L bandwidth)",
            items="float",
            low=0,
            strict=True,
        ),
        Param("decimate", "int", 10, "decimation factor after anti-aliasing (§2.2.3)", low=1),
        _pos("outlier_threshold", 5.0, "outlier threshold in robust standard deviations"),
        Param("t_discard", "float", 0.0, "start-up segment discarded from each record, s", low=0),
        Param(
            "gamma", "float", 1.2, "robust stability bound M_L (not printed)", low=1, strict=True
        ),
        Param(
            "dense_grid",
            "list",
            [0.1, 6.0, 40],
            "dense nominal grid for the NMP step and the fit [min rad/s, max rad/s, count]",
            check=lambda v: (
                None
                if len(v) == 3 and 0 < v[0] < v[1] and int(v[2]) >= 8
                else "[min > 0, max > min, count >= 8]"
            ),
        ),
        Param(
            "fit_orders",
            "list",
            [1, 2],
            "[nb, na] of the rational nominal (invfreqs, §9.6; the thesis gives none)",
            items="int",
            check=lambda v: None if len(v) == 2 and 0 <= v[0] < v[1] else "[nb, na], nb < na",
        ),
        Param(
            "controller_structure",
            "list",
            ["integrator", "real_zero", "real_zero", "real_pole", "real_pole"],
            "elements of G (npqft.loopshape.shape_loop)",
            check=_non_empty,
        ),
        Param(
            "corner_range", "list", [0.1, 100.0], "corner search range of G, rad/s", check=pair()
        ),
        Param("shape_maxiter", "int", 60, "differential-evolution generations", low=1),
        Param("prefilter_structure", "str", "lead_lag", "F(s) structure (npqft.prefilter)"),
        Param(
            "steps",
            "list",
            [[90.0, 180.0], [80.0, 160.0], [80.0, 200.0]],
            "speed steps on the rig [from, to] RPM (§9.9)",
            check=_steps,
        ),
        _pos("step_time", 2.0, "time of the speed steps, s"),
        _pos("test_duration", 45.0, "length of each rig test, s"),
        _pos("disturbance_torque", 450.0, "roller torque against the rotation, N m (§9.9)"),
        _pos("disturbance_speed", 150.0, "speed demand of the disturbance test, RPM (§9.9)"),
        _pos("disturbance_on", 5.0, "time the roller torque is applied, s"),
        _pos("disturbance_off", 25.0, "time it is removed, s"),
        _pos("recovery_band", 5.0, "band around the demand for the recovery time, RPM (§9.9)"),
        Param("seed", "int", 0, "seed of the optimisers and the rig's encoder noise"),
        Param("fast", "bool", False, "small, quick run (used by the tests)"),
        Param(
            "output_dir",
            "str",
            ".",
            "where figures/ and the summary JSON go",
            check=lambda v: None if v else "a non-empty path string",
        ),
    ],
    checks=[_across],
)


class Settings(NamedTuple):
    """Values derived from the checked parameters (the notebook unpacks them)."""

    W: np.ndarray  # thesis design frequencies Ω (templates, bounds as in the thesis)
    W_DESIGN: np.ndarray  # Ω with the extra low frequencies (our loop shaping)
    DENSE: np.ndarray
    MAXITER: int
    DURATION: float
    T_ON: float
    T_OFF: float
    MAX_SECONDS: float | None
    OUT: Path


def settings(params: Any) -> Settings:
    """Derived values of the checked parameters (grids, the ``fast`` reductions).

    Creates ``output_dir``. Fast mode keeps the first 100 s of each record, runs a
    shorter loop-shaping search and 20 s rig tests.

    Examples
    --------
    >>> s = settings(SCHEMA.check({"fast": True, "output_dir": "."}))
    >>> s.W.tolist(), s.W_DESIGN[:3].tolist(), s.MAXITER, s.DURATION
    ([0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.5], [0.1, 0.2, 0.5], 15, 20.0)
    """
    p = params
    W = np.asarray(p.freqs if p.freqs is not None else SCHEMA_DEFAULT_FREQS, dtype=float)
    W_design = np.unique(np.r_[np.asarray(p.low_freqs, float), W])
    lo, hi, n = float(p.dense_grid[0]), float(p.dense_grid[1]), int(p.dense_grid[2])
    dense = np.geomspace(lo, hi, n)
    maxiter, duration, t_on, t_off, max_s = p.shape_maxiter, p.test_duration, None, None, None
    t_on, t_off = p.disturbance_on, p.disturbance_off
    if p.fast:
        maxiter, max_s = min(maxiter, 15), 100.0
        duration = min(duration, 20.0)
        t_on, t_off = min(t_on, 3.0), min(t_off, 11.0)
    out = Path(p.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    return Settings(W, W_design, dense, maxiter, float(duration), t_on, t_off, max_s, out)


SCHEMA_DEFAULT_FREQS = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.5]


def load(params: Any) -> list:
    """The records named by the data parameters, read by :func:`npqft.chapters.load_data`.

    The loader every chapter shares: ``data_file`` is a path, or a name under the
    project's ``data/`` directory; ``input``/``output`` are column or variable names (or
    indices); ``time`` is the time column (None: ``dt`` is used); ``record`` splits a
    CSV/Parquet into records; ``segments`` splits each record into N. The mean or trend
    (``detrend``) is removed later, by :func:`prepare`, after the start-up is discarded.
    """
    from . import load_data

    return list(load_data({**params.as_dict(), "detrend": None}, "ch09").records)


class Prepared(NamedTuple):
    """Records after §2.2.3 preprocessing, as arrays (records x samples)."""

    u: np.ndarray
    y: np.ndarray
    dt: float
    names: list
    offsets_u: np.ndarray
    offsets_y: np.ndarray
    outliers: int
    raw_dt: float
    seconds: float


def prepare(records: list, params: Any, max_seconds: float | None = None) -> Prepared:
    """§2.2.3: discard the start-up, replace outliers, decimate (zero-phase anti-aliasing)
    and remove each record's mean (or linear trend); u and y are treated identically.

    Records of different lengths are cut to the shortest.
    """
    from .. import preprocess

    dt = float(np.median(np.diff(records[0].t)))
    k0 = int(round(params.t_discard / dt))
    n = min(r.t.size for r in records) - k0
    if max_seconds is not None:
        n = min(n, int(round(max_seconds / dt)))
    u = np.stack([np.asarray(r.u[k0 : k0 + n], float) for r in records])
    y = np.stack([np.asarray(r.y[k0 : k0 + n], float) for r in records])
    y, mask = preprocess.replace_outliers(y, threshold=params.outlier_threshold)
    u, mask_u = preprocess.replace_outliers(u, threshold=max(params.outlier_threshold, 50.0))
    if params.decimate > 1:
        u = preprocess.decimate(u, params.decimate)
        y = preprocess.decimate(y, params.decimate)
    mu, my = u.mean(axis=1), y.mean(axis=1)
    if params.detrend == "linear":
        u, y = preprocess.detrend(u), preprocess.detrend(y)
    elif params.detrend == "mean":
        u, y = u - mu[:, None], y - my[:, None]
    ddt = dt * params.decimate
    names = [r.name for r in records]
    return Prepared(u, y, ddt, names, mu, my, int(np.sum(mask)), dt, n * dt)


def spec_models():
    """T_U, T_L, T_D of Eq. (9.1)-(9.3) as printed (``control.TransferFunction``)."""
    from .thesis import tf

    return tf(EQ_9_1_TU), tf(EQ_9_2_TL), tf(EQ_9_3_TD)


def spec_table(W, TU, TL, TD):
    """The data behind Fig. 9.4: |T_U|, |T_L|, δT_R, |T_D| and L_D = 20 log(1/|T_D| - 1)."""
    import pandas as pd

    from .. import specs

    tu, tl, td = (specs.magnitude_db(m, W) for m in (TU, TL, TD))
    return pd.DataFrame(
        {
            "ω [rad/s]": W,
            "|T_U| [dB]": tu,
            "|T_L| [dB]": tl,
            "δT_R [dB]": tu - tl,
            "|T_D| [dB]": td,
            "L_D [dB]": specs.disturbance_loop_db(TD, W),
        }
    )


class RigTests(NamedTuple):
    """Closed-loop tests of one design on the rig."""

    t: np.ndarray
    steps: Any  # RigResult of the step records
    disturbance: Any  # RigResult of the disturbance record
    lower: np.ndarray
    upper: np.ndarray
    tracking_violation: np.ndarray  # RPM outside the envelope, per step
    recovery_s: dict  # {"load": s, "unload": s}
    max_deviation: dict  # {"load": RPM, "unload": RPM}
    disturbance_violation: float | None  # None: the test is shorter than 14 s per change


def _recovery(t, dev, start, stop, band):
    m = (t >= start) & (t < stop)
    out = np.nonzero(np.abs(dev[m]) > band)[0]
    return (float(t[m][out[-1]] - start + (t[1] - t[0])) if out.size else 0.0), float(
        np.abs(dev[m]).max()
    )


def rig_tests(G, F, params, s: Settings, TU, TL, rig_params=None) -> RigTests:
    """The §9.9 tests on the stand-in rig: speed steps against the envelopes of Eq. 9.1-9.2
    and the roller torque applied and removed at the disturbance speed.

    ``tracking_violation`` is the largest distance (RPM) of the true wheel speed outside
    the envelope of each step (0 inside). ``recovery_s`` is the time after the load is
    applied (removed) until the speed stays within ``recovery_band`` of the demand;
    ``disturbance_violation`` is how far (RPM) the speed is outside that band later than
    the printed 14 s after each change (0: the §9.4 rejection spec is met).
    """
    from .. import specs
    from ..plants import rig

    p = rig.RigParams() if rig_params is None else rig_params
    n = int(round(s.DURATION / p.dt))
    k = int(round(params.step_time / p.dt))
    ref = np.array([[a] * k + [b] * (n - k) for a, b in params.steps], dtype=float)
    dist_ref = np.full((1, n), float(params.disturbance_speed))
    tq = np.zeros((len(params.steps) + 1, n))
    on, off = int(round(s.T_ON / p.dt)), int(round(s.T_OFF / p.dt))
    tq[-1, on:off] = params.disturbance_torque
    res = rig.simulate_closed_loop(
        p, G, np.vstack([ref, dist_ref]), prefilter=F, roller_torque=tq, rng=params.seed
    )
    env = specs.tracking_envelope(ref, p.dt, TU, TL)
    y = res.wheel_rpm[:-1]
    viol = np.maximum(np.maximum(y - env.upper, env.lower - y), 0.0).max(axis=1)
    dev = res.wheel_rpm[-1] - params.disturbance_speed
    band = params.recovery_band
    rec_on, max_on = _recovery(res.t, dev, s.T_ON, s.T_OFF, band)
    rec_off, max_off = _recovery(res.t, dev, s.T_OFF, s.DURATION, band)
    late = ((res.t >= s.T_ON + 14.0) & (res.t < s.T_OFF)) | (res.t >= s.T_OFF + 14.0)
    dviol = float(np.max(np.abs(dev[late]) - band, initial=0.0)) if late.any() else None
    return RigTests(
        res.t,
        _select(res, slice(0, -1)),
        _select(res, slice(-1, None)),
        env.lower,
        env.upper,
        viol,
        {"load": rec_on, "unload": rec_off},
        {"load": max_on, "unload": max_off},
        None if dviol is None else max(dviol, 0.0),
    )


def _select(res, rows):
    import dataclasses

    out = {}
    for f in dataclasses.fields(res):
        v = getattr(res, f.name)
        out[f.name] = v[rows] if isinstance(v, np.ndarray) and v.ndim == 2 else v
    return type(res)(**out)
