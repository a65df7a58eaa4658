"""The design-from-data chapter's report: checks in one flag, the verdict, the summary JSON,
the thesis numbers (re-exported by :mod:`npqft.chapters.design`)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "FIGURES",
    "steps_ok",
    "step_envelopes",
    "check_ok",
    "template_size_db",
    "verdict",
    "summary",
    "thesis_rows",
]

#: The thesis figures this page redoes on the user's records
#: (rows of :func:`npqft.report.figure_table`).
FIGURES = [
    ("5.11", "QFT structure", "redrawn", "the loop being designed"),
    (
        "7.3",
        "Nichols chart of the NP plant templates",
        "stand-in",
        "the templates of the records (default: the simulated test drives)",
    ),
    (
        "7.21",
        "Controlled system response to input demand",
        "stand-in",
        "linear steps on per-record fitted models, not on a nonlinear model",
    ),
]


def step_envelopes(run: Any) -> Any:
    """The steps against the T_U peak envelope and the T_L step (1 % of the step tolerance),
    :func:`npqft.verify.step_envelope_check`; None without steps or specs."""
    if run.steps is None or run.specs is None or run.specs.tracking_upper is None:
        return None
    from ..specs import step_envelope
    from ..verify import step_envelope_check

    t, y = run.steps["t"], run.steps["y"]
    upper = step_envelope(run.specs.tracking_upper, t)
    return step_envelope_check(y, upper, step_envelope(run.specs.tracking_lower, t), tol=0.01)


def steps_ok(run: Any) -> bool | None:
    """Steps finite, peak within 1 + overshoot, final values within 5 % of 1, and inside the
    T_U peak envelope and above the T_L step within 1 % (:func:`step_envelopes`; None: no
    steps)."""
    if run.steps is None:
        return None
    y = run.steps["y"]
    if not np.all(np.isfinite(y)):
        return False
    env = step_envelopes(run)
    return bool(
        np.max(y) <= 1 + run.params.overshoot + 1e-3
        and np.all(abs(y[:, -1] - 1) <= 0.05)
        and (env is None or env.ok)
    )


def check_ok(run: Any) -> bool:
    """The check passed: stability and tracking, and the disturbance spec where it applies."""
    if run.check is None:
        return False
    dist = run.disturbance_margin_db
    return bool(run.check.ok) and (dist is None or bool(np.all(dist >= 0)))


def _envelope_clause(run: Any) -> str:
    """'' when the steps are inside their envelopes, else ' (<which side, by how much>).'"""
    if steps_ok(run):
        return ""
    env = step_envelopes(run)
    return "." if env is None or env.ok else f" ({env.message.split(';')[0]})."


def template_size_db(run: Any) -> list[float]:
    """Height of each template, dB (max − min of |P_i| over the records)."""
    if run.templates is None:
        return []
    return [float(np.ptp(t.mag_db)) for t in run.templates]


def _tf_json(sys: Any) -> dict | None:
    if sys is None:
        return None
    from ..lti import siso_coefficients

    num, den = siso_coefficients(sys)
    return {"num": [float(x) for x in num], "den": [float(x) for x in den]}


def _worst(run: Any) -> float | None:
    if run.check is None:
        return None
    dist = run.disturbance_margin_db
    extra = [] if dist is None or dist.size == 0 else [float(np.min(dist))]
    return min([float(np.min(run.check.worst_margin_db)), *extra])


def verdict(run: Any) -> str:
    """The verdict in words (Markdown): usable or not, and why, from the run's numbers.

    Examples
    --------
    >>> from npqft.chapters.design import SCHEMA, DesignRun
    >>> run = DesignRun(SCHEMA.check({"data_file": "missing.csv"}))
    >>> run.failures["data"] = "ParameterError: no such file"
    >>> print(verdict(run).splitlines()[0])
    **Verdict: no design.** The recipe stopped at the data step: ParameterError: no such file
    """
    order = [
        "data",
        "identification",
        "specifications",
        "bounds",
        "nominal model",
        "loop shaping",
        "prefilter",
        "check",
        "closed-loop steps",
    ]
    first = next((s for s in order if s in run.failures), None)
    if first in order[:6] and (run.shaped is None):
        lines = [
            f"**Verdict: no design.** The recipe stopped at the {first} step: {run.failures[first]}"
        ]
    else:
        shaped_ok = run.shaped is not None and run.shaped.ok
        passed = check_ok(run)
        stable = None if run.check is None else run.check.nominal_stable
        worst = _worst(run)
        fit_ok = run.fit is not None and run.fit.ok
        if shaped_ok and passed and stable and fit_ok and steps_ok(run) is not False:
            head = "**Verdict: a usable design.**"
        elif shaped_ok and stable:
            head = "**Verdict: a design that misses some specifications.**"
        else:
            head = "**Verdict: not usable as it stands.**"
        parts = [head]
        if run.fit is not None:
            parts.append(
                f"The nominal model fits the data with {100 * run.fit.error.relative_rms:.1f} % "
                f"RMS error ({'good' if fit_ok else 'poor: stability claims rest on it'}), "
                f"delay {run.fit.delay:.3g} {run.time_unit}."
            )
        if run.shaped is not None:
            parts.append(
                f"Loop shaping {'met every bound' if shaped_ok else 'did not meet every bound'}"
                f" with a {run.margin_used:g} dB margin kept ({run.shaped.message})."
            )
        if run.check is not None:
            st = {True: "stable", False: "UNSTABLE", None: "not decided by the data"}[stable]
            parts.append(
                f"check_design on all {run.frfset.response.shape[0]} identified plants: "
                f"{'all specifications met' if passed else 'some specifications missed'} "
                f"(output disturbance checked up to {run.params.disturbance_below:g} "
                f"{run.freq_unit}), worst margin {worst:.2f} dB; nominal closed loop {st}."
            )
            if not run.check.ok:
                parts.append(run.check.message + ".")
            elif getattr(run.check, "undecided", ""):
                parts.append(f"The data do not decide every specification: {run.check.undecided}.")
            if run.check.ok and getattr(run.check, "sweep_nominal_only", False):
                parts.append(
                    "Above the design frequencies |T| <= γ was checked on the fitted nominal "
                    "only, not on every record (the data stop at the design band)."
                )
        if run.steps is not None:
            y = run.steps["y"]
            if np.all(np.isfinite(y)):
                peak = float(np.max(y))
                parts.append(
                    f"Linear closed-loop steps on {y.shape[0]} per-record models peak at "
                    f"{peak:.3f} (allowed {1 + run.params.overshoot:.3f}) and end at "
                    f"{float(np.min(y[:, -1])):.3f}–{float(np.max(y[:, -1])):.3f} after "
                    f"{run.steps['t'][-1]:g} "
                    f"{run.time_unit} (a unit step should end at 1)"
                    + ("." if steps_ok(run) else ": the steps miss the tracking specification")
                    + _envelope_clause(run)
                )
            else:
                parts.append("Linear closed-loop steps on the per-record models diverge.")
        lines = [" ".join(parts)]
    for name, why in run.failures.items():
        if name != first:
            lines.append(f"- step *{name}*: {why}")
    lines += [f"- {n}" for n in run.notes]
    if run.warnings:
        lines.append(
            f"- {len(run.warnings)} warning(s) were raised; they are listed below and "
            "in design_summary.json."
        )
    text = "\n".join(lines)
    if run.data is not None and run.data.normalised:  # the library's messages say rad/s
        text = text.replace(" rad/s", " rad/sample")
    return text


def summary(run: Any) -> dict:
    """``design_summary.json``: records, freqs, template_size_db, controller, prefilter,
    check {ok, nominal_stable, worst_margin_db}, fit {ok, relative_error}, warnings."""
    chk = run.check
    return {
        "data": None if run.data is None else run.data.description,
        "records": [] if run.data is None else run.data.names,
        "freqs": [] if run.freqs is None else [float(w) for w in run.freqs],
        "freq_unit": run.freq_unit,
        "template_size_db": template_size_db(run),
        "controller": None if run.shaped is None else _tf_json(run.shaped.controller),
        "prefilter": None if run.prefilter is None else _tf_json(run.prefilter.prefilter),
        "shaping": None
        if run.shaped is None
        else {
            "ok": bool(run.shaped.ok),
            "margin_db": run.margin_used,
            "message": run.shaped.message,
        },
        "check": None
        if chk is None
        else {
            "ok": check_ok(run),
            "nominal_stable": chk.nominal_stable,
            "worst_margin_db": _worst(run),
        },
        "fit": None
        if run.fit is None
        else {
            "ok": bool(run.fit.ok),
            "relative_error": float(run.fit.error.relative_rms),
            "delay": float(run.fit.delay),
        },
        "failures": dict(run.failures),
        "verdict": verdict(run),
        "warnings": list(run.warnings),
    }


def thesis_rows(run: Any) -> list:
    """Thesis numbers beside ours, on the bundled test drives only (else an empty list).

    The nominal ``|P0|`` at 0.5 and 6.6 rad/s against the thesis' fitted nominal
    (Eq. 7.19), the estimated delay against the driveline's 0.15 s (Table 7.1) and the
    prefilter pole against Eq. (7.28). Our test drives are simulated from our Chapter 4
    model, not the thesis' data, so agreement is expected only roughly.
    """
    from ..lti import freqresp
    from ..report import compare
    from . import thesis

    if run.data is None or run.data.source.name != "testdrive.csv" or run.templates is None:
        return []
    rows = []
    p_th = thesis.tf(thesis.EQ_7_19_P0)
    for w in (0.5, 6.6):
        hit = np.flatnonzero(np.isclose(run.freqs, w))
        if hit.size:
            ours = run.templates[int(hit[0])].nominal_mag_db
            th = float(20 * np.log10(np.abs(freqresp(p_th, [w])[0])))
            rows.append(
                compare(
                    f"nominal |P0| at {w:g} rad/s (Eq. 7.19)",
                    th,
                    ours,
                    "dB",
                    "our simulated stand-in records, centroid nominal"
                    + ("; the test-drive inputs barely excite this frequency" if w > 5 else ""),
                )
            )
    if run.fit is not None:
        rows.append(
            compare(
                "plant delay (Table 7.1 τ_d)",
                thesis.TABLE_7_1["tau_d"].value,
                run.fit.delay,
                "s",
                f"estimated with a {run.params.fit_orders[0]}/"
                f"{run.params.fit_orders[1]} fit: the delay also absorbs the lag of "
                "the modes a low-order fit leaves out",
            )
        )
    if run.prefilter is not None and run.params.prefilter_structure == "pole":
        den = _tf_json(run.prefilter.prefilter)["den"]
        rows.append(
            compare(
                "prefilter pole (Eq. 7.28)",
                thesis.SECTION_7_4["F_pole"].value,
                den[-1] / den[0],
                "rad/s",
                "fitted to our loop and our T_U, T_L (from the time-domain parameters, "
                "not Eq. 7.11-7.12)",
            )
        )
    return rows
