"""The design-from-data chapter (``npqft run design``): the thesis' method as a recipe.

Records → FRF set (local smoothing, §7.4) → templates (§7.6) → specifications from
time-domain numbers (§5.5–5.7, §7.5) → bounds (§5.8, §7.5) → nominal model with a
delay estimate and the NMP step (§7.6) → automatic loop shaping (§7.7) → prefilter
(§7.8) → ``check_design`` on the FRF set → closed-loop steps on the identified plants →
a verdict in words. Every step runs under :func:`run_step`: a failure or a warning is
recorded (:attr:`DesignRun.warnings`) and turns into the verdict, never into a crash or
text on stderr.

=====================================  ==================================================
Function                               Notebook step
=====================================  ==================================================
:data:`SCHEMA`                         parameters (data parameters first; default
                                       ``data/testdrive/testdrive.csv``)
:func:`start`                          load the records (:func:`npqft.chapters.load_data`)
:func:`identify`                       FRF set and templates at ``freqs``; dense FRF set
:func:`qft_specs`                      T_U, T_L, T_D and γ from the time-domain numbers
:func:`bounds`                         :func:`npqft.bounds.compute_bounds`
:func:`nominal_model`                  fit with delay estimate, NMP split, Padé model
:func:`shape`                          :func:`npqft.loopshape.shape_loop` (margin relaxed)
:func:`prefilter`                      :func:`npqft.prefilter.design_prefilter`
:func:`check`                          :func:`npqft.verify.check_design`
:func:`steps`                          linear closed-loop steps on per-record fitted models
:func:`verdict`, :func:`summary`       the verdict paragraph and ``design_summary.json``
:func:`thesis_rows`                    thesis numbers beside ours (bundled data only)
=====================================  ==================================================
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._ch03_data import _texts
from ._design_report import (
    FIGURES,
    check_ok,
    step_envelopes,
    steps_ok,
    summary,
    template_size_db,
    thesis_rows,
    verdict,
)
from ._params import Param, Schema, data_params, pair, run_params

__all__ = [
    "SCHEMA",
    "DesignRun",
    "start",
    "run_step",
    "identify",
    "qft_specs",
    "bounds",
    "nominal_model",
    "shape",
    "prefilter",
    "check",
    "check_ok",
    "steps_ok",
    "step_envelopes",
    "steps",
    "verdict",
    "summary",
    "thesis_rows",
    "template_size_db",
    "FIGURES",
]

# the thesis' Ω (§7.4) and 0.2 rad/s, where the disturbance bound asks for integral action
_DRIVELINE_FREQS = [0.2, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 6.6]


def _pos(name: str, default: float, help: str) -> Param:
    return Param(name, "float", default, help, low=0, strict=True)


def _orders(v: list) -> str | None:
    ok = len(v) == 2 and all(isinstance(x, int) and x >= 0 for x in v) and v[0] <= v[1] >= 1
    return None if ok else "[nb, na] with 0 <= nb <= na and na >= 1"


def _structure(v: list) -> str | None:
    from ..loopshape import ELEMENT_KINDS

    bad = [e for e in v if (e[0] if isinstance(e, list | tuple) else e) not in ELEMENT_KINDS]
    return f"a list of elements of {sorted(ELEMENT_KINDS)}" if bad or not v else None


def _prefilter_structure(v: str) -> str | None:
    from ..prefilter import PREFILTER_STRUCTURES

    return None if v in PREFILTER_STRUCTURES else f"one of {sorted(PREFILTER_STRUCTURES)}"


SCHEMA = Schema(
    "design",
    [
        *data_params(
            data_file="testdrive/testdrive.csv",
            input="torque",
            output="wheel_speed",
            time="time",
            record="run",
            freqs=_DRIVELINE_FREQS,
            detrend=None,
        ),
        Param(
            "overshoot", "float", 0.17, "allowed step overshoot of T_U", low=0, high=1, strict=True
        ),
        _pos("settling_time", 5.0, "settling time (2 %) of T_U, s (samples without dt/time)"),
        _pos("lower_settling_time", 10.0, "settling time of the slowest allowed step T_L, s"),
        Param("gamma", "float", 1.2, "robust stability bound on |L/(1+L)|", low=1, strict=True),
        _pos("decay_time", 4.0, "time by which an output disturbance must have decayed, s"),
        Param(
            "decay_fraction",
            "float",
            0.03,
            "residue of an output disturbance allowed after decay_time",
            low=0,
            high=1,
            strict=True,
        ),
        Param(
            "disturbance_below",
            "float",
            1.0,
            "output-disturbance bounds only at freqs up to this (the thesis: 0.5 rad/s)",
            low=0,
            strict=True,
        ),
        Param(
            "fit_orders",
            "list",
            [2, 4],
            "[nb, na] of the nominal model (a delay is estimated too)",
            items="int",
            check=_orders,
        ),
        Param("dense_points", "int", 40, "frequencies of the dense FRF set for the fit", low=8),
        Param(
            "controller_structure",
            "list",
            ["integrator", "real_zero", "real_pole", "real_pole"],
            "elements of G (npqft.loopshape.ELEMENT_KINDS)",
            check=_structure,
        ),
        Param(
            "corner_range",
            "list|None",
            None,
            "search range of G's corner frequencies (None: two decades around freqs)",
            items="float",
            check=pair(),
        ),
        Param("gain_range", "list", [1e-3, 1e3], "search range of |gain| of G", check=pair()),
        Param("margin_db", "float", 1.0, "distance kept from every bound, dB", low=0),
        Param(
            "prefilter_structure",
            "str",
            "pole",
            "F structure (npqft.prefilter.PREFILTER_STRUCTURES)",
            check=_prefilter_structure,
        ),
        Param("shape_maxiter", "int", 100, "differential-evolution generations", low=1),
        Param("seed", "int", 0, "seed of the optimisers", low=0),
        *run_params(),
    ],
)


@dataclass
class DesignRun:
    """Everything the recipe made so far, what failed and every warning it raised."""

    params: Any
    data: Any = None
    freqs: Any = None
    frfset: Any = None
    templates: Any = None
    dense: Any = None
    specs: Any = None
    bounds: Any = None
    fit: Any = None
    nmp: Any = None
    plant_model: Any = None
    shaped: Any = None
    margin_used: float | None = None
    prefilter: Any = None
    check: Any = None
    disturbance_margin_db: Any = None
    steps: Any = None
    warnings: list = field(default_factory=list)
    failures: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def freq_unit(self) -> str:
        return self.data.freq_unit if self.data is not None else "rad/s"

    @property
    def time_unit(self) -> str:
        return self.data.time_unit if self.data is not None else "s"


def run_step(run: DesignRun, name: str, fn, *needs: str) -> Any:
    """Run ``fn()`` as recipe step ``name``: warnings captured, an exception recorded.

    Returns ``fn()``'s value, or None when a needed earlier result (attribute names in
    ``needs``) is missing or the step raised (then ``run.failures[name]`` says why).
    """
    missing = [n for n in needs if getattr(run, n) is None]
    if missing:
        run.failures.setdefault(name, f"skipped: no {', '.join(missing)} (an earlier step failed)")
        return None
    normalised = run.data is not None and run.data.normalised
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            value = fn()
        except Exception as exc:  # every failure becomes a verdict, not a crash
            run.failures[name] = f"{type(exc).__name__}: {exc}"
            value = None
    for text in _texts(caught, normalised):
        if text not in run.warnings:
            run.warnings.append(f"{name}: {text}")
    return value


def start(params: Any) -> DesignRun:
    """Load the records of the data parameters; a load failure is recorded, not raised."""
    from . import load_data

    run = DesignRun(params)
    run.data = run_step(run, "data", lambda: load_data(params, "design"))
    return run


def _default_freqs(data) -> np.ndarray:
    """Eight log-spaced frequencies from 4 DFT bins to a tenth of Nyquist."""
    lo = 4 * 2 * np.pi / (data.n_samples * data.dt)
    return np.geomspace(lo, max(0.1 * data.nyquist(), 2 * lo), 8)


def identify(run: DesignRun) -> None:
    """FRF set (local smoothing at ``freqs``), templates, and the dense FRF set for the fit."""
    from ..ident import estimate_frfset
    from ..templates import templates_from_frfset

    def go():
        p, data = run.params, run.data
        freqs = np.asarray(p.freqs if p.freqs is not None else _default_freqs(data), float)
        top = data.nyquist()
        if freqs[-1] >= top:
            raise ValueError(
                f"freqs reach {freqs[-1]:g} {data.freq_unit}, above the Nyquist frequency "
                f"{top:g} {data.freq_unit}: pass lower freqs"
            )
        u, y = data.arrays()
        lengths = [r.n_samples for r in data.records]
        if min(lengths) != max(lengths):  # the user should know data were left out
            cut = sum(n - min(lengths) for n in lengths)
            run.notes.append(
                f"the records are {min(lengths)}-{max(lengths)} samples long: every record is "
                f"cut to the shortest ({min(lengths)} samples), {cut} samples "
                f"({100 * cut / sum(lengths):.0f} %) left out; split long records "
                f"(segments) or trim them to use all the data"
            )
        run.freqs = freqs
        run.frfset = estimate_frfset(u, y, data.dt, freqs, names=data.names)
        run.templates = templates_from_frfset(run.frfset, nominal="centroid")
        n_dense = min(p.dense_points, 16) if p.fast else p.dense_points
        dense = np.geomspace(freqs[0], freqs[-1], n_dense)
        bins = 2 * np.pi / (data.n_samples * data.dt)
        width = np.maximum(np.gradient(dense), 2 * bins)
        run.dense = estimate_frfset(u, y, data.dt, dense, names=data.names, width=width)

    run_step(run, "identification", go, "data")


def qft_specs(run: DesignRun) -> None:
    """T_U (overshoot, settling time), T_L (settling time, ζ = 0.9), T_D (decay), γ.

    T_U and T_L follow Eq. (5.6)–(5.10); T_D = s/(s + a) with ``a`` from
    ``exp(-a decay_time) = decay_fraction`` (Eq. 5.12 with b = 0).
    """
    from .. import specs

    def go():
        p = run.params
        tu = specs.upper_tracking_model(p.overshoot, p.settling_time)
        wn_l = specs.natural_frequency_from_settling(0.9, p.lower_settling_time)
        tl = specs.second_order(0.9, wn_l)
        a = math.log(1 / p.decay_fraction) / p.decay_time
        td = specs.disturbance_model(a, 0.0)
        run.specs = specs.QFTSpecs(
            gamma=p.gamma,
            tracking_upper=tu,
            tracking_lower=tl,
            output_disturbance=td,
            freqs=run.freqs,
        )

    run_step(run, "specifications", go, "freqs")


def bounds(run: DesignRun) -> None:
    """QFT bounds at every design frequency (``compute_bounds``); the output-disturbance
    bound only up to ``disturbance_below`` (above it the loop cannot be large, §7.5)."""
    from ..bounds import compute_bounds

    def go():
        bset = compute_bounds(run.templates, run.specs)
        above = run.freqs > run.params.disturbance_below
        return bset.replace("output_disturbance", [None] * len(bset), where=above)

    run.bounds = run_step(run, "bounds", go, "templates", "specs")


def _with_pade(res) -> Any:
    """The fitted rational part times a 4th-order Padé approximation of its delay."""
    import control

    if res.delay > 0:
        return res.tf * control.tf(*control.pade(float(res.delay), 4))
    return res.tf


def nominal_model(run: DesignRun) -> None:
    """Fit the dense nominal (stable poles) with a delay estimate; NMP split; Padé model."""
    from .. import fit, nmp
    from ..templates import templates_from_frfset

    def go():
        nb, na = run.params.fit_orders
        w = run.dense.freqs
        p0 = np.array([t.nominal for t in templates_from_frfset(run.dense, nominal="centroid")])
        res = fit.fit_frequency_response(w, p0, nb, na, delay="estimate", stable=True)
        run.fit = res
        run.nmp = nmp.nmp_decomposition(w, p0, method="fit", fit=res)
        run.plant_model = _with_pade(res)

    run_step(run, "nominal model", go, "dense")


def shape(run: DesignRun) -> None:
    """Automatic loop shaping on the nominal, the margin relaxed to 0 dB if needed."""
    from .. import loopshape

    def go():
        p = run.params
        kw = dict(
            nominal_tf=run.fit if run.fit is not None and not run.fit.ok else run.plant_model,
            gain_range=tuple(p.gain_range),
            maxiter=min(p.shape_maxiter, 20) if p.fast else p.shape_maxiter,
            rng=p.seed,
        )
        if p.corner_range is not None:
            kw["corner_range"] = tuple(p.corner_range)
        structure = [tuple(e) if isinstance(e, list) else e for e in p.controller_structure]
        margins = [p.margin_db] if p.fast else [p.margin_db, p.margin_db / 2, 0.0]
        for margin in dict.fromkeys(margins):
            shaped = loopshape.shape_loop(
                structure, run.templates, run.bounds, margin_db=margin, **kw
            )
            if shaped.ok:
                break
            run.notes.append(f"loop shaping with margin {margin:g} dB: {shaped.message}")
        run.shaped, run.margin_used = shaped, margin

    run_step(run, "loop shaping", go, "bounds", "plant_model")


def prefilter(run: DesignRun) -> None:
    """The prefilter of the shaped loop (``design_prefilter``)."""
    from ..prefilter import design_prefilter

    run.prefilter = run_step(
        run,
        "prefilter",
        lambda: design_prefilter(
            run.shaped.controller,
            run.templates,
            run.specs,
            run.params.prefilter_structure,
            rng=run.params.seed,
        ),
        "shaped",
    )


def check(run: DesignRun) -> None:
    """``check_design`` of G and F on every identified plant (the FRF set).

    Stability and tracking everywhere; the output-disturbance spec (Eq. 7.3) up to
    ``disturbance_below``, as it was designed for (:attr:`DesignRun.disturbance_margin_db`):
    above, ``|S| <= |T_D|`` would ask ``|S| < 1`` through crossover, which no loop meets.
    """
    from ..specs import QFTSpecs
    from ..verify import check_design

    def go():
        F = run.prefilter.prefilter if run.prefilter is not None else None
        sp = run.specs
        G = run.shaped.controller
        base = QFTSpecs(
            gamma=sp.gamma,
            tracking_upper=sp.tracking_upper,
            tracking_lower=sp.tracking_lower,
            freqs=sp.freqs,
        )
        full = check_design(G, run.frfset, sp, F=F, plant_model=run.plant_model).table()
        low = full[(full["region"] != "sweep") & (full["freq"] <= run.params.disturbance_below)]
        run.disturbance_margin_db = low["output_disturbance_margin_db"].to_numpy(float)
        return check_design(G, run.frfset, base, F=F, plant_model=run.plant_model)

    run.check = run_step(run, "check", go, "shaped")


def steps(run: DesignRun) -> None:
    """Linear closed-loop unit steps ``F G P_i/(1 + G P_i)`` on per-record fitted models."""
    from .. import fit
    from ..verify import closed_loop_step_responses

    def go():
        nb, na = run.params.fit_orders
        rows = range(run.dense.response.shape[0])
        if run.params.fast:
            rows = sorted({0, run.dense.response.shape[0] - 1})
        models, bad = [], 0
        for i in rows:
            r = fit.fit_frequency_response(
                run.dense.freqs,
                run.dense.response[i],
                nb,
                na,
                delay="estimate",
                stable=True,
                warn=False,
            )
            models.append(_with_pade(r))
            bad += not r.ok
        t = np.linspace(0, 6 * run.params.settling_time, 600)
        F = run.prefilter.prefilter if run.prefilter is not None else None
        y = closed_loop_step_responses(run.shaped.controller, models, t, F=F)
        if bad:
            run.notes.append(f"{bad} of {len(models)} per-record fits are poor (over 10 % RMS)")
        return {"t": t, "y": np.asarray(y), "records": [run.frfset.names[i] for i in rows]}

    run.steps = run_step(run, "closed-loop steps", go, "shaped", "dense")
