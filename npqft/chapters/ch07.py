"""Chapter 7 (QFT design for the driveline from simulated data): schema and helpers.

=====================================  ==================================================
Function                               Notebook step
=====================================  ==================================================
:data:`SCHEMA`, :func:`settings`       parameters and their derived values (§7.3-§7.5)
:func:`tf_str`                         one-line transfer functions in the printed text
:func:`spec_rows`, :func:`table72`     §7.5 specifications beside Eq. (7.11)-(7.13),
                                       Table 7.2
:func:`speed_references`               tracking references from the driver demands (§7.9)
:func:`tuning_references`              references of the time-domain prefilter tuning
:func:`design_margins`,                worst margin per design frequency, the §7.7 table
:func:`margins_table`
:func:`tuning_report`                  what the time-domain prefilter tuning did
:func:`designs`                        the designs verified in §7.9 and their titles
:func:`tracking_table`                 worst excursion per design, demands and window
:func:`diagnostic_cases`,              the 8 cases of the excursion diagnosis and the
:func:`diagnose`                       diagnosis of each design's worst records
:func:`disturbance_runs`               output-disturbance steps at each operating torque
:func:`mp_templates`                   templates with the minimum-phase nominal (§7.6)
:func:`nmp_equivalence`                the MP-frame design against the direct one (§7.7)
:func:`findings`                       the Markdown "findings" paragraph (§7.9)
:func:`warnings_as_text`               a warning the reader should see, printed (no stderr)
:func:`start_cluster`,                 the Dask LocalCluster of the side computations, the
:func:`stop_cluster`,                  loop shaping and the Monte-Carlo section; a side
:func:`side_job`                       computation on it (or here, later, without one)
:func:`shape_relaxed`                  the §7.7 loop shaping, margin relaxed until ok, and
                                       the direct design on P_o (side by side on it)
:func:`monte_carlo_section`,           the Monte-Carlo section: every driver demand on
:func:`start_monte_carlo`,             ``mc_parameter_sets`` plants on a Dask cluster
:func:`mc_ranges`                      (started early, collected in its section)
:func:`final_rows`, :func:`summary`    the last comparison rows, ``ch07_summary.json``
=====================================  ==================================================
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from . import _ch07_explain as explain
from . import _ch07_figs as figures
from . import _ch07_page as page
from ._ch07_mc import mc_ranges, monte_carlo_section, start_monte_carlo
from ._ch07_report import (
    final_rows,
    findings,
    margins_table,
    spec_rows,
    summary,
    table72,
    tf_str,
    tuning_report,
)
from ._ch07_runs import (
    design_margins,
    designs,
    diagnose,
    diagnostic_cases,
    disturbance_runs,
    mp_templates,
    nmp_equivalence,
    speed_references,
    tracking_table,
    tuning_references,
    warnings_as_text,
)
from ._ch07_shape import ShapeRun, shape_relaxed, side_job, start_cluster, stop_cluster
from ._params import Param, Schema, grid3, increasing, pair, run_params

__all__ = [
    "explain",
    "figures",
    "page",
    "SCHEMA",
    "Settings",
    "settings",
    "tf_str",
    "spec_rows",
    "table72",
    "speed_references",
    "tuning_references",
    "diagnostic_cases",
    "tracking_table",
    "findings",
    "final_rows",
    "summary",
    "design_margins",
    "margins_table",
    "designs",
    "tuning_report",
    "disturbance_runs",
    "diagnose",
    "mp_templates",
    "nmp_equivalence",
    "warnings_as_text",
    "monte_carlo_section",
    "start_monte_carlo",
    "mc_ranges",
    "ShapeRun",
    "shape_relaxed",
    "start_cluster",
    "stop_cluster",
    "side_job",
]


def _pos(name: str, default: float, help: str) -> Param:
    return Param(name, "float", default, help, low=0, strict=True)


def _structure(v: list) -> str | None:
    return None if v else "a non-empty list of loop-shaping elements"


def _fit_orders(v: list) -> str | None:
    ok = len(v) == 2 and all(x >= 0 for x in v) and v[0] < v[1]
    return None if ok else "[nb, na] with 0 <= nb < na"


def _nominal(v: str) -> str | None:
    ok = v in ("centroid", "circle", "centroid_nichols") or v.isdigit()
    return None if ok else "'centroid', 'circle' or a record index"


def _prefilter_structures() -> tuple[str, ...]:
    from .. import prefilter

    return tuple(prefilter.PREFILTER_STRUCTURES)


def _time_structures() -> tuple[str, ...]:
    from .. import prefilter

    return tuple(prefilter.TIME_PREFILTER_STRUCTURES)


def _check_prefilter(v: str) -> str | None:
    ok = v in _prefilter_structures()
    return None if ok else f"one of {list(_prefilter_structures())}"


def _check_time_prefilter(v: str) -> str | None:
    ok = v in _time_structures()
    return None if ok else f"one of {list(_time_structures())}"


def _across(v: dict[str, Any]) -> tuple[str, str] | None:
    """Checks that involve several parameters (Nyquist, step times, the dense grid)."""
    W, dt, n = v["design_freqs"], v["dt"], 2 ** v["n_fft_exp"]
    if W[-1] >= np.pi / dt:
        return "design_freqs", f"below the Nyquist frequency {np.pi / dt:.4g} rad/s"
    if not v["t_step_up"] < v["t_step_down"] < n * dt:
        return "t_step_down", f"a time after t_step_up and before N dt = {n * dt:g} s"
    lo, hi = v["dense_grid"][:2]
    if lo > W[0] or hi < W[-1]:
        return "dense_grid", f"a grid covering the design frequencies {W[0]}..{W[-1]} rad/s"
    return None


SCHEMA = Schema(
    "ch07",
    [
        Param(
            "design_freqs",
            "list",
            [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 6.6],
            "Ω, template/design frequencies in rad/s (§7.4)",
            items="float",
            check=increasing(min_size=2),
        ),
        Param(
            "n_fft_exp", "int", 12, "log2 of the DFT length N per record (§7.4: 12)", low=8, high=16
        ),
        _pos("dt", 0.01, "sample time T_s in s (§7.4)"),
        Param(
            "torque_levels",
            "list",
            [50.0, 150.0, 21],
            "torque step sizes [min N m, max N m, count] (§7.3)",
            check=grid3(),
        ),
        Param(
            "zeta0_grid",
            "list",
            [0.5912, 1.2, 5],
            "driver filter damping ζ0 [min, max, count] (§7.3)",
            check=grid3(),
        ),
        Param(
            "omega0_grid",
            "list",
            [2.6667, 3.3832, 5],
            "driver filter ω0 [min rad/s, max rad/s, count] (§7.3)",
            check=grid3(),
        ),
        _pos("t_step_up", 1.0, "time of the step up, s"),
        _pos("t_step_down", 21.0, "time of the step down, s"),
        Param(
            "overshoot", "float", 0.17, "peak overshoot of T_U (§7.5)", low=0, high=1, strict=True
        ),
        _pos("peak_time", 1.36, "peak time of T_U, s (§7.5)"),
        _pos("settling_time", 5.0, "required settling time (2 %) of T_U, s (§7.5; checked)"),
        Param(
            "zeta_lower",
            "float",
            0.9,
            "damping ratio of T_L (§7.5)",
            check=lambda v: None if v >= 2**-0.5 else "a float >= 0.707 (non-oscillatory T_L)",
        ),
        _pos("e_ss", 1.4, "T_L steady-state error number giving ω_n as 2ζ/e_ss (§7.5)"),
        _pos("dist_a", 1.5, "disturbance model decay a (Eq. 7.10)"),
        Param("dist_b", "float", 0.5, "disturbance model frequency b (Eq. 7.10)", low=0),
        _pos("decay_time", 4.0, "s within which |y_d| must fall below decay_fraction (§7.5)"),
        Param(
            "decay_fraction",
            "float",
            0.03,
            "residue of an output disturbance allowed after decay_time (§7.5)",
            low=0,
            high=1,
            strict=True,
        ),
        Param(
            "gamma",
            "float",
            0.0,
            "robust stability bound M_L on |L/(1+L)| (Eq. 7.1); 0 takes M_P as 1 + overshoot "
            "(§5.8.3)",
            check=lambda v: None if v == 0 or v > 1 else "0 (take 1 + overshoot) or > 1",
        ),
        Param(
            "exact_disturbance_below",
            "float",
            0.5,
            "rad/s; design frequencies up to this use the exact T_D bound (Eq. 7.3), those "
            "above the L_D floor of Table 7.2",
            low=0,
        ),
        Param(
            "nominal",
            "str",
            "centroid",
            'template nominal: "centroid", "circle" or a record index (§7.6)',
            check=_nominal,
        ),
        Param(
            "dense_grid",
            "list",
            [0.2, 12.0, 160],
            "dense nominal grid for the NMP step [min rad/s, max rad/s, count]",
            check=grid3(),
        ),
        Param(
            "fit_order",
            "int",
            7,
            "numerator and denominator order of the nominal fit (Eq. 7.19: 7)",
            low=1,
            high=12,
        ),
        Param(
            "stability_fit_orders",
            "list",
            [4, 6],
            "[nb, na] of the rational nominal (delay removed) used for the closed-loop "
            "stability test",
            items="int",
            check=_fit_orders,
        ),
        Param(
            "controller_structure",
            "list",
            ["integrator", "real_zero", "lead_lag", "real_pole"],
            "elements of G (npqft.loopshape.shape_loop)",
            check=_structure,
        ),
        Param(
            "corner_range",
            "list",
            [0.5, 60.0],
            "search range of the corner frequencies of G, rad/s (to past the 12 rad/s |T0| peak)",
            check=pair(),
        ),
        Param(
            "gain_range",
            "list",
            [0.1, 100.0],
            "search range of the gain of G (N m s/rad per integrator)",
            check=pair(),
        ),
        Param(
            "design_margin_db",
            "float",
            1.0,
            "distance kept from every bound in the loop shaping, dB",
            low=0,
        ),
        Param(
            "prefilter_structure",
            "str",
            "pole",
            "F(s) structure (npqft.prefilter; Eq. 7.28 is a pole)",
            check=_check_prefilter,
        ),
        Param(
            "prefilter_design",
            "str",
            "frequency",
            '"frequency" (thesis §7.8) or "time" (tuned on the nonlinear model)',
            choices=("frequency", "time"),
        ),
        Param(
            "time_prefilter_structure",
            "str",
            "lead_lag",
            'F structure of the time-domain tuning: "pole", "lead_lag" or "second_order"',
            check=_check_time_prefilter,
        ),
        Param(
            "tune_grid",
            "int",
            4,
            "coarse grid points per parameter of the time-domain prefilter tuning",
            low=2,
        ),
        Param(
            "tune_maxiter",
            "int",
            20,
            "refinement iterations of the time-domain prefilter tuning",
            low=1,
        ),
        Param(
            "disturbance_sizes",
            "list",
            [0.5, 1.0, 2.0],
            "output-disturbance step sizes (both signs), rad/s",
            items="float",
            low=0,
            strict=True,
            check=lambda v: None if v else "a non-empty list",
        ),
        Param(
            "disturbance_torques",
            "list",
            [50.0, 100.0, 150.0],
            "operating torques of the disturbance runs, N m",
            items="float",
            low=0,
            strict=True,
            check=lambda v: None if v else "a non-empty list",
        ),
        _pos("disturbance_duration", 12.0, "length of each disturbance run, s"),
        Param(
            "shape_maxiter",
            "int",
            150,
            "differential-evolution generations of the loop shaping",
            low=1,
        ),
        Param("mc_parameter_sets", "int", 20, "Monte-Carlo plant sets (fast: 2)", low=1),
        Param("mc_workers", "int", 2, "Monte-Carlo Dask workers (0: no Dask)", low=0),
        Param(
            "mc_chunk_size",
            "int",
            525,
            "driver demands per Monte-Carlo task (525: one per plant)",
            low=1,
        ),
        Param("mc_spread", "float", 0.2, "Monte-Carlo k_s, α_bl, J_v: x(1 ± spread)", low=0),
        Param("mc_delay_range", "list", [0.1, 0.2], "Monte-Carlo τ_d range, s", check=pair()),
        Param("seed", "int", 0, "seed of the optimisers and of the Monte-Carlo draws"),
        Param("progress", "bool", False, "progress bars of the long simulations"),
        *run_params(),
    ],
    checks=[_across],
)


class Settings(NamedTuple):
    """Values derived from the checked parameters (the notebook unpacks them)."""

    W: np.ndarray
    N: int
    GAMMA: float
    EXACT_D: np.ndarray
    NOMINAL: Any
    STRUCTURE: list
    LEVELS: np.ndarray
    ZETA0: np.ndarray
    OMEGA0: np.ndarray
    DENSE: np.ndarray
    MAXITER: int
    TUNE_GRID: int
    TUNE_MAXITER: int
    D_SIZES: np.ndarray
    D_TORQUES: np.ndarray
    OUT: Path


def _linspace(v: Sequence[float]) -> np.ndarray:
    lo, hi, n = float(v[0]), float(v[1]), int(v[2])
    return np.linspace(lo, hi, n) if n > 1 else np.array([lo])


def settings(params: Any) -> Settings:
    """Derived values of the checked parameters (grids, γ, N, the ``fast`` reductions).

    Creates ``output_dir``.

    Examples
    --------
    >>> s = settings(SCHEMA.check({"fast": True, "output_dir": "."}))
    >>> s.N, s.GAMMA, s.LEVELS.tolist(), s.MAXITER
    (4096, 1.17, [50.0, 150.0], 30)
    """
    from .. import loopshape

    p = params
    W = np.asarray(p.design_freqs, dtype=float)
    gamma = 1.0 + p.overshoot if p.gamma == 0 else float(p.gamma)
    nominal = int(p.nominal) if str(p.nominal).isdigit() else p.nominal
    structure = [
        loopshape.as_element(tuple(e) if isinstance(e, list) else e) for e in p.controller_structure
    ]
    levels, zeta0, omega0 = (_linspace(v) for v in (p.torque_levels, p.zeta0_grid, p.omega0_grid))
    d = _linspace(p.dense_grid)
    dense = np.geomspace(d[0], d[-1], d.size)
    sizes = np.asarray(p.disturbance_sizes, float)
    torques = np.asarray(p.disturbance_torques, float)
    maxiter, tune_grid, tune_maxiter = p.shape_maxiter, p.tune_grid, p.tune_maxiter
    if p.fast:  # a small grid of driver inputs and short optimisations, for CI
        levels, zeta0, omega0 = levels[[0, -1]], zeta0[[0, -1]], omega0[[0, -1]]
        sizes, torques = sizes[-1:], torques[-1:]
        maxiter = min(maxiter, 30)
        tune_grid, tune_maxiter = 2, min(tune_maxiter, 3)
        dense = np.geomspace(dense[0], dense[-1], min(dense.size, 80))
    out = Path(p.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    return Settings(
        W,
        2**p.n_fft_exp,
        gamma,
        W <= p.exact_disturbance_below,
        nominal,
        structure,
        levels,
        zeta0,
        omega0,
        dense,
        maxiter,
        tune_grid,
        tune_maxiter,
        sizes,
        torques,
        out,
    )
