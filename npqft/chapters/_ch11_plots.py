"""Chapter 11 figures (Fig. 11.4-11.7 and the extension figures)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import plot as nplot
from ..lti import freqresp
from ..paramspace import gain_margin_locus, phase_margin_locus

__all__ = [
    "fig11_1",
    "fig11_2",
    "fig_vector_margin",
    "fig_parameter_plane",
    "fig_hilbert",
    "fig_templates_pair",
    "fig_records",
    "fig_example2",
]

C = nplot.COLORS


def fig_vector_margin(vm: dict, title: str) -> Any:
    """Fig. 11.4: the loci K·P_i (before) and K_c·P_i·Λ (after) with the circle of radius
    VM around −1 at the worst frequency."""
    fig, axes = nplot.new_figure(1, 2, figsize=(10, 4.6))
    for ax, key, lab in zip(axes, ("without", "with"), ("before Λ", "after Λ"), strict=True):
        r = vm.get(key)
        ax.plot([-1], [0], "k+", ms=10)
        if r is None:
            ax.set_title(f"{lab}: no PI meets the margins")
            continue
        pts = r["points"]
        ax.plot(pts.real.T, pts.imag.T, ".", color=C["template"], ms=2)
        ax.plot(pts.real.mean(axis=0), pts.imag.mean(axis=0), "-", color=C["nominal"],
                label="template centres")  # fmt: skip
        t = np.linspace(0, 2 * np.pi, 200)
        v = r["template"].margin
        ax.plot(-1 + v * np.cos(t), v * np.sin(t), color=C["stability"],
                label=f"|1+L| = VM = {v:.3f} (ω = {r['template'].freq:g})")  # fmt: skip
        ax.set_xlim(-3, 1)
        ax.set_ylim(-3, 1)
        ax.set_aspect("equal")
        ax.axhline(0, color="k", lw=0.4)
        ax.axvline(0, color="k", lw=0.4)
        ax.set_xlabel("Re L")
        ax.set_ylabel("Im L")
        ax.set_title(f"{title}, {lab}", fontsize="small")
        ax.legend(fontsize="x-small", loc="lower left")
    return fig


def fig_parameter_plane(plane: dict, gm_db: float, pm_deg: float, title: str) -> Any:
    """Fig. 11.5/11.6: the GM and PM boundary loci (Eq. 11.1) in the (Kp, Ki) plane, without
    and with Λ, and the chosen PI."""
    fig, axes = nplot.new_figure(1, 2, figsize=(10, 4.2))
    for ax, key, lab in zip(axes, ("without", "with"), ("P (no Λ)", "P Λ"), strict=True):
        w, g, d = plane[key]["freqs"], plane[key]["response"], plane[key]["design"]
        kp1, ki1 = gain_margin_locus(w, g, gm_db=gm_db)
        kp2, ki2 = phase_margin_locus(w, g, pm_deg=pm_deg)
        ax.plot(kp1, ki1, color=C["stability"], label=f"GM = {gm_db:g} dB locus")
        ax.plot(kp2, ki2, color=C["tracking"], label=f"PM = {pm_deg:g}° locus")
        if d.ok:
            ax.plot(d.kp, d.ki, "ko", label=f"max Ki PI: Kp = {d.kp:.3g}, Ki = {d.ki:.3g}")
            kp, ki = np.concatenate([kp1, kp2, [d.kp]]), np.concatenate([ki1, ki2, [d.ki]])
            near = np.isfinite(kp) & (ki >= 0) & (ki <= 2.0 * d.ki)
            lo, hi = float(np.min(kp[near])), float(np.max(kp[near]))
            pad = 0.1 * (hi - lo) + 1e-9
            ax.set_xlim(lo - pad, hi + pad)
            ax.set_ylim(0, 2.0 * d.ki + 1e-9)
        ax.set_xlabel("Kp")
        ax.set_ylabel("Ki")
        ax.set_title(f"{title}: {lab}", fontsize="small")
        ax.legend(fontsize="x-small")
    return fig


def fig_hilbert(hil: dict) -> Any:
    """Fig. 11.7: all-pass phase by the non-uniform Bode route (no fit) and the fit route."""
    curves = hil["curves"]
    fig, axes = nplot.new_figure(1, len(curves), figsize=(12, 3.8))
    for ax, (name, (fit, bode, exact)) in zip(axes, curves.items(), strict=True):
        w = hil["freqs"]
        ax.semilogx(w, np.degrees(fit), color=C["nominal"], label="fit + uniform DHT")
        ax.semilogx(w, np.degrees(bode), "--", color=C["stability"], label="non-uniform, no fit")
        if exact is not None:
            ax.semilogx(w, np.degrees(exact), ":", color="k", label="exact")
        ax.set_title(name, fontsize="small")
        ax.set_xlabel("ω [rad/s]")
        ax.set_ylabel("all-pass phase [deg]")
        ax.legend(fontsize="x-small")
    return fig


def fig_templates_pair(before: Any, after: Any, labels: tuple, title: str, mag=None) -> Any:
    """Two template sets side by side on Nichols charts."""
    fig, axes = nplot.new_figure(1, 2, figsize=(11, 4.4))
    for ax, ts, lab in zip(axes, (before, after), labels, strict=True):
        ph = np.concatenate([t.phase_deg for t in ts])
        mg = np.concatenate([t.mag_db for t in ts])
        pr = (np.floor(ph.min() / 30) * 30 - 30, np.ceil(ph.max() / 30) * 30 + 30)
        mr = (np.floor(mg.min()) - 3, np.ceil(mg.max()) + 3) if mag is None else mag
        nplot.nichols_chart(ax, phase_range=pr, mag_range=mr, labels=False)
        nplot.plot_templates(ts, ax)
        ax.set_xlim(*pr)
        ax.set_ylim(*mr)
        ax.set_title(f"{title}: {lab}", fontsize="small")
    return fig


def fig_records(df: Any, needed: int) -> Any:
    """Template size against the number of records of the LTIE set."""
    fig, ax = nplot.new_figure()
    ax.plot(
        df["records"], df["mean height [dB]"], "o-", color=C["nominal"], label="mean height [dB]"
    )
    ax2 = ax.twinx()
    ax2.plot(
        df["records"], df["mean width [deg]"], "s-", color=C["stability"], label="mean width [deg]"
    )
    ax.axvline(needed, color="k", ls=":", lw=0.8)
    ax.set_xlabel("records in the LTIE set")
    ax.set_ylabel("mean template height [dB]", color=C["nominal"])
    ax2.set_ylabel("mean template width [deg]", color=C["stability"])
    ax.set_title(f"templates stop growing (within 5 %) after {needed} records", fontsize="small")
    return fig


def fig_example2(ex: Any) -> Any:
    """Example 2: the loop on its bounds (Nichols), and |T| of the plant family on a dense grid
    against γ, for our G and the published G."""
    from ._ch11_example2 import published_G

    fig, axes = nplot.new_figure(1, 2, figsize=(12, 4.6))
    ax = axes[0]
    nplot.nichols_chart(ax, phase_range=(-270, -90), mag_range=(-40, 60), labels=False)
    w = np.geomspace(0.05, 3000, 500)
    p0 = freqresp(ex.nominal, w)
    from ._ch11_example2 import EX2_FREQS

    for G, lab, col, marks in ((ex.shape.controller, "ours (shape_loop)", C["loop"], EX2_FREQS),
                               (published_G(), "Toolbox manual G", C["thesis"], None)):  # fmt: skip
        marks = None if marks is None else list(marks[marks <= 100])
        nplot.plot_loop(w, freqresp(G, w) * p0, ax, design_freqs=marks, label=lab, color=col)
    ax.set_xlim(-270, -90)
    ax.set_ylim(-40, 60)
    ax.legend(fontsize="x-small")
    ax.set_title("nominal loops L0 = G P0 (k = a = 1)", fontsize="small")
    ax = axes[1]
    k, a = np.meshgrid(np.linspace(1, 10, 12), np.linspace(1, 10, 12))
    s = 1j * w[None, :]
    P = (k.ravel() * a.ravel())[:, None] / (s * (s + a.ravel()[:, None]))
    for G, lab, col in ((ex.shape.controller, "ours", C["loop"]),
                        (published_G(), "Toolbox G", C["thesis"])):  # fmt: skip
        L = freqresp(G, w)[None, :] * P
        ax.semilogx(w, 20 * np.log10(np.abs(L / (1 + L))).max(axis=0), color=col,
                    label=f"max |T| over 144 plants, {lab}")  # fmt: skip
    ax.axhline(20 * np.log10(1.2), color=C["stability"], ls="--", label="γ = 1.2")
    ax.set_ylim(-6, 3)
    ax.set_xlabel("ω [rad/s]")
    ax.set_ylabel("dB")
    ax.legend(fontsize="x-small")
    return fig


def fig11_1() -> Any:
    """Fig. 11.1: the inverse compensator Λ in series before the plant P."""
    from ..plot import Point, block_diagram

    nodes = {"u": Point((0, 0)), "L": nplot.Block("$\\Lambda(s)$", (1.3, 0)),
             "P": nplot.Block("$P(s)$", (2.7, 0)), "y": Point((4.0, 0))}  # fmt: skip
    links = [("u", "L", "$u$"), ("L", "P", "$u_c$"), ("P", "y", "$y$")]
    fig, _ = block_diagram(nodes, links)
    return fig


def fig11_2() -> Any:
    """Fig. 11.2: the inverse-compensated plant inside the QFT loop, F → G → Λ → P."""
    from ..plot import Arrow, Point, Sum, block_diagram

    B = nplot.Block
    nodes = {"r": Point((0, 0)), "F": B("$F(s)$", (1.2, 0)), "e": Sum((2.4, 0)),
             "G": B("$G(s)$", (3.6, 0)), "L": B("$\\Lambda(s)$", (5.0, 0)),
             "P": B("$P(s)$", (6.4, 0)), "b": Point((7.5, 0), dot=True), "y": Point((8.4, 0)),
             "c": Point((7.5, -1.1))}  # fmt: skip
    links = [("r", "F", "$r$"), Arrow("F", "e", sign="+"), ("e", "G", "$e$"),
             ("G", "L", "$u$"), ("L", "P", "$u_c$"), Arrow("P", "b", head=False),
             ("b", "y", "$y$"), Arrow("b", "c", head=False),
             Arrow("c", "e", via=[(2.4, -1.1)], sign="-")]  # fmt: skip
    fig, _ = block_diagram(nodes, links)
    return fig
