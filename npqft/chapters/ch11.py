"""Chapter 11 (conclusions and future work, carried out): schema and section functions.

=====================================  ==================================================
Function                               Notebook section
=====================================  ==================================================
:data:`SCHEMA`, :func:`settings`       parameters and their derived values
:func:`ltie_sets`                      the Chapter 7 and Chapter 9 LTIE sets
:func:`inverse_compensation`           §11.3.1: swapped estimate, Λ, templates before
                                       and after (both sets)
:func:`parameter_planes`               Fig. 11.5, 11.6 (Eq. 11.1), with and without Λ
:func:`vector_margins`                 Fig. 11.4
:func:`hilbert_routes`                 Fig. 11.7 (non-uniform route, no fit)
:func:`estimator_uncertainty`          confidence discs, inflated templates, records
:func:`example2`                       QFT Toolbox Example 2 by ``shape_loop``
:func:`time_domain_design`             the envelope-meeting design (``_ch11_time``,
                                       engineer ch11b)
:func:`figure_rows`, :func:`summary`   the figure table, ``ch11_summary.json``
``fig_*`` (``_ch11_plots``)            the figures; ``*_markdown`` (``_ch11_report``)
                                       the text written from the numbers
=====================================  ==================================================
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ._ch11_data import ch7_ltie, ch9_ltie
from ._ch11_example2 import example2_design, example2_summary, published_G
from ._ch11_plots import (
    fig11_1,
    fig11_2,
    fig_example2,
    fig_hilbert,
    fig_parameter_plane,
    fig_records,
    fig_templates_pair,
    fig_vector_margin,
)
from ._ch11_report import (
    data_markdown,
    example2_markdown,
    findings_markdown,
    hilbert_markdown,
    inverse_markdown,
    plane_markdown,
    uncertainty_markdown,
    vm_markdown,
)
from ._params import Param, Schema, grid3, increasing, run_params

try:  # engineer ch11b's module (merged from wt-ch11b)
    from ._ch11_time import TIME_DOMAIN_PARAMS, time_domain_design
    from ._ch11_time import comparison_rows as time_domain_rows
except ImportError:  # pragma: no cover - before the merge
    TIME_DOMAIN_PARAMS = []
    time_domain_design = time_domain_rows = None

__all__ = ["SCHEMA", "settings", "ltie_sets", "inverse_compensation", "parameter_planes",
           "vector_margins", "hilbert_routes", "estimator_uncertainty", "example2",
           "time_domain_design", "time_domain_rows", "figure_rows", "summary",
           "published_G", "example2_rows", "data_markdown", "inverse_markdown",
           "plane_markdown", "vm_markdown", "hilbert_markdown", "uncertainty_markdown",
           "example2_markdown", "findings_markdown", "fig_example2", "fig_hilbert",
           "fig_parameter_plane", "fig_records", "fig_templates_pair",
           "fig_vector_margin", "fig11_1", "fig11_2"]  # fmt: skip


def _pos(name: str, default: float, help: str) -> Param:
    return Param(name, "float", default, help, low=0, strict=True)


SCHEMA = Schema(
    "ch11",
    [
        *run_params(),
        Param("torque_levels", "list", [50.0, 150.0, 7],
              "Chapter 7 LTIE set: torque step sizes [min N m, max N m, count] (§7.3; fast: 4)",
              check=grid3()),
        Param("zeta0_grid", "list", [0.5912, 1.2, 3],
              "Chapter 7 LTIE set: driver filter ζ0 [min, max, count] (§7.3; fast: 2)",
              check=grid3()),
        Param("omega0_grid", "list", [2.6667, 3.3832, 3],
              "Chapter 7 LTIE set: driver filter ω0 [min, max, count] rad/s (§7.3; fast: 2)",
              check=grid3()),
        Param("design_freqs", "list", [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 6.6],
              "Chapter 7 template frequencies Ω, rad/s (§7.4)", check=increasing()),
        _pos("rolloff", 20.0, "roll-off corner of the inverse compensator Λ, rad/s (§11.3.1)"),
        _pos("gm_db", 6.0, "gain margin of the parameter-plane PI, dB (Eq. 11.1; not printed)"),
        _pos("pm_deg", 45.0, "phase margin of the parameter-plane PI, deg (not printed)"),
        Param("gamma", "float", 1.2,
              "robust stability level γ (on T) of the uncertainty margins (Eq. 7.1)", low=1,
              strict=True),
        Param("confidence", "float", 0.95,
              "coverage of each estimate's confidence disc (estimator uncertainty)", low=0,
              high=1, strict=True),
        Param("ex2_maxiter", "int", 60,
              "Example 2: differential-evolution generations of shape_loop (fast: 40)", low=1),
        Param("ex2_between", "int", 30,
              "Example 2: log-spaced design frequencies added between 0.1 and 2000 rad/s "
              "(fast: 20)",
              low=0),
        Param("seed", "int", 0, "seed of the optimisers and the record order"),
        *TIME_DOMAIN_PARAMS,
    ],
)  # fmt: skip


class Settings(NamedTuple):
    """Derived values."""

    levels: np.ndarray
    zeta0: np.ndarray
    omega0: np.ndarray
    freqs: np.ndarray
    ex2_maxiter: int
    out: Path


def _grid(v, n_fast: int, fast: bool) -> np.ndarray:
    n = min(int(v[2]), n_fast) if fast else int(v[2])
    return np.linspace(float(v[0]), float(v[1]), n) if n > 1 else np.array([float(v[0])])


def settings(params: Any) -> Settings:
    """Grids of the Chapter 7 LTIE set (reduced when ``fast``) and the output folder."""
    f = bool(params.fast)
    return Settings(_grid(params.torque_levels, 4, f), _grid(params.zeta0_grid, 2, f),
                    _grid(params.omega0_grid, 2, f), np.asarray(params.design_freqs, float),
                    min(params.ex2_maxiter, 40) if f else params.ex2_maxiter,
                    Path(params.output_dir))  # fmt: skip


def ltie_sets(params: Any, s: Settings) -> dict:
    """The Chapter 7 (simulated) and Chapter 9 (stand-in rig) LTIE sets."""
    return {"ch7": ch7_ltie(s.levels, s.zeta0, s.omega0, s.freqs), "ch9": ch9_ltie(params.fast)}


def inverse_compensation(sets: dict, rolloff: float) -> dict:
    """§11.3.1 on both sets (see :func:`._ch11_sections.inverse_section`)."""
    from ._ch11_sections import inverse_section

    return {k: inverse_section(v, rolloff) for k, v in sets.items()}


def parameter_planes(sets: dict, inv: dict, gm_db: float, pm_deg: float) -> dict:
    """Fig. 11.5 (Chapter 7) and 11.6 (Chapter 9), with and without Λ."""
    from ._ch11_sections import parameter_plane

    return {k: parameter_plane(v, inv[k]["compensator"], gm_db, pm_deg) for k, v in sets.items()}


def vector_margins(sets: dict, inv: dict, planes: dict) -> dict:
    """Fig. 11.4 for both sets."""
    from ._ch11_sections import vm_section

    return {k: vm_section(v, inv[k]["compensator"], planes[k]) for k, v in sets.items()}


def hilbert_routes(ltie: Any) -> dict:
    """Fig. 11.7 on the Chapter 7 nominal, a delay and an RHP-zero plant."""
    from ._ch11_sections import hilbert_section

    return hilbert_section(ltie)


def estimator_uncertainty(ltie: Any, plane: dict, gamma: float, level: float, seed: int) -> dict:
    """Inflated templates, the margins of the parameter-plane PI with and without them, and
    the records the LTIE set needs before its templates stop growing."""
    from ._ch11_sections import records_needed, uncertainty_section

    d = plane["without"]["design"]
    out = uncertainty_section(ltie, d.controller, gamma, level)
    n = ltie.frfset.n_records
    counts = sorted({int(c) for c in np.unique(np.geomspace(2, n, 8).round())} | {n})
    out["records"] = records_needed(ltie, counts, rng=seed)
    return out


def example2(params: Any, s: Settings) -> Any:
    """QFT Toolbox Example 2 (see :func:`._ch11_example2.example2_design`)."""
    f = bool(params.fast)
    return example2_design(maxiter=s.ex2_maxiter, n_between=min(params.ex2_between, 20) if f
                           else params.ex2_between, check_grid=8 if f else 15,
                           dense=4 if f else 8, sparse=not f, rng=params.seed)  # fmt: skip


FIGURES = [
    ("11.1", "Inverse compensated plant", "redrawn", "fig11_1: Λ in series before P"),
    ("11.2", "Inverse compensated plant in QFT structure", "redrawn",
     "fig11_2: F → G → Λ → P in the unity-feedback loop"),
    ("11.3", "Inverse simulation block diagram", "not reproducible",
     "from [172]; the scheme is not described in the thesis"),
    ("11.4", "VM for the plant open loop locus", "stand-in",
     "fig11_4: both LTIE sets, parameter-plane PI before and after Λ"),
    ("11.5", "Applying parameter plane controller technique on the simulation model",
     "stand-in", "fig11_5: Chapter 7 NP nominal, GM/PM chosen here (not printed)"),
    ("11.6", "Applying parameter plane controller technique on experimental NP model",
     "stand-in", "fig11_6: Chapter 9 stand-in rig data"),
    ("11.7", "Applying nonuniform discrete Hilbert transform", "stand-in",
     "fig11_7: the non-uniform route against the fit route"),
]  # fmt: skip


def figure_rows() -> list:
    """Rows of :func:`npqft.report.figure_table`."""
    return [list(r) for r in FIGURES]


def summary(
    inv: dict, planes: dict, vms: dict, hil: dict, unc: dict, ex2: Any, td: dict | None
) -> dict:
    """``ch11_summary.json`` (timings are not here: see ``ch11_timings.json``)."""

    def pi(d):
        return d.summary()

    def vm(r):
        return None if r is None else {"template": r["template"].summary(),
                                       "nominal": r["nominal"].summary()}  # fmt: skip

    out = {
        "inverse": {k: {"identity_max_error": v["identity_error"],
                        "compensator": v["compensator"].summary(),
                        "nichols_size_change": v["nichols_size_change"],
                        "radius_ratio": v["radius_ratio"].tolist()} for k, v in inv.items()},
        "parameter_plane": {k: {c: pi(p[c]["design"]) for c in p} for k, p in planes.items()},
        "vector_margin": {k: {c: vm(r[c]) for c in r} for k, r in vms.items()},
        "hilbert": hil["table"].to_dict(orient="records"),
        "uncertainty": {"table": unc["table"].to_dict(orient="list"),
                        "vector_margin": unc["vm"][0].margin,
                        "vector_margin_inflated": unc["vm"][1].margin,
                        "records_needed": unc["records"]["records_needed"],
                        "records_table": unc["records"]["table"].to_dict(orient="list")},
        "example2": example2_summary(ex2),
    }  # fmt: skip
    if td is not None:
        out["time_domain_design"] = td
    return out


def example2_rows(ex2: Any) -> list:
    """Example 2's k_hf beside the Toolbox's manual design (not a thesis number: the
    published controller of the benchmark, Borghesani, Chait & Yaniv)."""
    from .. import report

    return [
        report.compare("Example 2: high-frequency gain k_hf of G", 3462219.0,
                       ex2.shape.high_frequency_gain, "",
                       "QFT Toolbox Example 2 manual design (not a thesis value) against our "
                       "automatic design checked between the design frequencies"),
    ]  # fmt: skip
