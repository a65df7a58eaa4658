"""Tracking and disturbance models (§5.5–5.7, Eq. 5.6–5.12, §7.5, Eq. 7.9–7.13).

The tracking models follow the standard QFT recipe of the thesis (Houpis et al.): an upper
model ``T_U`` is a second-order system with the required overshoot and settling time
(Eq. 5.7–5.8), a lower model ``T_L`` a non-oscillatory second-order system chosen from ζ and
a steady-state error (ω_n = 2ζ/e_ss), each optionally multiplied by extra zeros ``1 + s/ω_x``
or poles ``1/(1 + s/ω_x)`` to widen the band between them (§5.6). The disturbance model is
Eq. (5.12), the Laplace transform of the step response ``e^{-at} cos(bt)`` of Eq. (5.9).
All models are :class:`control.TransferFunction`.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
from scipy import optimize, signal
from scipy.optimize import brentq

from .._validate import as_1d_float, check_in_range, check_positive, describe
from ..lti import freqresp

# --------------------------------------------------------------------------------------
# second-order relations (Eq. 5.6-5.8, 7.9)
# --------------------------------------------------------------------------------------


def zeta_from_overshoot(overshoot: float) -> float:
    """Damping ratio of a second-order system with a given step overshoot, Eq. (5.7).

    ``OS = exp(-ζπ/√(1-ζ²))`` inverted: ``ζ = -ln(OS) / √(π² + ln²(OS))``.

    Parameters
    ----------
    overshoot : float
        Fractional overshoot in (0, 1) (0.1 means 10 %).

    Returns
    -------
    float
        ζ in (0, 1).

    Examples
    --------
    >>> round(zeta_from_overshoot(0.1), 4)
    0.5912
    """
    os_ = check_in_range(overshoot, "overshoot", 0.0, 1.0, closed=False)
    lg = np.log(os_)
    return float(-lg / np.sqrt(np.pi**2 + lg**2))


def overshoot_from_zeta(zeta: float) -> float:
    """Fractional step overshoot of a second-order system, Eq. (5.7) (0 for ζ ≥ 1)."""
    z = check_positive(zeta, "zeta")
    if z >= 1.0:
        return 0.0
    return float(np.exp(-z * np.pi / np.sqrt(1.0 - z**2)))


def natural_frequency_from_settling(
    zeta: float, settling_time: float, factor: float = 4.0
) -> float:
    """Natural frequency from the settling time, Eq. (5.8): ``ω_n = factor / (ζ t_s)``.

    The thesis uses ``factor = 4`` ("2 % criterion"; strictly ``-ln 0.02 = 3.91``).
    Its worked example (§5.5.1) OS = 0.1, t_s = 3 s gives ζ = 0.5912 and ω_n = 2.2555 rad/s
    only when the *unrounded* ζ = 0.591155 is used (the rounded 0.5912 gives 2.2553).

    Examples
    --------
    >>> z = zeta_from_overshoot(0.1)
    >>> round(natural_frequency_from_settling(z, 3.0), 4)
    2.2555
    """
    z = check_positive(zeta, "zeta")
    ts = check_positive(settling_time, "settling_time")
    k = check_positive(factor, "factor")
    return k / (z * ts)


def second_order(zeta: float, wn: float) -> control.TransferFunction:
    """``ω_n² / (s² + 2ζω_n s + ω_n²)``, Eq. (5.10) / (7.9)."""
    z = check_positive(zeta, "zeta")
    w = check_positive(wn, "wn")
    return control.tf([w**2], [1.0, 2.0 * z * w, w**2])


def _check_corner_list(values: Sequence[float] | None, name: str) -> np.ndarray:
    if values is None:
        return np.zeros(0)
    a = np.atleast_1d(np.asarray(values, dtype=float))
    if a.ndim != 1 or np.any(~np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(
            f"{name} must be positive finite corner frequencies, got {describe(values)}"
        )
    return a


def add_zeros_poles(
    model: control.TransferFunction,
    zeros: Sequence[float] | None = None,
    poles: Sequence[float] | None = None,
) -> control.TransferFunction:
    """Multiply a model by ``Π(1 + s/ω_z)`` / ``Π(1 + s/ω_p)`` (unit DC gain), §5.6.

    A zero on the upper model or a pole on the lower model widens the band
    ``δ_R = |T_U| - |T_L|`` above the corner frequency.

    Parameters
    ----------
    model : control.TransferFunction
        Model to modify.
    zeros, poles : sequence of float, optional
        Corner frequencies ω_x in rad/s (positive: left-half-plane roots ``-ω_x``).
    """
    z = _check_corner_list(zeros, "zeros")
    p = _check_corner_list(poles, "poles")
    out = model
    for wz in z:
        out = out * control.tf([1.0 / wz, 1.0], [1.0])
    for wp in p:
        out = out * control.tf([1.0], [1.0 / wp, 1.0])
    return out


def upper_tracking_model(
    overshoot: float,
    settling_time: float,
    *,
    zeros: Sequence[float] | None = None,
    poles: Sequence[float] | None = None,
    factor: float = 4.0,
) -> control.TransferFunction:
    """Upper tracking model T_U from overshoot and settling time, Eq. (5.6)–(5.10).

    Examples
    --------
    >>> tu = upper_tracking_model(0.1, 3.0)
    >>> [round(float(c), 3) for c in tu.den[0][0]]
    [1.0, 2.667, 5.087]
    """
    z = zeta_from_overshoot(overshoot)
    wn = natural_frequency_from_settling(z, settling_time, factor)
    return add_zeros_poles(second_order(z, wn), zeros, poles)


def step_peak(
    model: control.TransferFunction, *, t_end: float = 20.0, n: int = 40001
) -> tuple[float, float]:
    """Overshoot above 1 and peak time of the unit-step response, from its partial fractions.

    ``y(t) = Σ_k r_k/p_k (e^{p_k t} − 1)`` for a strictly proper model with simple nonzero
    poles (the tracking models of Eq. 7.9–7.11), evaluated exactly on ``n`` uniform times in
    ``[0, t_end]``; the peak is the largest sample (time resolution ``t_end/(n − 1)``).

    Parameters
    ----------
    model : control.TransferFunction
        SISO, strictly proper, simple nonzero poles, unit DC gain (the overshoot is
        ``max y − 1``).
    t_end : float
        Horizon in seconds (must contain the peak).
    n : int
        Number of samples.

    Returns
    -------
    overshoot, peak_time : float

    Examples
    --------
    Eq. (5.6): ``M_p = exp(−ζπ/√(1−ζ²))`` at ``t_p = π/(ω_n √(1−ζ²))``.

    >>> os_, tp = step_peak(second_order(0.5, 2.0))
    >>> round(os_, 4), round(tp, 3)
    (0.163, 1.814)
    """
    if not isinstance(model, control.TransferFunction):
        raise TypeError(f"model must be a control.TransferFunction, got {describe(model)}")
    te = check_positive(t_end, "t_end")
    if int(n) != n or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n!r}")
    num, den = np.squeeze(model.num[0][0]), np.squeeze(model.den[0][0])
    if np.atleast_1d(num).size >= np.atleast_1d(den).size:
        raise ValueError(f"model must be strictly proper, got {model}")
    r, p, _ = signal.residue(num, den)
    if np.any(np.abs(p) < 1e-12):
        raise ValueError(f"model must have no pole at s = 0, got poles {p}")
    t = np.linspace(0, te, int(n))
    y = np.real(np.sum((r / p)[:, None] * (np.exp(np.outer(p, t)) - 1), axis=0))
    return float(y.max() - 1.0), float(t[np.argmax(y)])


@dataclass(frozen=True)
class UpperTrackingFit:
    """Result of :func:`upper_tracking_from_peak`.

    Attributes
    ----------
    model : control.TransferFunction
        ``T_U`` = second order (Eq. 7.9) × extra zeros/poles.
    zeta, wn : float
        Damping and natural frequency (rad/s) of the second-order part.
    overshoot, peak_time : float
        What ``model`` achieves (:func:`step_peak`).
    success : bool
        Whether the Nelder–Mead search converged.
    """

    model: control.TransferFunction
    zeta: float
    wn: float
    overshoot: float
    peak_time: float
    success: bool


def upper_tracking_from_peak(
    overshoot: float,
    peak_time: float,
    *,
    zeros: Sequence[float] | None = None,
    poles: Sequence[float] | None = None,
    x0: tuple[float, float] = (0.69, 2.9),
    t_end: float = 20.0,
) -> UpperTrackingFit:
    """T_U with a prescribed step overshoot and peak time, keeping given extra zeros/poles.

    The thesis' T_U (Eq. 7.11) factors as the second-order model of Eq. (7.9) times one
    extra zero and pole (§5.6): ``ω_n²/(s² + 2ζω_n s + ω_n²) · (1 + s/ω_z)/(1 + s/ω_p)``.
    With the extra factors the closed forms of Eq. (5.6)–(5.8) no longer hold, so ``(ζ, ω_n)``
    are solved numerically (Nelder–Mead on ``log ζ, log ω_n``, relative squared errors) for the
    requested overshoot and peak time of the exact step response (:func:`step_peak`).

    Parameters
    ----------
    overshoot : float
        Peak overshoot above the final value (e.g. 0.17 for 17 %).
    peak_time : float
        Time of the peak in seconds.
    zeros, poles : sequence of float, optional
        Extra corner frequencies ω_x (rad/s), as in :func:`add_zeros_poles`.
    x0 : (float, float)
        Start (ζ, ω_n).
    t_end : float
        Horizon of the step responses, seconds.

    Returns
    -------
    UpperTrackingFit

    Examples
    --------
    Without extra factors it is Eq. (5.6)–(5.7) inverted: ζ = 0.5 gives 16.3 % at
    ``π/(ω_n√(1 − ζ²))``.

    >>> fit = upper_tracking_from_peak(0.163, 1.8138, x0=(0.6, 1.5))
    >>> round(fit.zeta, 3), round(fit.wn, 2)
    (0.5, 2.0)
    """
    os_ = check_positive(overshoot, "overshoot")
    tp = check_positive(peak_time, "peak_time")
    z = _check_corner_list(zeros, "zeros")
    p = _check_corner_list(poles, "poles")
    if len(x0) != 2 or not all(np.isfinite(v) and v > 0 for v in x0):
        raise ValueError(f"x0 must be (zeta, wn) with both > 0, got {x0!r}")
    target = (os_, tp)

    def model(zeta, wn):
        return add_zeros_poles(second_order(zeta, wn), z, p)

    sol = optimize.minimize(
        lambda x: np.sum(
            (np.subtract(step_peak(model(*np.exp(x)), t_end=t_end), target) / target) ** 2
        ),
        np.log(list(x0)),
        method="Nelder-Mead",
        options={"xatol": 1e-7, "fatol": 1e-14},
    )
    zeta, wn = np.exp(sol.x)
    tu = model(zeta, wn)
    got = step_peak(tu, t_end=t_end)
    return UpperTrackingFit(
        tu, float(zeta), float(wn), float(got[0]), float(got[1]), bool(sol.success)
    )


def lower_tracking_model(
    zeta: float,
    steady_state_error: float,
    *,
    zeros: Sequence[float] | None = None,
    poles: Sequence[float] | None = None,
) -> control.TransferFunction:
    """Non-oscillatory lower tracking model T_L, §5.5.1: ``ω_n = 2ζ / e_ss``.

    ``ω_n = 2ζ/e_ss`` is the velocity-error relation of a type-1 second-order loop. The
    thesis applies it with ``e_ss`` as a plain number: "ζ = 0.9, e_ss = 2 %" gives
    ω_n = 0.9 rad/s (so 2 % enters as 2), and §7.5 "ζ = 0.9, e_ss = 1.4" gives ω_n = 1.2857 rad/s,
    i.e. Eq. (7.12) ``1.653/(s² + 2.314 s + 1.653)``. Pass the number the same way.

    The second argument is **not a settling time**: ``lower_tracking_model(0.9, 5.0)`` has
    ω_n = 0.36 rad/s and settles (2 %) in about 13 s. For the slowest allowed step given by
    its settling time ``t_s`` use
    ``second_order(zeta, natural_frequency_from_settling(zeta, t_s))`` (what the design
    page does with ``lower_settling_time``).

    Examples
    --------
    >>> tl = lower_tracking_model(0.9, 1.4)
    >>> [round(float(c), 3) for c in tl.den[0][0]]
    [1.0, 2.314, 1.653]
    """
    z = check_positive(zeta, "zeta")
    if z < 1.0 / np.sqrt(2.0):
        raise ValueError(
            f"zeta must be >= 0.707 for a non-oscillatory lower model (§5.5.1), got {zeta!r}"
        )
    ess = check_positive(steady_state_error, "steady_state_error")
    return add_zeros_poles(second_order(z, 2.0 * z / ess), zeros, poles)


def disturbance_model(a: float, b: float) -> control.TransferFunction:
    """Output-disturbance model T_D = (s² + a s)/((s + a)² + b²), Eq. (5.12) / (7.13).

    Its step response is ``e^{-at} cos(bt)`` (Eq. 5.9).

    Examples
    --------
    >>> td = disturbance_model(1.5, 0.5)
    >>> [round(float(c), 3) for c in td.den[0][0]]
    [1.0, 3.0, 2.5]
    """
    a_ = check_positive(a, "a")
    b_ = float(b)
    if not np.isfinite(b_) or b_ < 0:
        raise ValueError(f"b must be a finite number >= 0, got {b!r}")
    return control.tf([1.0, a_, 0.0], [1.0, 2.0 * a_, a_**2 + b_**2])


# --------------------------------------------------------------------------------------
# frequency-domain numbers (ω_b, ω_h, Table 7.2)
# --------------------------------------------------------------------------------------


def _freqresp(model, freqs: np.ndarray) -> np.ndarray:
    """Complex response of a model (TF/SS, continuous or discrete, or callable) at ``freqs``."""
    if not (isinstance(model, control.LTI) or callable(model)):
        raise TypeError(
            f"model must be a control.TransferFunction or callable, got {describe(model)}"
        )
    return freqresp(model, freqs)


def _freqs_arg(freqs, old: dict, where: str):
    """``freqs``, or the deprecated keyword ``w`` (DeprecationWarning)."""
    if "w" in old:
        warnings.warn(
            f"{where}: the argument w is deprecated, use freqs", DeprecationWarning, stacklevel=3
        )
        if freqs is not None:
            raise TypeError(f"{where}: give freqs or w, not both")
        freqs = old.pop("w")
    if old:
        raise TypeError(f"{where}: unexpected keyword argument {next(iter(old))!r}")
    if freqs is None:
        raise TypeError(f"{where}: missing the argument freqs (rad/s)")
    return freqs


def magnitude_db(model, freqs=None, **old) -> np.ndarray:
    """``20 log10 |model(jω)|`` at ``freqs`` (rad/s).

    Examples
    --------
    >>> import control
    >>> round(float(magnitude_db(control.tf([10.0], [1.0]), [1.0])[0]), 6)
    20.0
    """
    ww = as_1d_float(_freqs_arg(freqs, old, "magnitude_db"), "freqs")
    return 20.0 * np.log10(np.abs(_freqresp(model, ww)))


def bandwidth(model, level_db: float = -3.0, *, w_max: float = 1e4) -> float:
    """First frequency above 0 where ``20 log10|T(jω)|`` falls to ``level_db``.

    ``level_db = -3`` gives ω_b and ``-12`` gives ω_h of §7.5. For Eq. (7.11) the −12 dB
    frequency is 6.2249 rad/s (thesis 6.223); the −3 dB frequency comes out 3.389 rad/s,
    not the printed 3.073 (see the Chapter 7 notebook for the discussion).

    Raises
    ------
    ValueError
        If the magnitude never crosses ``level_db`` below ``w_max``.
    """
    lev = float(level_db)
    w = np.logspace(-6, np.log10(check_positive(w_max, "w_max")), 4000)
    m = magnitude_db(model, w) - lev
    idx = np.flatnonzero((m[:-1] > 0) & (m[1:] <= 0))
    if idx.size == 0:
        raise ValueError(f"the magnitude never falls to level_db={level_db!r} below w_max={w_max}")
    i = int(idx[0])
    f = lambda x: float(magnitude_db(model, [x])[0] - lev)  # noqa: E731
    return float(brentq(f, w[i], w[i + 1], xtol=1e-12))
