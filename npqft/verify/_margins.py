"""The margins :func:`npqft.verify.check_design` evaluates: one per spec kind, the
time-base check of ``G`` against ``plant_model``, and the ``|T| <= gamma`` sweep above the
design band (Eq. 5.13-5.17, 7.1-7.3)."""

from __future__ import annotations

from typing import Any

import control
import numpy as np

from .._validate import describe
from ..lti import closed_loop, freqresp
from ._plants import _PER_DECADE, PlantSet

__all__ = ["margins", "same_timebase", "sweep", "resonance_freqs", "db"]

_SWEEP_DECADES_ABOVE = 2.0  # stability sweep up to 100x the top design frequency


def db(x: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(np.abs(x))


def margins(specs: Any, w: np.ndarray, P: np.ndarray, g: np.ndarray, F: Any) -> dict:
    """Margin per spec kind from :data:`npqft.bounds.BOUND_KINDS` (dB, ≥ 0 met)."""
    from ..bounds import BOUND_KINDS

    L = g[np.newaxis, :] * P
    out: dict[str, np.ndarray] = {}
    for kind in specs.kinds:
        row = BOUND_KINDS[kind]
        level = row.level(specs, w)
        outside = ~row.applies(specs, w)  # not a requirement there: NaN
        m_db = db(row.measure(L, P, g[np.newaxis, :]))
        if kind == "tracking":
            out[kind] = np.where(outside, np.nan, level - (m_db.max(axis=0) - m_db.min(axis=0)))
            if F is not None:
                tu, tl = (
                    db(freqresp(specs.tracking_upper, w)),
                    db(freqresp(specs.tracking_lower, w)),
                )
                y = m_db + db(freqresp(F, w))[np.newaxis, :]
                band = np.minimum(tu - y.max(axis=0), y.min(axis=0) - tl)
                out["tracking_band"] = np.where(outside, np.nan, band)
        else:
            out[kind] = np.where(outside, np.nan, db(level) - m_db.max(axis=0))
    return out


def same_timebase(G: Any, plant_model: Any) -> None:
    """G and plant_model must share a time base to be put in one loop (not python-control's
    bare "incompatible timebases")."""
    if plant_model is None or not isinstance(G, control.LTI):
        return
    if not isinstance(plant_model, control.LTI):
        raise TypeError(
            f"plant_model must be a control.TransferFunction, got {describe(plant_model)}"
        )

    def base(sys: control.LTI) -> str:
        return f"discrete, dt = {sys.dt:g} s" if sys.isdtime(strict=True) else "continuous"

    if G.isdtime(strict=True) != plant_model.isdtime(strict=True) or (
        G.isdtime(strict=True) and G.dt != plant_model.dt
    ):
        raise ValueError(
            f"G ({base(G)}) and plant_model ({base(plant_model)}) must have the same time base "
            f"to close the loop; discretise the plant model (control.sample_system(plant_model, "
            f"dt)) or give a continuous G"
        )


def resonance_freqs(G: Any, systems: list, lo: float, hi: float, poles: Any = None) -> np.ndarray:
    """Frequencies at and around the lightly damped closed-loop poles of ``G·P`` (ζ < 0.3).

    A resonance narrower than the sweep's grid (80 points a decade) is missed by it: a
    closed-loop pair at ζ = 2e-4 (e.g. next to lightly damped plant zeros) peaks tens of dB
    above γ within 0.05 % of its frequency. For each such pole ``p`` the sweep also gets
    ``|Im p|`` and 16 points within ``±4 |Re p|`` of it; nothing for non-rational G or
    plants. ``poles``: the closed-loop poles per system when already known (e.g.
    :attr:`RobustStability.poles`).
    """
    if not isinstance(G, control.LTI) or not all(isinstance(P, control.LTI) for P in systems):
        return np.zeros(0)
    out = []
    for i, P in enumerate(systems):
        try:
            p = np.asarray(
                poles[i] if poles is not None else control.feedback(G * P, 1).poles(), complex
            )
        except Exception:  # an ill-posed loop: the grid alone
            continue
        if P.isdtime(strict=True) or G.isdtime(strict=True):
            dt = G.dt if G.isdtime(strict=True) else P.dt
            p = np.log(p[np.abs(p) > 0]) / dt
        wn = np.abs(p)
        keep = (np.abs(p.imag) > 0) & (np.abs(p.real) < 0.3 * wn)
        for pole in p[keep]:
            w0, sig = abs(pole.imag), max(abs(pole.real), 1e-12 * abs(pole.imag))
            out.append(w0 + sig * np.linspace(-4.0, 4.0, 17))
    if not out:
        return np.zeros(0)
    w = np.concatenate(out)
    return np.unique(w[(w >= lo) & (w <= hi)])


def sweep(G, specs, plants: PlantSet, plant_model, design_freqs, poles=None):
    """|T| ≤ γ from the lowest design frequency to 100× the top one, on models."""
    if plants.evaluate is None and plant_model is None:
        return None, None, "stability above the design band not checked: plants are data only"
    lo, hi = float(design_freqs[0]), float(design_freqs[-1]) * 10**_SWEEP_DECADES_ABOVE
    n = max(int(np.ceil(np.log10(hi / lo) * _PER_DECADE)), 2) + 1
    systems = plants.models if plants.evaluate is not None else [plant_model]
    extra = resonance_freqs(G, systems or [], lo, hi, poles if plants.evaluate else None)
    w = np.union1d(np.geomspace(lo, hi, n), extra)
    count = f"{n} points" + (
        f" + {extra.size} at lightly damped closed-loop poles" if extra.size else ""
    )
    if plants.evaluate is not None:
        P, what = plants.evaluate(w), "every plant model"
    else:
        P, what = freqresp(plant_model, w)[np.newaxis, :], "plant_model"
    T, _ = closed_loop(freqresp(G, w)[np.newaxis, :] * P)
    m = db(specs.magnitude("stability", w)) - db(T).max(axis=0)
    inside = specs.in_band("stability", w)
    if not inside.any():
        return None, None, "stability sweep: no sweep frequency inside the stability band"
    return w[inside], m[inside], f"|T| <= gamma on {what}, {lo:.3g}-{hi:.3g} rad/s ({count})"
