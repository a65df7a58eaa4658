"""Automatic loop shaping: minimum high-frequency gain subject to every bound (§7.7).

:func:`shape_loop` runs the steps of a Horowitz design in order: parse the structure,
bring the bounds to one :class:`~npqft.bounds.BoundSet`, warn where integral action
contradicts γ < 1, tabulate the bound distances (:class:`MarginTable`), build the
penalised cost (:class:`ShapingCost`), search it (:func:`npqft._search.search_box`),
tighten where the exact check falls short, and report.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from .._search import polish
from .._validate import describe
from ..bounds import BoundSet
from ..lti import siso_coefficients
from ._check import (
    LoopCheck,
    _deprecated,
)
from ._elements import ControllerStructure
from ._poly import companion_roots, polymul
from ._table import MarginTable

__all__ = ["LoopShape", "ShapingCost", "nominal_sign", "tighten_on_exact_check"]


@dataclass(frozen=True)
class LoopShape:
    """Result of :func:`shape_loop`.

    Attributes
    ----------
    controller : control.TransferFunction
        The shaped controller ``G(s)``.
    gain : float
        The overall (signed) gain ``k`` (``G = k·Π elements``).
    elements : tuple of (str, tuple)
        The tuned elements ``(kind, params)``.
    check : LoopCheck
        Exact check of the final loop against the bounds (and the dense-grid peak).
    high_frequency_gain : float
        ``k_hf`` of ``G`` (the minimised objective).
    ok : bool
        All bounds met (``bound_margin_db >= margin_db``, up to 1e-3 dB) and, when
        ``nominal_tf`` was given, the nominal closed loop stable and its ``|T0|`` peak
        within γ (or ``peak_db``) on the dense grid. False after a poor nominal fit.
    message : str
        What happened: which bound is missed where and by how much, the closed-loop pole
        that makes the loop unstable, notes on the nominal, and what to try.
    nominal_peak_db, nominal_peak_freq : float
        Peak of the nominal ``|L0/(1+L0)|`` (dB) and where (rad/s), on the dense grid of
        :func:`npqft.loopshape.dense_peak` (NaN without ``nominal_tf``).
    """

    controller: control.TransferFunction
    gain: float
    elements: tuple
    check: LoopCheck
    high_frequency_gain: float
    ok: bool
    message: str
    nominal_peak_db: float = math.nan
    nominal_peak_freq: float = math.nan

    @property
    def success(self) -> bool:
        """Deprecated: use :attr:`ok`."""
        _deprecated("LoopShape.success", "LoopShape.ok")
        return self.ok

    def summary(self) -> dict:
        """JSON-ready summary."""
        return {
            "ok": self.ok,
            "message": self.message,
            "gain": self.gain,
            "elements": [[k, list(p)] for k, p in self.elements],
            "high_frequency_gain": self.high_frequency_gain,
            "nominal_peak_db": None if math.isnan(self.nominal_peak_db) else self.nominal_peak_db,
            "nominal_peak_freq": None
            if math.isnan(self.nominal_peak_freq)
            else self.nominal_peak_freq,
            "check": self.check.summary(),
        }


_PEAK_CAP_DB = 60.0


class ShapingCost:
    """The penalised cost of :func:`shape_loop` at a search point ``x``.

    ``log10 k_hf`` (Horowitz's objective) plus ``1e3·`` the penalties: squared bound
    shortfalls (tabulated distances below ``slack`` dB), ``1e2·`` the stability excess
    ``max Re(p_k)/(|p_k| + ω_1)`` over the nominal closed-loop poles (negative when
    stable: a slope to descend where a pass/fail flag gives none), and the squared excess
    of the nominal ``|T0|`` over ``peak_db`` on a dense grid (capped at 60 dB, and the cap
    where the loop is unstable, so that stable points always win); plus a step of 100 so that
    every feasible point beats every infeasible one. Outside the box: 1e9.
    """

    def __init__(
        self,
        structure: ControllerStructure,
        freqs: np.ndarray,
        p0: np.ndarray,
        table: MarginTable,
        slack: float,
        nominal_tf: Any = None,
        peak_db: float | None = None,
    ):
        self.structure, self.table, self.slack = structure, table, float(slack)
        self.s, self.p0 = 1j * freqs, p0
        self.w_ref = float(freqs[0])
        self.plant = None if nominal_tf is None else siso_coefficients(nominal_tf, "nominal_tf")
        self.peak_db = peak_db
        self.w_top = float(freqs[-1]) * 1000.0
        self.s_coarse = 1j * np.geomspace(freqs[0], freqs[-1] * 1e6, 61)
        self._last: tuple[bytes, dict] | None = None
        self._dense: tuple[float, np.ndarray] | None = None

    def _at(self, x: np.ndarray) -> dict:
        """What every term needs at ``x``, computed once per search point: the element
        polynomials and, lazily, the characteristic polynomial (the optimiser asks for
        the same point's violation, stability and peak in turn)."""
        key = np.asarray(x, dtype=float).tobytes()
        if self._last is None or self._last[0] != key:
            self._last = (key, {"polys": self.structure.element_polynomials(x)})
        return self._last[1]

    def violation(self, x: np.ndarray) -> float:
        """Sum of squared tabulated shortfalls below ``slack`` (dB²)."""
        L = self.structure.response(x, self.s, self._at(x)["polys"]) * self.p0
        m = self.table.margins(np.degrees(np.angle(L)), 20 * np.log10(np.abs(L)))
        return float(np.sum(np.maximum(0.0, self.slack - m) ** 2))

    def characteristic(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(G_num·P_num, G_den·P_den + G_num·P_num)``."""
        at = self._at(x)
        if "char" not in at:
            gn, gd = self.structure.polynomials(x, at["polys"])
            pn, pd = self.plant
            num = polymul(gn, pn)
            at["char"] = (num, np.polyadd(polymul(gd, pd), num))
        return at["char"]

    def closed_loop_poles(self, x: np.ndarray) -> np.ndarray:
        """Poles of the nominal closed loop ``L0/(1+L0)``."""
        char = self.characteristic(x)[1]
        if char[0] == 0:
            char = np.trim_zeros(char, "f")
        return companion_roots(char) if char.size > 1 else np.zeros(0, complex)

    def stability_excess(self, x: np.ndarray) -> float:
        """``max Re(p)/(|p| + ω_1)`` over the closed-loop poles (< 0 when stable)."""
        r = self.closed_loop_poles(x)
        return float(np.max(r.real / (np.abs(r) + self.w_ref))) if r.size else -1.0

    def peak_excess(self, x: np.ndarray) -> float:
        """Excess in dB of the nominal ``|T0|`` over ``peak_db`` on a dense grid from the
        lowest design frequency to ``max(1000·ω_max, 10·ω_c)`` (400 points; ``ω_c`` the
        highest 0 dB crossing of ``|L0|`` on a coarse grid up to ``10^6·ω_max``)."""
        num, den = self.characteristic(x)
        sc = self.s_coarse
        with np.errstate(divide="ignore", invalid="ignore"):
            lc = np.abs(np.polyval(num, sc) / np.polyval(np.polysub(den, num), sc))
            above = np.flatnonzero(~(lc < 1.0))
            top = (
                max(self.w_top, 10.0 * float(self.s_coarse[above[-1]].imag))
                if above.size
                else self.w_top
            )
            s = self._dense_s(top)
            t = np.abs(np.polyval(num, s) / np.polyval(den, s))
        t = np.where(np.isfinite(t), t, 1e12)
        return float(np.max(np.maximum(0.0, 20 * np.log10(np.maximum(t, 1e-300)) - self.peak_db)))

    def _dense_s(self, top: float) -> np.ndarray:
        """``j·geomspace(ω_1, top, 400)``, kept for the last ``top`` (mostly ``w_top``)."""
        if self._dense is None or self._dense[0] != top:
            self._dense = (top, 1j * np.geomspace(self.w_ref, top, 400))
        return self._dense[1]

    def __call__(self, x: np.ndarray) -> float:
        st = self.structure
        if np.any(x < st.lo) or np.any(x > st.hi):
            return 1e9
        pen = self.violation(x)
        bad = pen > 0
        if self.plant is not None:
            excess = self.stability_excess(x)
            u = max(0.0, excess + 1e-4)
            pen += 1e2 * u
            bad = bad or u > 0
            if self.peak_db is not None:
                # |T0| -> inf at the stability edge: capped, so that every unstable point
                # costs more than every stable one
                pk = min(self.peak_excess(x), _PEAK_CAP_DB) if excess < 0 else _PEAK_CAP_DB
                pen += pk**2
                bad = bad or pk > 0
        return st.log_k_hf(x, self._at(x)["polys"]) + 1e3 * pen + (1e2 if bad else 0.0)


def nominal_sign(freqs: np.ndarray, p0: np.ndarray, nominal_tf: Any = None) -> tuple[float, str]:
    """Sign of the nominal plant's low-frequency gain, and a note when it is negative.

    With ``nominal_tf``: the sign of the ratio of the lowest nonzero coefficients
    (``P ≈ (b_m/a_n)·s^(m-n)`` as ``s → 0``). Otherwise from the data at the two lowest
    design frequencies: the type ``n`` from the magnitude slope (−20n dB/decade) and a
    phase more than 135° away from ``−90n`` degrees means a negative gain
    (e.g. a heat exchanger, −180° with a flat magnitude).

    Examples
    --------
    >>> w = np.array([0.01, 0.02])
    >>> nominal_sign(w, -2.0 / (1j * w + 1) ** 2)[0], nominal_sign(w, 1 / (1j * w) ** 2)[0]
    (-1.0, 1.0)
    """
    if nominal_tf is not None:
        num, den = siso_coefficients(nominal_tf, "nominal_tf")
        b, a = np.trim_zeros(num, "b"), np.trim_zeros(den, "b")
        if b.size == 0 or a.size == 0 or b[-1] / a[-1] > 0:
            return 1.0, ""
        return -1.0, "nominal_tf has a negative low-frequency gain"
    if freqs.size < 2:
        return 1.0, ""
    slope = (20 * np.log10(abs(p0[1]) / abs(p0[0]))) / (20 * np.log10(freqs[1] / freqs[0]))
    n = round(-slope)
    dev = (np.degrees(np.angle(p0[0])) + 90.0 * n + 180.0) % 360.0 - 180.0
    if abs(dev) <= 135.0:
        return 1.0, ""
    return -1.0, (
        f"the nominal has phase {np.degrees(np.angle(p0[0])):.0f} deg at {freqs[0]:.4g} rad/s "
        f"with a magnitude slope of {20 * slope:.0f} dB/decade: a negative gain"
    )


def _nominal_model(nominal_tf: Any) -> tuple[Any, list[str], bool]:
    """``(tf, notes, trusted)``: a FitResult gives its ``.tf``; a poor fit is not trusted."""
    if nominal_tf is None:
        return None, [], True
    notes, trusted = [], True
    if hasattr(nominal_tf, "tf") and hasattr(nominal_tf, "ok"):
        if not nominal_tf.ok:
            trusted = False
            notes.append(
                f"nominal_tf is a poor fit (relative RMS error "
                f"{nominal_tf.error.relative_rms:.3g} > {nominal_tf.ok_rms:g}): the closed-loop "
                f"stability check on it says nothing about the plant; refit with other orders "
                f"or a delay before trusting this loop"
            )
        nominal_tf = nominal_tf.tf
    if not isinstance(nominal_tf, control.LTI):
        raise TypeError(
            f"nominal_tf must be a control.TransferFunction or an npqft.fit.FitResult, got "
            f"{describe(nominal_tf)}"
        )
    p = np.asarray(nominal_tf.poles())
    if p.size and np.max(p.real) > 0:
        notes.append(
            f"nominal_tf is open-loop unstable (pole at {p[np.argmax(p.real)]:.3g}); if it is "
            f"a fit of a stable plant the fit is poor: stability was checked on this model"
        )
    return nominal_tf, notes, trusted


def _warn_integral_action(struct: ControllerStructure, bset: BoundSet) -> None:
    gam = [
        float(b.level)
        for d in bset
        for b in d.values()
        if getattr(b, "kind", "") == "stability"
        and isinstance(getattr(b, "level", None), (int, float))
    ]
    if gam and min(gam) < 1.0 and struct.n_integrators > 0:
        warnings.warn(
            f"a stability bound has gamma = {min(gam):g} < 1, but the structure has integral "
            f"action: |L/(1+L)| -> 1 > gamma as w -> 0, so the spec cannot hold below the "
            f"lowest design frequency",
            UserWarning,
            stacklevel=3,
        )


def tighten_on_exact_check(
    cost: ShapingCost, x: np.ndarray, check: Any, margin_db: float, mag_step: float
) -> tuple[np.ndarray, LoopCheck]:
    """Where the exact check falls short of the tabulated one, demand more slack and polish
    again (3 rounds at most; a round that does not improve the worst margin is dropped)."""
    chk = check(x)
    for _ in range(3):
        short = float(margin_db - np.min(chk.bound_margin_db))
        if short <= 0 or cost(x) >= 1e2:
            break
        cost.slack += short + 0.5 * float(mag_step)
        x_new, _ = polish(cost, x)
        chk_new = check(x_new)
        if np.min(chk_new.bound_margin_db) <= np.min(chk.bound_margin_db):
            break
        x, chk = x_new, chk_new
    return x, chk
