"""The minimum-phase / all-pass split (private; see :mod:`npqft.nmp`)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import scipy.interpolate

from npqft._validate import as_1d_float, as_increasing, check_positive
from npqft.fit import FitResult
from npqft.lti import siso_coefficients
from npqft.nmp._hilbert import _chi2
from npqft.nmp._routes import _bode_route, _fit_route

Method = Literal["fit", "bode"]

#: Fewest frequencies :func:`nmp_decomposition` accepts: below this a magnitude curve says
#: nothing about the phase (and no rational model can be checked against the data).
MIN_FREQS = 8
#: Default ``edge_factor``: the split is trusted at frequencies at least this factor inside
#: both ends of the data grid (see the module docstring for the error estimate).
EDGE_FACTOR = 3.0


class BandEdgeWarning(UserWarning):
    """The minimum-phase split was asked for too close to an end of the data grid."""


@dataclass(frozen=True, eq=False)
class NMPResult:
    """Minimum-phase / all-pass split of a nominal frequency response.

    Attributes
    ----------
    freqs : ndarray
        Frequencies in rad/s.
    response : ndarray
        The nominal ``P_o(jw)`` (complex).
    mp_response : ndarray
        ``P_mo(jw) = sign · |P_o| exp(j mp_phase)`` (Eq. (5.59), (7.16)).
    mp_phase : ndarray
        Phase of the minimum-phase equivalent in radians.
    allpass_phase : ndarray
        ``angle(P_o) - angle(P_mo)`` in radians (Eq. (5.60)), continuous in frequency, with
        the sign of the gain taken out (see ``sign``): its low-frequency limit is 0 for every
        plant, so a negative-gain minimum-phase plant has a zero all-pass phase.
    sign : float
        ``+1``, or ``-1`` for a negative low-frequency gain (a negative gain, or an odd number
        of unstable real poles): ``P_o = sign · A · |P_mo|``-type split, ``A(0) = 1``. The sign
        is part of ``mp_response`` (so ``mp_response · exp(j allpass_phase) = P_o``), not of
        the all-pass; a loop design handles it with the controller's sign
        (:func:`npqft.loopshape.shape_loop` searches a negative gain).
    method : str
        ``"fit"`` or ``"bode"``.
    is_nmp : bool
        ``max |allpass_phase|`` exceeds ``tol_deg``.
    tol_deg : float
        The tolerance used for ``is_nmp``.
    fit : FitResult or None
        The rational fit (``method="fit"``).
    grid_range : (float, float) or None
        First and last frequency of the data grid the split was computed from (``freqs``
        may be ``at`` inside it).
    edge_factor : float
        Frequencies within this factor of ``grid_range`` are not :attr:`reliable`.
    issues : tuple of str
        What makes the split doubtful (a poor fit, ``at`` frequencies near a grid end);
        empty when :attr:`ok`.
    """

    freqs: np.ndarray = field(repr=False)
    response: np.ndarray = field(repr=False)
    mp_response: np.ndarray = field(repr=False)
    mp_phase: np.ndarray = field(repr=False)
    allpass_phase: np.ndarray = field(repr=False)
    method: str
    is_nmp: bool
    tol_deg: float
    fit: FitResult | None = None
    grid_range: tuple[float, float] | None = None
    edge_factor: float = EDGE_FACTOR
    issues: tuple[str, ...] = ()
    sign: float = 1.0

    @property
    def ok(self) -> bool:
        """True when nothing makes the split doubtful: the fit route's model is ``ok`` and
        no requested (``at``) frequency lies near a grid end unless the Bode route was told
        what lies beyond (see :attr:`issues`)."""
        return not self.issues

    @property
    def message(self) -> str:
        """One line: the route and the largest all-pass phase, or what is doubtful and
        what to try."""
        if self.issues:
            return "; ".join(self.issues)
        kind = "non-minimum phase" if self.is_nmp else "minimum phase"
        neg = ", negative gain (sign -1 kept out of the all-pass)" if self.sign < 0 else ""
        return (
            f"{self.method} route: {kind}{neg}, max |all-pass phase| "
            f"{self.max_allpass_deg:.3g} deg (tol_deg {self.tol_deg:g})"
        )

    @property
    def reliable(self) -> np.ndarray:
        """True where ``freqs`` lies at least ``edge_factor`` inside both grid ends (bool)."""
        lo, hi = self.grid_range if self.grid_range else (self.freqs[0], self.freqs[-1])
        f = self.edge_factor
        return (self.freqs >= lo * f) & (self.freqs <= hi / f)

    @property
    def allpass_phase_deg(self) -> np.ndarray:
        """The all-pass phase in degrees (the Nichols-chart shift of the bounds)."""
        return np.degrees(self.allpass_phase)

    @property
    def phase(self) -> np.ndarray:
        """Unwrapped phase of the nominal itself, ``mp_phase + allpass_phase`` (radians);
        the three curves of thesis Figure 7.7 are ``phase``, ``mp_phase``, ``allpass_phase``."""
        return self.mp_phase + self.allpass_phase + (np.pi if self.sign < 0 else 0.0)

    @property
    def max_allpass_deg(self) -> float:
        """Largest absolute all-pass phase in degrees."""
        return float(np.max(np.abs(self.allpass_phase_deg)))


def nmp_decomposition(
    freqs: Any,
    response: Any,
    *,
    method: Method = "fit",
    at: Any = None,
    edge_factor: float = EDGE_FACTOR,
    tol_deg: float = 5.0,
    query: Any = None,
    **route_options: Any,
) -> NMPResult:
    """Split a nominal frequency response into a stable MP equivalent and an all-pass phase.

    Thesis §7.6 (Eq. (7.14)–(7.18)), §9.6 (Eq. (9.4)) and §5.10.2 (Eq. (5.56)–(5.60)); see the
    module docstring for the two routes and the sign of ``allpass_phase``.

    Parameters
    ----------
    freqs : array_like
        Positive, strictly increasing frequencies in rad/s (non-uniform is fine).
    response : array_like, complex
        Nominal plant ``P_o(jw)``; nonzero and finite.
    method : {"fit", "bode"}, default "fit"
        ``"fit"``: rational fit (delay included) + discrete Hilbert transform on a uniform
        grid (thesis route; exact for rational-times-delay data); ``"bode"``: gain–phase
        integral directly on ``freqs`` (no model; needs a dense, wide grid).
    at : array_like, optional
        Frequencies (rad/s, increasing, inside the grid) at which to return the split, e.g.
        the template frequencies; the result is then interpolated there (cubic splines of
        ``ln|P|``, MP phase and all-pass phase in ``ln w``) and ``NMPResult.freqs`` is
        ``at``.  Default: the data frequencies.
    edge_factor : float, default 3
        With ``at``, a :class:`BandEdgeWarning` is issued when a frequency lies within this
        factor of an end of the grid (below ``freqs[0] * edge_factor`` or above
        ``freqs[-1] / edge_factor``), unless the Bode route was told what lies beyond
        (``end_slopes_db`` or ``extend``); ``NMPResult.reliable`` marks the frequencies
        outside these zones in every case.  1 disables the warning.
    tol_deg : float, default 5
        ``is_nmp`` is set when ``max |allpass_phase|`` exceeds this (degrees).
    query : array_like, optional
        Deprecated alias of ``at`` (``DeprecationWarning``).
    **route_options
        Options of the chosen route (an option of the other route is an error).

        ``method="fit"``:

        - ``orders`` (nb, na): orders of the rational fit.  Default: the lowest orders
          (``na = 1 .. max_order``, ``nb = na - 1`` or ``na``, at most ``len(freqs)``
          coefficients) whose relative RMS error is below ``fit_tol``, else the best one
          tried.  The thesis uses 7/7, Eq. (7.19).
        - ``fit`` (FitResult): a fit already made; overrides ``orders`` and ``delay``.
        - ``max_order`` (8), ``fit_tol`` (1e-3): limits of the automatic order choice.
        - ``delay`` ("auto"): ``"auto"`` fits without a delay first and, when that fit
          misses ``fit_tol`` or (automatic orders) has right-half-plane zeros in or near
          the band, also with an estimated delay (kept if it halves the error), so a
          delay in the data is fitted rather than absorbed by spurious RHP zeros; a number
          (seconds, e.g. 0 for the thesis' delay-free fit) or ``"estimate"`` is passed on
          to :func:`~npqft.fit.fit_frequency_response`.
        - ``n_grid`` (32768): uniform intervals ``M`` of the Hilbert grid on ``[0, pi]``
          (the thesis' 32768 points, §9.6).
        - ``grid`` ("bilinear"): uniform in ``theta = 2 atan(w / c)`` (covers
          ``0 <= w <= inf``, ``c`` the geometric centre of ``freqs``), or ``"linear"``, the
          thesis' literal uniform grid in ``w`` on ``[0, w_max]`` (truncates the gain-phase
          kernel at ``w_max``; needs a type-0 model).
        - ``w_max`` (``freqs[-1]``): top of the ``"linear"`` grid, rad/s.

        ``method="bode"``:

        - ``end_slopes_db`` (low, high): asymptotic slopes below the first and above the
          last frequency, dB/decade (see :func:`bode_minimum_phase`); default estimated
          from the last 5 % of the log-frequency span at each end.  The true asymptotes
          (e.g. ``(0, -40)``) are the cheapest cure of the band-edge error.
        - ``extend`` (control.TransferFunction, FitResult or callable ``w -> P(jw)``): a
          model whose magnitude continues the data for ``extend_decades`` (2) decades
          beyond each end (scaled to meet the data at the end points).

    Returns
    -------
    NMPResult
        ``ok`` / ``message`` say whether the split can be trusted (poor fit, frequencies
        near a grid end).

    Raises
    ------
    ValueError
        Among others, for fewer than ``MIN_FREQS`` (8) frequencies.

    Warns
    -----
    BandEdgeWarning
        When ``at`` comes within ``edge_factor`` of a grid end.
    PoorFitWarning
        ``"fit"`` with automatic orders, when no order reaches ``FitResult.ok``.

    Examples
    --------
    A right-half-plane zero at 2 rad/s: the all-pass phase is ``-2 atan(w/2)``.

    >>> import numpy as np
    >>> w = np.logspace(-1, 1.5, 40)
    >>> s = 1j * w
    >>> res = nmp_decomposition(w, (2 - s) / ((s + 1) * (s + 5)), orders=(1, 2))
    >>> bool(np.allclose(res.allpass_phase, -2 * np.arctan(w / 2), atol=1e-6))
    True
    >>> res.ok, res.message
    (True, 'fit route: non-minimum phase, max |all-pass phase| 173 deg (tol_deg 5)')
    """
    w, h = _check_nominal(freqs, response)
    if method not in _ROUTE_OPTIONS:
        raise ValueError(f"method must be 'fit' or 'bode', got {method!r}")
    _check_route_options(method, route_options)
    tol_deg = check_positive(tol_deg, "tol_deg")
    edge_factor = check_positive(edge_factor, "edge_factor")
    if edge_factor < 1:
        raise ValueError(f"edge_factor must be >= 1, got {edge_factor!r}")
    if query is not None:
        warnings.warn(
            "nmp_decomposition(query=) is deprecated, use at=", DeprecationWarning, stacklevel=2
        )
        if at is None:
            at = query
    q = _check_at(at, w)
    route = _bode_route if method == "bode" else _fit_route
    mp_phase, ap, fitres = route(w, h, **route_options)
    issues = [] if fitres is None or fitres.ok else [f"poor fit: {fitres.message}"]
    grid_range = (float(w[0]), float(w[-1]))
    sign, ap = _gain_sign(ap, fitres)
    if q is not None:
        told = method == "bode" and (
            route_options.get("extend") is not None
            or route_options.get("end_slopes_db") is not None
        )
        if not told:
            issues += _band_edge(q, grid_range, edge_factor)
        w, h, mp_phase, ap = _at_query(w, h, mp_phase, ap, q)
    return NMPResult(
        freqs=w,
        response=h,
        mp_response=sign * np.abs(h) * np.exp(1j * mp_phase),
        mp_phase=mp_phase,
        allpass_phase=ap,
        method=method,
        is_nmp=bool(np.max(np.abs(np.degrees(ap))) > tol_deg),
        tol_deg=tol_deg,
        fit=fitres,
        grid_range=grid_range,
        edge_factor=edge_factor,
        issues=tuple(issues),
        sign=sign,
    )


def _gain_sign(ap: np.ndarray, fitres: FitResult | None) -> tuple[float, np.ndarray]:
    """Take the sign of the low-frequency gain out of the all-pass phase.

    The fit route reads it from the fitted model (the sign of its DC gain, the ratio of the
    lowest nonzero coefficients; a delay does not change it). The Bode route has only the
    data: the all-pass phase at the lowest frequency, a multiple of pi away from 0, is taken
    as the gain's sign (this assumes the lowest frequency lies below the all-pass corners,
    i.e. |allpass phase| < 90 deg there once the sign is out).
    """
    k = int(np.round(ap[0] / np.pi))
    if fitres is not None:
        num, den = siso_coefficients(fitres.tf)
        lead = [c[np.flatnonzero(np.abs(c) > 1e-14 * np.max(np.abs(c)))[-1]] for c in (num, den)]
        sign = 1.0 if lead[0] / lead[1] > 0 else -1.0
        # the fit route has put the all-pass phase's limit at w = 0 in [-pi, pi): 0, or -pi
        # for a negative DC gain (not ap[0]: RHP roots below the grid turn it by 2 pi)
        k = -1 if sign < 0 else 0
    else:
        sign = -1.0 if k % 2 else 1.0
    return sign, ap - k * np.pi


_ROUTE_OPTIONS = {
    "fit": ("orders", "fit", "max_order", "fit_tol", "delay", "n_grid", "grid", "w_max"),
    "bode": ("end_slopes_db", "extend", "extend_decades"),
}


def _check_route_options(method: str, options: dict[str, Any]) -> None:
    """Reject options of the other route (ValueError) and unknown ones (TypeError)."""
    other = "bode" if method == "fit" else "fit"
    for name in options:
        if name in _ROUTE_OPTIONS[method]:
            continue
        if name in _ROUTE_OPTIONS[other]:
            raise ValueError(
                f"{name}= is for method={other!r}, not method={method!r}"
                + (" (the fit route extends with its model)" if name == "extend" else "")
            )
        raise TypeError(
            f"nmp_decomposition got an unexpected option {name!r}; method={method!r} takes "
            f"{', '.join(_ROUTE_OPTIONS[method])}"
        )


def _check_nominal(freqs: Any, response: Any) -> tuple[np.ndarray, np.ndarray]:
    """The data grid and the nominal: positive increasing ``freqs``, nonzero ``response``."""
    w = as_increasing(freqs, "freqs", positive=True)
    h = as_1d_float(response, "response", complex_ok=True).astype(complex)
    if h.size != w.size:
        raise ValueError(f"response and freqs must have the same length, got {h.size} and {w.size}")
    if np.any(h == 0):
        raise ValueError("response must be nonzero at every frequency (ln|P| is needed)")
    if w.size < MIN_FREQS:
        raise ValueError(
            f"freqs must have at least {MIN_FREQS} frequencies for a minimum-phase split, got "
            f"{w.size}: the phase follows from the magnitude over a wide band (use a dense "
            f"grid from a decade below to a decade above the band of interest)"
        )
    return w, h


def _check_at(at: Any, w: np.ndarray) -> np.ndarray | None:
    if at is None:
        return None
    q = as_increasing(at, "at", positive=True)
    if q[0] < w[0] or q[-1] > w[-1]:
        raise ValueError(
            f"at must lie inside the data grid [{float(w[0])!r}, {float(w[-1])!r}] rad/s, "
            f"got {float(q[0])!r} .. {float(q[-1])!r}"
        )
    return q


def _band_edge(q: np.ndarray, grid_range: tuple[float, float], edge_factor: float) -> list[str]:
    """Warn (and return the issue) when ``q`` comes within ``edge_factor`` of a grid end."""
    near = (q < grid_range[0] * edge_factor) | (q > grid_range[1] / edge_factor)
    if not np.any(near):
        return []
    text = (
        f"minimum-phase split asked for at {np.count_nonzero(near)} frequencies within "
        f"a factor {edge_factor:g} of the grid ends ({grid_range[0]:g}, "
        f"{grid_range[1]:g} rad/s), e.g. {float(q[near][0]):g} rad/s: the phase there "
        f"depends on the magnitude beyond the grid (an end-slope error of 20 dB/decade "
        f"costs up to ~{_edge_error_deg(q[near], grid_range):.0f} deg there); widen the "
        f"grid, or give end_slopes_db= / extend= (method='bode')"
    )
    warnings.warn(text, BandEdgeWarning, stacklevel=3)
    return [text]


def _at_query(
    w: np.ndarray, h: np.ndarray, mp_phase: np.ndarray, ap: np.ndarray, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The split interpolated to ``q``: cubic splines of ``ln|P|``, MP and all-pass phase
    in ``ln w``; returns ``(q, response, mp_phase, allpass_phase)`` at ``q``."""
    lw, lq = np.log(w), np.log(q)
    spl = scipy.interpolate.CubicSpline
    mag = np.exp(spl(lw, np.log(np.abs(h)))(lq))
    mp_q = spl(lw, mp_phase)(lq)
    ap_q = spl(lw, ap)(lq)
    return q, mag * np.exp(1j * (mp_q + ap_q)), mp_q, ap_q


def _edge_error_deg(q: np.ndarray, grid_range: tuple[float, float]) -> float:
    """Largest phase change at ``q`` from a 20 dB/decade slope error beyond a grid end."""
    k = np.minimum(q / grid_range[0], grid_range[1] / q)
    return float(np.degrees(np.max((2.0 / np.pi) * _chi2(1.0 / k))))


def minimum_phase_equivalent(
    freqs: Any, response: Any, *, method: Method = "fit", **kwargs: Any
) -> tuple[np.ndarray, np.ndarray]:
    """Stable minimum-phase equivalent and all-pass phase of a nominal plant locus.

    The DESIGN.md contract: ``(mp_response, allpass_phase)`` with ``|mp_response| ==
    |response|`` and ``allpass_phase = angle(response) - angle(mp_response)`` in **radians**
    (Eq. (5.60); thesis §7.6), for a non-uniform ``freqs``.  See :func:`nmp_decomposition`
    for the parameters and :class:`NMPResult` for the full output.

    The default route is the most accurate one (DESIGN.md): the fit route with automatic
    orders and ``delay="auto"`` is exact (to ~1e-6 deg) for data of a rational plant times
    a delay, RHP zeros included, where the Bode route is 0.1–1.5 deg off on 60 points per
    3 decades; a delay is fitted rather than absorbed by spurious RHP zeros.  For data no
    low-order model fits (a :class:`~npqft.fit.PoorFitWarning`), use ``method="bode"`` on
    a dense, wide grid.

    At least ``MIN_FREQS`` (8) frequencies are needed.  The result is accurate only well
    inside the grid (a factor ``edge_factor`` = 3 or more from both ends; see the module
    docstring for the error estimate): pass ``at=`` the frequencies you need (they are
    checked, with a :class:`BandEdgeWarning`), and for the Bode route ``end_slopes_db=`` or
    ``extend=`` a model of the magnitude beyond the grid.

    Examples
    --------
    A delay of 0.1 s in front of a minimum-phase lag, on a dense grid, by the Bode route:

    >>> import numpy as np
    >>> w = np.logspace(-2, 3, 1000)
    >>> P = np.exp(-0.1j * w) / (1j * w + 1)
    >>> mp, ap = minimum_phase_equivalent(w, P, method="bode", end_slopes_db=(0, -20))
    >>> band = w < 10
    >>> bool(np.max(np.abs(ap[band] + 0.1 * w[band])) < 1e-3)
    True

    With the default route, on 60 points, the delay is fitted and the split is exact:

    >>> w = np.geomspace(0.05, 50, 60)
    >>> P = np.exp(-0.15j * w) / (1j * w + 1)
    >>> mp, ap = minimum_phase_equivalent(w, P)
    >>> bool(np.max(np.abs(ap + 0.15 * w)) < 1e-6)
    True
    """
    res = nmp_decomposition(freqs, response, method=method, **kwargs)
    return res.mp_response, res.allpass_phase


def is_minimum_phase(
    freqs: Any,
    response: Any,
    *,
    tol_deg: float = 5.0,
    method: Method = "bode",
    **kwargs: Any,
) -> bool:
    """The NMP test of §7.6: is the all-pass phase below ``tol_deg`` everywhere?

    True when ``max |angle(P_o) - angle(P_mo)|`` over ``freqs`` is at most ``tol_deg``
    degrees, i.e. the locus already is (within tolerance) that of a stable minimum-phase
    plant and no shift of the bounds is needed.  ``method`` and ``kwargs`` as for
    :func:`nmp_decomposition`; the default Bode route needs a dense, wide grid.

    Examples
    --------
    >>> import numpy as np
    >>> w = np.logspace(-2, 2, 400)
    >>> s = 1j * w
    >>> is_minimum_phase(w, 1 / (s + 1), end_slopes_db=(0, -20))
    True
    >>> is_minimum_phase(w, (1 - s) / (s + 1) ** 2, end_slopes_db=(0, -20))
    False
    """
    res = nmp_decomposition(freqs, response, method=method, tol_deg=tol_deg, **kwargs)
    return not res.is_nmp
