"""The margins of :func:`npqft.verify.check_design` within the estimator's confidence discs.

On measured data the plants are estimates ``Ĝ_i(jω)``: a margin of a few tenths of a dB
on the estimates says nothing when the estimate itself is uncertain by a dB. For a
local-smoothing FRF set (coherence and ``meta["effective_bins"]``) every record's point is
replaced by itself and 12 points on the circle of its confidence disc
(:func:`npqft.templates.confidence_radius`, Jenkins & Watts 1968 §10.3; the polygon
circumscribes the disc, as :func:`npqft.templates.inflate_templates` does), and every spec
is evaluated on that set at the design frequencies: the worst margin any plant inside the
discs could have. Where it is negative while the margin on the estimates is not, the data
do not decide the spec (``DesignCheck.message`` says so; ``.ok`` is unchanged).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._margins import margins

__all__ = ["disc_margins", "disc_points", "estimate_discs", "undecided"]

_N_POINTS = 12


def estimate_discs(plants: Any, level: float | None) -> np.ndarray | None:
    """Confidence radii (records × design freqs) of a local-smoothing FRF set, else None."""
    if level is None:
        return None
    try:
        level = float(level)
    except (TypeError, ValueError):
        raise TypeError(f"confidence must be a number in (0, 1) or None, got {level!r}") from None
    if not 0.0 < level < 1.0:
        raise ValueError(f"confidence must lie in (0, 1) (or be None), got {level!r}")
    meta = getattr(plants, "meta", None) or {}
    if getattr(plants, "coherence", None) is None or meta.get("effective_bins") is None:
        return None  # models, templates or an estimator without a known number of averages
    from ..templates import confidence_radius

    r = np.asarray(confidence_radius(plants, level), dtype=float)
    return np.where(np.isfinite(r), r, 0.0)


def disc_points(response: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Every record's point and ``_N_POINTS`` on its disc (capped at 0.9 |Ĝ|), stacked."""
    g = np.asarray(response, dtype=complex)
    r = np.minimum(np.asarray(radius, dtype=float) / np.cos(np.pi / _N_POINTS), 0.9 * np.abs(g))
    ring = np.exp(2j * np.pi * np.arange(_N_POINTS) / _N_POINTS)
    return np.concatenate([g, *[g + a * r for a in ring]], axis=0)


def disc_margins(specs, plants, ps, g, F, confidence) -> dict | None:
    """Margins on the confidence discs of a local-smoothing FRF set (NaN between design
    frequencies), or None (see :mod:`._uncertain`)."""
    r = estimate_discs(plants, confidence) if ps.evaluate is None else None
    if r is None or r.shape != ps.response[:, ps.is_design].shape:
        return None
    w = ps.freqs[ps.is_design]
    pts = disc_points(ps.response[:, ps.is_design], r)
    at = margins(specs, w, pts, g[ps.is_design], F)
    out = {}
    for k, v in at.items():
        full = np.full(ps.freqs.size, np.nan)
        full[ps.is_design] = v
        out[k] = full
    return out


def worst(per_kind: dict) -> np.ndarray:
    """Worst margin over the kinds that apply per frequency (dB; NaN where none does)."""
    m = np.vstack(list(per_kind.values()))
    out = np.full(m.shape[1], np.nan)
    some = ~np.all(np.isnan(m), axis=0)
    out[some] = np.nanmin(m[:, some], axis=0)
    return out


def undecided(freqs: np.ndarray, per_kind: dict | None, confidence: float | None) -> str:
    """The spec a plant inside the confidence discs may miss, as a clause, or ''."""
    if per_kind is None:
        return ""
    dw = worst(per_kind)
    if not np.any(dw < -1e-9):
        return ""
    j = int(np.nanargmin(dw))
    kind = min(per_kind, key=lambda k: np.nan_to_num(per_kind[k][j], nan=np.inf))
    return (
        f"inside the estimates' {100 * confidence:g} % confidence discs {kind} may "
        f"miss by {-dw[j]:.3g} dB at {freqs[j]:.4g} rad/s (not decided by the data)"
    )
