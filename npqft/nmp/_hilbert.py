"""Minimum-phase phase from a magnitude (private; see :mod:`npqft.nmp`).

The discrete Hilbert transform on a uniform grid (thesis Eq. (5.44)–(5.58)) and Bode's
gain–phase integral on a non-uniform grid (Bode 1945, ch. 14; the future work of §11.3.3).
"""

from __future__ import annotations

import warnings
from typing import Any, Literal

import numpy as np
import scipy.interpolate
import scipy.signal
import scipy.special

from npqft._validate import as_1d_float, as_increasing, check_int, check_positive, describe


def discrete_hilbert(x: Any, axis: int = -1) -> np.ndarray:
    """Discrete Hilbert transform of a real periodic sequence via the FFT (Eq. (5.44)–(5.55)).

    ``x_hat = IDFT( H[k] DFT(x)[k] )`` with ``H[k] = -j sgn(N/2 - k) sgn(k)``: ``-j`` for the
    positive frequencies ``0 < k < N/2``, ``+j`` for the negative ones, 0 at ``k = 0`` and (even
    ``N``) ``k = N/2``.  Its impulse response is Eq. (5.53) for odd ``N`` and
    ``h[n] = (2/N) sin^2(pi n / 2) cot(pi n / N)`` for even ``N`` (Eq. (5.49), whose printed
    ``cot(pi n N)`` is a typesetting slip for ``cot(pi n / N)``).

    This is Marple's (1999) discrete analytic signal, the method the thesis cites [105]:
    ``scipy.signal.hilbert(x)`` returns the analytic signal ``x + j x_hat`` built the same way
    (positive bins doubled, DC and Nyquist kept, negative bins zeroed), so
    ``discrete_hilbert(x) == numpy.imag(scipy.signal.hilbert(x))``.

    Parameters
    ----------
    x : array_like, real
        One period of the sequence.
    axis : int, default -1
        Axis along which to transform.

    Returns
    -------
    ndarray
        The Hilbert transform, real, same shape as ``x``.

    Examples
    --------
    >>> import numpy as np
    >>> n = np.arange(64)
    >>> xh = discrete_hilbert(np.cos(2 * np.pi * 5 * n / 64))
    >>> bool(np.allclose(xh, np.sin(2 * np.pi * 5 * n / 64)))
    True
    """
    x = np.asarray(x)
    if np.iscomplexobj(x):
        raise TypeError("x must be real, got complex values")
    if not (np.issubdtype(x.dtype, np.number) or x.dtype == bool):
        raise TypeError(f"x must hold real numbers, got an array of dtype {x.dtype}")
    x = x.astype(float)
    if x.ndim == 0 or x.shape[axis] < 1:
        raise ValueError(f"x must have at least one sample along axis {axis}")
    n = x.shape[axis]
    k = np.arange(n)
    mult = -1j * np.sign(n / 2 - k) * np.sign(k)
    shape = [1] * x.ndim
    shape[axis] = n
    X = np.fft.fft(x, axis=axis)
    return np.real(np.fft.ifft(X * mult.reshape(shape), axis=axis))


def hilbert_minimum_phase(log_magnitude: Any) -> np.ndarray:
    """Minimum-phase phase from a log-magnitude sampled uniformly on ``[0, pi]`` (Eq. (5.58)).

    ``log_magnitude[k] = ln|P(exp(j theta_k))|`` at ``theta_k = pi k / M``, ``k = 0..M``
    (both ends included).  The even periodic extension of length ``2M`` is Hilbert
    transformed with :func:`discrete_hilbert`; the stable minimum-phase phase is
    ``-H{ln|P|}`` (the causal-cepstrum sign: ``ln P_mp(e^{j theta}) = sum_{n>=0} c_n
    e^{-j n theta}``).  Exact for a discrete-time spectrum up to cepstral aliasing, which
    decays with ``M``; continuous-time spectra are mapped to ``theta`` by the bilinear map
    in :func:`nmp_decomposition`.

    Parameters
    ----------
    log_magnitude : array_like
        ``M + 1 >= 3`` finite samples of the natural log of the magnitude.

    Returns
    -------
    ndarray
        Phase in radians at the same ``theta_k``.

    Examples
    --------
    ``1 - 0.5 z^-1`` is minimum phase:

    >>> import numpy as np
    >>> th = np.linspace(0, np.pi, 1025)
    >>> P = 1 - 0.5 * np.exp(-1j * th)
    >>> bool(np.allclose(hilbert_minimum_phase(np.log(np.abs(P))), np.angle(P)))
    True
    """
    L = as_1d_float(log_magnitude, "log_magnitude", min_length=3)
    ext = np.concatenate([L, L[-2:0:-1]])
    return -discrete_hilbert(ext)[: L.size]


# --------------------------------------------------------------------------------------
# Bode gain-phase integral on a non-uniform grid
# --------------------------------------------------------------------------------------
_HALF = np.pi**2 / 4.0  # Int_0^inf ln coth(u/2) du = pi^2/4


def _kernel_integral(u: np.ndarray) -> np.ndarray:
    """``G(u) = Int_0^u ln coth(|v|/2) dv`` (odd in ``u``), via Legendre's chi_2.

    ``ln coth(v/2) = 2 sum_{k odd} e^{-kv}/k`` gives ``G(u) = sgn(u) (pi^2/4 - 2 chi_2(e^{-|u|}))``
    with ``chi_2(x) = (Li_2(x) - Li_2(-x)) / 2`` and ``Li_2(x) = spence(1 - x)``.
    """
    return np.sign(u) * (_HALF - 2.0 * _chi2(np.exp(-np.abs(u))))


def _end_slope(u: np.ndarray, L: np.ndarray, low: bool, fraction: float) -> float:
    span = u[-1] - u[0]
    sel = u <= u[0] + fraction * span if low else u >= u[-1] - fraction * span
    if np.count_nonzero(sel) < 3:
        sel = np.zeros(u.size, bool)
        if low:
            sel[: min(3, u.size)] = True
        else:
            sel[-min(3, u.size) :] = True
    return float(np.polyfit(u[sel], L[sel], 1)[0])


def _phase_from_breaks(
    u: np.ndarray, breaks: np.ndarray, s_lo: float, s_hi: float, lq: np.ndarray
) -> np.ndarray:
    """``(pi/4)(s_lo + s_hi) + (1/pi) sum_i breaks_i G(u_i - lq)`` for arbitrary ``lq``."""
    phi = np.empty(lq.size)
    chunk = max(1, 2_000_000 // u.size)
    for i in range(0, lq.size, chunk):  # chunks bound the memory of the kernel matrix
        G = _kernel_integral(u[None, :] - lq[i : i + chunk, None])
        phi[i : i + chunk] = G @ breaks / np.pi
    return phi + (np.pi / 4.0) * (s_lo + s_hi)


def bode_minimum_phase(
    freqs: Any,
    magnitude: Any,
    *,
    at: Any = None,
    end_slopes_db: tuple[float, float] | None = None,
    end_fraction: float = 0.05,
    interpolation: Literal["spline", "linear"] = "spline",
    n_fine: int = 65536,
    query: Any = None,
) -> np.ndarray:
    """Minimum-phase phase from magnitudes on a non-uniform grid (Bode gain–phase integral).

    ``phi(w0) = (1/pi) Int_{-inf}^{inf} (d ln|P| / du) ln coth(|u|/2) du``, ``u = ln(w/w0)``
    (Bode 1945, ch. 14), with ``ln|P|`` continued beyond the first and last samples with
    constant slopes.  For ``ln|P|`` piecewise linear in ``u`` with nodes ``u_i``, summation by
    parts turns the integral into a sum over the slope changes,

    ``phi(w0) = (pi/4)(s_lo + s_hi) + (1/pi) sum_i (s_{i-1} - s_i) G(u_i - ln w0)``,

    with ``G`` the closed-form integral of the kernel, ``G(u) = sgn(u)(pi^2/4 - 2 chi_2(e^-|u|))``
    (Legendre's chi function); a constant slope ``s`` (``20 s`` dB/decade) gives ``s pi/2``,
    as it must.  This is the "non-uniform discrete Hilbert transform" that §11.3.3 asks for.

    ``interpolation="linear"`` uses the samples themselves as the nodes (exact for a
    piecewise-linear log-magnitude, cost ``O(n * n_query)``).  ``"spline"`` (default)
    interpolates ``ln|P|`` with a cubic spline in ``u`` onto ``n_fine`` uniform nodes, where the
    sum is a convolution done by FFT: much more accurate near resonances on an irregular grid,
    and faster.

    Parameters
    ----------
    freqs : array_like
        Positive, strictly increasing frequencies in rad/s.  Accuracy needs a dense grid
        (several points across each resonance width) that extends well beyond the band
        where the phase is wanted.
    magnitude : array_like
        ``|P(jw)|`` (linear, > 0) at ``freqs``.
    at : array_like, optional
        Increasing positive frequencies at which to return the phase (default: ``freqs``).
    end_slopes_db : (float, float), optional
        Asymptotic slopes below the first and above the last frequency in dB/decade (e.g.
        ``(0, -40)`` for a type-0 plant of relative degree 2).  Default: least-squares slopes
        of ``ln|P|`` over the first/last ``end_fraction`` of the log-frequency span.
    end_fraction : float, default 0.05
        Fraction of the log-frequency span used to estimate the end slopes.
    interpolation : {"spline", "linear"}, default "spline"
        Model of ``ln|P|`` between the samples (see above).
    n_fine : int, default 65536
        Number of uniform intervals in ``ln w`` for ``"spline"``.
    query : array_like, optional
        Deprecated alias of ``at`` (``DeprecationWarning``).

    Returns
    -------
    ndarray
        Minimum-phase phase in radians at ``at``.

    Examples
    --------
    >>> import numpy as np
    >>> w = np.logspace(-3, 3, 600)
    >>> phi = bode_minimum_phase(w, np.abs(1 / (1j * w + 1)), at=[1.0])
    >>> round(float(np.degrees(phi[0])), 2)
    -45.0
    """
    w = as_increasing(freqs, "freqs", positive=True)
    if w.size < 3:
        raise ValueError(f"freqs must have at least 3 elements, got {w.size}")
    mag = as_1d_float(magnitude, "magnitude")
    if mag.size != w.size:
        raise ValueError(
            f"magnitude and freqs must have the same length, got {mag.size} and {w.size}"
        )
    if np.any(mag <= 0):
        raise ValueError(f"magnitude must be > 0, got {float(mag[mag <= 0][0])!r}")
    if interpolation not in ("spline", "linear"):
        raise ValueError(f"interpolation must be 'spline' or 'linear', got {interpolation!r}")
    if query is not None:
        warnings.warn(
            "bode_minimum_phase(query=) is deprecated, use at=", DeprecationWarning, stacklevel=2
        )
        if at is None:
            at = query
    q = w if at is None else as_increasing(at, "at", positive=True)
    u = np.log(w)
    L = np.log(mag)
    if end_slopes_db is None:
        check_positive(end_fraction, "end_fraction")
        s_lo = _end_slope(u, L, True, end_fraction)
        s_hi = _end_slope(u, L, False, end_fraction)
    else:
        try:
            lo_db, hi_db = (float(v) for v in end_slopes_db)
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"end_slopes_db must be two numbers (dB/decade), got {describe(end_slopes_db)}"
            ) from exc
        s_lo, s_hi = lo_db / 20.0, hi_db / 20.0
    lq = np.log(q)
    if interpolation == "linear":
        slopes = np.concatenate([[s_lo], np.diff(L) / np.diff(u), [s_hi]])
        return _phase_from_breaks(u, slopes[:-1] - slopes[1:], s_lo, s_hi, lq)
    K = check_int(n_fine, "n_fine", minimum=16)
    uf = np.linspace(u[0], u[-1], K + 1)
    Lf = scipy.interpolate.CubicSpline(u, L)(uf)
    d = uf[1] - uf[0]
    slopes = np.concatenate([[s_lo], np.diff(Lf) / d, [s_hi]])
    breaks = slopes[:-1] - slopes[1:]
    # phi at the fine nodes q: sum_j breaks_j G((j - q) d), a correlation done by FFT
    g = _kernel_integral(np.arange(-K, K + 1) * d)
    corr = scipy.signal.fftconvolve(breaks, g[::-1], mode="full")[K : 2 * K + 1]
    phi_f = corr / np.pi + (np.pi / 4.0) * (s_lo + s_hi)
    inside = (lq >= uf[0]) & (lq <= uf[-1])
    phi = np.empty(q.size)
    phi[inside] = np.interp(lq[inside], uf, phi_f)
    if not np.all(inside):
        phi[~inside] = _phase_from_breaks(uf, breaks, s_lo, s_hi, lq[~inside])
    return phi


def _chi2(x: np.ndarray) -> np.ndarray:
    """Legendre's chi function ``chi_2(x) = (Li_2(x) - Li_2(-x)) / 2``."""
    return 0.5 * (scipy.special.spence(1.0 - x) - scipy.special.spence(1.0 + x))
