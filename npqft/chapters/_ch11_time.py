"""Chapter 11 (extension, issue 13): designs against the time-domain envelopes, and the floor.

On the Chapter 7 nonlinear driveline, over all driver inputs of §7.3 (525 in full), four
designs side by side:

* the thesis' G and F (Eq. 7.21, 7.28) on our model;
* our frequency-domain design (the §7.7 loop shaping and the §7.8 prefilter fit, as
  :mod:`npqft.chapters.ch07`, here shaped directly on ``P_o`` with a shorter search);
* G and F chosen *together* against the nonlinear closed-loop runs, the QFT loop bounds
  kept as constraints (:func:`npqft.codesign.codesign`), tuned on the corner inputs;
* the model-following design: the frequency-domain G and, in place of F, a reference
  generator (the nominal nonlinear driveline with its own LQR on its undelayed states,
  :func:`npqft.codesign.model_following`),

each verified on every input, against the full-braking floor
(:func:`npqft.codesign.envelope_floor`, with the generator's peak torque) and the joint floor
of both borders on the model-following design's worst inputs
(:func:`npqft.codesign.joint_floor`, trajectory optimisation of the demand), with its control
effort, its cost in seconds and its worst excursion off nominal
(:func:`npqft.verify.monte_carlo`).

========================================  ================================================
Name                                      What
========================================  ================================================
:data:`TIME_DOMAIN_PARAMS`                the schema parameters (ch11 imports them)
:func:`time_domain_design`                the whole step: ``(summary, timings, figures,
                                          markdown)``
:func:`comparison_rows`                   the ``report.compare`` rows of the summary
                                          (``_ch11_timepage``)
========================================  ================================================
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._ch11_timepage import (
    comparison_rows,
    joint_figure,
    markdown,
    responses_figure,
    search_figure,
)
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
    Param("td_peak_torque", "float", 250.0,
          "time-domain design: largest engine torque of the reference generator and of the "
          "floor's fastest rise, N m (a mid-range 2-litre engine)", low=0, strict=True),
    Param("td_blend", "float", 0.9,
          "time-domain design: the generator follows (1-θ) T_L + θ T_U one delay ahead; θ",
          low=0, high=1),
    Param("td_generator_weight", "float", 1e7,
          "time-domain design: LQR weight on the wheel speed of the generator's internal "
          "controller", low=0, strict=True),
    Param("td_mc_sets", "int", 16,
          "time-domain design: plant parameter sets of the off-nominal Monte-Carlo check "
          "(fast: 2)", low=1),
    Param("td_mc_inputs", "int", 25,
          "time-domain design: driver inputs of the Monte-Carlo check, spread over the set "
          "(fast: 4)", low=1),
    Param("td_seed", "int", 0, "time-domain design: seed of the searches"),
    Param("td_joint_records", "int", 4,
          "time-domain design: records where the model-following design is worst that get "
          "the joint floor (the full-braking floor's record is added; fast: 1)", low=1),
    Param("td_joint_grid", "float", 0.2,
          "time-domain design: piece of the joint floor's demand, s (fast: 0.4)", low=0,
          strict=True),
]  # fmt: skip

_DEFAULTS = {p.name: p.default for p in TIME_DOMAIN_PARAMS}
_FAST = {
    "td_shape_maxiter": 8,
    "td_maxiter": 0,
    "td_polish_maxfev": 8,
    "td_mc_sets": 2,
    "td_mc_inputs": 4,
    "td_joint_records": 1,
}
DT, N_FFT, T_UP, T_DOWN = 0.01, 4096, 1.0, 21.0  # §7.4 and the ch07 runs
DESIGN_FREQS = np.array([0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 6.6])  # Ω of §7.4
JOINT_TOLERANCE = 2e-3  # rad/s: "at the floor" within this (the optimiser's spread, see page)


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


@dataclass
class _Effort:
    """A closed-loop simulator that keeps the control effort of its last batch.

    The engine torque after the restriction (Eq. 4.12): its peak and the RMS of its rate,
    worst over the records.
    """

    simulate: Any = None
    peak: float = field(default=0.0)
    rms_rate: float = field(default=0.0)

    def __call__(self, params, controller, reference, dt, **kw):
        from ..plants.driveline import simulate_closed_loop

        res = (self.simulate or simulate_closed_loop)(params, controller, reference, dt, **kw)
        te = np.asarray(res.engine_torque, float)
        self.peak = float(np.max(np.abs(te)))
        self.rms_rate = float(np.max(np.sqrt(np.mean((np.diff(te, axis=1) / dt) ** 2, axis=1))))
        return res


def _design_row(label, G, F, v, chain, floor, effort):
    """Summary entry of one design: worst excursion over every input, margins and effort."""
    from ..loopshape import check_loop
    from ..prefilter import verify_prefilter

    chk = check_loop(G, chain["tpls"], bounds=chain["bounds"], nominal_tf=chain["plant_tf"])
    pf_margin = None
    if F is not None:
        pc = verify_prefilter(F, G, chain["tpls"], chain["specs"])
        pf_margin = float(np.min(np.minimum(pc.upper_margin_db, pc.lower_margin_db)))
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
        "min_prefilter_margin_db": pf_margin,
        "peak_engine_torque": effort.peak,
        "rms_torque_rate": effort.rms_rate,
        "G": _nd(G),
        "F": None if F is None else _nd(F),
    }


def _off_nominal(designs: dict, ref: np.ndarray, s: dict, TU: Any, TL: Any) -> tuple[dict, dict]:
    """``verify.monte_carlo`` of every design over the issue-14 plant variations."""
    from .. import verify

    sets = verify.driveline_parameter_sets(n=int(s["td_mc_sets"]), rng=s["td_seed"])
    pick = np.unique(np.linspace(0, ref.shape[0] - 1, int(s["td_mc_inputs"])).round().astype(int))
    out, secs = {}, {}
    for label, (G, F, sim) in designs.items():
        t0 = time.perf_counter()
        mc = verify.monte_carlo(G, F, ref[pick], sets, DT, TU, TL, progress=False,
                                simulate=sim)  # fmt: skip
        secs[label] = time.perf_counter() - t0
        out[label] = mc.summary()
    return out, secs


def _with_braking_record(s: dict, fl: Any, top: list[int]) -> str:
    if fl.worst_record in top[: int(s["td_joint_records"])]:
        return ", which include the full-braking floor's"
    return "" if s["fast"] else " and the full-braking floor's record"


def _joint_floor(
    s: dict,
    v: Any,
    fl: Any,
    ref: np.ndarray,
    d: Any,
    names: list,
    TU: Any,
    TL: Any,
    u_ff: np.ndarray,
) -> tuple[Any, list[int], dict]:
    """The joint floor after the step down on the design's worst records (and the old floor's).

    Returns the :class:`npqft.codesign.JointFloor`, the record indices, and the curves of
    the figure (full braking, the design and the optimum on the design's worst record).
    """
    from ..codesign import joint_floor
    from ..plants import driveline

    exc = np.asarray(v.violation.excursion, float)
    top = [int(k) for k in np.argsort(-exc)[: int(s["td_joint_records"])]]
    if not s["fast"] and fl.worst_record not in top:
        top.append(int(fl.worst_record))
    k_d = int(round(T_DOWN / DT))
    grids = [max(s["td_joint_grid"], 0.4)] if s["fast"] else [s["td_joint_grid"]]
    jf = joint_floor(None, ref[top], DT, TU, TL, step_time=T_DOWN, hold_torque=d.level[top],
                     names=[names[k] for k in top], grid=grids,
                     peak_torque=s["td_peak_torque"], maxiter=40 if s["fast"] else 100,
                     starts={"model-following": u_ff[top, k_d:]})  # fmt: skip
    i = jf.worst_record
    k = top[i]
    x0 = driveline.steady_state(None, d.level[k])[None, :]
    y_opt = driveline.simulate(None, np.r_[d.level[k], jf.demand[i]][None, :], DT,
                               initial_state=x0, progress=False)  # fmt: skip
    u_brake = np.full(jf.demand.shape[1] + 1, -1e4)
    u_brake[0] = d.level[k]
    y_brake = driveline.simulate(None, u_brake[None, :], DT, initial_state=x0, progress=False)
    curves = {
        "t": T_DOWN + np.arange(jf.demand.shape[1]) * DT,
        "record": names[k],
        "lower": v.envelope.lower[k, k_d:], "upper": v.envelope.upper[k, k_d:],
        "reference": v.reference[k, k_d:],
        "design": v.response[k, k_d:], "design_demand": u_ff[k, k_d:],
        "optimum": y_opt.wheel_speed[0, 1:], "optimum_demand": jf.demand[i],
        "optimum_torque": y_opt.engine_torque[0, 1:],
        "braking": y_brake.wheel_speed[0, 1:],
    }  # fmt: skip
    return jf, top, curves


def time_domain_design(
    params: Any, output_dir: str | Path, *, progress: bool = False
) -> tuple[dict, dict, dict, str]:
    """Four designs on every driver input, the floor, the effort and the off-nominal check.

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
        ``worst_excursion`` (over every input), ``physical_floor`` (the joint floor,
        :func:`npqft.codesign.joint_floor`, of the model-following design's worst inputs;
        ``physical_floor_is`` says exactly what it is), ``full_braking_floor`` (the
        earlier floor, :func:`npqft.codesign.envelope_floor`), ``joint_floor`` (per input,
        with the design's excursion after the step down), ``G``, ``F`` of the
        model-following design (``F`` None: the ``generator`` entry describes what replaces
        it), ``meets_floor``, ``n_inputs``, ``designs`` (one entry per design, with effort
        and ``monte_carlo``), ``floor``, ``codesign`` (the joint search).
    timings : dict
        ``"seconds"`` (the issue's ``time_domain_design.seconds``: this whole section,
        wall clock), ``"generator_cpu_seconds"`` (the reference generator over every input),
        ``"design"`` and ``"verification"`` (seconds per design), ``"monte_carlo"``,
        ``"physical floor"``.
    figures : dict of name -> Figure
    markdown : str
        The table of the four designs and what it shows.
    """
    import control

    from .. import report, verify
    from ..codesign import codesign, envelope_floor, model_following, reference_generator
    from . import thesis

    t_all = time.perf_counter()
    s = _settings(params)
    out = Path(output_dir)
    design_s: dict[str, float] = {"thesis G, F (Eq. 7.21, 7.28)": 0.0}
    t0 = time.perf_counter()
    chain = _frequency_design(s, progress)
    design_s["frequency-domain design (§7.7, §7.8)"] = time.perf_counter() - t0
    d = chain["demands"]
    ref, names = _references(d)
    TU, TL = chain["specs"].tracking_upper, chain["specs"].tracking_lower
    t0 = time.perf_counter()
    fl = envelope_floor(None, ref, DT, TU, TL, step_up_time=T_UP, step_down_time=T_DOWN,
                        hold_torque=d.level, names=names,
                        peak_torque=s["td_peak_torque"])  # fmt: skip
    floor_s = time.perf_counter() - t0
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
    design_s["G and F together (nonlinear runs)"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    gen = reference_generator(None, DT, TU, TL, blend=s["td_blend"],
                              peak_torque=s["td_peak_torque"],
                              weight=s["td_generator_weight"])  # fmt: skip
    mf = model_following(chain["G"], gen)
    mf_label = "model-following: G and a reference generator"
    design_s[mf_label] = time.perf_counter() - t0
    designs = {
        "thesis G, F (Eq. 7.21, 7.28)": (thesis.tf(thesis.EQ_7_21_G), thesis.tf(thesis.EQ_7_28_F),
                                         None),
        "frequency-domain design (§7.7, §7.8)": (chain["G"], chain["F"], None),
        "G and F together (nonlinear runs)": (cd.controller, cd.prefilter, None),
        mf_label: (mf.controller, None, mf.simulate),
    }  # fmt: skip
    runs, rows, run_s = {}, [], {}
    for label, (G, F, sim) in designs.items():
        effort = _Effort(sim)
        t0 = time.perf_counter()
        runs[label] = verify.verify_tracking(None, G, ref, DT, TU, TL, prefilter=F, names=names,
                                             simulate=effort, progress=progress)  # fmt: skip
        run_s[label] = time.perf_counter() - t0
        rows.append(_design_row(label, G, F, runs[label], chain, fl.worst, effort))
    mc, mc_s = _off_nominal(designs, ref, s, TU, TL)
    for row in rows:
        row["monte_carlo"] = mc[row["design"]]
    g_out = mf.generate(ref)
    t0 = time.perf_counter()
    jf, top, curves = _joint_floor(s, runs[mf_label], fl, ref, d, names, TU, TL, g_out.feedforward)
    joint_s = time.perf_counter() - t0
    v_mf, k_d = runs[mf_label], int(round(T_DOWN / DT))
    mf_down = np.max(np.maximum(v_mf.response - v_mf.envelope.upper,
                                v_mf.envelope.lower - v_mf.response)[:, k_d:], axis=1)  # fmt: skip
    mf_down = np.maximum(mf_down, 0.0)
    for row in rows:
        row["excess_over_floor"] = float(row["worst_excursion"] - jf.worst)
    joint = rows[-1]
    tol = JOINT_TOLERANCE
    summary = {
        "worst_excursion": joint["worst_excursion"],
        "physical_floor": jf.worst,
        "physical_floor_is": (
            f"the largest per-record joint floor (both borders at once, after the step down, "
            f"codesign.joint_floor) over {len(top)} of the {ref.shape[0]} inputs: the "
            "model-following design's "
            + ("worst" if s["fast"] else f"{int(s['td_joint_records'])} worst")
            + _with_braking_record(s, fl, top)
            + "; every input's floor is at most the set's, so it is a lower bound of the set's "
            "floor up to the optimiser's tolerance (it is the best local optimum found, which "
            "may exceed the true floor of its input); the set's own floor may be set by "
            "another input"
        ),
        "full_braking_floor": fl.worst,
        "joint_floor": {
            **jf.summary(),
            "records": [names[k] for k in top],
            "design_excursion": {names[k]: float(mf_down[k]) for k in top},
            "step": "down",
            "positive_pulses": int(np.sum(np.diff((curves["optimum_torque"] > 50.0).astype(int))
                                          > 0)),  # fmt: skip
            "grids": [max(s["td_joint_grid"], 0.4)] if s["fast"] else [s["td_joint_grid"]],
            "meets_tolerance": tol,
        },
        "G": joint["G"],
        "F": None,
        "generator": {
            "model": "nominal nonlinear driveline (Table 7.1, Eq. 4.1-4.12), delay outside "
                     "its internal loop",
            "internal_gain": [float(v) for v in gen.gain],
            "gain_states": ["shaft torque", "engine speed", "wheel speed"],
            "blend": float(gen.blend), "peak_torque": float(gen.peak_torque),
            "brake_torque": float(gen.brake_torque),
            "feedforward_range": [float(g_out.feedforward.min()),
                                  float(g_out.feedforward.max())],
        },
        "meets_floor": bool(joint["worst_excursion"] <= jf.worst + tol),
        "n_inputs": int(ref.shape[0]),
        "floor": fl.summary(),
        "designs": rows,
        "monte_carlo": {"parameter_sets": int(s["td_mc_sets"]),
                        "inputs": int(mc[mf_label]["inputs"])},
        "codesign": cd.summary(),
        "frequency_design_ok": bool(chain["shaped"].ok),
        "prefilter_band_imposed": bool(s["td_constrain_prefilter"]),
        "notes": chain["notes"],
    }  # fmt: skip
    timings = {
        "seconds": time.perf_counter() - t_all,  # time_domain_design.seconds: this section
        "generator_cpu_seconds": float(g_out.seconds),  # the generator over every input
        "design": design_s,
        "verification": run_s,
        "monte_carlo": mc_s,
        "physical floor": {"seconds": floor_s},
        "joint floor": {"seconds": joint_s, "cpu_seconds": float(jf.seconds)},
    }
    figs = {
        "td_responses": responses_figure(runs, jf.worst),
        "td_search": search_figure(cd, jf.worst),
        "td_joint_floor": joint_figure(curves, jf.worst, fl.worst),
    }
    for name, fig in figs.items():
        report.save_figure(fig, name, out)
    return summary, timings, figs, markdown(summary, timings)
