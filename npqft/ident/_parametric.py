"""Parametric identification: ARX, ARMAX, OE and Box–Jenkins models (thesis §2.2, Ch. 3).

The general SISO model structure of Ljung (1999, *System Identification: Theory for the
User*, 2nd ed., §4.2, Eq. 4.33) is

.. math::  A(q)\\,y(t) = \\frac{B(q)}{F(q)}\\,u(t - n_k) + \\frac{C(q)}{D(q)}\\,e(t)

with polynomials in the delay operator :math:`q^{-1}` (``A = 1 + a_1 q^{-1} + ...``,
``B = b_1 + b_2 q^{-1} + ...``). ARX has ``C = D = F = 1`` and is a linear least-squares
problem (Ljung §7.3, Eq. 7.34); ARMAX (``D = F = 1``), OE (``A = C = D = 1``) and BJ
(``A = 1``) are fitted by the prediction-error method (Ljung §7.2, §10.2): the sum of
squared one-step prediction errors ``ε = (D/C)(A y − (B/F) u)`` is minimised by
``scipy.optimize.least_squares`` (trust-region reflective, Gauss–Newton like), started
from an ARX estimate. No well-kept Python library covers all four (statsmodels has ARMAX
only as regression with ARMA errors); the implementation here is plain scipy.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
from scipy import optimize, signal

from .._validate import as_1d_float, check_positive

__all__ = ["ParametricModel", "arx", "armax", "oe", "bj"]


def _stable(poly: np.ndarray) -> bool:
    """A monic polynomial in q^-1 has all its roots (in z) inside the unit circle."""
    return poly.size <= 1 or bool(np.all(np.abs(np.roots(poly)) < 1.0))


@dataclass(frozen=True)
class ParametricModel:
    """A fitted ``A y = (B/F) u(t - nk) + (C/D) e`` model (Ljung 1999, Eq. 4.33).

    Attributes
    ----------
    structure : str
        ``"arx"``, ``"armax"``, ``"oe"`` or ``"bj"``.
    A, B, C, D, F : ndarray
        Coefficients in powers of ``q^-1`` (A, C, D, F monic; B starts at ``q^-nk``).
    nk : int
        Input delay in samples.
    dt : float
        Sample time, s.
    loss : float
        Mean squared one-step prediction error (Ljung's ``V_N``).
    fit_percent : float
        Simulation fit ``100 (1 - |y - ŷ_sim| / |y - mean y|)`` of the deterministic part.
    """

    structure: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    F: np.ndarray
    nk: int
    dt: float
    loss: float
    fit_percent: float
    converged: bool = True
    info: str = field(default="", compare=False)

    @property
    def model(self) -> control.TransferFunction:
        """The plant ``G(z) = z^-nk B / (A F)`` as a discrete ``control.TransferFunction``."""
        num = np.r_[np.zeros(self.nk), self.B]
        den = np.polymul(self.A, self.F)
        n = max(num.size, den.size)
        return control.tf(np.r_[num, np.zeros(n - num.size)], np.r_[den, np.zeros(n - den.size)],
                          self.dt)  # fmt: skip

    @property
    def noise_model(self) -> control.TransferFunction:
        """``H(z) = C / (A D)``."""
        den = np.polymul(self.A, self.D)
        n = max(self.C.size, den.size)
        return control.tf(np.r_[self.C, np.zeros(n - self.C.size)],
                          np.r_[den, np.zeros(n - den.size)], self.dt)  # fmt: skip

    @property
    def ok(self) -> bool:
        """Converged, with stable F, C, D (a usable predictor) and a finite loss."""
        return (
            self.converged
            and np.isfinite(self.loss)
            and all(_stable(p) for p in (self.C, self.D, self.F))
        )

    @property
    def message(self) -> str:
        if self.ok:
            name = self.structure.upper()
            return f"{name} fitted: loss {self.loss:.4g}, fit {self.fit_percent:.1f} %"
        bad = [n for n, p in (("C", self.C), ("D", self.D), ("F", self.F)) if not _stable(p)]
        why = f"unstable {', '.join(bad)}" if bad else (self.info or "not converged")
        return f"{self.structure.upper()} fit not usable ({why}): try other orders or more data"

    def freqresp(self, freqs: Any) -> np.ndarray:
        """The plant's frequency response at ``freqs`` (rad/s)."""
        from ..lti import freqresp

        return freqresp(self.model, freqs)

    def summary(self) -> dict:
        return {
            "structure": self.structure,
            **{k: [float(v) for v in getattr(self, k)] for k in "ABCDF"},
            "nk": self.nk,
            "loss": float(self.loss),
            "fit_percent": float(self.fit_percent),
            "ok": self.ok,
        }


def _data(u: Any, y: Any, dt: float, orders: dict[str, int]) -> tuple[np.ndarray, ...]:
    u, y = as_1d_float(u, "u"), as_1d_float(y, "y")
    if u.size != y.size:
        raise ValueError(f"u and y must have the same length, got {u.size} and {y.size}")
    for name, n in orders.items():
        if not isinstance(n, int | np.integer) or n < (1 if name == "nb" else 0):
            low = 1 if name == "nb" else 0
            raise ValueError(f"{name} must be an integer >= {low}, got {n!r}")
    if u.size <= 4 * sum(orders.values()) + 2:
        raise ValueError(f"too few samples ({u.size}) for orders {orders}")
    return u, y, check_positive(dt, "dt")


def _shift(x: np.ndarray, k: int) -> np.ndarray:
    return np.r_[np.zeros(k), x[: x.size - k]] if k else x


def _fit_percent(y: np.ndarray, u: np.ndarray, B, F_total, nk) -> float:
    y_sim = signal.lfilter(np.r_[np.zeros(nk), B], F_total, u)
    den = np.linalg.norm(y - y.mean())
    return float(100 * (1 - np.linalg.norm(y - y_sim) / den)) if den > 0 else np.nan


def arx(u: Any, y: Any, dt: float, na: int, nb: int, nk: int = 1) -> ParametricModel:
    """ARX model ``A(q) y = B(q) u(t - nk) + e`` by linear least squares (Ljung Eq. 7.34).

    Parameters
    ----------
    u, y : array_like, 1-D
        Input and output samples (offsets removed by the caller).
    dt : float
        Sample time, s.
    na, nb, nk : int
        Orders of A and B and the input delay (samples).

    Returns
    -------
    ParametricModel

    Examples
    --------
    Noise-free data of ``y(t) = 0.9 y(t-1) + 0.5 u(t-1)`` give the coefficients exactly.

    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal(200)
    >>> y = signal.lfilter([0.0, 0.5], [1.0, -0.9], u)
    >>> m = arx(u, y, 0.1, na=1, nb=1)
    >>> np.round(m.A, 6).tolist(), np.round(m.B, 6).tolist()
    ([1.0, -0.9], [0.5])
    """
    u, y, dt = _data(u, y, dt, {"na": na, "nb": nb, "nk": nk})
    cols = [-_shift(y, i) for i in range(1, na + 1)] + [_shift(u, nk + i) for i in range(nb)]
    start = max(na, nk + nb - 1)
    phi = np.column_stack(cols)[start:]
    theta, *_ = np.linalg.lstsq(phi, y[start:], rcond=None)
    A, B = np.r_[1.0, theta[:na]], theta[na:]
    loss = float(np.mean((y[start:] - phi @ theta) ** 2))
    one = np.array([1.0])
    return ParametricModel("arx", A, B, one, one, one, nk, dt, loss,
                           _fit_percent(y, u, B, A, nk))  # fmt: skip


def _pem(structure, u, y, dt, orders, nk, x0, unpack) -> ParametricModel:
    """Prediction-error fit (Ljung §7.2): least squares on ``ε = (D/C)(A y − (B/F) u)``."""
    skip = 2 * sum(orders) + nk  # the filters' start-up samples are left out of the loss

    big = 1e6 * (np.std(y) + 1.0)  # an unstable candidate filter: large, finite errors

    def residual(x):
        A, B, C, D, F = unpack(x)
        with np.errstate(all="ignore"):
            w = signal.lfilter(np.r_[np.zeros(nk), B], F, u)
            v = signal.lfilter(A, [1.0], y) - w
            e = signal.lfilter(D, C, v)[skip:]
        return np.clip(np.nan_to_num(e, nan=big, posinf=big, neginf=-big), -big, big)

    with np.errstate(all="ignore"):
        res = optimize.least_squares(
            residual, x0, method="trf", x_scale="jac", max_nfev=200 * x0.size
        )
    A, B, C, D, F = unpack(res.x)
    loss = float(np.mean(residual(res.x) ** 2))
    return ParametricModel(structure, A, B, C, D, F, nk, dt, loss,
                           _fit_percent(y, u, B, np.polymul(A, F), nk), bool(res.success),
                           res.message)  # fmt: skip


def armax(u: Any, y: Any, dt: float, na: int, nb: int, nc: int, nk: int = 1) -> ParametricModel:
    """ARMAX model ``A y = B u(t - nk) + C e`` by the prediction-error method (Ljung §10.2).

    Started from the ARX estimate with ``C = 1``.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> u, e = rng.standard_normal(2000), 0.3 * rng.standard_normal(2000)
    >>> y = signal.lfilter([0.0, 0.5], [1.0, -0.9], u) + signal.lfilter([1.0, 0.5], [1.0, -0.9], e)
    >>> m = armax(u, y, 0.1, na=1, nb=1, nc=1)
    >>> bool(abs(m.A[1] + 0.9) < 0.02 and abs(m.C[1] - 0.5) < 0.1), m.ok
    (True, True)
    """
    u, y, dt = _data(u, y, dt, {"na": na, "nb": nb, "nc": nc, "nk": nk})
    m0 = arx(u, y, dt, na, nb, nk)
    one = np.array([1.0])

    def unpack(x):
        return np.r_[1.0, x[:na]], x[na : na + nb], np.r_[1.0, x[na + nb :]], one, one

    x0 = np.r_[m0.A[1:], m0.B, np.zeros(nc)]
    return _pem("armax", u, y, dt, (na, nb, nc), nk, x0, unpack)


def oe(u: Any, y: Any, dt: float, nb: int, nf: int, nk: int = 1) -> ParametricModel:
    """Output-error model ``y = (B/F) u(t - nk) + e`` by the prediction-error method.

    Started from the ARX estimate (``F = A``) of the same orders.

    Examples
    --------
    >>> rng = np.random.default_rng(2)
    >>> u = rng.standard_normal(1000)
    >>> y = signal.lfilter([0.0, 0.5], [1.0, -0.9], u) + 0.2 * rng.standard_normal(1000)
    >>> m = oe(u, y, 0.1, nb=1, nf=1)
    >>> bool(abs(m.F[1] + 0.9) < 0.02 and abs(m.B[0] - 0.5) < 0.05)
    True
    """
    u, y, dt = _data(u, y, dt, {"nb": nb, "nf": nf, "nk": nk})
    m0 = arx(u, y, dt, nf, nb, nk)
    one = np.array([1.0])

    def unpack(x):
        return one, x[:nb], one, one, np.r_[1.0, x[nb:]]

    return _pem("oe", u, y, dt, (nb, nf), nk, np.r_[m0.B, m0.A[1:]], unpack)


def bj(
    u: Any, y: Any, dt: float, nb: int, nc: int, nd: int, nf: int, nk: int = 1
) -> ParametricModel:
    """Box–Jenkins model ``y = (B/F) u(t - nk) + (C/D) e`` by the prediction-error method.

    Started from the output-error fit with ``C = D = 1``.

    Examples
    --------
    >>> rng = np.random.default_rng(3)
    >>> u, e = rng.standard_normal(2000), 0.3 * rng.standard_normal(2000)
    >>> y = signal.lfilter([0.0, 0.5], [1.0, -0.9], u) + signal.lfilter([1.0], [1.0, -0.5], e)
    >>> m = bj(u, y, 0.1, nb=1, nc=0, nd=1, nf=1)
    >>> bool(abs(m.F[1] + 0.9) < 0.02 and abs(m.D[1] + 0.5) < 0.1)
    True
    """
    u, y, dt = _data(u, y, dt, {"nb": nb, "nc": nc, "nd": nd, "nf": nf, "nk": nk})
    m0 = oe(u, y, dt, nb, nf, nk)
    one = np.array([1.0])

    def unpack(x):
        b, x = x[:nb], x[nb:]
        c, x = np.r_[1.0, x[:nc]], x[nc:]
        d, f = np.r_[1.0, x[:nd]], np.r_[1.0, x[nd:]]
        return one, b, c, d, f

    x0 = np.r_[m0.B, np.zeros(nc + nd), m0.F[1:]]
    return _pem("bj", u, y, dt, (nb, nc, nd, nf), nk, x0, unpack)
