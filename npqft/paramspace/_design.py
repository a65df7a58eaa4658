"""The feasible region and the max-Ki PI/PID of Sect. 6.4 (Eq. 6.3), private."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import control
import numpy as np
from scipy import optimize

from .._validate import as_increasing, check_int, describe
from ._frf import as_frf, interpolate_frf
from ._loci import check_gm, check_kd, check_pm, first_branch, gain_margin_locus, phase_margin_locus
from ._margins import evaluate_margins, margins, no_crossover_error

__all__ = ["FeasibleRegion", "PIDesign", "feasible_region", "pi_design"]


@dataclass(frozen=True)
class FeasibleRegion:
    """Controllers on a (Kp, Ki) grid labelled by their margins, evaluated directly.

    Arrays ``feasible``, ``gm_db``, ``pm_deg``, ``stable`` have shape
    ``(ki_grid.size, kp_grid.size)`` (rows: Ki, columns: Kp, as for ``contourf``).
    """

    kp_grid: np.ndarray
    ki_grid: np.ndarray
    feasible: np.ndarray
    gm_db: np.ndarray
    pm_deg: np.ndarray
    stable: np.ndarray
    gm_spec: float
    pm_spec: float
    kd: float = 0.0
    kd_ratio: float | None = None
    decided: np.ndarray | None = None
    """Where the FRF's frequency range decides the margins (crossovers inside it)."""

    @property
    def ok(self) -> bool:
        """Whether any grid point meets both margins."""
        return bool(self.feasible.any())

    @property
    def message(self) -> str:
        n = int(self.feasible.sum())
        und = 0 if self.decided is None else int((~self.decided).sum())
        extra = (
            f"; {und} point(s) undecided (a crossover outside the FRF's frequencies)" if und else ""
        )
        if n:
            return f"{n} of {self.feasible.size} grid points meet GM and PM{extra}"
        return (
            f"no grid point meets GM >= {self.gm_spec:g} dB and PM >= {self.pm_spec:g} deg"
            f"{extra}; widen kp_grid/ki_grid, relax the margins or extend the FRF"
        )

    def table(self):
        """Long table: one row per grid point (kp, ki, gm_db, pm_deg, stable, feasible)."""
        import pandas as pd

        KP, KI = np.meshgrid(self.kp_grid, self.ki_grid)
        cols = {"kp": KP, "ki": KI, "gm_db": self.gm_db, "pm_deg": self.pm_deg}
        cols.update(stable=self.stable, feasible=self.feasible)
        return pd.DataFrame({k: np.ravel(v) for k, v in cols.items()})

    def summary(self) -> dict:
        return {
            "gm_spec_db": self.gm_spec,
            "pm_spec_deg": self.pm_spec,
            "kp_range": [float(self.kp_grid[0]), float(self.kp_grid[-1])],
            "ki_range": [float(self.ki_grid[0]), float(self.ki_grid[-1])],
            "feasible_points": int(self.feasible.sum()),
            "ok": self.ok,
        }


def _json_float(v) -> float | None:
    """A float for JSON: None for NaN or infinity (no crossover / undecided)."""
    v = float(v)
    return v if np.isfinite(v) else None


def _kd_of(ki: np.ndarray, kd: float, kd_ratio: float | None) -> np.ndarray | float:
    return kd if kd_ratio is None else kd_ratio * np.asarray(ki)


def _label(w, g, KP, KI, gm, pm, kd, kd_ratio):
    KP, KI = np.asarray(KP, dtype=float), np.asarray(KI, dtype=float)
    m = evaluate_margins(w, g, KP, KI, np.asarray(_kd_of(KI, kd, kd_ratio), dtype=float))[0]
    with np.errstate(invalid="ignore"):
        feas = m.stable & (m.gm_db >= gm) & (m.pm_deg >= pm)
    return m, feas


def feasible_region(
    freqs: Any,
    response: Any = None,
    gm_db: float | None = None,
    pm_deg: float | None = None,
    kp_grid: Any = None,
    ki_grid: Any = None,
    *,
    kd: float = 0.0,
    kd_ratio: float | None = None,
) -> FeasibleRegion:
    """Label a (Kp, Ki) grid by evaluating GM, PM and stability of ``K G`` directly.

    The thesis does not give a labelling rule for the regions cut out by the loci
    (Fig. 6.4); here every grid point is checked with :func:`margins`, so the loci are
    only drawn, never trusted. Feasible: stable, ``GM >= gm_db`` and ``PM >= pm_deg``.

    Parameters
    ----------
    freqs, response : array_like
        The plant FRF, or an FRF object in place of ``freqs`` (then the rest by keyword).
    gm_db, pm_deg : float
        Required margins (dB > 0; degrees in (0, 180)).
    kp_grid, ki_grid : array_like
        Increasing grid values (Kp may be negative; Ki >= 0).
    kd, kd_ratio : float
        Fixed derivative gain, or fixed ``Kd/Ki`` (PID).

    Returns
    -------
    FeasibleRegion
    """
    w, g = as_frf(freqs, response)
    gm, pm = check_gm(gm_db), check_pm(pm_deg)
    kd, kd_ratio = check_kd(kd, kd_ratio)
    if kp_grid is None or ki_grid is None:
        raise TypeError("kp_grid and ki_grid are required (increasing grid values)")
    kpg = as_increasing(kp_grid, "kp_grid", positive=False)
    kig = as_increasing(ki_grid, "ki_grid", positive=False)
    if kig[0] < 0:
        raise ValueError(f"ki_grid must be >= 0, got {float(kig[0])!r}")
    KP, KI = np.meshgrid(kpg, kig)
    m, feas = _label(w, g, KP, KI, gm, pm, kd, kd_ratio)
    decided = ~np.isnan(m.gm_db)  # margins are NaN exactly where undecided
    if not decided.any():
        raise no_crossover_error(w)
    return FeasibleRegion(
        kpg, kig, feas, m.gm_db, m.pm_deg, m.stable, gm, pm, kd, kd_ratio, decided
    )


@dataclass(frozen=True)
class PIDesign:
    """A PI (or PID) from the parameter-space method, ``K(s) = Kp + Ki/s + Kd s``."""

    kp: float
    ki: float
    kd: float
    gm_db: float
    """Achieved gain margin [dB] (evaluated on the loop)."""
    pm_deg: float
    """Achieved phase margin [deg]."""
    phase_crossover: float
    gain_crossover: float
    gm_spec: float
    pm_spec: float
    ok: bool
    message: str
    region: FeasibleRegion | None = None

    @property
    def controller(self) -> control.TransferFunction:
        """``K(s) = (Kd s² + Kp s + Ki)/s`` (ideal PID; PI when ``kd = 0``)."""
        if self.kd == 0.0:
            return control.tf([self.kp, self.ki], [1.0, 0.0])
        return control.tf([self.kd, self.kp, self.ki], [1.0, 0.0])

    def summary(self) -> dict:
        """JSON-ready dict (NaN/inf, i.e. no crossover or no design, become None)."""
        keys = ("kp", "ki", "kd", "gm_db", "pm_deg", "phase_crossover", "gain_crossover")
        out = {k: _json_float(getattr(self, k)) for k in keys}
        out.update(gm_spec_db=self.gm_spec, pm_spec_deg=self.pm_spec)
        out.update(ok=bool(self.ok), message=self.message)
        return out


def _auto_box(w, g, gm, pm, kd, kd_ratio):
    """Search box from the first Ki > 0 branches of both loci (10 % / 25 % margins)."""
    kps, kis = [], []
    for locus, spec in ((gain_margin_locus, {"gm_db": gm}), (phase_margin_locus, {"pm_deg": pm})):
        kp, ki = locus(w, g, kd=kd, kd_ratio=kd_ratio, **spec)
        idx = first_branch(ki)
        kps.append(kp[idx])
        kis.append(ki[idx])
    kp_all, ki_all = np.concatenate(kps), np.concatenate(kis)
    if ki_all.size == 0:
        raise ValueError(
            "neither locus has a branch with Ki > 0 inside the FRF: check the sign of the "
            "plant's DC gain (negate the response for a reverse-acting plant) and that "
            "freqs reach the phase crossover"
        )
    lo, hi = float(kp_all.min()), float(kp_all.max())
    pad = 0.1 * max(hi - lo, abs(hi), abs(lo), 1e-300)
    return (lo - pad, hi + pad), (0.0, 1.25 * float(ki_all.max()))


def _range(rg, name, nonneg=False):
    try:
        lo, hi = (float(v) for v in rg)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (low, high) with low < high, got {rg!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi) or (nonneg and lo < 0):
        extra = " and low >= 0" if nonneg else ""
        raise ValueError(f"{name} must be (low, high) with low < high{extra}, got {rg!r}")
    return lo, hi


def _bisect_edge(feas, lo: float, hi: float, rtol: float) -> float:
    """Largest Ki in [lo, hi] with ``feas`` true, by bisection (``feas(lo)`` is true)."""
    while hi - lo > rtol * max(hi, 1e-300):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feas(mid) else (lo, mid)
    return lo


def _refine(w, g, region: FeasibleRegion, rtol: float) -> tuple[float, float, bool]:
    """The max-Ki point: the best grid columns, then Brent on the bisected upper edge.

    Returns ``(kp, ki, touches_top)``; ``touches_top`` when the region reaches the top
    of the Ki grid (the maximum may lie above the box).
    """
    gm, pm, kd, kd_ratio = region.gm_spec, region.pm_spec, region.kd, region.kd_ratio
    kpg, kig, F = region.kp_grid, region.ki_grid, region.feasible
    top = np.where(F.any(axis=0), kig.size - 1 - np.argmax(F[::-1], axis=0), -1)
    j = int(top.max())
    cols = np.flatnonzero(top == j)
    if j == kig.size - 1:
        return float(kpg[cols[0]]), float(kig[j]), True
    hi = float(kig[j + 1])
    starts = [float(kig[i]) for i in sorted({j, max(j - 1, 0), max(j - 3, 0), 0}, reverse=True)]

    def edge(kp: float) -> float:
        def feas(ki: float) -> bool:
            return bool(_label(w, g, kp, ki, gm, pm, kd, kd_ratio)[1])

        for lo in starts:  # a feasible lower end of the bracket at this kp
            if feas(lo):
                up, step = hi, hi - float(kig[j])
                while feas(up):  # the edge can peak above the grid between columns
                    lo, up, step = up, up + step, 2.0 * step
                return _bisect_edge(feas, lo, up, rtol)
        # no feasible Ki at this kp: a finite value below every feasible edge (Ki >= 0),
        # so that the bounded Brent search never meets inf - inf
        return -hi

    best_kp = float(kpg[cols[len(cols) // 2]])
    best_ki = edge(best_kp)
    a, b = float(kpg[max(cols[0] - 1, 0)]), float(kpg[min(cols[-1] + 1, kpg.size - 1)])
    res = optimize.minimize_scalar(
        lambda kp: -edge(kp), bounds=(a, b), method="bounded", options={"xatol": 1e-7 * (b - a)}
    )
    if np.isfinite(res.fun) and -res.fun > best_ki:
        best_kp, best_ki = float(res.x), float(-res.fun)
    return best_kp, best_ki, False


def pi_design(
    freqs: Any,
    response: Any = None,
    gm_db: float | None = None,
    pm_deg: float | None = None,
    *,
    kd: float = 0.0,
    kd_ratio: float | None = None,
    kp_range: tuple[float, float] | None = None,
    ki_range: tuple[float, float] | None = None,
    grid: int | tuple[int, int] = 61,
    dense_freqs: Any = None,
    rtol: float = 1e-9,
) -> PIDesign:
    """The PI (or PID) with the largest Ki meeting GM and PM (Sect. 6.4, Eq. 6.3).

    Search:

    1. Box: unless given, Kp spans the first ``Ki > 0`` branches of the GM and PM loci
       (Eq. 6.2) plus 10 %, and Ki runs from 0 to 1.25 times their largest Ki.
    2. Grid: ``grid`` Kp x Ki points labelled by :func:`feasible_region` (margins
       evaluated directly on the loop).
    3. Edge refinement: the upper edge ``Ki_max(Kp)`` of the region is found by
       bisection on Ki (relative tolerance ``rtol``) and maximised over Kp between the
       neighbours of the best grid column by bounded Brent (``scipy.optimize.
       minimize_scalar``). The returned point is the feasible end of the bisection, so
       its margins meet the specification (one of them with equality to ~``rtol``).

    Parameters
    ----------
    freqs, response : array_like
        Plant FRF (rad/s, complex) or an FRF object in place of ``freqs``.
    gm_db, pm_deg : float
        Required gain margin [dB, > 0] and phase margin [deg, in (0, 180)].
    kd : float
        Fixed derivative gain (PID); ``kd_ratio``: fixed ``Kd/Ki`` instead.
    kp_range, ki_range : (float, float), optional
        The search box (``ki_range`` low >= 0).
    grid : int or (int, int)
        Grid points along Kp and Ki.
    dense_freqs : array_like, optional
        Interpolate the FRF onto these first (:func:`interpolate_frf`, cubic).
    rtol : float
        Relative tolerance of the edge bisection.

    Returns
    -------
    PIDesign
        ``ok`` is False (with a message) when no grid point is feasible.

    Examples
    --------
    >>> w = np.logspace(-2, 1.5, 3000)
    >>> g = np.exp(-1j * w) / (1j * w + 1.0)
    >>> d = pi_design(w, g, gm_db=6.0, pm_deg=45.0)
    >>> d.ok, bool(d.gm_db >= 6.0 - 1e-6 and d.pm_deg >= 45.0 - 1e-6)
    (True, True)
    """
    w, g = as_frf(freqs, response)
    if dense_freqs is not None:
        g = interpolate_frf(w, g, dense_freqs=dense_freqs)
        w = as_increasing(dense_freqs, "dense_freqs")
    gm, pm = check_gm(gm_db), check_pm(pm_deg)
    kd, kd_ratio = check_kd(kd, kd_ratio)
    if g[0].real <= 0:
        raise ValueError(
            f"the plant's lowest-frequency response has Re G = {g[0].real:.4g} <= 0 at "
            f"{w[0]:g} rad/s: check the sign of the DC gain (a PI with Ki > 0 needs "
            "G(0) > 0; negate the response for a reverse-acting plant)"
        )
    nkp, nki = (grid, grid) if np.ndim(grid) == 0 else tuple(grid)
    nkp, nki = check_int(nkp, "grid", minimum=5), check_int(nki, "grid", minimum=5)
    if not (np.isfinite(rtol) and 0 < rtol < 0.1):
        raise ValueError(f"rtol must lie in (0, 0.1), got {describe(rtol)}")
    if kp_range is None or ki_range is None:
        auto_kp, auto_ki = _auto_box(w, g, gm, pm, kd, kd_ratio)
    kp_lo, kp_hi = _range(kp_range, "kp_range") if kp_range is not None else auto_kp
    ki_lo, ki_hi = _range(ki_range, "ki_range", True) if ki_range is not None else auto_ki
    region = feasible_region(
        w,
        g,
        gm,
        pm,
        np.linspace(kp_lo, kp_hi, nkp),
        np.linspace(ki_lo, ki_hi, nki),
        kd=kd,
        kd_ratio=kd_ratio,
    )
    nan = float("nan")
    if not region.ok:
        return PIDesign(nan, nan, nan, nan, nan, nan, nan, gm, pm, False, region.message, region)
    best_kp, best_ki, touches_top = _refine(w, g, region, rtol)
    kd_v = float(_kd_of(best_ki, kd, kd_ratio))
    m = margins(w, g, best_kp, best_ki, kd_v)
    ok = bool(m.stable and m.gm_db >= gm * (1 - 1e-6) and m.pm_deg >= pm * (1 - 1e-6))
    if best_ki <= 0.0:
        ok, msg = (
            False,
            (
                "only Ki = 0 is feasible and decided: every PI with Ki > 0 in the box has a "
                f"crossover outside freqs [{float(w[0]):g}, {float(w[-1]):g}] rad/s or fails "
                "the margins; measure lower frequencies or use extend_low_frequency"
            ),
        )
    elif touches_top:
        ok, msg = False, f"the region reaches the top of ki_range ({ki_hi:g}); raise ki_range"
    elif kd_v != 0.0 and not np.isfinite(m.gm_db):
        ok, msg = (
            False,
            (
                f"Kp = {best_kp:.4g}, Ki = {best_ki:.4g}, Kd = {kd_v:.4g}: the loop has no phase "
                f"crossover inside freqs [{float(w[0]):g}, {float(w[-1]):g}] rad/s, so the gain "
                "margin is not decided by the data (the derivative lifts the phase, and the "
                "crossover may lie above the data); measure higher frequencies or check the "
                "margins on a model"
            ),
        )
    elif ok:
        msg = (
            f"Kp = {best_kp:.4g}, Ki = {best_ki:.4g}: GM = {float(m.gm_db):.3f} dB, "
            f"PM = {float(m.pm_deg):.3f} deg"
        )
    else:
        msg = "the refined edge point failed the margins; use a finer grid"
    return PIDesign(
        best_kp,
        best_ki,
        kd_v,
        float(m.gm_db),
        float(m.pm_deg),
        float(m.phase_crossover),
        float(m.gain_crossover),
        gm,
        pm,
        ok,
        msg,
        region,
    )
