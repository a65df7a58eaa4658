"""Estimator uncertainty of local-smoothing estimates: confidence discs and inflated
templates (Chapter 11 extension; Eq. 3.19/3.20 in the standard reading)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import stats

from .._validate import check_int, describe
from ._template import Template, TemplateSet

__all__ = ["confidence_radius", "inflate_templates"]


def _effective_bins(frfset: Any, effective_bins: Any) -> np.ndarray:
    if effective_bins is None:
        effective_bins = (getattr(frfset, "meta", None) or {}).get("effective_bins")
        if effective_bins is None:
            raise ValueError(
                "frfset.meta has no 'effective_bins' (not a local-smoothing estimate): pass "
                "effective_bins= (the number of independent averages per frequency)"
            )
    n = np.broadcast_to(np.asarray(effective_bins, dtype=float), frfset.response.shape[-1:])
    if not np.all(np.isfinite(n)) or np.any(n <= 1):
        raise ValueError(f"effective_bins must be finite and > 1 at every frequency, got {n}")
    return n


def confidence_radius(
    frfset: Any, level: float = 0.95, *, effective_bins: Any = None
) -> np.ndarray:
    """Radius of the confidence disc around each local-smoothing estimate ``Ĝ(jω)``.

    For a smoothed spectral estimate with ``n`` independent averages (``effective_bins``,
    ``(ΣW)²/ΣW²`` of :func:`npqft.ident.local_smoothing`) the error ``Ĝ − G`` is
    asymptotically circular complex Gaussian, and (Jenkins & Watts 1968, §10.3; Bendat &
    Piersol 2010, Eq. 9.90) the disc

    .. math:: |G − Ĝ|^2 \\le \\frac{2}{2n − 2} F_{2, 2n−2}(p)\\,
              \\frac{1 − \\hat γ^2}{\\hat γ^2}\\,|Ĝ|^2

    holds the true response with probability ``p`` (``level``). The factor
    ``(1 − γ²)/γ² |Ĝ|² = Φ_v/Φ_uu`` is the noise-to-input ratio; for large ``n`` the radius
    tends to ``σ √(−ln(1 − p))`` with ``σ² = |G|² (1 − γ²)/(n γ²)``, twice the
    ``Var|Ĝ|`` of Eq. (3.20) read as Bendat & Piersol's ``(1 − γ²)/(2 n γ²)|G|²``.

    Parameters
    ----------
    frfset : npqft.ident.FRFSet or npqft.ident.FRF
        A local-smoothing estimate (``coherence`` and ``meta["effective_bins"]`` used).
    level : float
        Coverage probability ``p`` of each disc, in (0, 1).
    effective_bins : float or array_like, optional
        Independent averages per frequency (default from ``frfset.meta``).

    Returns
    -------
    ndarray
        Radii, the shape of ``frfset.response`` (NaN where the coherence is undefined).

    Examples
    --------
    >>> from npqft.ident import FRFSet
    >>> s = FRFSet(np.array([1.0]), np.array([[1.0 + 0j]]), np.array([[0.5]]),
    ...            np.array([[1.0]]), meta={"effective_bins": np.array([1000.0])})
    >>> round(float(confidence_radius(s, 0.95)[0, 0]), 4)  # ≈ sqrt(-ln 0.05 / 1000)
    0.0548
    """
    if not hasattr(frfset, "response") or not hasattr(frfset, "coherence"):
        raise TypeError(f"frfset must be an FRFSet or FRF, got {describe(frfset)}")
    p = float(level)
    if not 0.0 < p < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    n = _effective_bins(frfset, effective_bins)
    g = np.asarray(frfset.response, dtype=complex)
    coh = np.asarray(frfset.coherence, dtype=float)
    dof = 2.0 * n - 2.0
    f = stats.f.ppf(p, 2.0, dof)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(coh > 0, (1.0 - coh) / coh, np.inf)
    return np.sqrt(2.0 / dof * f * ratio) * np.abs(g)


def inflate_templates(
    templates: TemplateSet,
    frfset: Any,
    level: float = 0.95,
    *,
    n_points: int = 12,
    effective_bins: Any = None,
) -> TemplateSet:
    """Templates grown by each estimate's confidence disc (estimator uncertainty).

    Every record's point ``Ĝ_i(jω)`` is replaced by itself and ``n_points`` points on the
    circle of radius ``r_i(ω)`` of :func:`confidence_radius` around it (scaled by
    ``1/cos(π/n_points)`` so that the polygon circumscribes the disc). The nominal and its
    phase branch are kept, so bounds of the inflated set are directly comparable. A disc
    that would reach the origin is capped at ``0.9 |Ĝ_i|`` (the Nichols chart has no
    point at ``|P| = 0``).

    Parameters
    ----------
    templates : TemplateSet
        Templates of ``frfset`` (``templates_from_frfset(frfset, ...)``), same frequencies.
    frfset : npqft.ident.FRFSet
    level : float
        Coverage of each disc (see :func:`confidence_radius`).
    n_points : int
        Points on each circle (>= 4).
    effective_bins : optional
        As for :func:`confidence_radius`.

    Returns
    -------
    TemplateSet

    Examples
    --------
    >>> from npqft.ident import FRFSet
    >>> from npqft.templates import templates_from_frfset
    >>> s = FRFSet(np.array([1.0]), np.array([[1.0 + 0j], [2.0 + 0j]]),
    ...            np.array([[0.9], [0.9]]), np.zeros((2, 1)),
    ...            meta={"effective_bins": np.array([20.0])})
    >>> ts = inflate_templates(templates_from_frfset(s), s, 0.9, n_points=8)
    >>> len(ts[0]), bool(ts[0].nominal == templates_from_frfset(s)[0].nominal)
    (18, True)
    """
    m = check_int(n_points, "n_points", minimum=4)
    if not isinstance(templates, TemplateSet) or len(templates) != len(frfset.freqs):
        raise ValueError(
            f"templates must be a TemplateSet with one template per frfset frequency "
            f"({len(frfset.freqs)}), got {describe(templates)}"
        )
    if not np.allclose(templates.freqs, frfset.freqs, rtol=1e-9):
        raise ValueError("templates and frfset must share their frequencies")
    r = confidence_radius(frfset, level, effective_bins=effective_bins)
    g = np.asarray(frfset.response, dtype=complex)
    r = np.minimum(np.nan_to_num(r, nan=0.0, posinf=np.inf) / math.cos(math.pi / m),
                   0.9 * np.abs(g))  # fmt: skip
    ring = np.exp(2j * np.pi * np.arange(m) / m)
    out = []
    for k, t in enumerate(templates):
        pts = np.concatenate([g[:, k], (g[:, k, None] + r[:, k, None] * ring).ravel()])
        out.append(Template(t.freq, pts, t.nominal, t.nominal_phase_deg, name=t.name))
    return TemplateSet(out)
