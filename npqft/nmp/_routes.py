"""The two routes of the minimum-phase split (private; see :mod:`npqft.nmp`).

Each route returns ``(mp_phase, allpass_phase, fit)`` on the data grid: the fit route
(thesis §7.6, §9.6: rational fit, delay included, and the FFT Hilbert transform of its
magnitude) and the Bode route (gain–phase integral on the non-uniform grid, §11.3.3).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Literal

import control
import numpy as np

from npqft import _search
from npqft._validate import check_int, check_positive, describe
from npqft.fit import FitResult, fit_frequency_response, warn_poor_fit
from npqft.fit._response import _delay_grid_size, _fit_at_delay, default_max_delay
from npqft.nmp._hilbert import bode_minimum_phase
from npqft.nmp._rational import _mp_phase_of_fit, _RationalSplit

#: Roots of the fitted model beyond ``_FAR`` times the top of the grid are split off the
#: Hilbert transform by the fit route and their minimum-phase phase added exactly (the
#: uniform Hilbert grid cannot resolve a root far above the band: before session 4 they
#: were kept up to 1e6 times the top, with errors up to 8e-4 rad in the band).
_FAR = 10.0


#: RHP zeros of a delay-free fit within ``_NEAR`` times the top of the grid suggest an
#: absorbed delay (``delay="auto"``).
_NEAR = 1e3


def _max_delay(w: np.ndarray) -> float:
    """The delay search range: :func:`npqft.fit.default_max_delay` (``pi / max(diff(w))``,
    the delays whose phase step between neighbours stays below pi, within 1..10 turns at
    the top frequency)."""
    return default_max_delay(w)


def _auto_fit(
    w: np.ndarray, h: np.ndarray, max_order: int, fit_tol: float, delay: Any = "auto"
) -> FitResult:
    """The lowest orders (and delay) whose relative RMS error is at most ``fit_tol``.

    The orders ``na = 1 .. max_order``, ``nb = na - 1, na`` are fitted in turn with the
    delay ``delay`` (0 for ``"auto"``) until one reaches ``fit_tol``.  With ``"auto"``,
    when that fit has right-half-plane zeros below ``1e3 * w[-1]`` (how a rational fit
    absorbs a delay: a Padé approximant's zeros) or no order reaches ``fit_tol``, the same
    orders (below the one reached) are fitted again with an estimated delay
    (:func:`_delay_fit`), kept where it halves the error; the first of those to reach
    ``fit_tol`` is the answer.  A minimum-phase fit that reaches
    ``fit_tol`` is returned at once, so minimum-phase data cost no delay search.
    """
    orders = [
        (nb, na)
        for na in range(1, max_order + 1)
        for nb in (na - 1, na)
        if nb + na + 1 <= w.size  # keep at least two real equations per unknown
    ]
    if not orders:
        raise ValueError(f"too few frequencies ({w.size}) to fit any model")
    auto = isinstance(delay, str) and delay == "auto"
    tmax = _max_delay(w)
    fits: list[FitResult] = []
    for nb, na in orders:
        r = fit_frequency_response(
            w, h, nb, na, delay=0.0 if auto else delay, max_delay=tmax, warn=False
        )
        fits.append(r)
        if r.error.relative_rms <= fit_tol:
            break
    best = min(fits, key=lambda f: f.error.relative_rms)
    reached = best.error.relative_rms <= fit_tol
    z = best.zeros
    # RHP zeros that act in the band (beyond 1e3 w_max: < 0.1 deg each there)
    absorbed = np.any((z.real > 0) & (np.abs(z) < _NEAR * w[-1]))
    if auto and not (reached and not absorbed):
        # lower orders only when a delay-free fit reached fit_tol (it is kept otherwise)
        for r0 in fits[:-1] if reached else fits:
            nb, na = r0.b.size - 1, r0.a.size - 1
            rd = _delay_fit(w, h, nb, na, tmax)
            cand = rd if rd.error.relative_rms < 0.5 * r0.error.relative_rms else r0
            if cand.error.relative_rms <= fit_tol:
                return cand
            if cand.error.relative_rms < best.error.relative_rms:
                best = cand
    if not best.ok:
        warn_poor_fit(best, stacklevel=5)
    return best


def _delay_fit(w: np.ndarray, h: np.ndarray, nb: int, na: int, max_delay: float) -> FitResult:
    """A fit with its delay estimated cheaply: the search of ``delay="estimate"`` (grid, then
    Brent on ``[0, max_delay]``) on the Levi + Sanathanan–Koerner cost without the
    Gauss–Newton stage (~10x cheaper; at the true delay of rational-times-delay data SK is
    already exact), then the complete fit at the delay found."""
    wt = 1.0 / np.abs(h) ** 2
    w0 = float(np.sqrt(w[0] * w[-1]))
    opts = {"n_iter": 0, "tol": 0.0, "n_sk": 10, "stable": False}
    T = _search.grid_then_brent(
        lambda v: _fit_at_delay(h, w, w0, wt, nb, na, v, **opts)[4],
        0.0,
        max_delay,
        n=_delay_grid_size(max_delay, float(w[-1])),
    )
    r = fit_frequency_response(w, h, nb, na, delay=T, warn=False)
    return dataclasses.replace(r, delay_estimated=True)


def _normalise_low(ap: np.ndarray, low_limit: float) -> np.ndarray:
    """Shift by a multiple of 2 pi so that the low-frequency limit lies in [-pi, pi)."""
    shift = -2 * np.pi * np.floor((low_limit + np.pi + 1e-9) / (2 * np.pi))
    return ap + shift


# --------------------------------------------------------------------------------------
# public drivers
# --------------------------------------------------------------------------------------
def _bode_route(
    w: np.ndarray,
    h: np.ndarray,
    *,
    end_slopes_db: tuple[float, float] | None = None,
    extend: Any = None,
    extend_decades: float = 2.0,
) -> tuple[np.ndarray, np.ndarray, None]:
    """``(mp_phase, allpass_phase, None)`` by Bode's gain–phase integral on ``w``."""
    mag = np.abs(h)
    if extend is None:
        mp_phase = bode_minimum_phase(w, mag, end_slopes_db=end_slopes_db)
    else:
        w_ext, mag_ext = _extend_magnitude(w, mag, extend, extend_decades)
        mp_phase = bode_minimum_phase(w_ext, mag_ext, at=w, end_slopes_db=end_slopes_db)
    ap = np.unwrap(np.angle(h)) - mp_phase
    return mp_phase, _normalise_low(ap, ap[0]), None


def _fit_route(
    w: np.ndarray,
    h: np.ndarray,
    *,
    orders: tuple[int, int] | None = None,
    fit: FitResult | None = None,
    max_order: int = 8,
    fit_tol: float = 1e-3,
    delay: Any = "auto",
    n_grid: int = 32768,
    grid: Literal["bilinear", "linear"] = "bilinear",
    w_max: float | None = None,
) -> tuple[np.ndarray, np.ndarray, FitResult]:
    """``(mp_phase, allpass_phase, fit)`` by a rational fit and the FFT Hilbert transform."""
    n_grid = check_int(n_grid, "n_grid", minimum=16)
    if grid not in ("bilinear", "linear"):
        raise ValueError(f"grid must be 'bilinear' or 'linear', got {grid!r}")
    if fit is not None:
        if not isinstance(fit, FitResult):
            raise TypeError(f"fit must be a FitResult, got {describe(fit)}")
        fitres = fit
    elif orders is not None:
        try:
            nb, na = orders
        except (TypeError, ValueError) as exc:
            raise ValueError(f"orders must be (nb, na), got {describe(orders)}") from exc
        auto = isinstance(delay, str) and delay == "auto"
        fitres = fit_frequency_response(
            w, h, nb, na, delay=0.0 if auto else delay, max_delay=_max_delay(w), warn=False
        )
        if auto and not fitres.error.relative_rms <= check_positive(fit_tol, "fit_tol"):
            fd = fit_frequency_response(
                w, h, nb, na, delay="estimate", max_delay=_max_delay(w), warn=False
            )
            if fd.error.relative_rms < 0.5 * fitres.error.relative_rms:
                fitres = fd
        if not fitres.ok:
            warn_poor_fit(fitres, stacklevel=4)
    else:
        max_order = check_int(max_order, "max_order", minimum=1)
        fitres = _auto_fit(w, h, max_order, check_positive(fit_tol, "fit_tol"), delay)
    split = _RationalSplit(fitres.b, fitres.a, float(np.sqrt(w[0] * w[-1])), far=_FAR * w[-1])
    mp_phase, mp_phase0 = _mp_phase_of_fit(split, w, n_grid, grid, w_max)
    # data phase on the branch of the model's continuous phase (delay included)
    ref = split.phase_P(w) - w * fitres.delay
    wrapped = np.angle(h)
    data_phase = wrapped + 2 * np.pi * np.round((ref - wrapped) / (2 * np.pi))
    low = split.phase_P(np.zeros(1))[0] - mp_phase0
    return mp_phase, _normalise_low(data_phase - mp_phase, low), fitres


def _extend_magnitude(
    w: np.ndarray, mag: np.ndarray, extend: Any, decades: Any
) -> tuple[np.ndarray, np.ndarray]:
    """Data magnitude continued by a model's beyond both ends (scaled to meet the data)."""
    decades = check_positive(decades, "extend_decades")
    if isinstance(extend, FitResult):
        model = extend
    elif isinstance(extend, control.TransferFunction):

        def model(x: np.ndarray) -> np.ndarray:
            return np.asarray(extend(1j * x), dtype=complex).ravel()
    elif callable(extend):
        model = extend
    else:
        raise TypeError(
            f"extend must be a control.TransferFunction, FitResult or callable, "
            f"got {describe(extend)}"
        )
    n = max(8, int(np.ceil(50 * decades)))
    lo = np.geomspace(w[0] * 10.0**-decades, w[0], n + 1)
    hi = np.geomspace(w[-1], w[-1] * 10.0**decades, n + 1)
    m_lo = np.abs(np.asarray(model(lo), dtype=complex).ravel())
    m_hi = np.abs(np.asarray(model(hi), dtype=complex).ravel())
    if m_lo.size != lo.size or m_hi.size != hi.size:
        raise ValueError("extend(w) must return one response per frequency")
    if not (np.all(np.isfinite(m_lo)) and np.all(np.isfinite(m_hi))) or np.any(
        np.r_[m_lo, m_hi] <= 0
    ):
        raise ValueError("extend's magnitude must be finite and > 0 beyond the grid")
    m_lo *= mag[0] / m_lo[-1]
    m_hi *= mag[-1] / m_hi[0]
    return np.r_[lo[:-1], w, hi[1:]], np.r_[m_lo[:-1], mag, m_hi[1:]]
