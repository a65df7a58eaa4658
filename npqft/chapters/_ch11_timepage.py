"""Chapter 11, the time-domain section's page: figures, the table and its text, the rows.

Written from the numbers of :func:`npqft.chapters._ch11_time.time_domain_design`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["responses_figure", "search_figure", "joint_figure", "markdown", "comparison_rows"]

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
                           label=f"joint floor {floor:.3g}")  # fmt: skip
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
    ax.axhline(floor, color=nplot.COLORS["stability"], ls="--", label=f"joint floor {floor:.3g}")
    ax.set_yscale("log")
    ax.set_xlabel("nonlinear closed-loop batches (tuning inputs)")
    ax.set_ylabel("worst excursion + penalty [rad/s]")
    ax.legend(fontsize=7)
    return fig


def joint_figure(c: dict, joint: float, braking: float) -> Any:
    """The joint floor's optimal run on its record against the design and full braking."""
    from .. import plot as nplot

    fig, (ax, bx) = nplot.new_figure(2, 1, figsize=(9, 5.2), sharex=True)
    m = c["t"] <= T_DOWN + 10.0
    t = c["t"][m]
    ax.fill_between(t, c["lower"][m], c["upper"][m], color=nplot.COLORS["template"], alpha=0.3,
                    lw=0, label="envelope ($T_L r$, $T_U r$)")  # fmt: skip
    ax.plot(t, c["reference"][m], color="k", lw=0.6, ls=":", label="reference")
    ax.plot(t, c["braking"][m], color="0.5", lw=1.0, ls="--",
            label=f"full braking (old floor, {braking:.3g} above)")  # fmt: skip
    ax.plot(t, c["design"][m], color=nplot.COLORS["loop"], lw=1.2, label="model-following design")
    ax.plot(t, c["optimum"][m], color=nplot.COLORS["stability"], lw=1.2,
            label=f"joint floor's optimum ({joint:.3g} outside)")  # fmt: skip
    lo = min(c["lower"][m].min(), c["optimum"][m].min(), c["design"][m].min())
    ax.set_ylim(lo - 0.5, 1.05 * c["reference"][m].max() + 0.5)
    ax.set_ylabel("$\\omega_w$ [rad/s]")
    ax.set_title(f"after the step down, {c['record']}", fontsize=8, loc="left")
    ax.legend(fontsize=6, loc="upper right")
    bx.plot(t, c["design_demand"][m], color=nplot.COLORS["loop"], lw=1.0,
            label="design: demand $u_{ff}$")  # fmt: skip
    bx.step(t, c["optimum_demand"][m], where="post", color=nplot.COLORS["stability"], lw=0.8,
            alpha=0.6, label="optimum: demand (below $-T_f$ it is full braking)")  # fmt: skip
    bx.plot(t, c["optimum_torque"][m], color="tab:blue", lw=1.0,
            label="optimum: engine torque (after the delay and Eq. 4.12)")  # fmt: skip
    bx.set_ylim(-210.0, 260.0)
    bx.set_ylabel("torque [N m]")
    bx.set_xlabel("time [s]")
    bx.legend(fontsize=6, loc="upper right")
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
    dash = " — |" * 2
    jf = summary["joint_floor"]
    lines.append(f"| *floor: full braking* (one border, `envelope_floor`) |{dash} "
                 f"{summary['full_braking_floor']:.4f} (above) |" + " — |" * 7)  # fmt: skip
    n_j = len(jf["records"])
    lines.append(f"| *floor: joint, both borders* (`joint_floor`, {n_j} inputs) |{dash} "
                 f"{summary['physical_floor']:.4f} ({jf['side']}) |" + " — |" * 7)  # fmt: skip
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
            "shown)."
        )
    )


def _joint_table(summary: dict) -> list[str]:
    """Per record: the design's excursion, the joint floor and each start's excursion."""
    jf = summary["joint_floor"]
    starts = list(jf["starts"])
    lines = [
        "| input | model-following design, after the step down [rad/s] | joint floor [rad/s] | "
        + " | ".join(f"start: {n} [rad/s]" for n in starts)
        + " |",
        "|---|---|---|" + "---|" * len(starts),
    ]
    for r in jf["records"]:
        lines.append(
            f"| {r} | {jf['design_excursion'][r]:.4f} | {jf['per_record'][r]:.4f} | "
            + " | ".join(f"{jf['starts'][n][r]:.4f}" for n in starts)
            + " |"
        )
    return lines


def _floor_text(summary: dict, gen: dict) -> list[str]:
    """The two floors: full braking (one border) and the joint floor (both)."""
    fl, jf, mf = summary["floor"], summary["joint_floor"], summary["designs"][-1]
    at = "meets" if summary["meets_floor"] else "does **not** reach"
    down = max(jf["design_excursion"].values())
    return [
        f"**Full braking** ({summary['n_inputs']} inputs, the earlier floor, "
        "`codesign.envelope_floor`): after the step up the output cannot move during the "
        "0.15 s delay and then rises at most as fast as the peak torque of "
        f"{gen['peak_torque']:.0f} N m allows ({fl['step_up']:.4f} rad/s). After the step down "
        "full braking, cut to $-T_f$ by Eq. 4.12, is "
        f"{summary['full_braking_floor']:.4f} rad/s above the upper border ({fl['worst_record']}, "
        f"{fl['step_down_time_after']:.2f} s after the step down, where the border falls to "
        "zero and below while the driveline coasts down; the bump right after the step is "
        f"{fl['step_down_first']:.4f}), but it takes the wheel speed up to "
        f"{fl['brake_undershoot']:.2f} rad/s *below* the lower border: no run is at both "
        "borders' floor at once, and on this model full braking is not even the slowest "
        "descent (the restriction admits more braking once the clutch is loaded).",
        "",
        "**The joint floor** (`codesign.joint_floor`): over every torque-demand sequence after "
        f"the step down (piecewise constant on {jf['grid']:.2g} s pieces"
        + (", solved first on twice that" if len(jf["grids"]) > 1 else "")
        + ", within [−400, "
        f"{gen['peak_torque']:.0f}] N m, the delay and Eq. 4.12 applied by the nominal model, "
        "from the pre-step steady state), the smallest worst excursion outside "
        "$[T_L r, T_U r]$ on *both* borders at once, by SLSQP on the epigraph problem from "
        "full braking and from the design's own demand. The optimiser knows the whole future "
        "of the reference; a causal controller knows less, so on these inputs none within "
        "the torque limits does better than the true minimum. The number below is the best "
        "local minimum found on the grid, so it may lie above the true minimum (a local "
        "optimum, a finite grid): the starts show the spread, and the best optimum, scaled "
        "to each other input's level, is one more start. It is not a proof that a causal "
        "controller *reaches* it: the optimum knows the driver filter's whole response at "
        "the step, a controller sees it a sample at a time (a generator that identifies "
        "ζ0, ω0 from the first samples of r and replays a precomputed optimum would be "
        "causal; it is not built here):",
        "",
        *_joint_table(summary),
        "",
        f"The joint floor of these inputs is {summary['physical_floor']:.4f} rad/s "
        f"({jf['worst_record']}, {jf['side']} the envelope {jf['time_after']:.2f} s after the "
        f"step down); it is the `physical_floor` of `ch11_summary.json`: "
        f"{summary['physical_floor_is']}. After the step down on these inputs the "
        f"model-following design is at most {down:.4f} rad/s outside "
        f"({down / summary['physical_floor']:.2f} × the joint floor); its worst over the whole "
        f"set, {mf['worst_excursion']:.4f} rad/s ("
        + (
            "after the step down"
            if mf["worst_time"] >= T_DOWN
            else "after the step up, where "
            f"only the full-braking estimate {fl['step_up']:.4f} is computed"
        )
        + f"), is {mf['worst_excursion'] / summary['physical_floor']:.2f} × it, so the design "
        f"{at} the floor (tolerance {jf['meets_tolerance']:.0e} rad/s). The figure below "
        "shows, on the input of the largest joint floor, what the optimum does that the "
        "design does not"
        + (
            f": it does not brake throughout but alternates braking with {jf['positive_pulses']} "
            "positive torque pulses, so the wheel speed swings between the borders, and each "
            "pulse loads the clutch, after which the restriction (Eq. 4.12) admits more braking."
            if jf.get("positive_pulses", 0) >= 2
            else "."
        ),
    ]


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
        *_floor_text(summary, gen),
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
        f"joint floor ({ratio:.2f} ×). {_where(mf, fl)}",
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
            "extension, not in the thesis: the joint floor (both borders) of the design's "
            "worst inputs",
            rel=False,
        )  # fmt: skip
    )
    rows.append(
        report.compare(
            "time-domain design: full-braking floor",
            None,
            summary["full_braking_floor"],
            "rad/s",
            "extension, not in the thesis: full braking after the step down, above T_U",
            rel=False,
        )  # fmt: skip
    )
    return rows
