"""Nichols-chart pictures: M-contours, templates, QFT bounds, loops (Chapter 5, §7.5–7.7).

Plots take values (templates, bounds, frequency responses) and never compute designs.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

from .._validate import as_1d_float, describe
from ._style import COLORS, _axes

__all__ = [
    "nichols_chart",
    "plot_templates",
    "plot_bounds",
    "plot_loop",
    "plot_shaping_panel",
    "BOUND_STYLES",
]

#: Line style per bound kind (colour from ``COLORS[kind]``).
BOUND_STYLES = {
    "stability": "-",
    "tracking": "--",
    "output_disturbance": "-.",
    "input_disturbance": ":",
    "control_effort": (0, (5, 1, 1, 1, 1, 1)),
    "sensor_noise": (0, (1, 1)),
}

_KIND_LABEL = {
    "stability": "stability (U-contour)",
    "tracking": "tracking",
    "output_disturbance": "output disturbance",
    "input_disturbance": "input disturbance",
    "control_effort": "control effort",
    "sensor_noise": "sensor noise",
}


def _as_templates(templates) -> list:
    """A list of Template from a TemplateSet, a list of Template or one Template.

    An FRFSet is still accepted for one release, with a DeprecationWarning: plots draw
    templates, they do not make them (call :func:`npqft.templates.templates_from_frfset`).
    """
    from ..templates import Template, templates_from_frfset

    if isinstance(templates, Template):
        return [templates]
    if not isinstance(templates, list) and hasattr(templates, "response"):
        warnings.warn(
            "plotting an FRFSet as templates is deprecated: pass "
            "npqft.templates.templates_from_frfset(frfset)",
            DeprecationWarning,
            stacklevel=3,
        )
        return templates_from_frfset(templates)
    if isinstance(templates, (str, bytes)) or not hasattr(templates, "__iter__"):
        raise TypeError(
            "templates must be a list of npqft.templates.Template (a TemplateSet, from "
            f"npqft.templates.templates_from_frfset), got {describe(templates)}"
        )
    ts = list(templates)
    for i, t in enumerate(ts):
        if not isinstance(t, Template):
            raise TypeError(
                "templates must be a list of npqft.templates.Template (a TemplateSet), got "
                f"{describe(t)} at index {i}"
            )
    return ts


def _branches(phase: np.ndarray, window: tuple[float, float]) -> list[float]:
    """Multiples of 360° that bring parts of ``phase`` into ``window``."""
    lo, hi = window
    kmin = int(np.floor((lo - np.nanmax(phase)) / 360.0))
    kmax = int(np.ceil((hi - np.nanmin(phase)) / 360.0))
    return [360.0 * k for k in range(kmin, kmax + 1)]


def nichols_chart(
    ax=None,
    *,
    m_db: Sequence[float] = (-20, -12, -6, -3, -1, 0, 1, 3, 6, 12),
    phase_contours_deg: Sequence[float] = (-150, -120, -90, -60, -30, -10),
    phase_range: tuple[float, float] = (-360.0, 0.0),
    mag_range: tuple[float, float] = (-30.0, 40.0),
    labels: bool = True,
):
    """Empty Nichols chart with closed-loop M-contours and phase contours, Fig. 5.13.

    The contour of closed-loop magnitude M is the M-circle of Eq. (5.21)–(5.24) mapped to
    (phase, dB): ``L = T/(1 − T)`` with ``T = M e^{jψ}``, ψ swept over a turn. Critical
    points (−180° + k·360°, 0 dB) are marked with "+".

    Parameters
    ----------
    ax : matplotlib Axes, optional
    m_db : sequence of float
        Closed-loop magnitudes |L/(1+L)| in dB to draw.
    phase_contours_deg : sequence of float
        Closed-loop phases ∠L/(1+L) in degrees to draw (dotted).
    phase_range, mag_range : (float, float)
        Axis window (degrees, dB).
    labels : bool
        Label the M-contours with their dB value.

    Returns
    -------
    matplotlib Axes
    """
    _, ax = _axes(ax)
    grid_kw = dict(color="0.75", lw=0.6, zorder=0)
    psi = np.linspace(-np.pi, np.pi, 1441)[1:-1]
    for mdb in m_db:
        M = 10 ** (mdb / 20.0)
        T = M * np.exp(1j * psi)
        if np.isclose(M, 1.0):
            T = T[np.abs(psi) > 1e-3]
        L = T / (1 - T)
        ph = np.degrees(np.unwrap(np.angle(L)))
        ph -= 360.0 * np.round((ph[ph.size // 2] + 180.0) / 360.0)
        mag = 20 * np.log10(np.abs(L))
        for k in _branches(ph, phase_range):
            ax.plot(ph + k, mag, **grid_kw)
            if labels:
                i = int(np.argmax(mag)) if mdb > 0 else int(np.argmin(np.abs(ph + 90)))
                x, y = ph[i] + k, mag[i]
                if phase_range[0] < x < phase_range[1] and mag_range[0] < y < mag_range[1]:
                    ax.text(
                        x,
                        y,
                        f"{mdb:g} dB",
                        fontsize="x-small",
                        color="0.5",
                        ha="center",
                        va="bottom",
                    )
    r = np.logspace(-3, 3, 600)
    for pdeg in phase_contours_deg:
        T = r * np.exp(1j * np.radians(pdeg))
        L = T / (1 - T)
        ph = np.degrees(np.unwrap(np.angle(L)))
        ph -= 360.0 * np.round((np.median(ph) + 180.0) / 360.0)
        mag = 20 * np.log10(np.abs(L))
        for k in _branches(ph, phase_range):
            ax.plot(ph + k, mag, color="0.8", lw=0.5, ls=":", zorder=0)
            ax.plot(-360.0 - ph + k, mag, color="0.8", lw=0.5, ls=":", zorder=0)
    for k in _branches(np.array([-180.0]), phase_range):
        ax.plot(-180.0 + k, 0.0, "+", color="k", ms=8, zorder=1)
    ax.set_xlim(*phase_range)
    ax.set_ylim(*mag_range)
    ax.set_xlabel("open-loop phase [deg]")
    ax.set_ylabel("open-loop magnitude [dB]")
    step = 45 if phase_range[1] - phase_range[0] <= 360 else 90
    ax.set_xticks(np.arange(np.ceil(phase_range[0] / step) * step, phase_range[1] + 1e-9, step))
    return ax


def plot_templates(
    templates,
    ax=None,
    *,
    hull: bool = True,
    points: bool = True,
    nominal: bool = True,
    label: bool = True,
    colors: Sequence | None = None,
):
    """Templates on the Nichols chart: point cloud, convex hull and nominal, Fig. 7.3.

    Parameters
    ----------
    templates : sequence of npqft.templates.Template, or npqft.ident.FRFSet
        The templates; an FRFSet is turned into templates with
        :func:`npqft.templates.templates_from_frfset` (centroid nominal).
    ax : matplotlib Axes, optional
    hull, points, nominal : bool
        What to draw: hull outline, the points, the nominal point (and the nominal locus
        through all templates).
    label : bool
        Legend entry "ω = … rad/s" per template.
    colors : sequence of colours, optional
        One per template (default: the style's colour cycle).

    Returns
    -------
    matplotlib Axes
    """
    ts = _as_templates(templates)
    _, ax = _axes(ax)
    cyc = colors or plt.rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    nom_ph, nom_mg = [], []
    for i, t in enumerate(ts):
        c = cyc[i % len(cyc)]
        if points:
            ax.plot(t.phase_deg, t.mag_db, ".", ms=2, color=COLORS["template"], alpha=0.6, zorder=2)
        if hull:
            ph, mg = t.hull_polygon()
            ax.plot(
                ph,
                mg,
                "-",
                color=c,
                lw=1.2,
                zorder=3,
                label=f"ω = {t.freq:g} rad/s" if label else None,
            )
        if nominal:
            ax.plot(
                t.nominal_phase_deg,
                t.nominal_mag_db,
                "o",
                ms=4,
                color=c,
                mec="k",
                mew=0.5,
                zorder=4,
            )
        nom_ph.append(t.nominal_phase_deg)
        nom_mg.append(t.nominal_mag_db)
    if nominal and len(ts) > 1:
        ax.plot(
            nom_ph,
            nom_mg,
            "--",
            color="k",
            lw=0.8,
            zorder=3,
            label="nominal $P_0$" if label else None,
        )
    if not ax.get_xlabel():
        ax.set_xlabel("phase [deg]")
        ax.set_ylabel("magnitude [dB]")
    if label:
        ax.legend(fontsize="small")
    return ax


def _flat_bounds(bounds) -> list[tuple[float, object]]:
    """``(freq, Bound)`` pairs from a BoundSet (its ``.freqs``), Bounds or dicts of Bounds."""
    if hasattr(bounds, "intervals_db"):
        bounds = [bounds]
    if hasattr(bounds, "freqs") and hasattr(bounds, "kinds"):  # a BoundSet
        return [
            (float(f), b) for f, per in zip(bounds.freqs, bounds, strict=True) for b in per.values()
        ]
    flat = []
    for b in bounds:
        flat.extend(b.values() if isinstance(b, dict) else [b])
    return [(float(b.freq), b) for b in flat]


def plot_bounds(
    bounds,
    ax=None,
    *,
    legend: bool = True,
    labels: bool = True,
    colors: dict | None = None,
    lw: float = 1.3,
    phase_range: tuple[float, float] | None = None,
    **deprecated,
):
    """QFT bounds on the Nichols chart, each kind in its own colour and line style.

    Draws the finite edges of the forbidden |L_0| intervals of each
    :class:`npqft.bounds.Bound` against phase (closing islands with vertical ends): a
    tracking or disturbance bound is a "stay above" line, the stability bound a closed
    U-contour (Fig. 5.14–5.17, 7.12–7.19). A bound whose kind is an intersection
    (``"a+b"``) is drawn in black.

    Parameters
    ----------
    bounds : npqft.bounds.BoundSet, Bound or sequence of Bound (or of dicts kind → Bound)
        The bounds (a BoundSet from :func:`npqft.bounds.compute_bounds` labels each bound
        with its ``.freqs``, the others with ``Bound.freq``).
    ax : matplotlib Axes, optional
    legend : bool
        One legend entry per kind.
    labels : bool or "ends"
        Write the frequency beside each bound (``label_freqs`` is a deprecated alias);
        ``"ends"`` labels only the lowest and the highest frequency of each kind, placed
        apart (the right and the left end of the bound's top), so that the labels of many
        nested bounds do not overlap.
    colors : dict, optional
        Override of ``COLORS`` per kind.
    phase_range : (float, float), optional
        Phase window of the chart, degrees. Bounds repeat every 360°: the copies shifted by
        multiples of 360° that fall in the window are drawn too (default: the bounds' own
        phase grid only).

    Returns
    -------
    matplotlib Axes
    """
    if "label_freqs" in deprecated:
        warnings.warn(
            "plot_bounds(label_freqs=...) is deprecated: use labels=",
            DeprecationWarning,
            stacklevel=2,
        )
        labels = deprecated.pop("label_freqs")
    if deprecated:
        raise TypeError(f"plot_bounds() got unexpected keyword arguments {sorted(deprecated)}")
    _, ax = _axes(ax)
    flat = _flat_bounds(bounds)
    col = dict(COLORS)
    if colors:
        col.update(colors)
    seen: set[str] = set()
    ends: dict[str, tuple[float, float]] = {}
    for freq, b in flat:
        lo_hi = ends.get(b.kind, (freq, freq))
        ends[b.kind] = (min(lo_hi[0], freq), max(lo_hi[1], freq))
    for freq, b in flat:
        c = col.get(b.kind, "k")
        ls = BOUND_STYLES.get(b.kind, "-")
        shifts = [0.0] if phase_range is None else _branches(b.phase_deg, phase_range)
        for shift in shifts:
            _draw_bound(ax, b, shift, c, ls, lw)
        top = b.min_allowed_db()
        if labels == "ends":
            if freq in ends[b.kind] and np.any(np.isfinite(top)):
                _label_end(ax, b, top, freq, c, right=freq == ends[b.kind][0])
        elif labels and np.any(np.isfinite(top)):
            j = int(np.nanargmax(np.where(np.isfinite(top), top, -np.inf)))
            ax.annotate(
                f"{freq:g}",
                (b.phase_deg[j], top[j]),
                fontsize="x-small",
                color=c,
                xytext=(2, 2),
                textcoords="offset points",
            )
        if b.kind not in seen:
            seen.add(b.kind)
            # an empty proxy line carries the legend entry, so later legend() calls keep it
            ax.plot([], [], color=c, ls=ls, lw=lw, label=_KIND_LABEL.get(b.kind, b.kind))
    if legend and seen:
        ax.legend(fontsize="small")
    return ax


def _label_end(ax, b, top, freq, color, *, right: bool) -> None:
    """Label a bound with its frequency at the right (or left) end of its finite top."""
    ph = b.phase_deg
    idx = np.flatnonzero(np.isfinite(top))
    j = idx[np.argmax(ph[idx])] if right else idx[np.argmin(ph[idx])]
    if b.kind == "stability":  # a closed U-contour: label it beside its highest point
        j = int(np.nanargmax(np.where(np.isfinite(top), top, -np.inf)))
        ax.annotate(
            f"{freq:g} rad/s",
            (ph[j], top[j]),
            fontsize="x-small",
            color=color,
            ha="left" if right else "right",
            xytext=(28 if right else -28, 3),
            textcoords="offset points",
        )
        return
    ax.annotate(
        f"{freq:g} rad/s",
        (ph[j], top[j]),
        fontsize="x-small",
        color=color,
        ha="right" if right else "left",
        xytext=(-2 if right else 2, 3),
        textcoords="offset points",
    )


def _draw_bound(ax, b, shift: float, c, ls, lw) -> None:
    """The edges of one bound's forbidden intervals, shifted in phase by ``shift`` degrees."""
    f = b.forbidden_db
    ph = b.phase_deg + shift
    # the k-th interval slot holds a different physical interval wherever the number
    # of forbidden intervals changes along phase: break the lines there
    count = np.sum(~np.isnan(f[..., 0]), axis=1)
    breaks = np.flatnonzero(np.diff(count) != 0) + 1
    ph_b = np.insert(ph.astype(float), breaks, np.nan)
    for k in range(f.shape[1]):
        lo, hi = f[:, k, 0], f[:, k, 1]
        for edge in (lo, hi):
            e = np.where(np.isfinite(edge), edge, np.nan)
            if np.any(np.isfinite(e)):
                ax.plot(ph_b, np.insert(e, breaks, np.nan), color=c, ls=ls, lw=lw, zorder=5)
        # close a forbidden island (U-contour) where it appears or vanishes
        closed = np.isfinite(lo) & np.isfinite(hi)
        ends = closed & ~np.r_[False, closed[:-1]] | closed & ~np.r_[closed[1:], False]
        at_break = np.zeros(ph.size, bool)
        at_break[breaks] = True
        at_break[breaks - 1] = True
        ends |= closed & at_break
        if np.any(ends):
            ax.vlines(ph[ends], lo[ends], hi[ends], color=c, ls=ls, lw=lw, zorder=5)


def plot_loop(
    freqs,
    response,
    ax=None,
    *,
    design_freqs: Sequence[float] | None = None,
    label: str = "$L_0(j\\omega)$",
    color=None,
    phase_window: tuple[float, float] = (-360.0, 0.0),
    label_offset: tuple[float, float] = (3.0, -8.0),
):
    """A loop L(jω) on the Nichols chart with its design frequencies marked.

    Parameters
    ----------
    freqs : array_like
        Increasing frequencies (rad/s) of ``response`` (a dense grid).
    response : array_like of complex
        L(jω) at ``freqs``.
    design_freqs : sequence of float, optional
        Frequencies to mark (interpolated along the plotted locus).
    phase_window : (float, float)
        The unwrapped phase is shifted by a multiple of 360° so that its start lies in this
        window.
    label_offset : (float, float)
        Offset of the design-frequency labels from their markers, points (give two loops
        on one chart different offsets so that their labels do not overlap).

    Returns
    -------
    matplotlib Axes
    """
    w = as_1d_float(freqs, "freqs")
    L = as_1d_float(response, "response", complex_ok=True).astype(complex)
    if L.size != w.size:
        raise ValueError(
            f"response must have one value per frequency: freqs has {w.size} values, "
            f"response {L.size}"
        )
    if np.any(L == 0):
        raise ValueError("response must be non-zero (the Nichols chart needs finite dB)")
    _, ax = _axes(ax)
    ph = np.degrees(np.unwrap(np.angle(L)))
    ph -= 360.0 * np.floor((ph[0] - phase_window[0]) / 360.0)
    if ph[0] > phase_window[1]:
        ph -= 360.0
    mag = 20 * np.log10(np.abs(L))
    c = COLORS["loop"] if color is None else color
    ax.plot(ph, mag, "-", color=c, lw=1.5, label=label, zorder=6)
    if design_freqs is not None:
        lw, lf = np.log(w), np.log(np.asarray(design_freqs, float))
        pd_, md_ = np.interp(lf, lw, ph), np.interp(lf, lw, mag)
        ax.plot(pd_, md_, "s", ms=4, color=c, mfc="w", zorder=7)
        for f, x, y in zip(design_freqs, pd_, md_, strict=True):
            ax.annotate(
                f"{f:g}",
                (x, y),
                fontsize="x-small",
                color=c,
                xytext=label_offset,
                textcoords="offset points",
            )
    ax.legend(fontsize="small")
    return ax


def _nichols_point(value: complex) -> tuple[float, float]:
    """Phase in [-360, 0) degrees and magnitude in dB of one loop value."""
    return np.degrees(np.angle(value)) % 360 - 360, 20 * np.log10(abs(value))


def plot_shaping_panel(
    bounds,
    template,
    loops: Sequence[tuple],
    ax=None,
    *,
    floor_db: float | None = None,
    floor_label: str = "$L_D$ floor (thesis reading)",
    template_label: str = "template at $L_0$ (ours)",
    mag_range: tuple[float, float] = (-30.0, 40.0),
    title: str | None = None,
    inset: bool | None = None,
    inset_loc: Sequence[float] | None = None,
):
    """Loop shaping at one design frequency: bounds, the template placed at the loop, loop points.

    The picture of Fig. 7.12–7.19 of the thesis: the bounds of one frequency on a Nichols
    chart, optionally a phase-independent ``|L_0|`` floor (the thesis' ``L_D`` reading of the
    disturbance bound, :func:`npqft.bounds.loop_magnitude_floor`), the template hull shifted so
    that its nominal sits on the first loop value (every plant's ``L_i = L_0 P_i/P_0``, §5.7),
    and each loop value ``L_0(jω_i)`` as a marker.

    Parameters
    ----------
    bounds : dict kind → Bound, or sequence of Bound
        Bounds of this frequency (drawn by :func:`plot_bounds` without legend entries or
        frequency labels).
    template : npqft.templates.Template
        Template of this frequency.
    loops : sequence of (value, label, color, marker)
        Complex loop values ``L_0(jω_i)``; the template is drawn at the first.
    ax : matplotlib Axes, optional
    floor_db : float, optional
        Draw a horizontal floor at this |L_0| (dB).
    floor_label, template_label : str
        Legend entries.
    mag_range : (float, float)
        Magnitude axis range, dB (the phase axis is −360° … 0°).
    title : str, optional
    inset : bool, optional
        Add a zoomed inset around the template and the loop points, with the bounds there
        (default: when the template is smaller than 3 dB or 10° and would be a dot on the
        chart, the templates at 0.5–3 rad/s of Fig. 7.12–7.15).
    inset_loc : (x0, y0, width, height), optional
        Where the inset sits, in axes fractions (default: the lower corner on the other
        side of -180° from the loop point, so that it never hides the point).

    Returns
    -------
    matplotlib Axes
    """
    if not loops:
        raise ValueError("loops must hold at least one (value, label, color, marker) entry")
    _, ax = _axes(ax)
    nichols_chart(ax, mag_range=mag_range, labels=False)
    one = isinstance(bounds, dict) or hasattr(bounds, "intervals_db")
    plot_bounds([bounds] if one else list(bounds), ax, legend=False, labels=False)
    if floor_db is not None:
        ax.hlines(
            floor_db, -360, 0, color=COLORS["output_disturbance"], lw=1.0, ls=":", label=floor_label
        )
    lph, lmag = _nichols_point(loops[0][0])
    hp = np.r_[template.hull_indices, template.hull_indices[:1]]
    ax.plot(
        lph + (template.phase_deg[hp] - template.nominal_phase_deg),
        lmag + (template.mag_db[hp] - template.nominal_mag_db),
        color=COLORS["template"],
        lw=1.0,
        label=template_label,
    )
    t_ph = lph + (template.phase_deg[hp] - template.nominal_phase_deg)
    t_mag = lmag + (template.mag_db[hp] - template.nominal_mag_db)
    points = [_nichols_point(v) for v, *_ in loops]
    for (ph, mag), (_, label, color, marker) in zip(points, loops, strict=True):
        ax.plot(ph, mag, marker, color=color, ms=5, label=label)
    if title is not None:
        ax.set_title(title)
    ax.set_xlim(-360, 0)
    ax.set_ylim(*mag_range)
    ax.legend(fontsize="x-small", loc="upper left")
    small = np.ptp(t_mag) < 3.0 or np.ptp(t_ph) < 10.0
    if inset if inset is not None else small:
        if inset_loc is None:
            inset_loc = (0.06, 0.05, 0.36, 0.4) if lph > -180 else (0.6, 0.05, 0.36, 0.4)
        _shaping_inset(ax, bounds, one, t_ph, t_mag, points, loops, floor_db, inset_loc)
    return ax


def _shaping_inset(ax, bounds, one, t_ph, t_mag, points, loops, floor_db, loc) -> None:
    """A zoomed inset: the template at the loop, the loop points and the bounds near them."""
    xs = np.r_[t_ph, [p for p, _ in points]]
    ys = np.r_[t_mag, [m for _, m in points]]
    half_x = max(0.6 * np.ptp(xs), 4.0)
    half_y = max(0.6 * np.ptp(ys), 1.5)
    cx, cy = 0.5 * (xs.min() + xs.max()), 0.5 * (ys.min() + ys.max())
    ins = ax.inset_axes(list(loc))
    plot_bounds([bounds] if one else list(bounds), ins, legend=False, labels=False)
    if floor_db is not None:
        ins.axhline(floor_db, color=COLORS["output_disturbance"], lw=1.0, ls=":")
    ins.plot(t_ph, t_mag, color=COLORS["template"], lw=1.0)
    for (ph, mag), (_, _, color, marker) in zip(points, loops, strict=True):
        ins.plot(ph, mag, marker, color=color, ms=5)
    ins.set_xlim(cx - half_x, cx + half_x)
    ins.set_ylim(cy - half_y, cy + half_y)
    ins.tick_params(labelsize="xx-small")
    ins.set_title(f"zoom: {2 * half_x:.0f}° × {2 * half_y:.1f} dB", fontsize="xx-small", pad=2)
    ins.set_facecolor("white")
    ax.indicate_inset_zoom(ins, edgecolor="0.4")
