"""The bound constructors (Eq. 5.13-5.17), the BOUND_KINDS table and compute_bounds."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import check_positive, describe
from ..templates import Template
from ._bound import (
    Bound,
    _FloorSpec,
    _grid,
    _make_bound,
    _phase_grid,
)
from ._geometry import _envelope_lines, _forbidden_from_quadratic, _ragged_to_padded
from ._set import BoundSet


def _single_point_coeffs(level, c_of):
    """Coefficient builder for the one-point specs; ``c_of(r, cos, q) -> (A, B, C)``."""

    def coeffs(q, phi):
        r = np.abs(q)[np.newaxis, :]
        c = np.cos(phi[:, np.newaxis] + np.angle(q)[np.newaxis, :])
        A, B, C = c_of(r, c)
        lo, hi = _forbidden_from_quadratic(A, B, C)
        return lo.reshape(phi.size, -1), hi.reshape(phi.size, -1)

    return coeffs


def stability(
    template: Template,
    gamma: float,
    **grid: Any,
) -> Bound:
    """Robust stability bound (U-contour) ``|L_i/(1+L_i)| ≤ γ``, Eq. (5.13)/(7.1), Fig. 5.17.

    Parameters
    ----------
    template : Template
    gamma : float
        M_L as a linear magnitude (> 0).
    **grid
        The grid keywords of :class:`BoundGrid`, shared by every constructor:
        ``phase_deg`` (default −360..0 step 1°), ``points`` (``"hull"``, the default, or
        ``"all"``), ``step_deg`` = 2 and ``step_db`` = 0.5 (hull edge subdivision).

    Examples
    --------
    >>> t = Template(1.0, [1.0 + 0j], 1.0)
    >>> b = stability(t, 1.2, phase_deg=[-180.0], points="all")
    >>> [round(float(x), 4) for x in b.intervals_db[0].ravel()]
    [-inf, -5.2648, 15.563, inf]
    """
    g = check_positive(gamma, "gamma")
    co = _single_point_coeffs(
        g, lambda r, c: ((g * g - 1) * r * r, 2 * g * g * r * c, g * g + 0 * r)
    )
    return _make_bound("stability", template, g, _grid(grid, "stability"), co)


def sensor_noise(
    template: Template,
    dn_mag: float,
    **grid: Any,
) -> Bound:
    """Sensor-noise bound ``|L_i/(1+L_i)| ≤ δ_n(ω)``: the noise-to-output map is ``−T``.

    The same quadratic as the stability bound (Eq. 5.13) with γ replaced by the level
    δ_n(ω) at the template frequency (Houpis, Rasmussen & Garcia-Sanz 2006, §3.7); usually
    δ_n < 1 at high frequency, where it asks the loop to stay *below* a magnitude.

    Examples
    --------
    A one-point template at −180°: ``m/|1 − m| ≤ 0.5`` allows only ``m ≤ 1/3`` (−9.54 dB):

    >>> t = Template(1.0, [1.0 + 0j], 1.0)
    >>> b = sensor_noise(t, 0.5, phase_deg=[-180.0], points="all")
    >>> [round(float(x), 4) for x in b.intervals_db[0].ravel()]
    [-inf, -9.5424]
    """
    g = check_positive(dn_mag, "dn_mag")
    co = _single_point_coeffs(
        g, lambda r, c: ((g * g - 1) * r * r, 2 * g * g * r * c, g * g + 0 * r)
    )
    return _make_bound("sensor_noise", template, g, _grid(grid, "sensor_noise"), co)


def output_disturbance(
    template: Template,
    td_mag: float,
    **grid: Any,
) -> Bound:
    """Output-disturbance bound ``|1/(1+L_i)| ≤ |T_D(jω)|``, Eq. (5.14)/(7.3), Fig. 5.15.

    ``td_mag`` is the linear magnitude |T_D(jω)| at the template frequency.

    Examples
    --------
    A one-point template ``P = P_0`` at 180°: ``|1/(1 − m)| ≤ 0.5`` needs ``m ≥ 3``
    (9.54 dB) or ``m ≤ −1`` (impossible), so the loop must stay above 9.54 dB there:

    >>> t = Template(1.0, [1.0 + 0j], 1.0)
    >>> b = output_disturbance(t, 0.5, phase_deg=[-180.0], points="all")
    >>> [round(float(x), 4) for x in b.intervals_db[0].ravel()]
    [9.5424, inf]
    >>> bool(b.allows(-180.0, 10.0)), bool(b.allows(-180.0, 9.0))
    (True, False)
    """
    t = check_positive(td_mag, "td_mag")
    co = _single_point_coeffs(t, lambda r, c: (t * t * r * r, 2 * t * t * r * c, t * t - 1 + 0 * r))
    return _make_bound("output_disturbance", template, t, _grid(grid, "output_disturbance"), co)


def loop_magnitude_floor(template: Template, floor_db: float, *, phase_deg=None) -> Bound:
    """Phase-independent disturbance bound ``|L_i(jω)| ≥ L_D`` for every plant (Table 7.2).

    The thesis (§7.5, Table 7.2) tabulates ``L_D = 1/|T_D| − 1`` (in dB) from Eq. (7.13) and
    shapes the loop so that its magnitude exceeds ``L_D`` for every plant of the template: the
    classical QFT approximation ``|1 + L| ≈ 1 + |L|`` of the output-disturbance bound
    Eq. (7.3)/(5.14) (Houpis, Rasmussen & Garcia-Sanz 2006, §4). With ``L_i = L_0 · P_i/P_0``
    this is a floor on the nominal loop,
    ``|L_0| ≥ L_D − min_i 20 log10 |P_i/P_0|`` dB, the same at every phase.

    Parameters
    ----------
    template : Template
        Template at the design frequency (every point is used, not only the hull: the floor
        is set by the point of smallest relative magnitude, which is a hull vertex).
    floor_db : float
        ``L_D`` in dB, the floor on every plant's loop ``|L_i|`` (e.g. from
        :func:`npqft.specs.disturbance_loop_db`).
    phase_deg : array_like, optional
        Phase grid for ``intervals_db`` (drawing); default :func:`default_phase_grid`.

    Returns
    -------
    Bound
        Kind ``"output_disturbance_floor"``; ``level`` is the floor on ``|L_0|`` in dB and
        ``intervals_db`` is ``[[level, inf]]`` at every phase. ``allows`` is exact at any
        phase (within the 1e-7 dB tolerance of all bounds).

    Examples
    --------
    Two plants ``P_0`` and ``P_0/2``: the weaker one needs 6.02 dB more nominal loop gain.

    >>> t = Template(1.0, [1.0 + 0j, 0.5 + 0j], 1.0)
    >>> b = loop_magnitude_floor(t, 10.0, phase_deg=[-180.0, -90.0])
    >>> round(b.level, 3), bool(b.allows(-120.0, 16.1)), bool(b.allows(-120.0, 15.9))
    (16.021, True, False)
    """
    if not isinstance(template, Template):
        raise TypeError(f"template must be an npqft.templates.Template, got {describe(template)}")
    f = float(np.asarray(floor_db, dtype=float)) if np.ndim(floor_db) == 0 else None
    if f is None or not np.isfinite(f):
        raise ValueError(f"floor_db must be a finite number (dB), got {floor_db!r}")
    level = f - 20 * np.log10(np.abs(template.points / template.nominal)).min()
    ph = _phase_grid(phase_deg)
    iv = np.empty((ph.size, 1, 2))
    iv[..., 0], iv[..., 1] = level, np.inf
    ph.setflags(write=False)
    iv.setflags(write=False)
    spec = _FloorSpec(float(level))
    return Bound("output_disturbance_floor", float(template.freq), ph, iv, float(level), (spec,))


def input_disturbance(
    template: Template,
    du_mag: float,
    **grid: Any,
) -> Bound:
    """Input-disturbance bound ``|P_i/(1+L_i)| ≤ δ_U(ω)``, Eq. (5.16)."""
    d = check_positive(du_mag, "du_mag")
    p0 = abs(template.nominal)
    co = _single_point_coeffs(
        d, lambda r, c: (d * d * r * r, 2 * d * d * r * c, d * d - (r * p0) ** 2)
    )
    return _make_bound("input_disturbance", template, d, _grid(grid, "input_disturbance"), co)


def control_effort(
    template: Template,
    dc_mag: float,
    **grid: Any,
) -> Bound:
    """Control-effort bound ``|G/(1+L_i)| ≤ δ_C(ω)`` with ``G = L_0/P_0``, Eq. (5.17)."""
    d = check_positive(dc_mag, "dc_mag")
    p0 = abs(template.nominal)
    co = _single_point_coeffs(
        d, lambda r, c: (d * d * r * r - 1.0 / p0**2, 2 * d * d * r * c, d * d + 0 * r)
    )
    return _make_bound("control_effort", template, d, _grid(grid, "control_effort"), co)


def tracking(
    template: Template,
    delta_db: float,
    **grid: Any,
) -> Bound:
    """Tracking bound: spread of |L_i/(1+L_i)| over the template ≤ δ_R(ω), Eq. (5.15), Fig. 5.14.

    Every ordered pair (i, j) must satisfy ``|T_i| ≤ δ |T_j|`` (δ = 10^(δ_R/20)); each pair
    is one quadratic inequality in |L_0| (module docstring). Only the pairs that can be
    active are formed: with ``u = 1/q``, ``|T_i| = m/|u_i + m e^{jφ}|`` and
    ``|u_i + m e^{jφ}|² = |u_i|² + 2mRe(u_i e^{-jφ}) + m²``, so at each phase the plant of
    largest (smallest) |T| follows the lower (upper) envelope of the lines
    ``|u_i|² + 2mRe(u_i e^{-jφ})`` over m ≥ 0; these envelopes are found by a vectorised
    gift-wrapping walk, and on each m-segment where both envelope lines are fixed only
    that pair is formed (its forbidden interval clipped to the segment): O(n) pairs per
    phase instead of n², with the same result as the union over all pairs.

    Parameters
    ----------
    template : Template
    delta_db : float
        Allowed spread δ_R(ω) = |T_U| − |T_L| in dB (≥ 0), e.g. from
        :func:`npqft.specs.tracking_spread_db`.

    Examples
    --------
    >>> t = Template(1.0, [1.0 + 0j, 2.0 + 0j], 1.0)
    >>> b = tracking(t, 3.0, phase_deg=[0.0], points="all")
    >>> b.intervals_db.shape
    (1, 1, 2)
    """
    dd = float(delta_db)
    if not np.isfinite(dd) or dd < 0:
        raise ValueError(f"delta_db must be a finite number >= 0 dB, got {delta_db!r}")
    d2 = 10 ** (dd / 10.0)

    def coeffs(q, phi):
        # |T_i| = m / |u_i + m e^{jφ}|, u = 1/q; |u_i + m e|² = |u_i|² + 2 m β_i + m² with
        # β_i = Re(u_i e^{-jφ}). The nearest (largest |T|) and farthest (smallest |T|) u_i
        # along m ≥ 0 follow the lower / upper envelopes of the lines |u_i|² + 2 β_i m; on
        # each m-segment where both are fixed only that one pair can be active.
        u = 1.0 / q
        a = np.abs(u) ** 2
        beta = 2.0 * (u[np.newaxis, :] * np.exp(-1j * phi)[:, np.newaxis]).real
        ii, si = _envelope_lines(a, beta, upper=False)  # largest |T|
        jj, sj = _envelope_lines(a, beta, upper=True)  # smallest |T|
        ei = np.column_stack([si[:, 1:], np.full(si.shape[0], np.inf)])
        ej = np.column_stack([sj[:, 1:], np.full(sj.shape[0], np.inf)])
        over = (
            (si[:, :, None] < ej[:, None, :])
            & (sj[:, None, :] < ei[:, :, None])
            & (si < ei)[:, :, None]
            & (sj < ej)[:, None, :]
        )
        p, ka, kb = np.nonzero(over)
        i, j = ii[p, ka], jj[p, kb]
        seg_lo = np.maximum(si[p, ka], sj[p, kb])
        seg_hi = np.minimum(ei[p, ka], ej[p, kb])
        r, th = np.abs(q), np.angle(q)
        ri, rj = r[i], r[j]
        ci, cj = np.cos(phi[p] + th[i]), np.cos(phi[p] + th[j])
        A = (d2 - 1.0) * ri * ri * rj * rj
        B = 2.0 * ri * rj * (d2 * rj * ci - ri * cj)
        C = d2 * rj * rj - ri * ri
        lo, hi = _forbidden_from_quadratic(A, B, C)
        lo = np.maximum(lo, seg_lo[:, None])
        hi = np.minimum(hi, seg_hi[:, None])
        pp = np.repeat(p, lo.shape[-1])
        return _ragged_to_padded(pp, lo.ravel(), hi.ravel(), phi.size)

    return _make_bound("tracking", template, dd, _grid(grid, "tracking"), coeffs)


@dataclass(frozen=True)
class BoundKind:
    """One row of the table of QFT specification kinds (Eq. 5.13–5.17, 7.1–7.3).

    Shared by :func:`compute_bounds` (which builds the Nichols bound from ``construct`` and
    ``level``) and by :func:`npqft.verify.check_design` (which evaluates ``measure`` on
    every plant's closed loop and compares it with ``level``), so that a new kind is one
    row here.

    Attributes
    ----------
    name : str
    equation : str
        Where the thesis states it.
    construct : callable
        ``construct(template, level, **grid_options) -> Bound``.
    level : callable
        ``level(specs, freqs) -> ndarray``: the spec magnitude at ``freqs``, linear
        (tracking: the allowed spread δ_R in dB, clipped at 0); frequency-dependent levels
        (γ(ω), tables, transfer functions) are evaluated here.
    measure : callable
        ``measure(L, P, G) -> ndarray``: the closed-loop function whose magnitude the spec
        bounds, from loop, plant and controller responses (broadcasting arrays);
        for tracking, ``T``, whose spread over the plants is bounded.
    """

    name: str
    equation: str
    construct: Callable[..., Bound]
    level: Callable[[Any, np.ndarray], np.ndarray]
    measure: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]

    def applies(self, specs: Any, freqs) -> np.ndarray:
        """True at the frequencies inside this kind's band of ``specs`` (``specs.bands``).

        :func:`compute_bounds` builds the kind only there and
        :func:`npqft.verify.check_design` checks it only there.
        """
        w = np.asarray(freqs, dtype=float)
        in_band = getattr(specs, "in_band", None)
        return np.ones(w.shape, bool) if in_band is None else in_band(self.name, w)


def _t_of(L, P, G):
    return L / (1.0 + L)


def _s_of(L, P, G):
    return 1.0 / (1.0 + L)


BOUND_KINDS: dict[str, BoundKind] = {
    "stability": BoundKind(
        "stability",
        "Eq. (5.13), (7.1): |L/(1+L)| <= gamma",
        lambda t, lev, **kw: stability(t, lev, **kw),
        lambda specs, w: specs.magnitude("stability", w),
        _t_of,
    ),
    "tracking": BoundKind(
        "tracking",
        "Eq. (5.15), (7.2): spread of 20log|L/(1+L)| <= delta_R",
        lambda t, lev, **kw: tracking(t, lev, **kw),
        lambda specs, w: np.maximum(specs.tracking_spread_db(w), 0.0),
        _t_of,
    ),
    "output_disturbance": BoundKind(
        "output_disturbance",
        "Eq. (5.14), (7.3): |1/(1+L)| <= |T_D|",
        lambda t, lev, **kw: output_disturbance(t, lev, **kw),
        lambda specs, w: specs.magnitude("output_disturbance", w),
        _s_of,
    ),
    "input_disturbance": BoundKind(
        "input_disturbance",
        "Eq. (5.16): |P/(1+L)| <= delta_U",
        lambda t, lev, **kw: input_disturbance(t, lev, **kw),
        lambda specs, w: specs.magnitude("input_disturbance", w),
        lambda L, P, G: P / (1.0 + L),
    ),
    "control_effort": BoundKind(
        "control_effort",
        "Eq. (5.17): |G/(1+L)| <= delta_C",
        lambda t, lev, **kw: control_effort(t, lev, **kw),
        lambda specs, w: specs.magnitude("control_effort", w),
        lambda L, P, G: G / (1.0 + L),
    ),
    "sensor_noise": BoundKind(
        "sensor_noise",
        "Houpis et al. (2006) §3.7: |L/(1+L)| <= delta_n (noise to output)",
        lambda t, lev, **kw: sensor_noise(t, lev, **kw),
        lambda specs, w: specs.magnitude("sensor_noise", w),
        _t_of,
    ),
}


def compute_bounds(templates, specs, *, kinds=None, **grid: Any) -> BoundSet:
    """All bounds of :class:`npqft.specs.QFTSpecs` for each template.

    Parameters
    ----------
    templates : sequence of Template
        E.g. from :func:`npqft.templates.templates_from_frfset` (one Template is accepted).
    specs : npqft.specs.QFTSpecs
    kinds : sequence of str, optional
        A subset of ``specs.kinds``. A kind with a band (``specs.bands``) is built only at
        the design frequencies inside it (see :meth:`BoundKind.applies`); its entry is
        absent elsewhere (``BoundSet.of_kind`` gives ``None`` there).
    **grid
        The grid keywords of :class:`BoundGrid` (``phase_deg``, ``points``,
        ``step_deg``, ``step_db``), used for every kind; validated once here.

    Returns
    -------
    BoundSet
        One dict per template, kind → :class:`Bound`, for the kinds set in ``specs``
        (or the subset ``kinds``) that apply at its frequency; ``.bands`` holds the bands.
        :func:`npqft.loopshape.shape_loop`, :func:`npqft.loopshape.check_loop` and
        :func:`npqft.plot.plot_bounds` take it as is.

    Examples
    --------
    >>> from npqft.specs import QFTSpecs, disturbance_model
    >>> from npqft.templates import templates_from_responses
    >>> import numpy as np
    >>> w = np.array([1.0, 2.0])
    >>> tpl = templates_from_responses(w, np.array([k / (1j * w) for k in (1.0, 2.0)]))
    >>> specs = QFTSpecs(gamma=1.2, output_disturbance=disturbance_model(1.5, 0.5))
    >>> bs = compute_bounds(tpl, specs)
    >>> len(bs), list(bs[0]), bs[1]["stability"].freq
    (2, ['stability', 'output_disturbance'], 2.0)
    """
    from ..specs import QFTSpecs

    if not isinstance(specs, QFTSpecs):
        raise TypeError(f"specs must be an npqft.specs.QFTSpecs, got {describe(specs)}")
    if isinstance(templates, Template):
        templates = [templates]
    if not isinstance(templates, list) and hasattr(templates, "response"):
        raise TypeError(
            "templates must be a list of npqft.templates.Template, got an FRFSet: build them "
            "first with npqft.templates.templates_from_frfset(frfset, nominal=...)"
        )
    if isinstance(templates, (str, bytes)) or not hasattr(templates, "__iter__"):
        raise TypeError(
            f"templates must be a list of npqft.templates.Template, got {describe(templates)}"
        )
    templates = list(templates)
    if not templates:
        raise ValueError(
            "templates is empty: expected at least one npqft.templates.Template (one per "
            "design frequency, e.g. from templates_from_frfset)"
        )
    for i, t in enumerate(templates):
        if not isinstance(t, Template):
            raise TypeError(
                f"templates must hold npqft.templates.Template objects, got {describe(t)} "
                f"at index {i}"
            )
    use = specs.kinds if kinds is None else tuple(kinds)
    for k in use:
        if k not in specs.kinds:
            raise ValueError(f"kind {k!r} is not set in specs (set: {specs.kinds})")
    g = _grid(grid, "compute_bounds")
    kw = dict(vars(g), phase_deg=_phase_grid(g.phase_deg))  # phases validated once
    freqs = np.array([t.freq for t in templates], dtype=float)
    levels = {k: np.asarray(BOUND_KINDS[k].level(specs, freqs), dtype=float) for k in use}
    inside = {k: BOUND_KINDS[k].applies(specs, freqs) for k in use}
    out = []
    for i, t in enumerate(templates):
        here = [k for k in use if inside[k][i]]
        if not here:
            raise ValueError(
                f"no spec applies at the design frequency {freqs[i]:.4g} rad/s (bands "
                f"{specs.bands}); drop that frequency or widen a band"
            )
        out.append({k: BOUND_KINDS[k].construct(t, float(levels[k][i]), **kw) for k in here})
    bands = {k: v for k, v in specs.bands.items() if k in use}
    return BoundSet(out, freqs, bands=bands)
