"""Rational models: roots, RHP reflection and the MP phase of a fit (private; see :mod:`npqft.nmp`).

The fit route of thesis §7.6 / §9.6: the magnitude of the fitted ``B/A`` on a uniform
Hilbert grid (bilinear in ``theta = 2 atan(w / c)``, or the thesis' literal uniform ``w``),
with the behaviour at 0 and infinity split off analytically.
"""

from __future__ import annotations

import numpy as np

from npqft._validate import check_positive
from npqft.nmp._hilbert import hilbert_minimum_phase


def _trim(p: np.ndarray) -> np.ndarray:
    p = np.asarray(p, dtype=float)
    tiny = 1e-13 * np.max(np.abs(p))
    nz = np.flatnonzero(np.abs(p) > tiny)
    return p[nz[0] :] if nz.size else p[:1]


def _roots_split(p: np.ndarray) -> tuple[float, np.ndarray, int]:
    """Leading coefficient, roots away from the origin, number of roots at the origin."""
    p = _trim(p)
    tiny = 1e-13 * np.max(np.abs(p))
    n0 = 0
    while p.size > 1 and abs(p[-1]) <= tiny:
        p = p[:-1]
        n0 += 1
    return float(p[0]), np.roots(p), n0


def _continuous_angle(w: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Sum over roots of angle(jw - r), continuous in w (no 2 pi jumps)."""
    out = np.zeros(w.size)
    for root in r:
        if root.real > 0:
            out += np.pi + np.arctan2(root.imag - w, root.real)
        else:
            out += np.arctan2(w - root.imag, -root.real)
    return out


def _log_abs(w: np.ndarray, r: np.ndarray) -> np.ndarray:
    out = np.zeros(w.size)
    for root in r:
        out += np.log(np.abs(1j * w - root))
    return out


class _RationalSplit:
    """Magnitude and continuous phase of B/A, with the origin/infinity factor split off.

    ``P = k s^m prod(s - z)/prod(s - p)``; ``F(s) = c^r s^m (s + c)^-(m + r)`` (``r`` the
    relative degree) is minimum phase with the same behaviour as ``P`` at 0 and infinity,
    so ``R = P / F`` has finite, nonzero magnitude on the whole closed axis ``0..inf``.
    """

    def __init__(self, b: np.ndarray, a: np.ndarray, c: float, far: float | None = None):
        kb, zb, nzb = _roots_split(b)
        ka, pa, nza = _roots_split(a)
        k = kb / ka
        self.z_far = self.p_far = np.zeros(0, complex)
        if far is not None:
            # roots beyond ``far`` (e.g. a zero at -5e8 rad/s of an order-1/2 fit to an
            # order-0/2 plant, from a negligible leading coefficient) are split off as
            # factors (1 - s/r), -r going into k, with their phase exact (phase_far); kept
            # in ln|R|, they would put a step of ln|r/c| next to theta = pi, which the
            # uniform Hilbert grid cannot resolve (0.3 deg of error in the band for
            # r = -5e8, c = 1.6; 0.04 deg for r = -1e7, c = 10)
            fz, fp = np.abs(zb) > far, np.abs(pa) > far
            k *= float(np.real(np.prod(-zb[fz]) / np.prod(-pa[fp])))
            self.z_far, self.p_far = zb[fz], pa[fp]
            zb, pa = zb[~fz], pa[~fp]
        self.k = k
        self.z, self.p = zb, pa
        self.m = nzb - nza
        self.r = (pa.size + nza) - (zb.size + nzb)
        self.c = c

    def log_abs_R(self, w: np.ndarray, at_infinity: bool = False) -> np.ndarray:
        if at_infinity:
            return np.full(w.size, np.log(abs(self.k)) - self.r * np.log(self.c))
        return (
            np.log(abs(self.k))
            - self.r * np.log(self.c)
            + (self.p.size - self.z.size) * np.log(np.abs(1j * w + self.c))
            + _log_abs(w, self.z)
            - _log_abs(w, self.p)
        )

    def phase_F(self, w: np.ndarray) -> np.ndarray:
        return self.m * np.pi / 2 - (self.m + self.r) * np.arctan(w / self.c)

    def phase_P(self, w: np.ndarray) -> np.ndarray:
        k_angle = 0.0 if self.k > 0 else np.pi
        angles = _continuous_angle(w, self.z) - _continuous_angle(w, self.p)
        return k_angle + self.m * np.pi / 2 + angles + self.phase_far(w)

    def phase_far(self, w: np.ndarray, minimum: bool = False) -> np.ndarray:
        """Phase of the far factors ``prod(1 - s/z) / prod(1 - s/p)`` (0 at w = 0), or with
        ``minimum`` of their minimum-phase equivalent (the roots reflected into the LHP)."""
        z, p = self.z_far, self.p_far
        if minimum:
            z, p = -np.abs(z.real) + 1j * z.imag, -np.abs(p.real) + 1j * p.imag
        zero = np.zeros(1)
        return (_continuous_angle(w, z) - _continuous_angle(zero, z)) - (
            _continuous_angle(w, p) - _continuous_angle(zero, p)
        )


def _mp_phase_of_fit(
    split: _RationalSplit, w: np.ndarray, n_grid: int, grid: str, w_max: float | None
) -> tuple[np.ndarray, float]:
    """MP phase of the fitted magnitude at ``w`` and at ``w = 0`` (FFT Hilbert, Eq. (5.58))."""
    if grid == "bilinear":
        theta = np.pi * np.arange(n_grid + 1) / n_grid
        wg = split.c * np.tan(theta[:-1] / 2)
        logR = np.concatenate(
            [split.log_abs_R(wg), split.log_abs_R(np.array([np.inf]), at_infinity=True)]
        )
        phase_R = hilbert_minimum_phase(logR)
        mp = np.interp(2 * np.arctan(w / split.c), theta, phase_R) + split.phase_F(w)
        return mp + split.phase_far(w, True), float(phase_R[0] + split.phase_F(np.zeros(1))[0])
    # the thesis' literal grid: uniform in w on [0, w_max], Hilbert of ln|P| itself
    if split.m != 0:
        raise ValueError(
            f"grid='linear' needs a model with finite nonzero gain at w = 0, but the fit has "
            f"{abs(split.m)} {'zero(s)' if split.m > 0 else 'pole(s)'} at the origin"
        )
    top = float(w[-1]) if w_max is None else check_positive(w_max, "w_max")
    if top < w[-1]:
        raise ValueError(f"w_max must be >= freqs[-1] = {float(w[-1])!r}, got {top!r}")
    wg = top * np.arange(n_grid + 1) / n_grid
    logP = (
        split.log_abs_R(wg)
        + split.r * np.log(split.c)
        - split.r * np.log(np.abs(1j * wg + split.c))
    )
    phase = hilbert_minimum_phase(logP)
    return np.interp(w, wg, phase) + split.phase_far(w, True), float(phase[0])
