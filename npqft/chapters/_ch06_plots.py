"""Figures of the Chapter 6 notebook (Fig. 6.2-6.6); public through :mod:`npqft.chapters.ch06`."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = [
    "plot_excitation",
    "plot_nyquist",
    "plot_parameter_space",
    "plot_closed_loop",
    "plot_anti_windup",
]


# ---------------------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------------------


def _layout(fig) -> None:
    """Tight layout, unless the figure already has a layout engine (the house style of
    :mod:`npqft.plot` turns on constrained layout; tight_layout would then warn)."""
    if fig.get_layout_engine() is None:
        fig.tight_layout()


def plot_excitation(data: Any, record: int = 0):
    """Fig. 6.2: the ABV duty and the engine speed of one identification record."""
    import matplotlib.pyplot as plt

    t = np.arange(data.u.shape[1]) * data.dt
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    a1.plot(t, data.u[record], lw=0.8)
    a1.set_ylabel("ABV duty [-]")
    a2.plot(t, data.y[record], lw=0.8, color="C1")
    a2.set_ylabel("engine speed [RPM]")
    a2.set_xlabel("time [s]")
    a1.set_title(f"identification record {data.names[record]} ({data.source})")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    _layout(fig)
    return fig


def plot_nyquist(freqs: Any, response: Any, reference: tuple | None = None, frfset=None):
    """Fig. 6.3: the Nyquist plot of the NP engine model [RPM per unit duty]."""
    import matplotlib.pyplot as plt

    w, g = np.asarray(freqs, float), np.asarray(response)
    fig, ax = plt.subplots(figsize=(6.5, 6))
    if frfset is not None:
        for r in frfset.response:
            ax.plot(r.real, r.imag, ".", color="0.7", ms=4)
    if reference is not None:
        wr, gr, label = reference
        ax.plot(gr.real, gr.imag, "-", color="C2", lw=1, label=label)
    ax.plot(g.real, g.imag, "o-", color="C0", label="local smoothing, mean of records")
    span = float(np.ptp(np.r_[g.real, g.imag])) or 1.0
    last = None
    for wi, gi in zip(w, g, strict=True):  # skip labels that would overlap
        if last is None or abs(gi - last) > 0.04 * span:
            ax.annotate(f"{wi:g}", (gi.real, gi.imag), textcoords="offset points", xytext=(4, 4))
            last = gi
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Re G [RPM]")
    ax.set_ylabel("Im G [RPM]")
    ax.set_title("NP engine model, ABV duty to speed (labels: rad/s)")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_aspect("equal", adjustable="datalim")
    _layout(fig)
    return fig


def _loci_panel(ax, w, g, gm_db, pm_deg, points, title, n=80):
    """Loci (first Ki > 0 branches), the region on a fine grid of the zoomed box, points."""
    from ..paramspace import feasible_region, first_branch, gain_margin_locus, phase_margin_locus

    kps = [k for k, _ in points]
    kis = [k for _, k in points]
    loci = []
    for locus, spec, style, label in (
        (gain_margin_locus, {"gm_db": gm_db}, "C0-", f"GM = {gm_db:g} dB"),
        (phase_margin_locus, {"pm_deg": pm_deg}, "C3-", f"PM = {pm_deg:g} deg"),
    ):
        kp, ki = locus(w, g, **spec)
        idx = first_branch(ki)
        loci.append((kp[idx], ki[idx], style, label))
    kp_gm, ki_gm = loci[0][:2]
    if ki_gm.size:  # zoom on the GM locus' first branch (the PM locus runs far above)
        kps += [float(kp_gm.min()), float(kp_gm.max())]
        kis += [float(ki_gm.max())]
    lo, hi = min(kps), max(kps)
    pad = 0.15 * (hi - lo or abs(hi) or 1.0)
    xlim, ylim = (lo - pad, hi + pad), (0.0, 1.6 * max(kis))
    try:
        r = feasible_region(w, g, gm_db, pm_deg, np.linspace(*xlim, n), np.linspace(*ylim, n))
        shade = (r.feasible & r.decided).astype(float)
        ax.contourf(r.kp_grid, r.ki_grid, shade, levels=[0.5, 1.5], colors=["C2"], alpha=0.3)
        ax.plot([], [], "s", color="C2", alpha=0.3, label="GM and PM met (decided by the FRF)")
    except ValueError:  # no controller in the box crosses over inside the FRF
        pass
    for kp, ki, style, label in loci:
        ax.plot(kp, ki, style, marker="." if w.size < 30 else None, label=label)
    for (kp, ki), (marker, label) in points.items():
        ax.plot(kp, ki, marker, ms=9, label=label)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_xlabel("Kp [duty/RPM]")
    ax.set_ylabel("Ki [duty/(RPM s)]")
    ax.set_title(title, fontsize=10)
    ax.ticklabel_format(style="sci", scilimits=(-3, 3))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")


def plot_parameter_space(panels: list, gm_db: float, pm_deg: float):
    """Fig. 6.4: GM and PM loci, the feasible region (green) and the chosen PIs.

    ``panels``: a list of ``(freqs, response, points, title)``; ``points`` maps
    ``(kp, ki)`` to ``(marker, label)``. The region is labelled on an 80 x 80 grid of
    the zoomed box by the margins evaluated directly (:func:`feasible_region`), shaded
    only where the FRF's frequencies decide them.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.8))
    for ax, (w, g, points, title) in zip(np.atleast_1d(axes), panels, strict=True):
        _loci_panel(ax, np.asarray(w), np.asarray(g), gm_db, pm_deg, points, title)
    _layout(fig)
    return fig


def plot_closed_loop(res, names: list, kind: str):
    """Fig. 6.5 / 6.6: speed and duty of closed-loop runs (one line per controller)."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    if kind == "step":
        a1.plot(res.t, res.reference[0], "k--", lw=0.8, label="demand")
    for i, name in enumerate(names):
        a1.plot(res.t, res.speed_rpm[i], lw=1.1, label=name)
        a2.plot(res.t, res.duty[i], lw=1.1, label=name)
    if kind == "load":
        a3 = a2.twinx()
        a3.plot(res.t, res.engine.load[0], "k:", lw=0.8)
        a3.set_ylabel("load torque [N m] (dotted)")
    a1.set_ylabel("engine speed [RPM]")
    a2.set_ylabel("ABV duty [-]")
    a2.set_xlabel("time [s]")
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    _layout(fig)
    return fig


def plot_anti_windup(with_aw, without_aw):
    """Speed, duty and integrator of one loop with and without anti-windup."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    t = with_aw.t
    axes[0].plot(t, with_aw.reference[0], "k--", lw=0.8, label="demand")
    for res, name in ((with_aw, "with anti-windup"), (without_aw, "without anti-windup")):
        axes[0].plot(t, res.speed_rpm[0], lw=1.1, label=name)
        axes[1].plot(t, res.duty[0], lw=1.1, label=name)
        axes[2].plot(t, res.integrator[0], lw=1.1, label=name)
    axes[1].axhline(with_aw.meta["duty_limits"][1], color="k", lw=0.6, ls=":")
    axes[2].axhline(with_aw.meta["duty_limits"][1], color="k", lw=0.6, ls=":")
    axes[0].set_ylabel("engine speed [RPM]")
    axes[1].set_ylabel("ABV duty [-]")
    axes[2].set_ylabel("integrator [duty]")
    axes[2].set_xlabel("time [s]")
    axes[0].legend(fontsize=8)
    for a in axes:
        a.grid(True, alpha=0.3)
    _layout(fig)
    return fig
