"""Chapter 7: the figures of the page (Fig. 7.2-7.22), drawn from computed values.

Each function takes what the notebook computed and returns the matplotlib figure; the
notebook saves and shows it (``report.save_figure``). No design is computed here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = [
    "fig7_2",
    "fig7_3",
    "fig7_4",
    "fig7_5",
    "fig7_6",
    "fig7_7",
    "fig7_8",
    "fig7_9",
    "fig_nmp_route",
    "fig7_11",
    "shaping_panels",
    "fig7_20",
    "fig7_21",
    "fig7_22",
    "PLANT_MAG",
    "PLANT_PHASE",
]

#: Axis labels of the plant P: wheel speed per engine torque (thesis: [rad/s/Nm]).
PLANT_MAG = "|P| [dB re 1 (rad/s)/(N m)]"
PLANT_PHASE = "∠P [deg]"


def _plot():
    import npqft.plot as nplot

    return nplot


def fig7_2(demands, open_loop, show):
    """Fig. 7.2: the driver inputs (engine torque demands) and the wheel speeds."""
    nplot = _plot()
    fig, axes = nplot.new_figure(2, 1, sharex=True)
    axes[0].plot(demands.t, demands.torque[show].T, color=nplot.COLORS["template"], lw=0.6)
    axes[0].set_ylabel("engine torque demand [N m]")
    axes[1].plot(open_loop.t, open_loop.wheel_speed[show].T, color=nplot.COLORS["nominal"], lw=0.6)
    axes[1].set_ylabel("wheel speed [rad/s]")
    axes[1].set_xlabel("time [s]")
    n = demands.n_records
    axes[0].set_title(
        f"{n} driver inputs (every {max(1, n // len(show))}th drawn) "
        "and the nonlinear driveline's wheel speed"
    )
    return fig


def fig7_3(tpls):
    """Fig. 7.3: the templates on the Nichols chart, in the plant's units."""
    nplot = _plot()
    fig, ax = nplot.new_figure()
    nplot.nichols_chart(ax, phase_range=(-270, 0), mag_range=(-40, -15), labels=False)
    nplot.plot_templates(tpls, ax)
    ax.set_xlim(-220, 0)
    ax.set_ylim(-36, -20)
    ax.set_xlabel(PLANT_PHASE + " (wheel speed per engine torque)")
    ax.set_ylabel(PLANT_MAG)
    ax.set_title("LTIE templates of P (points, convex hull, centroid nominal)")
    return fig


def fig7_4(TU, TL, TD, dt, tu_fit):
    """Fig. 7.4: the step responses of T_U, T_L and T_D."""
    from .. import specs

    nplot = _plot()
    t = np.arange(0, 10, dt)
    fig, ax = nplot.new_figure()
    ax.plot(t, specs.step_envelope(TU, t), color=nplot.COLORS["upper"], label="$T_U$ step response")
    ax.plot(t, specs.step_envelope(TL, t), color=nplot.COLORS["lower"], label="$T_L$ step response")
    ax.plot(t, specs.step_envelope(TD, t), color=nplot.COLORS["output_disturbance"], ls="--",
            label="$T_D$ step response")  # fmt: skip
    ax.axhline(1.0, color="k", lw=0.5)
    ax.plot(tu_fit.peak_time, 1 + tu_fit.overshoot, "v", color=nplot.COLORS["upper"])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("unit-step response")
    ax.legend()
    return fig


def fig7_5(TU, TL, TD, W, w_plot, w_b, w_h):
    """Fig. 7.5: |T_U|, |T_L| and |T_D| with the bandwidths ω_b and ω_h."""
    from .. import specs

    nplot = _plot()
    fig, ax = nplot.plot_magnitude_band(
        w_plot, specs.magnitude_db(TU, w_plot), specs.magnitude_db(TL, w_plot),
        upper_label="$|T_U|$", lower_label="$|T_L|$",
        curves={"$|T_D|$": (w_plot, specs.magnitude_db(TD, w_plot))},
        markers={"design frequencies": (W, specs.magnitude_db(TU, W))},
    )  # fmt: skip
    for w in (w_b, w_h):
        ax.axvline(w, color="k", lw=0.5, ls=":")
    ax.set_ylim(-60, 10)
    return fig


def fig7_6(tpls):
    """Fig. 7.6: the templates and the nominal in the complex plane."""
    nplot = _plot()
    fig, ax = nplot.new_figure()
    nplot.plot_nyquist_templates(tpls, ax)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Re P [(rad/s)/(N m)]")
    ax.set_ylabel("Im P [(rad/s)/(N m)]")
    ax.set_title("templates and their centres of gravity (the nominal $P_0$)")
    ax.legend()
    return fig


def fig7_7(dense, split_fit, split_bode, W, ap_fit, tau):
    """Fig. 7.7: nominal, MP and all-pass phase, with the delay's phase for reference."""
    nplot = _plot()
    fig, ax = nplot.new_figure()
    for phase, color, ls, label in (
        (split_fit.allpass_phase + split_fit.mp_phase, "loop", "-", "NMP nominal phase ∠P_o"),
        (split_fit.mp_phase, "nominal", "-", "MP phase (Hilbert, fit route)"),
        (split_fit.allpass_phase, "stability", "-", "all-pass phase ∠A (fit route)"),
        (split_bode.allpass_phase, "stability", "--", "all-pass phase ∠A (Bode, non-uniform)"),
    ):
        ax.semilogx(dense, np.degrees(phase), color=nplot.COLORS[color], ls=ls, label=label)
    ax.semilogx(dense, -np.degrees(tau * dense), color="0.4", ls=":",
                label=f"the {tau:g} s delay alone, −ωτ")  # fmt: skip
    ax.semilogx(W, np.degrees(ap_fit), "o", color=nplot.COLORS["stability"], ms=4)
    ax.axvspan(W[-1], dense[-1], color="0.9", zorder=0, label="above the design band")
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("phase [deg]")
    ax.legend(fontsize="small", loc="lower left")
    return fig


def fig7_8(P0_dense, nominal_fit, thesis_P0_resp, fit_order):
    """Fig. 7.8: the dense nominal, our fit and the thesis' Eq. 7.19 in the complex plane."""
    nplot = _plot()
    fig, ax = nplot.new_figure()
    ax.plot(P0_dense.real, P0_dense.imag, ".", ms=3, color=nplot.COLORS["template"],
            label="nominal (dense grid)")  # fmt: skip
    ax.plot(nominal_fit.fitted.real, nominal_fit.fitted.imag, color=nplot.COLORS["nominal"],
            label=f"fitted {fit_order}/{fit_order} model")  # fmt: skip
    th = thesis_P0_resp
    ax.plot(th.real, th.imag, color=nplot.COLORS["thesis"], ls="--", label="thesis Eq. 7.19")
    ax.set_xlabel("Re P [(rad/s)/(N m)]")
    ax.set_ylabel("Im P [(rad/s)/(N m)]")
    ax.legend()
    return fig


def fig7_9(dense, err, power_db, top, causes=None):
    """Fig. 7.9: the fit error, with the poorly excited band shaded and the error without
    the backlash gap (from :func:`npqft.chapters._ch07_explain.allpass_causes`)."""
    nplot = _plot()
    fig, ax = nplot.new_figure()
    ax.semilogx(dense, 100 * np.asarray(err), color=nplot.COLORS["nominal"],
                label="our nominal, as simulated")  # fmt: skip
    if causes is not None:
        s = causes.splits["no backlash gap (α_bl = 0)"]
        e = np.abs(s["fit"].fitted - s["P0_dense"]) / np.abs(s["P0_dense"])
        ax.semilogx(dense, 100 * e, color=nplot.COLORS["stability"], lw=1.0,
                    label="the same fit without the backlash gap (α_bl = 0)")  # fmt: skip
    poor = np.asarray(power_db) < -30
    ax.fill_between(dense, 0, 1, where=poor, transform=ax.get_xaxis_transform(), color="0.9",
                    zorder=0, label="input power < −30 dB of its peak")  # fmt: skip
    ax.axvline(top, color="k", lw=0.6, ls=":")
    ax.text(top, 0.98, " top design frequency", transform=ax.get_xaxis_transform(),
            fontsize="x-small", va="top")  # fmt: skip
    ax.set_xlabel("frequency [rad/s]")
    ax.set_ylabel("relative fitting error [%]")
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(0.0, -0.14), ncol=2)
    return fig


def fig_nmp_route(G, direct_G, tpls, tpls_mo, ap_fit, W):
    """The MP route against the direct design on the Nichols chart (§7.6-7.7)."""
    from .. import loopshape

    nplot = _plot()
    fig, ax = nplot.new_figure()
    nplot.nichols_chart(ax, mag_range=(-30, 50), labels=False)
    L_mo = loopshape.nominal_loop(G, tpls_mo)
    for L, lab, mk, col in (
        (L_mo, "$L_{mo} = G P_{mo}$ (MP route)", "o", "nominal"),
        (np.exp(1j * ap_fit) * L_mo, "$A L_{mo}$", "s", "loop"),
        (loopshape.nominal_loop(direct_G, tpls), "$G_{direct} P_o$", "x", "thesis"),
    ):
        ph = np.degrees(np.unwrap(np.angle(L)))
        ax.plot(ph - 360 * (ph[0] > 0), 20 * np.log10(np.abs(L)), mk + "-",
                color=nplot.COLORS[col], label=lab, ms=6, mfc="none")  # fmt: skip
    ax.set(xlim=(-360, 0))
    ax.legend(fontsize="small")
    ax.set_title(f"MP route vs direct design at {W[0]:g}–{W[-1]:g} rad/s (design frequencies)")
    return fig


def _loop_curves(controllers, dense, P0_dense, w_loop):
    """G P0 on ``w_loop`` inside the dense grid (P0 interpolated in log-magnitude and phase)."""
    from ..lti import freqresp

    mag = np.interp(np.log(w_loop), np.log(dense), np.log(np.abs(P0_dense)))
    ph = np.interp(np.log(w_loop), np.log(dense), np.unwrap(np.angle(P0_dense)))
    inside = (w_loop >= dense[0]) & (w_loop <= dense[-1])
    p0 = np.exp(mag[inside] + 1j * ph[inside])
    return w_loop[inside], [np.asarray(freqresp(G, w_loop[inside])) * p0 for G in controllers]


def fig7_11(shaped_bounds, floors, exact_d, G, thesis_G, dense, P0_dense, W):
    """Fig. 7.11: both loops on the Nichols chart with the bounds they were shaped against.

    The phase axis extends past -360° as far as the loops go (the bounds repeat every
    360°); bound labels name only the lowest and highest frequency of each kind, and the
    two loops' frequency labels sit on opposite sides of their markers.
    """
    nplot = _plot()
    w, (L, L_th) = _loop_curves([G, thesis_G], dense, P0_dense, np.geomspace(0.05, 30, 600))
    lowest = min(np.degrees(np.unwrap(np.angle(x))).min() - 360 * (np.angle(x[0]) > 0)
                 for x in (L, L_th))  # fmt: skip
    left = min(-360.0, 90.0 * np.floor(lowest / 90.0))
    window = (left, 0.0)
    fig, ax = nplot.new_figure(figsize=(8.0, 5.2))
    nplot.nichols_chart(ax, phase_range=window, mag_range=(-30, 50), labels=False)
    nplot.plot_bounds(shaped_bounds, ax, legend=True, labels="ends", phase_range=window)
    for fl, exact in zip(floors, exact_d, strict=True):
        if not exact:
            ax.hlines(fl.level, *window, color=nplot.COLORS["output_disturbance"], lw=0.8, ls=":")
    if not np.all(exact_d):
        ax.plot([], [], color=nplot.COLORS["output_disturbance"], ls=":",
                label="$L_D$ floors (thesis reading)")  # fmt: skip
    nplot.plot_loop(w, L, ax, design_freqs=W, label="$L_0 = G P_0$ (ours)",
                    label_offset=(4, -10))  # fmt: skip
    nplot.plot_loop(w, L_th, ax, design_freqs=W, label="thesis G (Eq. 7.21) on our $P_0$",
                    color=nplot.COLORS["thesis"], label_offset=(-12, 5))  # fmt: skip
    ax.set_xlim(*window)
    ax.set_ylim(-30, 50)
    ax.legend(fontsize="x-small", loc="upper left")
    return fig


def shaping_panels(shaped_bounds, tpls, L_ours, L_thesis, ours_bm, thesis_bm, floors, exact_d):
    """Fig. 7.12-7.19: one shaping panel per design frequency (zoomed inset on small
    templates). Returns a list of figures."""
    nplot = _plot()
    figs = []
    for i, t in enumerate(tpls):
        fig, ax = nplot.new_figure()
        nplot.plot_shaping_panel(
            shaped_bounds[i], t,
            [(L_ours[i], f"ours, margin {ours_bm[i]:.2f} dB", nplot.COLORS["loop"], "o"),
             (L_thesis[i], f"thesis G, margin {thesis_bm[i]:.2f} dB", nplot.COLORS["thesis"],
              "s")],
            ax, floor_db=None if exact_d[i] else floors[i].level, mag_range=(-30, 40),
            title=f"Fig. 7.{12 + i}: shaping the template of ω = {t.freq:g} rad/s "
            f"({np.ptp(t.mag_db):.2f} dB × {np.ptp(t.phase_deg):.1f}° tall × wide)",
        )  # fmt: skip
        figs.append(fig)
    return figs


def fig7_20(W, w_plot, pf_bounds, pf_bounds_thesis, F_freq, F_time, thesis_F):
    """Fig. 7.20: the prefilter band F_L..F_U and |F| of the three prefilters."""
    from ..lti import freqresp

    nplot = _plot()

    def db(F, w):
        return 20 * np.log10(np.abs(freqresp(F, w)))

    fig, ax = nplot.plot_magnitude_band(
        W, pf_bounds.upper_db, pf_bounds.lower_db, upper_label="$F_U$", lower_label="$F_L$",
        curves={"|F| (ours, frequency domain)": (w_plot, db(F_freq, w_plot)),
                "|F| (time-domain tuned, extension)": (w_plot, db(F_time, w_plot))},
        markers={"$F_U$ for the thesis G": (W, pf_bounds_thesis.upper_db),
                 "$F_L$ for the thesis G": (W, pf_bounds_thesis.lower_db),
                 "|thesis F| (Eq. 7.28)": (W, db(thesis_F, W))},
    )  # fmt: skip
    ax.set_xlim(W[0] / 2, W[-1] * 2)
    return fig


def _shown_runs(v, n_show):
    """The worst record and ``n_show - 1`` others spread over the records (by index)."""
    k = int(v.violation.worst_record)
    spread = np.linspace(0, v.response.shape[0] - 1, max(n_show - 1, 1)).astype(int)
    return [k] + [int(i) for i in spread if i != k][: n_show - 1]


def fig7_21(runs: Mapping, designs: Sequence[str], titles: Mapping[str, str],
            names: Sequence[str], t_step_up: float, t_step_down: float, *,
            n_show: int = 4, span: float = 6.0):  # fmt: skip
    """Fig. 7.21: zoomed step-up and step-down panels per design, each shown run with its
    own envelope (dashed, same colour), the worst run bold with its envelope shaded and its
    worst excursion marked.

    ``runs[label, "driver"]`` are tracking verifications (``t``, ``response``,
    ``envelope.upper/lower``, ``violation``); ``span`` is the time shown after each step.
    """
    import matplotlib.pyplot as plt

    nplot = _plot()
    n = len(designs)
    fig, axes = nplot.new_figure(n, 2, figsize=(9.0, 2.6 * n + 1.0), sharey="row", squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    handles = {}
    for row, label in zip(axes, designs, strict=True):
        v = runs[label, "driver"]
        shown = _shown_runs(v, n_show)
        for ax, t0, what in ((row[0], t_step_up, "step up"), (row[1], t_step_down, "step down")):
            m = (v.t >= t0 - 0.5) & (v.t <= t0 + span)
            for j, k in enumerate(shown):
                c = "k" if j == 0 else colours[j % len(colours)]
                lw = 1.6 if j == 0 else 0.9
                up, lo = v.envelope.upper[k][m], v.envelope.lower[k][m]
                if j == 0:
                    ax.fill_between(v.t[m], lo, up, color=nplot.COLORS["envelope"], alpha=0.18,
                                    lw=0)  # fmt: skip
                (h,) = ax.plot(v.t[m], v.response[k][m], color=c, lw=lw)
                ax.plot(v.t[m], up, color=c, lw=0.7, ls="--")
                ax.plot(v.t[m], lo, color=c, lw=0.7, ls="--")
                handles.setdefault(names[k] + (" (worst in its row)" if j == 0 else ""), h)
            k = shown[0]
            y, up, lo = v.response[k][m], v.envelope.upper[k][m], v.envelope.lower[k][m]
            exc = np.maximum(y - up, lo - y)
            i = int(np.argmax(exc))
            if exc[i] > 0:
                ax.plot(v.t[m][i], y[i], "x", color="r", ms=8, mew=2)
                ax.annotate(f"{exc[i]:.2f} rad/s", (v.t[m][i], y[i]), fontsize=7, color="r",
                            xytext=(6, -10), textcoords="offset points")  # fmt: skip
            ax.set_xlim(t0 - 0.5, t0 + span)
            ax.set_title(f"{titles[label]} — {what}", fontsize=8)
        row[0].set_ylabel("$\\omega_w$ [rad/s]")
        row[0].set_title(
            f"{titles[label]} — step up\n(worst excursion {v.worst:.3f} rad/s, "
            f"{v.violation.n_violating}/{v.response.shape[0]} runs outside)",
            fontsize=8,
        )
        row[1].set_title(f"{titles[label]} — step down\n", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    (env,) = axes[0][0].plot([], [], color="0.3", ls="--", lw=0.7)
    (mark,) = axes[0][0].plot([], [], "x", color="r", ms=8, mew=2)
    fig.legend(
        [*handles.values(), env, mark],
        [*handles, "its envelope (dashed, same colour)", "worst run's largest excursion here"],
        loc="outside lower center", ncol=3, fontsize=7,
    )  # fmt: skip
    return fig


def _decay_inset(ax, t, devs, bound):
    """Zoom on the tail, where the residue must stay below the decay fraction."""
    nplot = _plot()
    tail = t >= t[np.argmax(np.diff(bound) < 0) + 1] - 0.5 if np.any(np.diff(bound) < 0) else t > 0
    level = float(np.max(bound[tail][-10:]))
    ins = ax.inset_axes([0.52, 0.12, 0.45, 0.42])
    ins.plot(t[tail], devs[:, tail].T, color=nplot.COLORS["nominal"], lw=0.7, alpha=0.6)
    ins.plot(t[tail], bound[tail], color=nplot.COLORS["upper"], ls="--", lw=1.0)
    ins.plot(t[tail], -bound[tail], color=nplot.COLORS["lower"], ls="-.", lw=1.0)
    ins.set_ylim(-3 * level, 3 * level)
    ins.set_xlim(t[tail][0], t[-1])
    ins.tick_params(labelsize="xx-small")
    ins.set_title(f"zoom: the residue bound ±{level:g}", fontsize="xx-small", pad=2)
    ins.set_facecolor("white")


def fig7_22(d_runs, sizes, d_shape, n_d, dt, t_d_on, D_SIZES, D_TORQUES, d_worst):
    """Fig. 7.22: output-disturbance responses (normalised by the step) in their envelope."""
    nplot = _plot()
    fig, axes = nplot.new_figure(len(d_runs), 1, sharex=True)
    axes = np.atleast_1d(axes)
    k_on = int(round(t_d_on / dt))
    for ax, label in zip(axes, d_runs, strict=True):
        devs = np.vstack([v.response / sizes[m][:, None] for m, v in d_runs[label]])
        nplot.plot_disturbance_responses(
            np.arange(n_d) * dt, devs, np.r_[np.zeros(k_on), d_shape[: n_d - k_on]],
            symmetric=True, ax=ax, ylabel="deviation / d",
            response_label=f"{label}: ±{', ±'.join(f'{s:g}' for s in D_SIZES)} rad/s at "
            f"{', '.join(f'{t:g}' for t in D_TORQUES)} N m",
        )  # fmt: skip
        who = "our G" if label == "ours" else "thesis G"
        ax.set_title(f"{who}: worst excursion {d_worst[label]:.4f} rad/s")
        _decay_inset(ax, np.arange(n_d) * dt, devs, np.r_[np.zeros(k_on), d_shape[: n_d - k_on]])
        if label != list(d_runs)[-1]:
            ax.set_xlabel("")
    return fig
