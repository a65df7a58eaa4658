"""Linear checks of a QFT design: every spec on every plant, and step responses (§5.11, §7.8).

:func:`check_design` evaluates the closed-loop specifications of Eq. (5.13)–(5.17),
(7.1)–(7.3) directly on every plant (not through the bounds), in four steps:

1. :func:`checked_plant_set` — the plant responses on the design frequencies plus dense
   points between them: exact for models (a list of transfer functions or a callable
   family), interpolated (and labelled so) for data (an FRFSet or a TemplateSet);
2. ``T, S = npqft.lti.closed_loop(G(jω) P(jω))``;
3. one margin per kind from :data:`npqft.bounds.BOUND_KINDS` (``.level(specs, freqs)``
   against ``.measure(L, P, G)``);
4. :func:`nominal_stability`: closed-loop poles for rational models, a Nyquist count only
   when the data decide it, otherwise ``None`` with a note; and, for a list of rational
   plant models, :func:`robust_stability` (every plant's closed-loop poles, the worst one).

:func:`closed_loop_step_responses` and :func:`step_envelope_check` (the linear time-domain
check of Fig. 5.6, Eq. 5.3, 5.63) live in ``_step.py`` and are re-exported here.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import pandas as pd

from .._validate import describe
from ..lti import freqresp
from ._margins import margins as _margins
from ._margins import same_timebase as _same_timebase
from ._margins import sweep as _sweep
from ._plants import (
    RobustStability,
    checked_plant_set,
    nominal_stability,
    robust_stability,
)
from ._step import StepEnvelopeCheck, closed_loop_step_responses, step_envelope_check
from ._uncertain import disc_margins as _disc_margins
from ._uncertain import undecided as _undecided
from ._uncertain import worst

__all__ = [
    "DesignCheck",
    "check_design",
    "closed_loop_step_responses",
    "StepEnvelopeCheck",
    "step_envelope_check",
]


@dataclass(frozen=True, eq=False)
class DesignCheck:
    """Result of :func:`check_design`.

    Attributes
    ----------
    freqs : ndarray
        Frequencies checked (design frequencies plus the dense points between them).
    is_design : ndarray of bool
        True at the design frequencies.
    margins_db : dict[str, ndarray]
        Closed-loop spec margins per kind over all plants, dB (≥ 0: met); NaN at the
        frequencies outside the kind's band (``specs.bands``: not a requirement there).
    nominal_stable : bool or None
        Nominal closed-loop stability; None where the data cannot decide it.
    stability_note : str
        How nominal stability was decided (or why not).
    interpolated : ndarray of bool
        True where the plant responses were interpolated from data.
    sweep_freqs, sweep_margin_db : ndarray or None
        The stability sweep ``20log γ − max 20log|T|`` from the lowest design frequency to
        100× the top one on plant models (None when only data were given).
    sweep_note : str
    robust : RobustStability or None
        Closed-loop poles of every plant model with G (None when the plants are data or G
        is not rational): :attr:`worst_pole`, :attr:`worst_plant`, :attr:`robustly_stable`.
    sweep_nominal_only : bool
        True when the plants are data and the sweep ran on ``plant_model`` alone: above the
        design band only the nominal was checked, not every plant (``.message`` says so).
    disc_margins_db : dict[str, ndarray] or None
        For a local-smoothing FRF set: the margins per kind at the design frequencies (NaN
        between them) on every point of the estimates' confidence discs at level
        ``confidence`` (the worst a plant inside them could have); None otherwise.
    confidence : float or None
        The level of those discs.
    """

    freqs: np.ndarray
    is_design: np.ndarray
    margins_db: dict
    nominal_stable: bool | None
    stability_note: str = ""
    interpolated: np.ndarray | None = None
    sweep_freqs: np.ndarray | None = None
    sweep_margin_db: np.ndarray | None = None
    sweep_note: str = ""
    robust: RobustStability | None = None
    sweep_nominal_only: bool = False
    disc_margins_db: dict | None = None
    confidence: float | None = None

    @property
    def robustly_stable(self) -> bool | None:
        """Every plant model's closed loop stable (None when it cannot be decided)."""
        return None if self.robust is None else self.robust.ok

    @property
    def worst_pole(self) -> complex | None:
        """Worst closed-loop pole over the plant set (largest Re; discrete largest |z|)."""
        return None if self.robust is None else self.robust.worst_pole

    @property
    def worst_plant(self) -> int | None:
        """Index of the plant with the worst closed-loop pole."""
        return None if self.robust is None else self.robust.worst_plant

    @property
    def worst_margin_db(self) -> np.ndarray:
        """Worst margin over the specs that apply per frequency (dB; NaN where none does)."""
        return worst(self.margins_db)

    @property
    def disc_worst_margin_db(self) -> np.ndarray | None:
        """Worst margin within the estimates' confidence discs (dB; None without discs)."""
        return None if self.disc_margins_db is None else worst(self.disc_margins_db)

    @property
    def undecided(self) -> str:
        """The spec a plant inside the estimates' confidence discs may miss, or ''."""
        return _undecided(self.freqs, self.disc_margins_db, self.confidence)

    def worst_db(self) -> np.ndarray:
        """Deprecated: use :attr:`worst_margin_db`."""
        warnings.warn(
            "DesignCheck.worst_db() is deprecated, use .worst_margin_db",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.worst_margin_db

    def _interp(self) -> np.ndarray:
        return np.zeros(self.freqs.size, bool) if self.interpolated is None else self.interpolated

    @property
    def ok(self) -> bool:
        """All margins in band (and the sweep) ≥ 0 within 1e-9 dB, no loop known unstable."""
        met = all(bool(np.all(~(m < -1e-9))) for m in self.margins_db.values())
        if self.sweep_margin_db is not None:
            met = met and bool(np.all(~(self.sweep_margin_db < -1e-9)))
        return met and self.nominal_stable is not False and self.robustly_stable is not False

    @property
    def message(self) -> str:
        """One line: what failed where and what to try, or that every spec is met."""
        worst = self.worst_margin_db
        i = int(np.nanargmin(worst))
        kind = min(self.margins_db, key=lambda k: np.nan_to_num(self.margins_db[k][i], nan=np.inf))
        interp = " (interpolated between design frequencies)" if self._interp()[i] else ""
        parts = []
        if worst[i] < -1e-9:
            parts.append(
                f"{kind} fails by {-worst[i]:.3g} dB at {self.freqs[i]:.4g} rad/s{interp}; "
                f"reshape the loop there"
            )
        if self.sweep_margin_db is not None and np.nanmin(self.sweep_margin_db) < -1e-9:
            j = int(np.nanargmin(self.sweep_margin_db))
            parts.append(
                f"|T| exceeds gamma by {-self.sweep_margin_db[j]:.3g} dB at "
                f"{self.sweep_freqs[j]:.4g} rad/s (stability sweep); add roll-off"
            )
        if self.nominal_stable is False:
            parts.append(f"the nominal closed loop is unstable ({self.stability_note})")
        if self.robustly_stable is False:
            parts.append(self.robust.message)
        stab = {True: "nominal loop stable", None: "nominal stability not decided"}
        if not parts:
            head = f"check_design: OK — worst margin {worst[i]:.3g} dB ({kind} at " \
                f"{self.freqs[i]:.4g} rad/s{interp}); {stab[self.nominal_stable]}"  # fmt: skip
            if self.sweep_margin_db is None:
                head += "; stability above the design band not checked (data only)"
            elif self.sweep_nominal_only:
                head += (
                    "; |T| <= gamma above the design band checked on plant_model only, "
                    "not every plant"
                )
            if self.robust is not None:
                head += f"; {self.robust.message}"
            if self.undecided:
                head += f"; but {self.undecided}"
            return head
        return "check_design: FAILED — " + "; ".join(parts)

    def table(self) -> pd.DataFrame:
        """One row per frequency: region, design and interpolated flags, margins, stability.

        The stability sweep (with plant models) follows as rows of region ``"sweep"``; with
        rational plant models the columns ``robustly_stable``, ``worst_pole`` and
        ``worst_plant`` (the same on every row) follow.
        """
        df = pd.DataFrame(
            {
                "freq": self.freqs,
                "region": np.where(self.is_design, "design", "between"),
                "design": self.is_design,
                "interpolated": self._interp(),
            }
        )
        for k, v in self.margins_db.items():
            df[f"{k}_margin_db"] = v
        df["worst_margin_db"] = self.worst_margin_db
        if self.sweep_margin_db is not None:
            sw = pd.DataFrame(
                {
                    "freq": self.sweep_freqs,
                    "region": "sweep",
                    "design": False,
                    "interpolated": False,
                    "stability_margin_db": self.sweep_margin_db,
                    "worst_margin_db": self.sweep_margin_db,
                }
            )
            df = pd.concat([df, sw], ignore_index=True)
        df["nominal_stable"] = self.nominal_stable
        if self.disc_margins_db is not None:  # data: the worst within the confidence discs
            n = self.freqs.size
            df["disc_worst_margin_db"] = np.r_[
                self.disc_worst_margin_db, np.full(len(df) - n, np.nan)
            ]
        if self.robust is not None:  # plant models: robust stability over the set
            df["robustly_stable"] = self.robustly_stable
            df["worst_pole"] = self.worst_pole
            df["worst_plant"] = self.worst_plant
        return df

    def summary(self) -> dict:
        """JSON-ready: ok, stability (nominal, robust, worst pole), margins, notes.

        Per-kind worst margins are over the kind's band (None for a kind checked nowhere);
        ``worst_pole`` is ``[re, im]``.
        """
        worst = self.worst_margin_db
        i = int(np.nanargmin(worst))
        p = self.worst_pole

        def low(v):
            v = np.asarray(v, float)
            return None if np.all(np.isnan(v)) else float(np.nanmin(v))

        return {
            "ok": self.ok,
            "nominal_stable": self.nominal_stable,
            "worst_margin_db": float(worst[i]),
            "worst_freq": float(self.freqs[i]),
            "worst_interpolated": bool(self._interp()[i]),
            "margins_db": {k: low(v) for k, v in self.margins_db.items()},
            "sweep_margin_db": None if self.sweep_margin_db is None else low(self.sweep_margin_db),
            "robustly_stable": self.robustly_stable,
            "worst_pole": None if p is None else [float(p.real), float(p.imag)],
            "worst_plant": self.worst_plant,
            "stability_note": self.stability_note,
            "sweep_note": self.sweep_note,
            "sweep_nominal_only": self.sweep_nominal_only,
            "confidence": self.confidence,
            "disc_worst_margin_db": None
            if self.disc_margins_db is None
            else low(self.disc_worst_margin_db),
            "message": self.message,
        }


def check_design(
    G: Any,
    plants: Any = None,
    specs: Any = None,
    *,
    F: Any = None,
    nominal: Any = "centroid",
    dense: int = 4,
    plant_model: Any = None,
    design_freqs: Any = None,
    confidence: float | None = 0.95,
    **old: Any,
) -> DesignCheck:
    """Evaluate every closed-loop spec directly on every plant (Eq. 5.13–5.17, 7.1–7.3).

    Not through the bounds: for each plant i and frequency ω, ``L_i = G P_i`` and the
    margins are (dB, ≥ 0 when met), per kind of :data:`npqft.bounds.BOUND_KINDS`:

    - stability: ``20log γ − max_i 20log|L_i/(1+L_i)|`` (Eq. 7.1),
    - tracking: ``δ_R − (max_i − min_i) 20log|L_i/(1+L_i)|`` (the spread the prefilter cannot
      fix, Eq. 7.2); with ``F`` also ``min_i`` of the distances of ``|F L_i/(1+L_i)|`` to
      T_U and T_L (``tracking_band``),
    - output disturbance: ``20log|T_D| − max_i 20log|1/(1+L_i)|`` (Eq. 7.3),
    - input disturbance and control effort likewise (Eq. 5.16, 5.17).

    With plant models (or ``plant_model``) ``|T| ≤ γ`` is also swept from the lowest design
    frequency to 100× the top one (rows of region ``"sweep"``). With data and
    ``plant_model`` that sweep sees the nominal only: a plant of the set with more gain can
    exceed γ above the design band unseen, and ``.message`` says that only the nominal was
    swept (``.sweep_nominal_only``); give plant models to sweep every plant. A kind with a band
    (``specs.bands``) is checked only inside it (NaN margins outside). With a list of
    rational plant models and a rational ``G`` every plant's closed-loop poles are computed
    (robust stability over the set): ``.robustly_stable``, ``.worst_pole`` (largest real
    part; discrete: largest ``|z|``) and ``.worst_plant``, in ``.ok``, ``.table()`` and
    ``.summary()``.

    Parameters
    ----------
    G : control.TransferFunction or callable
        Controller; a callable is evaluated as ``G(freqs)`` (complex, rad/s).
    plants : FRFSet, TemplateSet, list of control.TransferFunction or callable
        Data (interpolated between design frequencies, labelled ``interpolated``) or models
        (evaluated exactly; a callable is ``plants(freqs) -> records × freqs``). A
        parametric family of transfer functions ``family(**params)`` over a grid is
        :func:`npqft.templates.plant_models` ``(family, params)``. The old keyword
        ``frfset=`` is a deprecated alias.
    specs : npqft.specs.QFTSpecs
    F : control.TransferFunction, optional
        Prefilter, for the full tracking band check.
    nominal : "centroid" | "circle" | int
        Nominal plant for the Nyquist test on data.
    dense : int
        Extra frequencies (log-spaced) checked between consecutive design frequencies.
    plant_model : control.TransferFunction, optional
        Rational nominal plant: nominal stability from the closed-loop poles of
        ``G·plant_model``, and the stability sweep on it when ``plants`` are data.
    design_freqs : array_like, optional
        Design frequencies for plant models (default ``specs.freqs``).
    confidence : float or None
        For a local-smoothing FRF set: also evaluate every spec at the design frequencies
        on the estimates' confidence discs at this level (``.disc_margins_db``); when a
        spec met on the estimates may be missed inside them, ``.message`` says the data do
        not decide it. None: not done.

    Returns
    -------
    DesignCheck

    Examples
    --------
    Plants ``k/s``, k = 1, 2, with ``G = 1``: ``|T| = k/√(1 + k²)`` at 1 rad/s, −0.97 dB
    at worst, 2.55 dB inside ``γ = 1.2`` (1.58 dB); the nominal loop ``1.5/s`` is stable.

    >>> import control, numpy as np
    >>> from npqft.ident import FRFSet
    >>> from npqft.specs import QFTSpecs
    >>> fs = FRFSet(np.array([1.0, 2.0]), np.array([[1 / 1j, 1 / 2j], [2 / 1j, 2 / 2j]]))
    >>> dc = check_design(control.tf([1.0], [1.0]), fs, QFTSpecs(gamma=1.2), dense=0,
    ...                   plant_model=control.tf([1.5], [1.0, 0.0]))
    >>> dc.ok, round(float(dc.margins_db["stability"][0]), 2)
    (True, 2.55)
    >>> list(dc.table().columns)[:6]
    ['freq', 'region', 'design', 'interpolated', 'stability_margin_db', 'worst_margin_db']
    """
    from ..specs import QFTSpecs

    if "frfset" in old:
        warnings.warn(
            "check_design(frfset=...) is deprecated, use plants=", DeprecationWarning, stacklevel=2
        )
        if plants is not None:
            raise TypeError("check_design: give plants or frfset, not both")
        plants = old.pop("frfset")
    if old:
        raise TypeError(f"check_design: unexpected keyword argument {next(iter(old))!r}")
    if not isinstance(specs, QFTSpecs):
        raise TypeError(
            f"specs must be an npqft.specs.QFTSpecs (gamma, tracking models, ...), got "
            f"{describe(specs)}"
        )
    if not (isinstance(G, control.LTI) or callable(G)):
        raise TypeError(
            f"G must be a control.TransferFunction or a callable of freqs, got {describe(G)}"
        )
    if plants is None:
        raise TypeError("check_design: missing the plants (FRFSet, TemplateSet or models)")
    if F is not None and not (isinstance(F, control.LTI) or callable(F)):
        raise TypeError(
            f"F must be a control.TransferFunction or a callable of freqs, got {describe(F)}"
        )
    if F is not None and "tracking" not in specs.kinds:
        warnings.warn(
            "check_design: F is not checked, specs have no tracking_upper/tracking_lower "
            "(the tracking band is the only spec F enters)",
            UserWarning,
            stacklevel=2,
        )
    _same_timebase(G, plant_model)
    explicit_freqs = design_freqs is not None
    if design_freqs is None:
        design_freqs = specs.freqs
    ps = checked_plant_set(plants, dense, design_freqs=design_freqs)
    if explicit_freqs and ps.evaluate is None:
        warnings.warn(
            "check_design: design_freqs is ignored, the plants are data and are checked at "
            "their own frequencies (plants.freqs); give plant models to choose them",
            UserWarning,
            stacklevel=2,
        )
    g = freqresp(G, ps.freqs)
    margins = _margins(specs, ps.freqs, ps.response, g, F)
    stable, note = nominal_stability(G, ps, plant_model=plant_model, nominal=nominal)
    robust = None
    if ps.models is not None and isinstance(G, control.LTI):
        robust = robust_stability(G, ps.models)
    poles = None if robust is None else robust.poles
    sw, sm, snote = _sweep(G, specs, ps, plant_model, ps.freqs[ps.is_design], poles)
    nominal_only = sw is not None and ps.evaluate is None  # data: the sweep saw plant_model only
    discs = _disc_margins(specs, plants, ps, g, F, confidence)
    return DesignCheck(
        ps.freqs,
        ps.is_design,
        margins,
        stable,
        note,
        ps.interpolated,
        sw,
        sm,
        snote,
        robust,
        nominal_only,
        discs,
        None if discs is None else float(confidence),
    )
