"""Chapter 11 (extension, issue 13): G and F chosen together against the time-domain envelopes.

On the Chapter 7 nonlinear driveline, over all driver inputs of §7.3 (525 in full), three
designs side by side:

* the thesis' G and F (Eq. 7.21, 7.28) on our model;
* our frequency-domain design (the §7.7 loop shaping and the §7.8 prefilter fit, as
  :mod:`npqft.chapters.ch07`, here shaped directly on ``P_o`` with a shorter search);
* G and F chosen *together* against the nonlinear closed-loop runs, the QFT loop bounds
  kept as constraints (:func:`npqft.codesign.codesign`), tuned on the corner inputs and
  verified on every input,

each against the physical floor (:func:`npqft.codesign.envelope_floor`), with its cost in
seconds.

========================================  ================================================
Name                                      What
========================================  ================================================
:data:`TIME_DOMAIN_PARAMS`                the schema parameters (ch11 imports them)
:func:`time_domain_design`                the whole step: ``(summary, timings, figures,
                                          markdown)``
:func:`comparison_rows`                   the ``report.compare`` rows of the summary
========================================  ================================================
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from ._params import Param, grid3

__all__ = ["TIME_DOMAIN_PARAMS", "time_domain_design", "comparison_rows"]

#: Parameters of the time-domain design; ``fast=True`` reduces them as stated in the help.
TIME_DOMAIN_PARAMS: list[Param] = [
    Param("td_torque_levels", "list", [50.0, 150.0, 21],
          "time-domain design: torque step sizes [min N m, max N m, count] (§7.3; fast: the "
          "two ends)", check=grid3()),
    Param("td_zeta0_grid", "list", [0.5912, 1.2, 5],
          "time-domain design: driver filter ζ0 [min, max, count] (§7.3; fast: the ends)",
          check=grid3()),
    Param("td_omega0_grid", "list", [2.6667, 3.3832, 5],
          "time-domain design: driver filter ω0 [min rad/s, max rad/s, count] (§7.3; fast: "
          "the ends)", check=grid3()),
    Param("td_shape_maxiter", "int", 40,
          "time-domain design: generations of the frequency-domain loop shaping (fast: 8)",
          low=1),
    Param("td_maxiter", "int", 1,
          "time-domain design: differential-evolution generations of the joint G, F search "
          "(fast: 0, a Nelder-Mead polish only)", low=0),
    Param("td_polish_maxfev", "int", 80,
          "time-domain design: Nelder-Mead evaluations after the joint search (fast: 8)",
          low=0),
    Param("td_span", "float", 0.5,
          "time-domain design: decades each corner of G and F may move in the joint search",
          low=0, strict=True),
    Param("td_penalty", "float", 1.0,
          "time-domain design: cost (rad/s) per dB of QFT bound violation", low=0),
    Param("td_prefilter_lead", "float", 3.0,
          "time-domain design: the starting F is a lead-lag with its zero this many times "
          "above the pole of the frequency-domain F", low=1),
    Param("td_constrain_prefilter", "bool", False,
          "time-domain design: also keep |F T| inside [|T_L|, |T_U|] (Eq. 5.15) as a "
          "constraint (the loop bounds always are)"),
    Param("td_seed", "int", 0, "time-domain design: seed of the searches"),
]  # fmt: skip

_DEFAULTS = {p.name: p.default for p in TIME_DOMAIN_PARAMS}
_FAST = {"td_shape_maxiter": 8, "td_maxiter": 0, "td_polish_maxfev": 8}
DT, N_FFT, T_UP, T_DOWN = 0.01, 4096, 1.0, 21.0  # §7.4 and the ch07 runs
DESIGN_FREQS = np.array([0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 6.6])  # Ω of §7.4


def _value(params: Any, name: str) -> Any:
    if isinstance(params, dict):
        return params.get(name, _DEFAULTS.get(name))
    return getattr(params, name, _DEFAULTS.get(name))


def _grid(v: Any, fast: bool) -> np.ndarray:
    lo, hi, n = float(v[0]), float(v[1]), int(v[2])
    g = np.linspace(lo, hi, n) if n > 1 else np.array([lo])
    return g[[0, -1]] if fast and g.size > 2 else g


def _settings(params: Any) -> dict[str, Any]:
    fast = bool(_value(params, "fast"))
    s = {name: _value(params, name) for name in _DEFAULTS}
    if fast:
        s.update({k: min(s[k], v) for k, v in _FAST.items()})
    s["fast"] = fast
    s["levels"] = _grid(s["td_torque_levels"], fast)
    s["zeta0"] = _grid(s["td_zeta0_grid"], fast)
    s["omega0"] = _grid(s["td_omega0_grid"], fast)
    return s


def _specs():
    """T_U, T_L, T_D and the QFTSpecs of §7.5 exactly as the ch07 defaults build them."""
    from .. import specs
    from . import thesis

    num, den = thesis.EQ_7_11_TU.value
    roots = np.roots(den)
    tu = specs.upper_tracking_from_peak(
        0.17,
        1.36,
        zeros=[num[1] / num[0]],
        poles=[float(-roots[np.abs(roots.imag) < 1e-9].real[0])],
    ).model
    tl, td = specs.lower_tracking_model(0.9, 1.4), specs.disturbance_model(1.5, 0.5)
    q = specs.QFTSpecs(gamma=1.17, tracking_upper=tu, tracking_lower=tl, output_disturbance=td,
                       freqs=DESIGN_FREQS)  # fmt: skip
    return q, td


def _frequency_design(s: dict[str, Any], progress: bool) -> dict[str, Any]:
    """The Chapter 7 chain: LTIE set, templates, bounds, G (loop shaping), F (§7.4-§7.8)."""
    import control

    from .. import bounds as qbounds
    from .. import loopshape, specs, templates
    from .. import prefilter as qprefilter
    from ..ident import estimate_frfset
    from ..plants import driveline
    from ..signals import driver_demands

    d = driver_demands(s["levels"], s["zeta0"], s["omega0"], dt=DT, n_samples=N_FFT,
                       t_step_up=T_UP, t_step_down=T_DOWN)  # fmt: skip
    ol = driveline.simulate(None, d.torque, DT, progress=progress)
    with warnings.catch_warnings(record=True) as caught:  # reported in the markdown, no stderr
        warnings.simplefilter("always")
        frf = estimate_frfset(d.torque, ol.wheel_speed, DT, DESIGN_FREQS, n_fft=N_FFT)
    tpls = templates.templates_from_frfset(frf, nominal="centroid")
    q, td = _specs()
    exact = DESIGN_FREQS <= 0.5  # the exact T_D bound at 0.5 rad/s, the L_D floor above (§7.5)
    l_d = specs.disturbance_loop_db(td, DESIGN_FREQS)
    floors = [qbounds.loop_magnitude_floor(t, ld) for t, ld in zip(tpls, l_d, strict=True)]
    bset = qbounds.compute_bounds(tpls, q)
    bset = bset.replace("output_disturbance", [None] * DESIGN_FREQS.size, where=~exact)
    bset = bset.replace("output_disturbance_floor", floors, where=~exact)
    # rational nominal for the stability test: the Sect. 4.3 linearisation at 100 N m with a
    # 4th-order Padé delay (ch07 fits one to the data; the linearisation is quicker)
    lin = control.tf(control.ss2tf(driveline.linearise(None, 100.0)))
    plant_tf = lin * control.tf(*control.pade(driveline.DrivelineParams().tau_d, 4))
    structure = ["integrator", "real_zero", "lead_lag", "real_pole"]  # ch07's default
    shaped = loopshape.shape_loop(
        [loopshape.as_element(e) for e in structure], tpls, bset, nominal_tf=plant_tf,
        margin_db=1.0, maxiter=s["td_shape_maxiter"], rng=s["td_seed"], corner_range=(0.5, 60.0),
        gain_range=(0.1, 100.0),
    )  # fmt: skip
    G = shaped.controller
    pf = qprefilter.fit_prefilter(qprefilter.prefilter_bounds(G, tpls, q), "pole", rng=s["td_seed"])
    notes = [f"{w.category.__name__}: {w.message}" for w in caught]
    return dict(notes=notes, demands=d, tpls=tpls, specs=q, bounds=bset, plant_tf=plant_tf,
                shaped=shaped, G=G, F=pf.tf)  # fmt: skip


def _references(d: Any) -> tuple[np.ndarray, list[str]]:
    from ..plants import driveline

    w_ss = driveline.steady_state(None, d.level)[:, 6]
    ref = w_ss[:, None] * d.torque / d.level[:, None]  # as §7.9: w_ss * shape
    names = [f"T={lv:.0f} ζ0={z:.3f} ω0={w:.3f}"
             for lv, z, w in zip(d.level, d.zeta0, d.omega0, strict=True)]  # fmt: skip
    return ref, names


def _tuning_references(s: dict[str, Any]) -> np.ndarray:
    """The corner driver inputs and plain steps to the end levels, 10 s long (as ch07)."""
    from .. import prefilter as qprefilter
    from ..plants import driveline
    from ..signals import driver_demands
    from ._ch07_runs import tuning_references

    n, t_up, t_down = 1000, 0.5, 6.0
    ts = driver_demands(s["levels"], s["zeta0"], s["omega0"], dt=DT, n_samples=n,
                        t_step_up=t_up, t_step_down=t_down)  # fmt: skip
    corners = qprefilter.corner_records(ts.level, ts.zeta0, ts.omega0)
    w_c = driveline.steady_state(None, ts.level[corners])[:, 6]
    w_ends = driveline.steady_state(None, s["levels"][[0, -1]])[:, 6]
    return tuning_references(ts.torque[corners], ts.level[corners], w_c, w_ends,
                             np.arange(n) * DT, t_up, t_down)  # fmt: skip


def _nd(sys: Any) -> dict[str, list[float]]:
    from ..lti import siso_coefficients

    num, den = siso_coefficients(sys)
    return {"num": [float(v) for v in num], "den": [float(v) for v in den]}


def _design_row(label, G, F, v, chain, floor):
    """Summary entry of one design: its worst excursion over every input and its margins."""
    from ..loopshape import check_loop
    from ..prefilter import verify_prefilter

    chk = check_loop(G, chain["tpls"], bounds=chain["bounds"], nominal_tf=chain["plant_tf"])
    pc = verify_prefilter(F, G, chain["tpls"], chain["specs"])
    k = v.violation.worst_record
    return {
        "design": label,
        "worst_excursion": float(v.worst),
        "worst_record": v.violation.names[k] if v.violation.names else str(k),
        "worst_time": float(v.violation.worst_time),
        "side": str(v.violation.side[k]),
        "violating_inputs": int(np.sum(v.violation.excursion > 0)),
        "excess_over_floor": float(v.worst - floor),
        "min_bound_margin_db": float(np.min(chk.bound_margin_db)),
        "min_prefilter_margin_db": float(
            np.min(np.minimum(pc.upper_margin_db, pc.lower_margin_db))
        ),
        "G": _nd(G),
        "F": _nd(F),
    }


def time_domain_design(
    params: Any, output_dir: str | Path, *, progress: bool = False
) -> tuple[dict, dict, dict, str]:
    """Thesis, frequency-domain and jointly chosen G, F on every driver input, and the floor.

    Parameters
    ----------
    params : checked ch11 parameters (or a dict)
        The :data:`TIME_DOMAIN_PARAMS` and ``fast``; missing names take their defaults.
    output_dir : str or Path
        Figures go to ``output_dir/figures`` (``td_responses``, ``td_search``).
    progress : bool
        Progress bars of the long simulations (False in notebooks).

    Returns
    -------
    summary : dict
        ``worst_excursion`` and ``physical_floor`` (over every input), ``G``, ``F``
        (``{num, den}``) of the joint design, ``meets_floor``, ``n_inputs``,
        ``designs`` (one entry per design), ``codesign`` (the search result).
    timings : dict
        ``"seconds"`` (the joint design's search: the issue's ``time_domain_design.seconds``),
        ``{label: {"seconds": s}}`` per design and for the floor, and ``"verification"``
        (seconds of each design's runs over every input).
    figures : dict of name -> Figure
    markdown : str
        The table of the three designs and what it shows.
    """
    from .. import report, verify
    from ..codesign import codesign, envelope_floor
    from . import thesis

    s = _settings(params)
    out = Path(output_dir)
    timings: dict[str, dict[str, float]] = {}
    t0 = time.perf_counter()
    chain = _frequency_design(s, progress)
    timings["frequency-domain design"] = {"seconds": time.perf_counter() - t0}
    d = chain["demands"]
    ref, names = _references(d)
    TU, TL = chain["specs"].tracking_upper, chain["specs"].tracking_lower
    t0 = time.perf_counter()
    fl = envelope_floor(None, ref, DT, TU, TL, step_up_time=T_UP, step_down_time=T_DOWN,
                        hold_torque=d.level, names=names)  # fmt: skip
    timings["physical floor"] = {"seconds": time.perf_counter() - t0}
    import control

    pole = float(-np.real(chain["F"].poles()[0]))
    F0 = control.tf([1.0 / (s["td_prefilter_lead"] * pole), 1.0], [1.0 / pole, 1.0])
    t0 = time.perf_counter()
    cd = codesign(
        None, chain["G"], F0, _tuning_references(s), DT, chain["specs"], templates=chain["tpls"],
        bounds=chain["bounds"], target=fl.worst, nominal_tf=chain["plant_tf"],
        constrain_prefilter=s["td_constrain_prefilter"], penalty=s["td_penalty"],
        span=s["td_span"], gain_span=s["td_span"], maxiter=s["td_maxiter"],
        popsize=1, polish_maxfev=s["td_polish_maxfev"], rng=s["td_seed"], progress=progress,
    )  # fmt: skip
    timings["joint G, F design"] = {"seconds": time.perf_counter() - t0}
    designs = {
        "thesis G, F (Eq. 7.21, 7.28)": (thesis.tf(thesis.EQ_7_21_G), thesis.tf(thesis.EQ_7_28_F)),
        "frequency-domain design (§7.7, §7.8)": (chain["G"], chain["F"]),
        "G and F together (nonlinear runs)": (cd.controller, cd.prefilter),
    }
    runs, rows = {}, []
    for label, (G, F) in designs.items():
        t0 = time.perf_counter()
        runs[label] = verify.verify_tracking(None, G, ref, DT, TU, TL, prefilter=F, names=names,
                                             progress=progress)  # fmt: skip
        timings.setdefault(label, {})["verification_seconds"] = time.perf_counter() - t0
        rows.append(_design_row(label, G, F, runs[label], chain, fl.worst))
    joint = rows[-1]
    summary = {
        "worst_excursion": joint["worst_excursion"],
        "physical_floor": fl.worst,
        "G": joint["G"],
        "F": joint["F"],
        "meets_floor": bool(joint["worst_excursion"] <= fl.worst),
        "n_inputs": int(ref.shape[0]),
        "floor": fl.summary(),
        "designs": rows,
        "codesign": cd.summary(),
        "frequency_design_ok": bool(chain["shaped"].ok),
        "prefilter_band_imposed": bool(s["td_constrain_prefilter"]),
        "notes": chain["notes"],
    }
    timings = {
        "seconds": timings["joint G, F design"]["seconds"],  # time_domain_design.seconds
        "thesis design": {"seconds": 0.0},  # printed in the thesis: nothing to compute
        "frequency-domain design": timings["frequency-domain design"],
        "joint G, F design": timings["joint G, F design"],
        "physical floor": timings["physical floor"],
        "verification": {
            k: v["verification_seconds"] for k, v in timings.items() if "verification_seconds" in v
        },  # fmt: skip
    }
    figs = {"td_responses": _responses_figure(runs), "td_search": _search_figure(cd, fl.worst)}
    for name, fig in figs.items():
        report.save_figure(fig, name, out)
    return summary, timings, figs, _markdown(summary, timings)


def _responses_figure(runs: dict) -> Any:
    """Each design's worst input around the step up and the step down, with its envelope."""
    from .. import plot as nplot

    fig, axes = nplot.new_figure(len(runs), 2, sharey="row", figsize=(9, 2.4 * len(runs)))
    axes = np.atleast_2d(axes)
    for row, (label, v) in zip(axes, runs.items(), strict=True):
        k = v.violation.worst_record
        for ax, (a, b) in zip(row, ((T_UP - 0.5, T_UP + 7.0), (T_DOWN - 0.5, T_DOWN + 7.0)),
                              strict=True):  # fmt: skip
            m = (v.t >= a) & (v.t <= b)
            ax.fill_between(v.t[m], v.envelope.lower[k, m], v.envelope.upper[k, m],
                            color=nplot.COLORS["template"], alpha=0.25, lw=0,
                            label="envelope ($T_L$, $T_U$)")  # fmt: skip
            ax.plot(v.t[m], v.response[k, m], color=nplot.COLORS["loop"], lw=1.2,
                    label="wheel speed")  # fmt: skip
            ax.plot(v.t[m], v.reference[k, m], color="k", lw=0.6, ls=":", label="reference")
            ax.set_xlim(a, b)
        row[0].set_ylabel("$\\omega_w$ [rad/s]")
        name = v.violation.names[k] if v.violation.names else str(k)
        row[0].set_title(f"{label}: worst input {name}", fontsize=8, loc="left")
        row[1].set_title(f"worst excursion {v.worst:.3f} rad/s ({v.violation.side[k]})",
                         fontsize=8, loc="right")  # fmt: skip
    axes[0, 0].legend(fontsize=6, loc="lower right")
    axes[-1, 0].set_xlabel("time [s] (step up)")
    axes[-1, 1].set_xlabel("time [s] (step down)")
    return fig


def _search_figure(cd: Any, floor: float) -> Any:
    """Best cost of the joint search after each nonlinear batch, against the floor."""
    from .. import plot as nplot

    fig, ax = nplot.new_figure(figsize=(6, 3))
    h = np.asarray(cd.history, float)
    ax.plot(np.arange(1, h.size + 1), h, color=nplot.COLORS["loop"], label="best cost so far")
    ax.axhline(floor, color=nplot.COLORS["stability"], ls="--", label=f"physical floor {floor:.3g}")
    ax.set_yscale("log")
    ax.set_xlabel("nonlinear closed-loop batches (tuning inputs)")
    ax.set_ylabel("worst excursion + penalty [rad/s]")
    ax.legend(fontsize=7)
    return fig


def _band_sentence(margin: float, imposed: bool) -> str:
    """What the joint design does with the prefilter band of Eq. 5.15."""
    state = "inside it" if margin >= 0 else f"outside it by up to {-margin:.1f} dB"
    how = "imposed as a constraint" if imposed else "reported, not imposed"
    return (
        f"The prefilter band $|T_L| \\le |F T| \\le |T_U|$ (Eq. 5.15) was {how}; the joint "
        f"design's F is {state}: the band constrains only the magnitude of T at the design "
        "frequencies, and the F that brings the nonlinear responses closest to the envelope "
        "is a lead the band does not allow."
    )


def _markdown(summary: dict, timings: dict) -> str:
    """The table of the three designs and one paragraph of what it shows."""
    from .. import report

    def tf_text(c):
        import control

        return report.format_tf(control.tf(c["num"], c["den"]))

    secs = [timings["thesis design"]["seconds"], timings["frequency-domain design"]["seconds"],
            timings["joint G, F design"]["seconds"]]  # fmt: skip
    lines = [
        "| design | G(s) | F(s) | worst excursion [rad/s] | above the floor [rad/s] | "
        "inputs outside | min loop-bound margin [dB] | min prefilter-band margin [dB] | "
        "design cost [s] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for e, sec in zip(summary["designs"], secs, strict=True):
        lines.append(
            f"| {e['design']} | `{tf_text(e['G'])}` | `{tf_text(e['F'])}` | "
            f"{e['worst_excursion']:.3f} | {max(e['excess_over_floor'], 0):.3f} | "
            f"{e['violating_inputs']} of {summary['n_inputs']} | {e['min_bound_margin_db']:.2f} | "
            f"{e['min_prefilter_margin_db']:.2f} | {sec:.1f} |"
        )
    j, f = summary["designs"][-1], summary["physical_floor"]
    verdict = "meets" if summary["meets_floor"] else "does **not** reach"
    lines += [
        "",
        f"Over all {summary['n_inputs']} driver inputs the physical floor (full braking from "
        f"the step down, the output held during the {0.15:g} s delay after the step up) is "
        f"{f:.4f} rad/s. G and F chosen together against the nonlinear runs reach a worst "
        f"excursion of {j['worst_excursion']:.3f} rad/s (thesis design "
        f"{summary['designs'][0]['worst_excursion']:.3f}, frequency-domain design "
        f"{summary['designs'][1]['worst_excursion']:.3f}), so the joint design {verdict} the "
        f"floor; its smallest loop-bound margin is {j['min_bound_margin_db']:.2f} dB "
        "(>= 0: every QFT loop bound kept).",
        "",
        _band_sentence(j["min_prefilter_margin_db"], summary["prefilter_band_imposed"]),
    ]
    if not summary["meets_floor"]:
        lines.append(
            "\nThe floor assumes a controller that brakes fully the instant the reference "
            "drops; a linear G of bounded gain (the QFT stability bound |T| <= γ caps it) "
            "drives the torque demand from the holding torque to braking only as the error "
            "grows, which is what the remaining excursion measures."
        )
    lines += [f"\nNote ({n.split(':')[0]}): {n.split(': ', 1)[-1]}" for n in summary["notes"]]
    return "\n".join(lines)


def comparison_rows(summary: dict) -> list:
    """The ``report.compare`` rows of the time-domain design (quantity names unique).

    The thesis prints no excursion; it states that the responses stay "always within the
    desired boundaries" (§7.9), i.e. a worst excursion of 0, compared with ``atol`` 1e-3.
    """
    from .. import report

    rows = []
    for entry in summary["designs"]:
        rows.append(
            report.compare(
                f"time-domain design: worst excursion, {entry['design']}", 0.0,
                entry["worst_excursion"], "rad/s",
                "thesis §7.9: 'always within the desired boundaries' (read as 0), our model, "
                f"{summary['n_inputs']} inputs", rel=False, atol=1e-3,
            )
        )  # fmt: skip
    rows.append(
        report.compare(
            "time-domain design: physical floor",
            None,
            summary["physical_floor"],
            "rad/s",
            "extension: not in the thesis",
            rel=False,
        )  # fmt: skip
    )
    return rows
