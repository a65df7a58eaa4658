"""The fitting engine (private): Levi, Sanathanan–Koerner, damped Gauss–Newton.

Levi (1959) equation-error fit, Sanathanan & Koerner (1963) reweightings and
Levenberg–Marquardt on the output error (Dennis & Schnabel 1983, §10.2), in a normalised
variable; see :mod:`npqft.fit` for the conventions.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from npqft._validate import as_1d_float, as_increasing, check_int, check_nonnegative, describe

Plane = Literal["s", "z"]


def _check_plane(plane: Any) -> None:
    if plane not in ("s", "z"):
        raise ValueError(f"plane must be 's' (continuous) or 'z' (discrete), got {plane!r}")


def is_stable(a: Any, plane: Plane = "s") -> bool:
    """True if the polynomial ``a`` (highest power first) has only stable roots.

    s-plane: every root has a negative real part; z-plane (``a`` in powers of ``z**-1``,
    MATLAB convention): every root lies strictly inside the unit circle.
    """
    _check_plane(plane)
    r = np.roots(as_1d_float(a, "a"))
    if r.size == 0:
        return True
    return bool(np.all(r.real < 0)) if plane == "s" else bool(np.all(np.abs(r) < 1))


def reflect_unstable(a: Any, plane: Plane = "s") -> np.ndarray:
    """Reflect the unstable roots of ``a`` into the stable region, keeping ``a[0]``.

    s-plane: a root ``p`` with ``Re p > 0`` becomes ``-conj(p)`` (mirror across the imaginary
    axis, which keeps ``|jw - p|`` for every ``w``); z-plane: ``|p| > 1`` becomes
    ``1 / conj(p)``.  Roots on the boundary are left alone.

    Examples
    --------
    >>> reflect_unstable([1.0, -1.0])          # s - 1  ->  s + 1
    array([1., 1.])
    """
    _check_plane(plane)
    a = as_1d_float(a, "a")
    r = np.roots(a)
    if r.size == 0:
        return a.copy()
    if plane == "s":
        bad = r.real > 0
        r[bad] = -np.conj(r[bad])
    else:
        bad = np.abs(r) > 1
        r[bad] = 1.0 / np.conj(r[bad])
    if not np.any(bad):
        return a.copy()
    return a[0] * np.real(np.poly(r))


# --------------------------------------------------------------------------------------
# the engine
# --------------------------------------------------------------------------------------
class _Model:
    """Basis matrices for B and A on the data points (s: powers of x, z: powers of z^-1)."""

    def __init__(self, x: np.ndarray, nb: int, na: int, plane: Plane):
        self.nb, self.na, self.plane = nb, na, plane
        if plane == "s":
            s = 1j * x
            self.var = s
            # columns highest power first
            self.Pb = s[:, None] ** np.arange(nb, -1, -1)[None, :]
            self.Pa = s[:, None] ** np.arange(na, -1, -1)[None, :]
        else:
            zi = np.exp(-1j * x)
            self.var = zi
            self.Pb = zi[:, None] ** np.arange(nb + 1)[None, :]
            self.Pa = zi[:, None] ** np.arange(na + 1)[None, :]

    def split(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        b = theta[: self.nb + 1]
        a = np.concatenate(([1.0], theta[self.nb + 1 :]))
        return b, a

    def evaluate(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # Horner evaluation (elementwise; avoids a BLAS call per cost evaluation)
        b, a = self.split(theta)
        if self.plane == "s":
            B, A = np.polyval(b, self.var), np.polyval(a, self.var)
        else:
            B, A = np.polyval(b[::-1], self.var), np.polyval(a[::-1], self.var)
        return B, A, B / A


def _lstsq_real(M: np.ndarray, rhs: np.ndarray, sw: np.ndarray) -> np.ndarray:
    """Real least squares of a complex system ``sw*(M x - rhs)`` with column equilibration."""
    Mr = np.concatenate([(sw[:, None] * M).real, (sw[:, None] * M).imag])
    rr = np.concatenate([(sw * rhs).real, (sw * rhs).imag])
    scale = np.linalg.norm(Mr, axis=0)
    scale[scale == 0] = 1.0
    sol = np.linalg.lstsq(Mr / scale, rr, rcond=None)[0]
    return sol / scale


def _levi(m: _Model, h: np.ndarray, sw: np.ndarray) -> np.ndarray:
    """Levi's equation-error fit: min sum |sw (B - h A)|^2 with a[0] = 1."""
    M = np.concatenate([m.Pb, -h[:, None] * m.Pa[:, 1:]], axis=1)
    rhs = h * m.Pa[:, 0]
    return _lstsq_real(M, rhs, sw)


def _refit_numerator(m: _Model, a: np.ndarray, h: np.ndarray, sw: np.ndarray) -> np.ndarray:
    """Output-error optimal numerator for a fixed denominator (a linear problem)."""
    _, A, _ = m.evaluate(np.concatenate([np.zeros(m.nb + 1), a[1:]]))
    b = _lstsq_real(m.Pb / A[:, None], h, sw)
    return np.concatenate([b, a[1:]])


def _cost(m: _Model, theta: np.ndarray, h: np.ndarray, sw: np.ndarray) -> float:
    _, _, H = m.evaluate(theta)
    r = sw * (H - h)
    return float(np.vdot(r, r).real)


# Stability margin used with ``stable=True``: s-plane poles (in the normalised variable
# x = s/w0) are kept at Re p <= -_MARGIN, z-plane poles at |p| <= 1 - _MARGIN.  The best
# stable approximation of data from an unstable system often lies on the boundary; the
# margin keeps the result strictly (and robustly) stable.
_MARGIN = 1e-6


def _stable_with_margin(a: np.ndarray, plane: Plane) -> bool:
    r = np.roots(a)
    if r.size == 0:
        return True
    if plane == "s":
        return bool(np.all(r.real <= -_MARGIN))
    return bool(np.all(np.abs(r) <= 1 - _MARGIN))


def _stabilise(m: _Model, theta: np.ndarray, h: np.ndarray, sw: np.ndarray) -> np.ndarray:
    """Reflect unstable poles (with margin) and refit the numerator."""
    _, a = m.split(theta)
    if _stable_with_margin(a, m.plane):
        return theta
    r = np.roots(a)
    if m.plane == "s":
        r = np.where(r.real > 0, -np.conj(r), r)
        r = np.where(r.real > -_MARGIN, -_MARGIN + 1j * r.imag, r)
    else:
        r = np.where(np.abs(r) > 1, 1.0 / np.conj(r), r)
        big = np.abs(r) > 1 - _MARGIN
        r = np.where(big, r / np.abs(r) * (1 - _MARGIN), r)
    a = np.real(np.poly(r))
    return _refit_numerator(m, a, h, sw)


def _gauss_newton(
    m: _Model,
    theta: np.ndarray,
    h: np.ndarray,
    sw: np.ndarray,
    n_iter: int,
    tol: float,
    stable: bool,
) -> tuple[np.ndarray, int, bool]:
    """Levenberg–Marquardt on the output error (Dennis & Schnabel 1983, §10.2)."""
    cost = _cost(m, theta, h, sw)
    href = float(np.vdot(sw * h, sw * h).real)
    if cost <= 1e-28 * href:
        return theta, 0, True
    lam = 1e-3
    converged = False
    it = 0
    for it in range(1, n_iter + 1):  # noqa: B007 - it is returned
        B, A, H = m.evaluate(theta)
        Jc = np.concatenate([m.Pb / A[:, None], -(H / A)[:, None] * m.Pa[:, 1:]], axis=1)
        Jc = sw[:, None] * Jc
        rc = sw * (H - h)
        # normal equations of the real-stacked problem, column-scaled (Marquardt scaling);
        # one small eigen-decomposition per iteration makes every damped step cheap:
        # step = -V diag(1 / (e + lam)) V^T g
        JhJ = np.real(Jc.conj().T @ Jc)
        g = np.real(Jc.conj().T @ rc)
        scale = np.sqrt(np.diag(JhJ))
        scale[scale == 0] = 1.0
        e, V = np.linalg.eigh(JhJ / np.outer(scale, scale))
        e = np.maximum(e, 0.0)
        Vg = V.T @ (g / scale)
        accepted = False
        for _ in range(30):
            step = -(V @ (Vg / (e + lam))) / scale
            trial = theta + step
            if stable:
                trial = _stabilise(m, trial, h, sw)
            c_trial = _cost(m, trial, h, sw)
            if np.isfinite(c_trial) and c_trial < cost:
                accepted = True
                break
            lam *= 10.0
        if not accepted:
            converged = True  # no descent direction left: a (local) minimum
            break
        decrease = cost - c_trial
        theta, cost = trial, c_trial
        lam = max(lam / 10.0, 1e-12)
        if decrease <= tol * cost or cost <= 1e-28 * href:
            converged = True
            break
    return theta, it, converged


def _fit(
    h: np.ndarray,
    x: np.ndarray,
    nb: int,
    na: int,
    *,
    plane: Plane,
    weights: np.ndarray,
    n_iter: int,
    tol: float,
    stable: bool,
    n_sk: int = 0,
) -> tuple[np.ndarray, np.ndarray, int, bool]:
    """Fit in the (normalised) variable ``x``; returns theta split as (b, a), iters, conv."""
    m = _Model(x, nb, na, plane)
    sw = np.sqrt(weights)
    theta = _levi(m, h, sw)
    if na == 0:
        b, a = m.split(theta)
        return b, a, 0, True
    candidates = [theta]
    for _ in range(n_sk):
        _, A, _ = m.evaluate(theta)
        absA = np.abs(A)
        if not np.all(np.isfinite(absA)) or np.any(absA == 0):
            break
        theta = _levi(m, h, sw / absA)
        candidates.append(theta)
    if stable:
        candidates = [_stabilise(m, c, h, sw) for c in candidates]
    costs = [_cost(m, c, h, sw) for c in candidates]
    costs = [c if np.isfinite(c) else np.inf for c in costs]
    theta = candidates[int(np.argmin(costs))]
    iters, converged = 0, True
    if n_iter > 0:
        theta, iters, converged = _gauss_newton(m, theta, h, sw, n_iter, tol, stable)
    b, a = m.split(theta)
    return b, a, iters, converged


# --------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------
def _check_data(
    h: Any, w: Any, nb: Any, na: Any, weights: Any, *, hname: str, wname: str, plane: Plane
) -> tuple[np.ndarray, np.ndarray, int, int, np.ndarray]:
    h = as_1d_float(h, hname, complex_ok=True).astype(complex)
    w = as_1d_float(w, wname)
    if h.size != w.size:
        raise ValueError(
            f"{hname} and {wname} must have the same length, got {h.size} and {w.size}"
        )
    if np.any(w < 0):
        raise ValueError(f"{wname} must be >= 0, got {float(w[w < 0][0])!r}")
    if plane == "z" and np.any(w > np.pi):
        raise ValueError(f"{wname} must lie in [0, pi] rad/sample, got {float(w[w > np.pi][0])!r}")
    w = as_increasing(w, wname, positive=False)
    nb = check_int(nb, "nb", minimum=0)
    na = check_int(na, "na", minimum=0)
    if weights is None:
        wt = np.ones(w.size)
    else:
        wt = as_1d_float(weights, "weights")
        if wt.size != w.size:
            raise ValueError(
                f"weights must have the same length as {wname} ({w.size}), got {wt.size}"
            )
        if np.any(wt < 0) or not np.any(wt > 0):
            raise ValueError(f"weights must be >= 0 and not all zero, got {describe(weights)}")
    # real equations: two per frequency, one where the basis is real (w = 0, or w = pi in z)
    real_pts = np.sum(w == 0) + (np.sum(w == np.pi) if plane == "z" else 0)
    n_eq = 2 * int(np.sum(wt > 0)) - int(real_pts)
    n_unknown = nb + 1 + na
    if n_unknown > n_eq:
        raise ValueError(
            f"too many unknowns: nb + na + 1 = {n_unknown} coefficients but only {n_eq} real "
            f"equations from {w.size} frequencies; lower nb/na or give more frequencies"
        )
    return h, w, nb, na, wt


def _check_iter(n_iter: Any, tol: Any) -> tuple[int, float]:
    return check_int(n_iter, "n_iter", minimum=0), check_nonnegative(tol, "tol")


def _unscale_s(b: np.ndarray, a: np.ndarray, w0: float) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients in x = s/w0 -> coefficients in s, keeping a monic."""
    na, nb = a.size - 1, b.size - 1
    a_s = a * w0 ** np.arange(0, na + 1)
    b_s = b * w0 ** (na - nb + np.arange(0, nb + 1))
    return b_s, a_s


def _band_scale(w: np.ndarray) -> float:
    pos = w[w > 0]
    if pos.size == 0:
        return 1.0
    return float(np.sqrt(pos.min() * pos.max()))
