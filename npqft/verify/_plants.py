"""The plant set as :func:`npqft.verify.check_design` checks it, and nominal stability.

:func:`checked_plant_set` evaluates plant models exactly (a list of transfer functions or a
callable family ``plants(freqs) -> records × freqs``) or interpolates data (an FRFSet or
a TemplateSet, :func:`npqft.ident.interpolate_frfset`) on the design frequencies plus dense
points between them, and says which values were interpolated. :func:`nominal_stability`
answers only where the information decides: closed-loop poles for rational models, a
Nyquist count (Nyquist criterion, e.g. Skogestad & Postlethwaite 2005, Thm 4.9) when the
band covers the crossover and both ends are decisive, otherwise ``None`` with a note.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from .._validate import as_increasing
from ..lti import freqresp, is_stable

__all__ = [
    "PlantSet",
    "checked_plant_set",
    "nominal_stability",
    "RobustStability",
    "robust_stability",
]

_PER_DECADE = 80


def _dense_grid(freqs: np.ndarray, dense: int) -> tuple[np.ndarray, np.ndarray]:
    if dense <= 0 or freqs.size < 2:
        return freqs.copy(), np.ones(freqs.size, bool)
    parts, flags = [], []
    for a, b in zip(freqs[:-1], freqs[1:], strict=True):
        parts.append(np.geomspace(a, b, dense + 2)[:-1])
        flags.append(np.r_[True, np.zeros(dense, bool)])
    parts.append(freqs[-1:])
    flags.append(np.array([True]))
    return np.concatenate(parts), np.concatenate(flags)


@dataclass(frozen=True, eq=False)
class PlantSet:
    """The plants as :func:`check_design` checks them (from :func:`checked_plant_set`).

    Attributes
    ----------
    freqs : ndarray
        Design frequencies plus the dense points between them, rad/s.
    is_design : ndarray of bool
    response : ndarray of complex, shape (records, freqs)
    interpolated : ndarray of bool
        True where the response was interpolated from data (not evaluated on a model).
    evaluate : callable or None
        ``evaluate(freqs) -> records × freqs`` for models (None for data).
    models : list of control.LTI or None
        The rational models when a list of them was given.
    """

    freqs: np.ndarray
    is_design: np.ndarray
    response: np.ndarray
    interpolated: np.ndarray
    evaluate: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False)
    models: list | None = field(default=None, repr=False)


def _family(plants: Any) -> tuple[Callable[[np.ndarray], np.ndarray], list | None] | None:
    """(evaluate, models) when ``plants`` are models, else None (data)."""
    if isinstance(plants, control.LTI):
        plants = [plants]
    if (
        isinstance(plants, (list, tuple))
        and plants
        and all(isinstance(p, control.LTI) for p in plants)
    ):
        models = list(plants)
        return (lambda w: np.vstack([freqresp(p, w) for p in models])), models
    if callable(plants) and not hasattr(plants, "response"):

        def evaluate(w: np.ndarray) -> np.ndarray:
            r = np.asarray(plants(w), dtype=complex)
            if r.ndim == 1:
                r = r[np.newaxis, :]
            if r.ndim != 2 or r.shape[1] != w.size:
                raise ValueError(
                    f"plants(freqs) must return records x freqs ({w.size} columns), got "
                    f"shape {r.shape}"
                )
            return r

        return evaluate, None
    return None


def checked_plant_set(plants: Any, dense: int = 4, *, design_freqs: Any = None) -> PlantSet:
    """The plant responses on the design frequencies and ``dense`` points between each pair.

    Parameters
    ----------
    plants : FRFSet, TemplateSet, list of control.TransferFunction or callable
        Data (``.freqs``/``.response``, or templates: point i of every template is record
        i), interpolated between design frequencies by :func:`npqft.ident.interpolate_frfset`
        (log-magnitude and unwrapped phase); or models, evaluated exactly (a callable is
        ``plants(freqs) -> records × freqs``).
    dense : int
        Extra log-spaced frequencies between consecutive design frequencies.
    design_freqs : array_like, optional
        Design frequencies for models (data carry their own).

    Returns
    -------
    PlantSet

    Examples
    --------
    >>> import control
    >>> ps = checked_plant_set([control.tf([1.0], [1.0, 0.0])], 1, design_freqs=[1.0, 4.0])
    >>> ps.freqs.tolist(), bool(ps.interpolated.any())
    ([1.0, 2.0, 4.0], False)
    """
    from ..templates import _plant_set

    if isinstance(dense, bool) or not isinstance(dense, (int, np.integer)) or dense < 0:
        if not (isinstance(dense, float) and dense.is_integer() and dense >= 0):
            raise ValueError(f"dense must be an integer >= 0, got {dense!r}")
    fam = _family(plants)
    if fam is not None:
        if design_freqs is None:
            raise ValueError(
                "plants given as models need design frequencies: pass design_freqs= or "
                "specs with freqs"
            )
        w0 = as_increasing(design_freqs, "design_freqs")
        w, is_design = _dense_grid(w0, int(dense))
        r = fam[0](w)
        return PlantSet(w, is_design, r, np.zeros(w.size, bool), fam[0], fam[1])
    if isinstance(plants, np.ndarray):
        raise TypeError(
            "plants must have .freqs and .response (an npqft.ident.FRFSet), be a TemplateSet, "
            "a list of control.TransferFunction or a callable of freqs; for an array of "
            "responses use FRFSet(freqs, response)"
        )
    w0, r0, _ = _plant_set(plants, name="plants")
    if np.any(np.isnan(r0)):
        raise ValueError(
            "plants: the templates hold different numbers of points; check_design needs the "
            "same records at every frequency (pass the FRFSet)"
        )
    if not np.all(np.isfinite(r0)) or np.any(r0 == 0):
        raise ValueError("plants.response must be finite, non-zero, shape (records, freqs)")
    w, is_design = _dense_grid(w0, int(dense))
    if w.size == w0.size:
        return PlantSet(w, is_design, r0, np.zeros(w.size, bool))
    from ..ident import FRFSet, interpolate_frfset

    r = np.asarray(interpolate_frfset(FRFSet(w0, r0), w).response, dtype=complex)
    return PlantSet(w, is_design, r, ~is_design)


def _nyquist_encirclements(l0: np.ndarray) -> int:
    """Clockwise encirclements of −1 by the closed curve L(jω), ω from −∞..∞ (grid)."""
    curve = np.concatenate([np.conj(l0[::-1]), l0])
    z = curve + 1.0
    ang = np.unwrap(np.angle(z))
    total = ang[-1] - ang[0] + np.angle(z[0] / z[-1])
    return int(-np.round(total / (2 * np.pi)))


def _end_decisive(l: complex) -> bool:
    """The straight closure between ``l`` and its conjugate stays well away from −1."""
    return bool(abs(l) < 0.5 or abs(l.imag) <= 0.25 * abs(l.real + 1.0))


def _rhp_poles(G: Any) -> int | None:
    if not isinstance(G, control.LTI):
        return None
    p = np.asarray(G.poles())
    return int(np.sum(np.abs(p) > 1)) if G.isdtime(strict=True) else int(np.sum(p.real > 0))


def nominal_stability(
    G: Any,
    plants: PlantSet,
    *,
    plant_model: Any = None,
    nominal: Any = "centroid",
) -> tuple[bool | None, str]:
    """Nominal closed-loop stability, only where it is decided, and how.

    - ``plant_model`` (and a rational ``G``): closed-loop poles of ``G·plant_model``;
    - rational plant models and ``G``: the closed-loop poles for every model (all stable);
    - otherwise a Nyquist count of the nominal loop (plant assumed stable), decided only when
      the band covers the crossover (``|L| < 1`` at its top) and both ends are decisive
      (``|L| < 0.5``, or the closing segment of the curve crosses the real axis well away
      from −1); a callable family is evaluated over 1000× the band on each side first.
      Otherwise ``None``, with a note saying why.

    Returns
    -------
    stable : bool or None
    note : str

    Examples
    --------
    ``L = 10/(s(s+1))`` measured over 0.1–100 rad/s: the integrator's closure of the Nyquist
    curve is not in the data, so the data do not decide; the model does (``s² + s + 10``).

    >>> import control, numpy as np
    >>> P = control.tf([10.0], [1.0, 1.0, 0.0])
    >>> w = np.geomspace(0.1, 100, 50)
    >>> from npqft.ident import FRFSet
    >>> data = checked_plant_set(FRFSet(w, P(1j * w)[None, :]), 0)
    >>> nominal_stability(control.tf(1, 1), data)[0] is None
    True
    >>> nominal_stability(control.tf(1, 1), checked_plant_set([P], 0, design_freqs=w))[0]
    True
    """
    from ..templates import templates_from_responses

    if plant_model is not None and isinstance(G, control.LTI):
        cl = control.feedback(G * plant_model, 1)
        return is_stable(cl), "closed-loop poles of G*plant_model"
    if plants.models is not None and isinstance(G, control.LTI):
        bad = [i for i, p in enumerate(plants.models) if not is_stable(control.feedback(G * p, 1))]
        note = f"closed-loop poles of G*P for each of the {len(plants.models)} plant models"
        if bad:
            note += f"; unstable for plants {bad[:5]}"
        return not bad, note
    w, P = plants.freqs, plants.response
    if plants.evaluate is not None:
        w = np.geomspace(w[0] / 1e3, w[-1] * 1e3, 6 * _PER_DECADE + 1)
        P = plants.evaluate(w)
    p0 = np.asarray(templates_from_responses(w, P, nominal).nominal, dtype=complex)
    l0 = freqresp(G, w) * p0
    p_rhp = _rhp_poles(G)
    where = f"over {w[0]:.3g}-{w[-1]:.3g} rad/s"
    if not (abs(l0[-1]) < 1 and _end_decisive(l0[-1])):
        return None, (
            f"not decided: |L| = {abs(l0[-1]):.3g} at the top of the band {where}, the band "
            f"does not demonstrably cover the crossover; pass plant_model or plant models"
        )
    if not _end_decisive(l0[0]):
        return None, (
            f"not decided: L = {l0[0]:.3g} at the bottom of the band {where} (integrators or "
            f"low-frequency dynamics outside the data); pass plant_model or plant models"
        )
    n_cw = _nyquist_encirclements(l0)
    z = n_cw + (p_rhp or 0)
    note = (
        f"Nyquist count {where} (plant assumed stable, open-loop RHP poles of G = "
        f"{'unknown, taken as 0' if p_rhp is None else p_rhp}, clockwise encirclements of "
        f"-1 = {n_cw})"
    )
    return z == 0, note


# --------------------------------------------------------------------------------------
# robust stability over the whole plant set (issue 18)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class RobustStability:
    """Closed-loop poles of ``G·P_i/(1 + G·P_i)`` for every plant model (from
    :func:`robust_stability`).

    Attributes
    ----------
    poles : tuple of ndarray
        Closed-loop poles per plant: the roots of ``n_G n_P + d_G d_P``.
    discrete : bool
        Discrete time (the worst pole is the largest ``|z|``) or continuous (largest real
        part).
    """

    poles: tuple
    discrete: bool = False

    def _measure(self) -> np.ndarray:
        f = np.abs if self.discrete else np.real
        return np.array([f(p).max() if p.size else -np.inf for p in self.poles])

    def _worst_each(self) -> np.ndarray:
        f = np.abs if self.discrete else np.real
        return np.array(
            [p[int(np.argmax(f(p)))] if p.size else np.nan + 0j for p in self.poles], complex
        )

    @property
    def worst_plant(self) -> int:
        """Index of the plant whose closed loop has the worst pole."""
        return int(np.argmax(self._measure()))

    @property
    def worst_pole(self) -> complex:
        """The worst closed-loop pole over the set (largest real part; discrete: ``|z|``)."""
        return complex(self._worst_each()[self.worst_plant])

    @property
    def ok(self) -> bool:
        """Every closed loop stable (all poles with ``Re p < 0``; discrete ``|z| < 1``)."""
        m = self._measure()
        return bool(np.all(m < 1.0)) if self.discrete else bool(np.all(m < 0.0))

    @property
    def unstable_plants(self) -> list:
        """Indices of the plants with an unstable closed loop."""
        m = self._measure()
        return np.flatnonzero(m >= (1.0 if self.discrete else 0.0)).tolist()

    @property
    def message(self) -> str:
        """One line: robustly stable, or which plants are not and what to try."""
        p = self.worst_pole
        where = "|z|" if self.discrete else "Re"
        val = abs(p) if self.discrete else p.real
        head = f"worst closed-loop pole {p:.4g} ({where} = {val:.4g}) for plant {self.worst_plant}"
        if not self.discrete and p.imag != 0 and p.real < 0:  # a resonance: how sharp
            head += f"; damping of that pair ζ = {-p.real / abs(p):.3g}"
        if self.ok:
            return f"robustly stable over {len(self.poles)} plants; {head}"
        bad = self.unstable_plants
        return (
            f"not robustly stable: {len(bad)} of {len(self.poles)} closed loops unstable "
            f"(plants {bad[:5]}); {head}; lower the gain or add phase lead at crossover"
        )

    def table(self):
        """One row per plant: its worst closed-loop pole and whether its loop is stable."""
        import pandas as pd

        w = self._worst_each()
        m = self._measure()
        lim = 1.0 if self.discrete else 0.0
        return pd.DataFrame(
            {
                "plant": np.arange(len(self.poles)),
                "worst_pole_real": w.real,
                "worst_pole_imag": w.imag,
                "worst_pole_abs": np.abs(w),
                "stable": m < lim,
            }
        )


def _char_poly(G: Any, P: Any, i: int) -> np.ndarray:
    from ..lti import siso_coefficients

    ng, dg = siso_coefficients(G, "G")
    npl, dpl = siso_coefficients(P, f"plants[{i}]")
    return np.polyadd(np.polymul(ng, npl), np.polymul(dg, dpl))


def robust_stability(G: Any, models: Any) -> RobustStability:
    """Closed-loop poles of the unity-feedback loop ``G·P_i`` for every plant model ``P_i``.

    The poles are the roots of the characteristic polynomial ``n_G n_P + d_G d_P``
    (numerators and denominators of G and P_i, no cancellation), the check the QFT Toolbox
    and QFTbx make on the whole plant set before sign-off.

    Parameters
    ----------
    G : control.TransferFunction or StateSpace
        Controller (SISO).
    models : list of control.LTI
        The plant models, same time base as ``G`` (a family ``family(**params) -> TF`` over a
        grid: :func:`npqft.templates.plant_models`).

    Returns
    -------
    RobustStability
        ``.worst_pole``, ``.worst_plant``, ``.ok``, ``.table()``.

    Examples
    --------
    ``G = 2``, plants ``1/(s - 1)`` and ``1/(s + 1)``: poles at −1 and −3.

    >>> import control
    >>> rs = robust_stability(control.tf(2, 1), [control.tf(1, [1, -1]), control.tf(1, [1, 1])])
    >>> rs.ok, rs.worst_plant, rs.worst_pole
    (True, 0, (-1+0j))
    """
    if isinstance(models, control.LTI):
        models = [models]
    models = list(models)
    if not models:
        raise ValueError("models must hold at least one control.TransferFunction, got none")
    if not isinstance(G, control.LTI):
        raise TypeError(f"G must be a control.TransferFunction for closed-loop poles, got {G!r}")
    dt_g = G.dt
    discrete = bool(G.isdtime(strict=True))
    poles = []
    for i, P in enumerate(models):
        if not isinstance(P, control.LTI):
            raise TypeError(f"models[{i}] must be a control.TransferFunction, got {P!r}")
        if bool(P.isdtime(strict=True)) != discrete or (discrete and P.dt != dt_g):
            raise ValueError(
                f"models[{i}] has sampling time {P.dt!r} but G has {dt_g!r}; the loop needs "
                f"one time base"
            )
        poles.append(np.roots(np.trim_zeros(_char_poly(G, P, i), "f")))
    return RobustStability(tuple(poles), discrete)
