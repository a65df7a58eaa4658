"""The vector margin ``min_ω |1 + L(jω)|`` (Fig. 11.4; Shenton & Petridis 2002)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from .._validate import as_increasing
from ..lti import freqresp

__all__ = ["VectorMargin", "vector_margin"]


@dataclass(frozen=True)
class VectorMargin:
    """Result of :func:`vector_margin`.

    Attributes
    ----------
    freqs : ndarray
        Frequencies, rad/s.
    distance : ndarray
        ``|1 + L(jω)|`` at each frequency; for a template (several loops per frequency)
        the worst (smallest) over its points.
    margin : float
        ``VM = min_ω |1 + L(jω)| = 1/‖S‖∞`` on this grid (the modulus margin).
    freq : float
        Where the minimum is, rad/s.
    level : float
        The required margin (0: only that the locus misses −1).
    ok : bool
        ``margin > level``.
    message : str
        One line: the margin, where, and what it means.
    """

    freqs: np.ndarray
    distance: np.ndarray
    margin: float
    freq: float
    level: float
    ok: bool
    message: str

    @property
    def sensitivity_peak_db(self) -> float:
        """``20 log10 ‖S‖∞ = −20 log10 VM`` in dB."""
        return math.inf if self.margin <= 0 else -20.0 * math.log10(self.margin)

    def table(self) -> pd.DataFrame:
        """One row per frequency: ω, ``|1 + L|`` and ``|S| = 1/|1 + L|``."""
        with np.errstate(divide="ignore"):
            s = 1.0 / self.distance
        return pd.DataFrame({"freq": self.freqs, "distance": self.distance, "abs_S": s})

    def summary(self) -> dict:
        """JSON-ready summary."""
        return {"ok": self.ok, "message": self.message, "margin": self.margin,
                "freq": self.freq, "level": self.level}  # fmt: skip


def vector_margin(L: Any, freqs: Any, *, level: float = 0.0) -> VectorMargin:
    """Vector (modulus) margin of a loop: ``VM = min_ω |1 + L(jω)|`` (Fig. 11.4).

    The distance of the Nyquist locus of ``L`` from the critical point −1; with
    ``S = 1/(1 + L)`` it is ``1/‖S‖∞`` (Shenton & Petridis 2002, the thesis' [171]).
    A vector margin ``VM`` guarantees a gain margin of at least ``1/(1 − VM)`` and a
    phase margin of at least ``2 arcsin(VM/2)``.

    Parameters
    ----------
    L : control.TransferFunction, callable of freqs, or array_like of complex
        The loop. An array holds its response at ``freqs``: shape ``(n_freq,)``, or
        ``(n_points, n_freq)`` for a template set (e.g. ``G·P_i`` over the LTIE points),
        in which case the worst point per frequency is taken.
    freqs : array_like
        Frequencies, rad/s (positive, increasing).
    level : float
        Required margin (``ok`` is ``margin > level``).

    Returns
    -------
    VectorMargin

    Examples
    --------
    >>> import control
    >>> vm = vector_margin(control.tf([1.0], [1.0, 1.0, 0.0]), np.geomspace(0.01, 100, 2001))
    >>> round(vm.margin, 4), round(vm.freq, 3)  # minimum at ω² = (1 + √3)/2
    (0.6813, 1.169)
    """
    w = as_increasing(freqs, "freqs")
    if isinstance(L, np.ndarray | list | tuple):
        resp = np.asarray(L, dtype=complex)
        if resp.ndim not in (1, 2) or resp.shape[-1] != w.size:
            raise ValueError(
                f"L as an array must have shape (n_freq,) or (n_points, n_freq) with "
                f"n_freq = len(freqs) = {w.size}, got shape {resp.shape}"
            )
    else:
        resp = freqresp(L, w)
    resp = np.atleast_2d(resp)
    if not np.all(np.isfinite(resp)):
        raise ValueError("L must be finite at every frequency (move freqs off poles on jω)")
    level = float(level)
    if not math.isfinite(level) or level < 0:
        raise ValueError(f"level must be a finite number >= 0, got {level!r}")
    dist = np.min(np.abs(1.0 + resp), axis=0)
    i = int(np.argmin(dist))
    vm, at = float(dist[i]), float(w[i])
    ok = vm > level
    if ok:
        gm = math.inf if vm >= 1 else 1.0 / (1.0 - vm)
        pm = math.degrees(2 * math.asin(min(vm / 2, 1.0)))
        msg = (f"vector margin {vm:.4g} at {at:.4g} rad/s (|S| peak {-20 * math.log10(vm):.3g} "
               f"dB): gain margin >= {gm:.3g}, phase margin >= {pm:.3g} deg")  # fmt: skip
    else:
        msg = (f"vector margin {vm:.4g} at {at:.4g} rad/s is not above {level:g}: the locus "
               f"passes too near -1; reduce the loop gain there or add phase lead")  # fmt: skip
    return VectorMargin(w, dist, vm, at, level, ok, msg)
