"""Chapter 7: the printed text, comparison rows and summary (see :mod:`.ch07`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from . import thesis


def tf_str(sys: Any, digits: int = 4) -> str:
    """Compact one-line form of a SISO transfer function.

    Examples
    --------
    >>> import control
    >>> tf_str(control.tf([1.0], [0.2, 1.0]))
    '(1) / (0.2 s + 1)'
    """

    def poly(c):
        c = np.atleast_1d(np.squeeze(c))
        n = c.size - 1
        terms = [
            f"{v:.{digits}g}" + (f" s^{n - i}" if n - i > 1 else " s" if n - i == 1 else "")
            for i, v in enumerate(c)
            if v != 0
        ]
        return " + ".join(terms).replace("+ -", "- ") or "0"

    return f"({poly(sys.num[0][0])}) / ({poly(sys.den[0][0])})"


def _row(track_table, label, kind, window):
    t = track_table
    return t[(t.design == label) & (t.demands == kind) & (t.window == window)].iloc[0]


def _diag(diag_table, label, rec_kind, window, case):
    d = diag_table
    r = d[(d.design == label) & (d.window == window) & (d.case == case)]
    is_step = r.record.str.startswith("step to")
    r = r[is_step] if rec_kind == "step" else r[~is_step]
    return float(r["excursion [rad/s]"].iloc[0]) if len(r) else float("nan")


def _worst(track_table, label, kind):
    t = track_table
    r = t[(t.design == label) & (t.demands == kind) & (t.window == "whole run")]
    return float(r["worst excursion [rad/s]"].iloc[0]) if len(r) else float("nan")


def _excursion_lines(track_table, designs, titles):
    lines = []
    for label in designs:
        parts = []
        for kind, what in (("driver", "driver demands"), ("step", "plain steps")):
            for window in ("step up", "step down"):
                r = _row(track_table, label, kind, window)
                parts.append(
                    f"{what}, {window}: {r['worst excursion [rad/s]']:.3f} rad/s {r['side']} the "
                    f"envelope {r['after the step [s]']:.2f} s after the {window.split()[1]} "
                    f"({r['worst record']}, {r['violating records']}/{r['records']} records "
                    "outside)"
                )
        lines.append(f"- **{titles[label]}** — " + "; ".join(parts) + ".")
    return lines


def _diagnosis_lines(diag_table, diag_designs, titles):
    lines = []
    for label in diag_designs:
        for rec_kind, what in (("driver", "worst driver demand"), ("step", "worst plain step")):
            for window in ("step up", "step down"):

                def g(case, label=label, rec_kind=rec_kind, window=window):
                    return _diag(diag_table, label, rec_kind, window, case)

                b = g("as verified")
                if not np.isfinite(b) or b <= 0:
                    continue
                fl = min(g("physical floor"), b)
                lines.append(
                    f"- *{titles[label]}, {what}, {window}* ({b:.3f} rad/s): without the torque "
                    f"restriction {g('no torque restriction'):.3f}, without the delay "
                    f"{g('no delay (τ_d = 0)'):.3f}, without the backlash gap "
                    f"{g('no backlash gap (α_bl = 0)'):.3f}, without all three "
                    f"{g('none of the three'):.3f} rad/s (the linear loop alone). F slower / "
                    f"faster / F = 1 give {g('F two times slower'):.3f} / "
                    f"{g('F two times faster'):.3f} / {g('F = 1'):.3f} rad/s. Physical floor "
                    "(what no controller, linear or not, can avoid on this plant): "
                    f"{fl:.3f} rad/s = {100 * fl / b:.0f} % of the excursion; the other "
                    f"{100 * (1 - fl / b):.0f} % is not forced by the plant: design."
                )
    return lines


def _restriction_text(diag_table, diag_resp, diag_designs, titles, k_down, dt):
    restr_text, share_text = [], []
    combos = [(rk, wd) for rk in ("driver", "step") for wd in ("step up", "step down")]
    for lb in diag_designs:
        dif = np.abs(diag_resp[lb, "as verified"] - diag_resp[lb, "no torque restriction"]) > 1e-3
        t_first = [(np.argmax(r) - k_down) * dt for r in dif if r.any()]
        changed = max(
            abs(
                _diag(diag_table, lb, rk, wd, "as verified")
                - _diag(diag_table, lb, rk, wd, "no torque restriction")
            )
            for rk, wd in combos
        )
        restr_text.append(
            f"{titles[lb]}: changes the worst excursions by up to {changed:.3f} rad/s"
            + (
                f", first acts {min(t_first):.2f} s after the step down"
                if t_first
                else ", never acts"
            )
        )
        pct = [
            100 * min(_diag(diag_table, lb, rk, wd, "physical floor"), v) / v
            for rk, wd in combos
            if (v := _diag(diag_table, lb, rk, wd, "as verified")) > 0
        ]
        share_text.append(f"{titles[lb]} {min(pct):.0f}–{max(pct):.0f} %")
    return restr_text, share_text


def findings(
    track_table: Any,
    diag_table: Any,
    diag_resp: Mapping[tuple[str, str], np.ndarray],
    *,
    designs: Sequence[str],
    titles: Mapping[str, str],
    diag_designs: Sequence[str],
    prefilter_design: str,
    time_prefilter_structure: str,
    t_step_down: float,
    k_down: int,
    dt: float,
    d_sizes: Sequence[float],
    d_torques: Sequence[float],
    decay_fraction: float,
    decay_time: float,
    d_worst: Mapping[str, float],
    worst: Any = None,
) -> str:
    """The findings of §7.9 as Markdown: excursions, their diagnosis, disturbance rejection.

    Parameters
    ----------
    track_table : DataFrame from :func:`tracking_table`
    diag_table : DataFrame of the diagnosis (columns design, record, window, case,
        ``excursion [rad/s]``); records named ``"step to ..."`` are plain steps.
    diag_resp : mapping (design, case) -> responses, records x samples
    designs, titles, diag_designs : the designs (labels "ours", "ours, <other> F",
        "thesis"), their titles, and those diagnosed.
    worst : callable, optional
        ``worst(label, kind)``, the worst excursion of a run (default: the whole-run row of
        ``track_table``).

    Returns
    -------
    str
        Markdown text.
    """
    other = "time" if prefilter_design == "frequency" else "frequency"
    lbl_freq = "ours" if prefilter_design == "frequency" else f"ours, {other} F"
    lbl_time = "ours" if prefilter_design == "time" else f"ours, {other} F"
    text = [
        "**Tracking in the time domain.** Every design meets its frequency-domain tracking "
        "bounds on the templates, yet the nonlinear closed loop leaves the envelope. Worst "
        "excursions, side and time:",
        "",
        *_excursion_lines(track_table, designs, titles),
        *_diagnosis_lines(diag_table, diag_designs, titles),
    ]
    restr_text, share_text = _restriction_text(
        diag_table, diag_resp, diag_designs, titles, k_down, dt
    )

    def w(label, kind):
        return worst(label, kind) if worst is not None else _worst(track_table, label, kind)

    if "ours" not in designs:  # our G was not simulated (its nominal loop is unstable)
        return "\n".join(
            text
            + [
                "",
                "**Our design was not simulated**: its nominal closed loop is unstable; only the "
                f"thesis' G, F were run (worst disturbance excursion "
                f"{d_worst['thesis']:.4f} rad/s).",
            ]
        )
    left = "; ".join(
        f"for the {what} what is left peaks {r['side']} the envelope "
        f"{r['after the step [s]']:.2f} s after the step "
        f"{'down' if r['at [s]'] >= t_step_down else 'up'}"
        for what, r in (
            ("driver demands", _row(track_table, lbl_time, "driver", "whole run")),
            ("plain steps", _row(track_table, lbl_time, "step", "whole run")),
        )
    )
    inside = (
        f" — the tuned {time_prefilter_structure} F does not bring every response inside."
        if max(w(lbl_time, "driver"), w(lbl_time, "step")) > 0
        else " — every response is inside."
    )
    text += [
        "",
        "**What the numbers show.** The negative torque restriction (Eq. 4.12) — "
        + "; ".join(restr_text)
        + ". Physical share (floor / excursion) of the four worst excursions per design: "
        + "; ".join(share_text)
        + ". The delay and backlash rows show how much the excursion of a given G, F depends on "
        "them (removing one can also make it worse for a G, F that compensates it), yet the "
        "floor shows that the plant itself forces only that share; the rest is design: the QFT "
        "tracking bounds constrain only $|T(j\\omega)|$ at the design frequencies, not its "
        "phase, so a loop and prefilter inside every bound can still lag the $T_L$ step "
        "response (and the faster F and F = 1 rows show the prefilter alone moves it). The "
        "time-domain tuning of $F$ (extension) takes the worst driver-demand excursion of our "
        f"G from {w(lbl_freq, 'driver'):.3f} (frequency-domain F) to "
        f"{w(lbl_time, 'driver'):.3f} rad/s and that of the plain steps from "
        f"{w(lbl_freq, 'step'):.3f} to {w(lbl_time, 'step'):.3f} rad/s; " + left + inside,
        "",
        "**Disturbance rejection in the time domain.** Output-disturbance steps of "
        f"±{', ±'.join(f'{s:g}' for s in d_sizes)} rad/s at "
        f"{', '.join(f'{t:g}' for t in d_torques)} N m: worst excursion outside the "
        f"{decay_fraction:g}-in-{decay_time:g}-s envelope "
        f"{d_worst.get('ours', float('nan')):.4f} rad/s (our G), "
        f"{d_worst['thesis']:.4f} rad/s (thesis G).",
    ]
    return "\n".join(text)


def _den_order(sys: Any) -> int:
    return len(np.atleast_1d(np.squeeze(sys.den[0][0]))) - 1


def final_rows(
    *, n_records: int, N: int, G: Any, F_freq: Any, prefilter_structure: str,
    prefilter_design: str, worst_ours: float, worst_thesis: float,
) -> list[dict]:  # fmt: skip
    """The closing comparison rows of Chapter 7 (sizes, G, F, worst tracking excursions)."""
    from .. import report

    s = thesis.SECTION_7_4
    c = report.compare
    return [
        c("driver inputs (records)", s["records"].value, n_records, "",
          "21 levels × 5 ζ0 × 5 ω0 (fast mode: fewer)"),
        c("DFT length N", s["dft_length"].value, N, "", "§7.4"),
        c("G(s) order (denominator)", s["G_order"].value, _den_order(G), "",
          "Eq. 7.21 vs our structure"),
        c("G unstable pole (a4 = -0.01156)", s["G_unstable_pole"].value,
          float(np.max(np.real(G.poles()))), "rad/s",
          "thesis G has a pole at +0.000575; ours an integrator"),
        c("F(s) pole (frequency-domain F)", s["F_pole"].value,
          float(-np.max(np.real(F_freq.poles()))), "rad/s",
          f"Eq. 7.28; ours fitted centrally in our F_L..F_U ({prefilter_structure})"),
        c("worst tracking excursion, driver demands", s["tracking_excursion"].value, worst_ours,
          "rad/s",
          f"thesis: 'always within the desired boundaries'; ours with the {prefilter_design}-"
          "domain F"),
        c("worst tracking excursion, thesis G, F on our model", s["tracking_excursion"].value,
          worst_thesis, "rad/s", "Eq. 7.21, 7.28 on our plant and envelopes"),
    ]  # fmt: skip


def _tf_dict(sys: Any) -> dict[str, list[float]]:
    return {
        "num": np.atleast_1d(np.squeeze(sys.num[0][0])).tolist(),
        "den": np.atleast_1d(np.squeeze(sys.den[0][0])).tolist(),
    }


def _finite_or_none(r: Mapping[str, Any]) -> dict[str, Any]:
    return {k: (None if isinstance(v, float) and not np.isfinite(v) else v) for k, v in r.items()}


def _ok(result: Any) -> bool | None:
    """``result.ok`` (or the old ``success`` of a stand-in without ``ok``; None if neither)."""
    if hasattr(result, "ok"):
        return bool(result.ok)
    return bool(result.success) if hasattr(result, "success") else None


def summary(
    *, n_records: int, W: Any, ours_margin: Any, design_check: Any, thesis_check: Any,
    thesis_margin: Any, worst: Any, d_worst: Mapping[str, float], prefilter_design: str,
    F_freq: Any, F_time: Any, tuning: Any, diag_table: Any, runs: Mapping, shaped: Any,
    G: Any, F: Any, thesis_G: Any, thesis_F: Any, timings: Mapping[str, float] | None = None,
    nmp_route: Mapping[str, Any] | None = None,
) -> dict[str, Any]:  # fmt: skip
    """The content of ``ch07_summary.json`` (keys as listed in DESIGN.md, Chapters).

    ``worst(label, kind)`` is the worst tracking excursion of a design (NaN if not run);
    ``nmp_route`` the comparison of the MP-route design with the direct one
    (:func:`npqft.chapters.ch07.nmp_equivalence`, tolerances, verdict). Nothing here depends
    on the wall clock, so a re-run with the same parameters gives the same summary: the
    time of a run's worst excursion is ``worst_at_s`` (``time_s`` is a wall-clock key for
    :func:`npqft.report.write_summary`), and the timings go to
    ``write_summary(..., timings=)`` (``timings=`` here is deprecated and ignored).
    """
    if timings is not None:
        import warnings

        warnings.warn(
            "summary(timings=...) is deprecated and ignored: pass the timings to "
            "npqft.report.write_summary(..., timings=)",
            DeprecationWarning,
            stacklevel=2,
        )
    other = "time" if prefilter_design == "frequency" else "frequency"
    W = np.asarray(W, float)
    exact = design_check.worst_margin_db[design_check.is_design]
    return {
        "records": int(n_records),
        "bound_margin_db": {f"{w:g}": float(m) for w, m in zip(W, ours_margin, strict=True)},
        "bound_margin_exact_disturbance_db": {
            f"{w:g}": float(m) for w, m in zip(W, exact, strict=True)
        },
        "envelope_violation": {
            "tracking": max(worst("ours", "driver"), worst("ours", "step")),
            "disturbance": d_worst.get("ours", float("nan")),
        },
        "envelope_violation_design": (
            f"our G with the {prefilter_design}-domain F (parameter prefilter_design)"
        ),
        "prefilter_design": prefilter_design,
        "envelope_violation_other_prefilter": {
            "prefilter_design": other,
            "tracking": max(worst(f"ours, {other} F", "driver"), worst(f"ours, {other} F", "step")),
            "disturbance": d_worst.get("ours", float("nan")),
        },
        "F_frequency": _tf_dict(F_freq),
        "F_time": {**_tf_dict(F_time), "tuning": tuning.summary()},
        "tracking_diagnostics": [_finite_or_none(r) for r in diag_table.to_dict("records")],
        "envelope_violation_detail": {
            f"{k[0]}_{k[1]}".replace(", ", "_").replace(" ", "_"): _no_clock_keys(v.summary())
            for k, v in runs.items()
        },
        "thesis_envelope_violation": {
            "tracking": max(worst("thesis", "driver"), worst("thesis", "step")),
            "disturbance": d_worst["thesis"],
        },
        "loop_shaping_ok": _ok(shaped),
        "loop_shaping_message": getattr(shaped, "message", ""),
        "design_check_ok": _ok(design_check),
        "design_check_message": getattr(design_check, "message", ""),
        "nmp_route": dict(nmp_route or {}),
        "thesis_bound_margin_db": {
            f"{w:g}": float(m) for w, m in zip(W, thesis_margin, strict=True)
        },
        "nominal_closed_loop_stable": {
            "ours": bool(design_check.nominal_stable),
            "thesis": bool(thesis_check.nominal_stable),
        },
        "G": _tf_dict(G),
        "F": _tf_dict(F),
        "thesis_G_F": {"G": _tf_dict(thesis_G), "F": _tf_dict(thesis_F)},
    }


def _no_clock_keys(d: Mapping[str, Any]) -> dict[str, Any]:
    """``time_s`` (a time in the run, not a wall-clock time) renamed ``worst_at_s``."""
    return {("worst_at_s" if k == "time_s" else k): v for k, v in d.items()}


# the §7.5 rows, Table 7.2 and the §7.7-7.8 tables live in _ch07_tables (module size); the
# names stay importable from here, where npqft.chapters.ch07 imports them
from ._ch07_tables import margins_table, spec_rows, table72, tuning_report  # noqa: E402,F401
