"""Chapter 11, the time-domain section's page: figures, the table and its text, the rows.

Written from the numbers of :func:`npqft.chapters._ch11_time.time_domain_design`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["responses_figure", "search_figure", "markdown", "comparison_rows"]

T_UP, T_DOWN = 1.0, 21.0


def responses_figure(runs: dict, floor: float | None = None) -> Any:
    """Each design's worst input around the step up and the step down, with its envelope,
    and its distance outside the envelope over the whole record against the floor."""
    from .. import plot as nplot

    fig, axes = nplot.new_figure(len(runs), 3, figsize=(12, 2.3 * len(runs)))
    axes = np.atleast_2d(axes)
    for row, (label, v) in zip(axes, runs.items(), strict=True):
        k = v.violation.worst_record
        late = max(T_DOWN + 7.0, min(float(v.violation.worst_time) + 1.5, v.t[-1]))
        for ax, (a, b) in zip(row[:2], ((T_UP - 0.5, T_UP + 7.0), (T_DOWN - 0.5, late)),
                              strict=True):  # fmt: skip
            m = (v.t >= a) & (v.t <= b)
            ax.fill_between(v.t[m], v.envelope.lower[k, m], v.envelope.upper[k, m],
                            color=nplot.COLORS["template"], alpha=0.25, lw=0,
                            label="envelope ($T_L$, $T_U$)")  # fmt: skip
            ax.plot(v.t[m], v.response[k, m], color=nplot.COLORS["loop"], lw=1.2,
                    label="wheel speed")  # fmt: skip
            ax.plot(v.t[m], v.reference[k, m], color="k", lw=0.6, ls=":", label="reference")
            ax.set_xlim(a, b)
        t_w = float(v.violation.worst_time)
        ax = row[0] if t_w < T_DOWN else row[1]
        ax.axvline(t_w, color=nplot.COLORS["stability"], lw=0.8, ls="--")
        out = np.maximum(v.response[k] - v.envelope.upper[k], v.envelope.lower[k] - v.response[k])
        row[2].plot(v.t, np.maximum(out, 0.0), color=nplot.COLORS["loop"], lw=1.0,
                    label="outside the envelope")  # fmt: skip
        if floor is not None:
            row[2].axhline(floor, color=nplot.COLORS["stability"], ls="--", lw=0.8,
                           label=f"physical floor {floor:.3g}")  # fmt: skip
        row[2].set_ylim(0.0, 1.15 * max(v.worst, floor or 0.0, 1e-6))
        row[2].set_xlim(v.t[0], v.t[-1])
        row[2].axvline(t_w, color=nplot.COLORS["stability"], lw=0.8, ls="--")
        name = v.violation.names[k] if v.violation.names else str(k)
        row[0].set_ylabel("$\\omega_w$ [rad/s]")
        row[0].set_title(label, fontsize=8, loc="left")
        row[1].set_title(f"worst input {name}", fontsize=8, loc="left")
        row[2].set_title(f"outside: worst {v.worst:.3f} rad/s ({v.violation.side[k]}) at "
                         f"{t_w:.2f} s (dashed)", fontsize=8, loc="left")  # fmt: skip
    axes[0, 0].legend(fontsize=6, loc="lower right")
    axes[-1, 0].set_xlabel("time [s] (step up)")
    axes[-1, 1].set_xlabel("time [s] (step down)")
    axes[-1, 2].set_xlabel("time [s] (whole record)")
    axes[0, 2].legend(fontsize=6, loc="center right")
    return fig


def search_figure(cd: Any, floor: float) -> Any:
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


def _tf_text(c: dict | None) -> str:
    import control

    from .. import report

    if c is None:
        return "reference generator"
    return f"`{report.format_tf(control.tf(c['num'], c['den']))}`"


def _table(summary: dict, secs: list) -> list[str]:
    lines = [
        "| design | G(s) | F(s) | worst excursion [rad/s] (side) | inputs outside | "
        "min loop-bound margin [dB] | peak engine torque [N m] | RMS torque rate [N m/s] | "
        "off nominal: worst, runs outside | design cost [s] | run cost [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for e, (design_s, run_s) in zip(summary["designs"], secs, strict=True):
        mc = e.get("monte_carlo") or {}
        off = (f"{mc['worst_excursion']:.3f}, {mc['runs_outside']} of {mc['runs']}" if mc
               else "—")  # fmt: skip
        lines.append(
            f"| {e['design']} | {_tf_text(e['G'])} | {_tf_text(e['F'])} | "
            f"{e['worst_excursion']:.4f} ({e['side']}) | {e['violating_inputs']} of "
            f"{summary['n_inputs']} | {e['min_bound_margin_db']:.2f} | "
            f"{e['peak_engine_torque']:.0f} | {e['rms_torque_rate']:.0f} | {off} | "
            f"{design_s:.1f} | {run_s:.1f} |"
        )
    return lines


def _where(mf: dict, fl: dict) -> str:
    """Where the model-following design misses the floor, and what limits it there."""
    down = mf["worst_time"] >= T_DOWN
    after = mf["worst_time"] - (T_DOWN if down else T_UP)
    head = (f"Where it misses: {mf['worst_record']}, {after:.2f} s after the step "
            f"{'down' if down else 'up'}, {mf['side']} the envelope. ")  # fmt: skip
    if down:
        why = (
            "There the upper border falls to zero and below while the driveline coasts down. "
            "The generator brakes fully only once its model is above its target; braking at "
            "once, as the floor's run does, takes the wheel speed up to "
            f"{fl['brake_undershoot']:.2f} rad/s below the lower border in the first second, "
            "so the speed it must keep early, to stay above the lower border, is what the "
            "upper border sees late."
        )
    else:
        why = (
            "There the generator's wheel speed lags the lower border: its internal loop "
            "follows a target predicted one delay ahead from the last reference increment; a "
            "faster internal loop and a longer extrapolation shrink this excursion in our "
            "trials (not shown) until the loop limit-cycles in the backlash."
        )
    return (
        head
        + why
        + (
            " A bang-bang brake switch we tried on the model limit-cycled in the backlash (not "
            "shown). What is missing is a floor for the joint problem (the smallest worst "
            "excursion on both borders at once, an optimal-control problem on the exact model), "
            "which this page does not compute."
        )
    )


def markdown(summary: dict, timings: dict) -> str:
    """The table of the four designs, the floor and what they show."""
    labels = [e["design"] for e in summary["designs"]]
    secs = [(timings["design"].get(lb, 0.0), timings["verification"].get(lb, 0.0))
            for lb in labels]  # fmt: skip
    fl, mf = summary["floor"], summary["designs"][-1]
    gen = summary["generator"]
    ratio = mf["worst_excursion"] / summary["physical_floor"]
    verdict = "meets" if summary["meets_floor"] else "does **not** reach"
    lines = _table(summary, secs) + [
        "",
        f"*Design cost*: seconds to compute G and F (the thesis prints its design: 0; the "
        f"model-following design reuses the frequency-domain G, its generator gain is one "
        f"LQR); *run cost*: seconds of the nonlinear runs of all {summary['n_inputs']} inputs "
        f"(the model-following row includes its generator, "
        f"{timings.get('generator_cpu_seconds', 0.0):.1f} s CPU). "
        "Seconds are in `ch11_timings.json`. Peak engine torque and RMS torque rate are "
        "those of the engine torque after the restriction (Eq. 4.12), worst over the inputs. "
        f"*Off nominal*: {summary['monte_carlo']['parameter_sets']} plant parameter sets "
        "(stiffness, backlash, vehicle inertia ±20 %, delay 0.10–0.20 s, "
        f"`verify.driveline_parameter_sets`) × {summary['monte_carlo']['inputs']} of the "
        "inputs, `verify.monte_carlo`; the generator's model stays the nominal plant.",
        "",
        f"**The physical floor** ({summary['n_inputs']} inputs, engine torque at most "
        f"{gen['peak_torque']:.0f} N m): {summary['physical_floor']:.4f} rad/s, set by "
        f"{fl['worst_record']} {fl['step_down_time_after']:.2f} s after the step down. "
        "After the step up the output cannot move during the 0.15 s delay and then rises at "
        f"most as fast as the peak torque allows ({fl['step_up']:.4f} rad/s). After the step "
        "down the fastest descent is full braking, cut to $-T_f$ by Eq. 4.12; the bump "
        f"right after the step is {fl['step_down_first']:.4f} rad/s (the floor's earlier "
        "reading counted only that), but later the upper border falls to zero and below (the "
        "driver's pedal filter and $T_L$ undershoot) while the driveline coasts down at the "
        f"rate braking allows: the braking run itself is {fl['step_down']:.4f} rad/s above "
        "the border there. Beyond the delay the floor is an estimate, not a bound: on this "
        "model a demand that alternates braking and positive pulses brakes harder than full "
        "braking (the restriction admits more braking once the clutch is loaded).",
        "",
        f"**The model-following design** keeps the frequency-domain G (same loop, same QFT "
        f"bounds: margin {mf['min_bound_margin_db']:.2f} dB) and replaces F by the nominal "
        "nonlinear driveline run inside the controller, its own LQR acting on the model's "
        "undelayed states and following the blend "
        f"$s_\\theta = {1 - gen['blend']:.2g}\\,s_L + {gen['blend']:.2g}\\,s_U$ of the tracking "
        "models one delay ahead; the plant loop is $u = u_{ff} + G(y_m - y)$ "
        f"(`npqft.codesign.model_following`). Its worst excursion is "
        f"{mf['worst_excursion']:.4f} rad/s against {summary['designs'][2]['worst_excursion']:.3f}"
        f" for the best linear G, F ({summary['designs'][0]['worst_excursion']:.3f} thesis, "
        f"{summary['designs'][1]['worst_excursion']:.3f} frequency-domain), so it {verdict} the "
        f"floor ({ratio:.2f} × the floor). {_where(mf, fl)}",
        "",
        "*Off nominal* the generator's model is no longer the plant (its 0.15 s delay "
        "against 0.10–0.20 s, stiffness, backlash and inertia against ±20 %) and G corrects "
        "only as fast as the QFT loop allows: "
        f"worst {mf['monte_carlo']['worst_excursion']:.3f} rad/s over "
        f"{mf['monte_carlo']['runs']} runs, against "
        f"{min(e['monte_carlo']['worst_excursion'] for e in summary['designs'][:-1]):.3f} "
        "for the best linear design. Its price is control effort: the generator brakes and "
        f"drives at the torque limits, an RMS torque rate of {mf['rms_torque_rate']:.0f} "
        f"N m/s against {summary['designs'][2]['rms_torque_rate']:.0f} for the joint linear "
        "design.",
    ]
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
