"""Nonparametric inverse compensation (§11.3.1): the swapped input/output estimate and a
realisable compensator Λ."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from .._validate import check_positive, describe
from ..lti import freqresp, siso_coefficients
from ._frf import FRF, FRFSet
from ._smoothing import estimate_frfset, local_smoothing

__all__ = ["inverse_estimate", "inverse_frfset", "InverseCompensator", "inverse_compensator"]


def inverse_estimate(u: Any, y: Any, dt: float, freqs: Any = None, **options: Any) -> FRF:
    """The swapped input/output local-smoothing estimate of §11.3.1: ``Λ̂ = Φ_uy/Φ_yy``.

    "When the output signal is used as an input signal and vice versa, the obtained model
    represents the inverse compensator" (§11.3.1). With ``y`` as the input of
    :func:`local_smoothing` and ``u`` as its output, the estimate is ``Φ_uy/Φ_yy``: the
    reciprocal of the H2 estimator ``Φ_yy/Φ_yu`` of ``P``, not of the H1 estimator
    ``Φ_yu/Φ_uu`` the thesis uses for ``P``. Their product is the squared coherence,
    ``Λ̂·P̂_H1 = |Φ_yu|²/(Φ_uu Φ_yy) = γ²`` (same windows, same records), so with output
    noise ``|Λ̂| ≈ γ²/|P|`` is biased low by the coherence.

    Parameters
    ----------
    u, y : array_like
        Plant input and output samples (one record).
    dt : float
        Sampling interval, s.
    freqs : array_like, optional
        Frequencies Ω, rad/s (as for :func:`local_smoothing`).
    **options
        ``width``, ``n_fft``, ``min_bins``, ``remove_mean`` of :func:`local_smoothing`.

    Returns
    -------
    FRF
        ``response`` is Λ̂; ``coherence`` the same γ² as the forward estimate;
        ``noise_spectrum`` the residual spectrum of ``u`` given ``y``; ``method``
        ``"local_smoothing_inverse"``.

    Examples
    --------
    >>> from scipy import signal
    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal(4096)
    >>> y = signal.lfilter([0.1], [1, -0.9], u) + 0.05 * rng.standard_normal(4096)
    >>> w = [1.0, 2.0, 4.0]
    >>> lam = inverse_estimate(u, y, 0.01, w, width=0.5)
    >>> p = local_smoothing(u, y, 0.01, w, width=0.5)
    >>> bool(np.allclose(lam.response * p.response, p.coherence))
    True
    """
    frf = local_smoothing(y, u, dt, freqs, **options)
    meta = dict(frf.meta, swapped=True)
    return FRF(frf.freqs, frf.response, frf.coherence, frf.noise_spectrum,
               "local_smoothing_inverse", meta)  # fmt: skip


def inverse_frfset(inputs: Any, outputs: Any, dt: float, freqs: Any, **options: Any) -> FRFSet:
    """:func:`inverse_estimate` for every record: the LTIE set of Λ̂ (§11.3.1).

    Parameters are those of :func:`estimate_frfset` with ``inputs``/``outputs`` the plant's
    (they are swapped here).

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> u = rng.standard_normal((3, 2048))
    >>> s = inverse_frfset(u, 2.0 * u, 0.01, [1.0, 2.0], width=0.5)
    >>> np.round(s.response.real, 6).tolist()
    [[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]]
    """
    s = estimate_frfset(outputs, inputs, dt, freqs, **options)
    return FRFSet(s.freqs, s.response, s.coherence, s.noise_spectrum, s.names,
                  "local_smoothing_inverse", dict(s.meta, swapped=True))  # fmt: skip


@dataclass(frozen=True)
class InverseCompensator:
    """Result of :func:`inverse_compensator`.

    Attributes
    ----------
    model : control.TransferFunction
        Λ(s), stable and proper.
    ok : bool
        Λ is stable and proper and matches ``1/P_mo`` below the roll-off.
    message : str
        What was built, or what went wrong.
    reflected_zeros, reflected_poles : int
        RHP zeros (poles) of the plant model mirrored into the LHP to form ``P_mo``.
    rolloff : float
        Roll-off corner, rad/s.
    rolloff_order : int
        Number of roll-off poles (the plant's relative degree, so that Λ is biproper).
    """

    model: control.TransferFunction
    ok: bool
    message: str
    reflected_zeros: int
    reflected_poles: int
    rolloff: float
    rolloff_order: int

    def summary(self) -> dict:
        """JSON-ready summary (Λ as numerator and denominator coefficients)."""
        num, den = siso_coefficients(self.model, "model")
        return {"ok": self.ok, "message": self.message, "num": num.tolist(),
                "den": den.tolist(), "reflected_zeros": self.reflected_zeros,
                "reflected_poles": self.reflected_poles, "rolloff": self.rolloff,
                "rolloff_order": self.rolloff_order}  # fmt: skip


def _mirror(roots: np.ndarray) -> tuple[np.ndarray, int]:
    rhp = roots.real > 0
    out = np.where(rhp, -roots.real + 1j * roots.imag, roots)
    return out, int(np.sum(rhp))


def inverse_compensator(
    plant: Any, rolloff: float, *, order: int | None = None
) -> InverseCompensator:
    """A realisable inverse compensator ``Λ = 1/P_mo`` with a roll-off (§11.3.1, Fig. 11.1).

    ``P_mo`` is the minimum-phase part of the rational plant model: RHP zeros and poles
    mirrored into the LHP (same magnitude on jω) with the sign that keeps ``P_mo(0) = P(0)``
    (the all-pass ``P/P_mo`` is 1 at ``s = 0``), any delay of a fit dropped. Its inverse
    is made proper by ``order`` poles at ``rolloff`` rad/s (default the relative degree of
    the plant, so ``Λ`` is biproper and ``P Λ`` is an all-pass times the roll-off):

    .. math:: Λ(s) = \\frac{1}{P_{mo}(s)}\\,\\frac{1}{(s/ω_r + 1)^r}.

    Zeros of the plant at ``s = 0`` (a differentiating plant) would give Λ a pole on the
    imaginary axis; they are moved to ``-rolloff/1000``.

    Parameters
    ----------
    plant : control.TransferFunction or npqft.fit.FitResult
        Rational plant model, e.g. the fitted nominal of §7.6 (``fit_frequency_response``).
    rolloff : float
        Roll-off corner ω_r, rad/s (> 0): above the design band, below where noise matters.
    order : int, optional
        Number of roll-off poles (≥ the plant's relative degree).

    Returns
    -------
    InverseCompensator

    Examples
    --------
    >>> P = control.tf([2.0, -2.0], [1.0, 3.0, 2.0])  # 2(s - 1)/((s + 1)(s + 2))
    >>> inv = inverse_compensator(P, 100.0)
    >>> inv.ok, inv.reflected_zeros, inv.rolloff_order
    (True, 1, 1)
    >>> w = np.array([0.1, 1.0, 10.0])
    >>> np.round(np.abs(freqresp(P * inv.model, w)), 3).tolist()  # |P Λ| ≈ 1 in band
    [1.0, 1.0, 0.995]
    """
    fit_delay = 0.0
    if hasattr(plant, "tf") and hasattr(plant, "delay"):
        fit_delay = float(plant.delay)
        plant = plant.tf
    if not isinstance(plant, control.TransferFunction):
        raise TypeError(f"plant must be a control.TransferFunction or a FitResult, got "
                        f"{describe(plant)}")  # fmt: skip
    if plant.isdtime(strict=True):
        raise ValueError("plant must be a continuous-time model (dt = 0)")
    wr = check_positive(rolloff, "rolloff")
    num, den = siso_coefficients(plant, "plant")
    num, den = np.trim_zeros(num, "f"), np.trim_zeros(den, "f")
    if num.size == 0:
        raise ValueError("plant must not be identically zero")
    k = num[0] / den[0]
    zr, pr = np.roots(num), np.roots(den)
    z, nz = _mirror(zr)
    p, np_ = _mirror(pr)
    # (s - z0) = -(z0 - s): each mirrored real RHP root flips the sign, so that the
    # all-pass P/P_mo is 1 at s = 0 (P_mo(0) = P(0))
    flips = sum(int(np.sum((r.real > 0) & (np.abs(r.imag) <= 1e-12 * np.abs(r)))) for r in (zr, pr))
    k = -k if flips % 2 else k
    # zeros far beyond the roll-off (a fit's near-zero leading coefficient) act as gains
    # in the band: (s - z) ≈ -z; dropping them keeps Λ free of absurdly fast poles
    far = np.abs(z) > 1e3 * wr
    k = k * np.prod(-z[far]).real if np.any(far) else k
    n_far = int(np.sum(far))
    z = z[~far]
    z = np.where(np.abs(z) < 1e-12 * max(1.0, wr), -wr / 1000.0, z)
    rel = int(den.size - 1 - z.size)
    r = rel if order is None else int(order)
    if r < rel:
        raise ValueError(f"order must be >= the plant's relative degree {rel}, got {order!r}")
    lam_num = np.real(np.poly(p)) / k
    lam_den = (
        np.real(np.polymul(np.poly(z), np.poly(np.full(r, -wr)) / wr**r))
        if r
        else np.real(np.poly(z))
    )
    lam = control.tf(lam_num, lam_den)
    stable = bool(np.all(np.roots(lam_den).real < 0)) if lam_den.size > 1 else True
    proper = lam_num.size <= lam_den.size
    ok = stable and proper
    notes = [f"Lambda = 1/P_mo with {r} roll-off pole(s) at {wr:g} rad/s"]
    if nz or np_:
        notes.append(f"{nz} RHP zero(s) and {np_} RHP pole(s) of the plant mirrored")
    if n_far:
        notes.append(f"{n_far} zero(s) beyond 1000 x the roll-off treated as gains")
    if fit_delay:
        notes.append(f"the fit's delay {fit_delay:g} s stays in the compensated plant")
    if not ok:
        notes.append("not realisable: " + ("unstable" if not stable else "improper"))
    return InverseCompensator(lam, ok, "; ".join(notes), nz, np_, wr, r)


def compensated_gain_error_db(plant: Any, compensator: InverseCompensator, freqs: Any) -> float:
    """Largest ``|20 log10|P Λ||`` on ``freqs`` (dB): how far ``P Λ`` is from an all-pass."""
    m = np.abs(freqresp(plant, freqs) * freqresp(compensator.model, freqs))
    return float(np.max(np.abs(20 * np.log10(m)))) if m.size else math.nan
