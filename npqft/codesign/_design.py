"""G and F chosen together against nonlinear closed-loop runs, QFT bounds as constraints."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from .._search import polish, search_box
from .._validate import as_2d_float, check_positive, describe

__all__ = ["BodeForm", "CoDesign", "codesign"]


@dataclass(frozen=True)
class BodeForm:
    """A SISO transfer function in Bode form, ``K Π(s/z + 1) / (s^m Π(s/p + 1))``.

    Real corners are held as ``log10 |root|``, complex pairs as ``(log10 ω_n, log10 ζ)``;
    ``K`` (the gain of the lowest power of ``s``) as ``log10 K``, or fixed (unit DC gain,
    a prefilter) with ``fixed_gain``. :meth:`vector` and :meth:`build` map between the
    transfer function and the search vector.

    Examples
    --------
    >>> g = control.tf([2.0, 2.0], [1.0, 4.0, 0.0])  # 0.5 (s + 1) / (s (s/4 + 1))
    >>> form = BodeForm.of(g)
    >>> np.round(form.vector(), 4).tolist()
    [-0.301, 0.0, 0.6021]
    >>> h = form.build(form.vector())
    >>> bool(np.allclose(h.num[0][0] / h.den[0][0][0], g.num[0][0] / g.den[0][0][0]))
    True
    """

    zeros_real: int
    zeros_pairs: int
    poles_real: int
    poles_pairs: int
    integrators: int
    fixed_gain: bool
    x0: np.ndarray = field(repr=False)

    @staticmethod
    def _split(roots: np.ndarray) -> tuple[list[float], list[tuple[float, float]], int]:
        real, pairs, origin = [], [], 0
        for r in roots:
            if abs(r) < 1e-9:
                origin += 1
            elif abs(r.imag) < 1e-9 * max(1.0, abs(r)):
                if r.real > 0:
                    raise ValueError(
                        f"a root in the right half-plane ({r.real:g}) is not supported"
                    )
                real.append(float(np.log10(-r.real)))
            elif r.imag > 0:
                wn = abs(r)
                pairs.append((float(np.log10(wn)), float(np.log10(-r.real / wn))))
        return real, pairs, origin

    @classmethod
    def of(cls, sys: Any, *, fixed_gain: bool = False) -> BodeForm:
        """The Bode form of a continuous SISO transfer function with LHP (or origin) roots."""
        if not isinstance(sys, control.TransferFunction) or sys.dt not in (0, None):
            raise TypeError(
                f"sys must be a continuous control.TransferFunction, got {describe(sys)}"
            )
        num = np.trim_zeros(np.atleast_1d(np.squeeze(sys.num[0][0])).astype(float), "f")
        den = np.trim_zeros(np.atleast_1d(np.squeeze(sys.den[0][0])).astype(float), "f")
        zr, zp, z0 = cls._split(np.roots(num))
        pr, pp, p0 = cls._split(np.roots(den))
        if z0:
            raise ValueError("a zero at the origin is not supported")
        k = num[np.flatnonzero(num)[-1]] / den[np.flatnonzero(den)[-1]]
        if k <= 0:
            raise ValueError(f"the Bode gain must be positive, got {k:g}")
        x = ([] if fixed_gain else [float(np.log10(k))]) + zr + [v for q in zp for v in q]
        x += pr + [v for q in pp for v in q]
        return cls(len(zr), len(zp), len(pr), len(pp), p0, fixed_gain, np.asarray(x, float))

    def vector(self) -> np.ndarray:
        return self.x0.copy()

    def size(self) -> int:
        return self.x0.size

    def build(self, x: Any) -> control.TransferFunction:
        """The transfer function of the search vector ``x``."""
        x = np.asarray(x, dtype=float)
        i = 0
        k = 1.0
        if not self.fixed_gain:
            k, i = 10.0 ** x[0], 1

        def factors(n_real, n_pairs):
            nonlocal i
            poly = np.array([1.0])
            for _ in range(n_real):
                poly = np.polymul(poly, [10.0 ** -x[i], 1.0])
                i += 1
            for _ in range(n_pairs):
                wn, z = 10.0 ** x[i], 10.0 ** x[i + 1]
                poly = np.polymul(poly, [1.0 / wn**2, 2.0 * z / wn, 1.0])
                i += 2
            return poly

        num = k * factors(self.zeros_real, self.zeros_pairs)
        den = np.polymul(
            factors(self.poles_real, self.poles_pairs), [1.0] + [0.0] * self.integrators
        )
        return control.tf(num, den)

    def box(self, span: float, gain_span: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """Search box: ``±span`` decades around each corner and ``±gain_span`` on the gain;
        the damping ratios of complex pairs in ``[0.1, 2]``."""
        lo, hi = self.x0 - span, self.x0 + span
        if not self.fixed_gain:
            lo[0], hi[0] = self.x0[0] - gain_span, self.x0[0] + gain_span
        i = 0 if self.fixed_gain else 1
        for n_real, n_pairs in (
            (self.zeros_real, self.zeros_pairs),
            (self.poles_real, self.poles_pairs),
        ):
            i += n_real
            for _ in range(n_pairs):
                lo[i + 1], hi[i + 1] = np.log10(0.1), np.log10(2.0)
                i += 2
        return lo, hi


@dataclass(frozen=True)
class CoDesign:
    """Result of :func:`codesign`.

    Attributes
    ----------
    controller, prefilter : control.TransferFunction
        G and F chosen together.
    worst : float
        Worst envelope excursion over the tuning records (output units).
    target : float
        The excursion the design was asked not to exceed (the physical floor).
    bound_margin_db : ndarray
        Smallest loop-bound margin per design frequency (>= 0: met).
    prefilter_margin_db : ndarray or None
        Smallest margin of ``|F T|`` inside ``[|T_L|, |T_U|]`` per design frequency, or None
        when the prefilter band was not a constraint.
    evaluations : int
        Nonlinear closed-loop batches run.
    seconds : float
        Wall-clock time of the search.
    history : ndarray
        Best cost after each evaluation.
    """

    controller: control.TransferFunction
    prefilter: control.TransferFunction
    worst: float
    target: float
    bound_margin_db: np.ndarray
    prefilter_margin_db: np.ndarray | None
    evaluations: int
    seconds: float = field(compare=False)
    history: np.ndarray = field(repr=False, compare=False)

    @property
    def bounds_ok(self) -> bool:
        ok = bool(np.all(self.bound_margin_db >= -1e-9))
        if self.prefilter_margin_db is not None:
            ok = ok and bool(np.all(self.prefilter_margin_db >= -1e-9))
        return ok

    @property
    def ok(self) -> bool:
        """The QFT bounds are met and the tuning records stay within the target."""
        return self.bounds_ok and self.worst <= self.target

    @property
    def message(self) -> str:
        if self.ok:
            return (f"worst excursion {self.worst:.4g} <= target {self.target:.4g} on the "
                    "tuning records; every QFT bound met")  # fmt: skip
        parts = []
        if self.worst > self.target:
            parts.append(
                f"worst excursion {self.worst:.4g} above the target {self.target:.4g}: try a "
                "richer F or G structure, more iterations or a wider span"
            )
        if not self.bounds_ok:
            parts.append(
                f"a QFT bound is missed by {-min(self._margins()):.3g} dB: raise the penalty"
            )
        return "; ".join(parts)

    def _margins(self) -> list[float]:
        m = [float(np.min(self.bound_margin_db))]
        if self.prefilter_margin_db is not None:
            m.append(float(np.min(self.prefilter_margin_db)))
        return m

    def summary(self) -> dict:
        from ..lti import siso_coefficients

        def nd(sys):
            num, den = siso_coefficients(sys)
            return {"num": [float(v) for v in num], "den": [float(v) for v in den]}

        return {
            "ok": self.ok,
            "worst_excursion_tuning": float(self.worst),
            "target": float(self.target),
            "min_bound_margin_db": float(np.min(self.bound_margin_db)),
            "min_prefilter_margin_db": (
                None
                if self.prefilter_margin_db is None
                else float(np.min(self.prefilter_margin_db))
            ),
            "evaluations": int(self.evaluations),
            "G": nd(self.controller),
            "F": nd(self.prefilter),
        }


def codesign(
    params: Any,
    controller: control.TransferFunction,
    prefilter: control.TransferFunction,
    reference: Any,
    dt: float,
    specs: Any,
    *,
    templates: Any,
    bounds: Any,
    target: float = 0.0,
    nominal_tf: Any = None,
    constrain_prefilter: bool = True,
    penalty: float = 1.0,
    span: float = 0.5,
    gain_span: float = 0.5,
    maxiter: int = 4,
    popsize: int = 2,
    polish_maxfev: int = 60,
    rng: Any = None,
    simulate: Callable[..., Any] | None = None,
    names: Sequence[str] | None = None,
    **sim_kwargs: Any,
) -> CoDesign:
    r"""Choose G and F together: smallest nonlinear envelope excursion, QFT bounds kept.

    The cost of a candidate ``(G, F)`` is the worst excursion of the nonlinear closed-loop
    runs of ``reference`` outside their tracking envelopes (:func:`npqft.verify.
    verify_tracking`, Eq. 7.2 in time) plus ``penalty`` times the dB by which the loop
    ``G P_0`` misses any of ``bounds`` (:func:`npqft.loopshape.check_loop`, the QFT
    bounds of §7.5 as constraints) and, with ``constrain_prefilter``, by which
    ``|F G P/(1 + G P)|`` leaves ``[|T_L|, |T_U|]`` on any template point
    (:func:`npqft.prefilter.verify_prefilter`, Eq. 5.15). A candidate whose nominal loop
    is unstable (with ``nominal_tf``) costs ``inf`` and is not simulated. The search is
    :func:`npqft._search.search_box` (differential evolution then Nelder–Mead) in the
    :class:`BodeForm` of the starting ``controller`` and ``prefilter`` (their structures
    are kept; corners move within ``±span`` decades, the gain within ``±gain_span``).
    Below ``target`` the excursion no longer counts: the search then only keeps the bounds.

    Parameters
    ----------
    params : DrivelineParams or None
        The nonlinear plant.
    controller, prefilter : control.TransferFunction
        Starting G and F (F: unit DC gain; give a lead–lag to let F shape the phase).
    reference : array_like (records, samples)
        The tuning references (absolute wheel speed).
    dt : float
    specs : npqft.specs.QFTSpecs
        With the tracking models T_U, T_L.
    templates, bounds : TemplateSet, BoundSet
        The LTIE templates and the QFT bounds at the design frequencies.
    target : float
        Excursion that is good enough (the physical floor, :func:`envelope_floor`).
    nominal_tf : control.TransferFunction, optional
        Rational nominal plant (with its delay): closed-loop stability of every candidate.
    constrain_prefilter : bool
    penalty : float
        Cost per dB of bound violation (output units per dB).
    span, gain_span : float
        Search box half-widths in decades.
    maxiter, popsize, polish_maxfev : int
        Differential-evolution generations, population factor and Nelder–Mead evaluations;
        ``maxiter=0`` skips the global stage (a Nelder–Mead polish from the start only).
    rng : int or Generator
    simulate : callable, optional
        Closed-loop simulator (default :func:`npqft.plants.driveline.simulate_closed_loop`).
    names : sequence of str, optional
    **sim_kwargs
        Passed to the simulator.

    Returns
    -------
    CoDesign
    """
    from ..loopshape import check_loop
    from ..lti import is_stable
    from ..prefilter import verify_prefilter
    from ..verify import verify_tracking

    ref = as_2d_float(reference, "reference")
    dt = check_positive(dt, "dt")
    if getattr(specs, "tracking_upper", None) is None:
        raise ValueError("specs must be a QFTSpecs with tracking models (tracking_upper/lower)")
    g_form = BodeForm.of(controller)
    f_form = BodeForm.of(prefilter, fixed_gain=True)
    n_g = g_form.size()
    lo_g, hi_g = g_form.box(span, gain_span)
    lo_f, hi_f = f_form.box(span)
    lo, hi = np.r_[lo_g, lo_f], np.r_[hi_g, hi_f]
    x0 = np.r_[g_form.vector(), f_form.vector()]
    TU, TL = specs.tracking_upper, specs.tracking_lower
    state = {"n": 0, "best": np.inf, "history": []}

    def split(x):
        return g_form.build(x[:n_g]), f_form.build(x[n_g:])

    def violations(G, F):
        chk = check_loop(G, templates, bounds=bounds, nominal_tf=nominal_tf)
        stable = True
        if nominal_tf is not None:
            stable = is_stable(control.feedback(G * nominal_tf, 1))
        m = np.asarray(chk.bound_margin_db, float)
        if np.isfinite(chk.peak_db) and chk.peak_db > chk.peak_level_db:  # |T0| <= γ above
            m = np.r_[m, chk.peak_level_db - chk.peak_db]
        pm = None
        if constrain_prefilter:
            pc = verify_prefilter(F, G, templates, specs)
            pm = np.minimum(pc.upper_margin_db, pc.lower_margin_db)
        return stable, m, pm

    def cost(x):
        G, F = split(np.clip(x, lo, hi))
        stable, m, pm = violations(G, F)
        if not stable:
            return np.inf
        miss = np.sum(np.maximum(-m, 0.0)) + (0.0 if pm is None else np.sum(np.maximum(-pm, 0)))
        try:
            v = verify_tracking(params, G, ref, dt, TU, TL, prefilter=F, simulate=simulate,
                                names=names, **sim_kwargs)  # fmt: skip
            worst = v.worst if np.isfinite(v.worst) else np.inf
        except (ValueError, FloatingPointError, np.linalg.LinAlgError):
            worst = np.inf
        state["n"] += 1
        c = max(worst, target) + penalty * miss
        state["best"] = min(state["best"], c)
        state["history"].append(state["best"])
        return c

    t0 = time.perf_counter()
    if maxiter > 0:
        x, _ = search_box(
            cost, lo, hi, rng=rng, x0=x0, maxiter=maxiter, popsize=popsize,
            polish_options={"maxfev": polish_maxfev},
        )  # fmt: skip
    elif polish_maxfev > 0:  # no global stage: a Nelder-Mead polish from the start
        x, _ = polish(cost, x0, maxfev=polish_maxfev)
    else:
        x = x0
    c0 = cost(x0)
    if c0 <= cost(x):
        x = x0
    seconds = time.perf_counter() - t0
    G, F = split(np.clip(x, lo, hi))
    _, m, pm = violations(G, F)
    v = verify_tracking(params, G, ref, dt, TU, TL, prefilter=F, simulate=simulate, names=names,
                        **sim_kwargs)  # fmt: skip
    return CoDesign(G, F, float(v.worst), float(target), m, pm, state["n"], seconds,
                    np.asarray(state["history"]))  # fmt: skip
