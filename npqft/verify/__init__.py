"""Verification of a QFT design: linear checks on every plant, nonlinear closed-loop runs.

================================================  ==========================================
Thesis                                            Function
================================================  ==========================================
Eq. 5.13–5.17, 7.1–7.3 on every plant (§5.10)     :func:`check_design` → :class:`DesignCheck`
                                                  (:func:`checked_plant_set`,
                                                  :func:`nominal_stability`)
robust stability over the plant set (issue 18)    :func:`robust_stability` →
                                                  :class:`RobustStability` (worst
                                                  closed-loop pole and plant)
Eq. 5.3, 5.63, Fig. 5.6 (linear step check)       :func:`closed_loop_step_responses`,
                                                  :func:`step_envelope_check`
Eq. 7.2 / 7.3 in time, §7.9, Fig. 7.21–7.22       :func:`verify_tracking`,
                                                  :func:`verify_disturbance`,
                                                  :func:`envelope_violation`,
                                                  :class:`Verification`
§7.9 excursion causes (extension)                 :func:`diagnose_excursions`,
                                                  :func:`window_excursions`,
                                                  :func:`physical_floor`, :func:`time_scaled`
§7.9 on N inputs x M plants (Monte-Carlo,         :func:`monte_carlo` →
extension; any executor, Dask included)           :class:`MonteCarloResult`,
                                                  :func:`driveline_parameter_sets`
Fig. 11.4 vector margin (min |1+L| = 1/‖S‖∞)      :func:`vector_margin` →
                                                  :class:`VectorMargin`
================================================  ==========================================

The envelopes themselves (Eq. 7.2, 7.3, 7.10–7.13) are specifications and live in
:mod:`npqft.specs` (:func:`npqft.specs.tracking_envelope`,
:func:`npqft.specs.disturbance_envelope`).

``check_design`` uses no bound: with plant models the checks between design frequencies are
exact and ``|T| ≤ γ`` is swept to 100× the top design frequency; with data they are
interpolated (flagged ``interpolated``) and the sweep is reported as not checked. Nominal
stability is ``None`` where the data cannot decide it. On a local-smoothing FRF set the specs
are also evaluated on the estimates' confidence discs (``_uncertain.py``): the message says
where the data do not decide a spec. The sweep also evaluates ``|T|`` at the lightly damped
closed-loop poles (``_margins.py``), which a grid alone can miss.

:mod:`npqft.prefilter` (time-domain tuning, :func:`npqft.prefilter.tune_prefilter`) uses
:func:`verify_tracking` as its objective: the one intended upward use in the data order
(the tuner's objective *is* this verification).
"""

from ._diagnose import (
    ExcursionDiagnosis,
    PhysicalFloor,
    diagnose_excursions,
    physical_floor,
    time_scaled,
)
from ._linear import (
    DesignCheck,
    StepEnvelopeCheck,
    check_design,
    closed_loop_step_responses,
    step_envelope_check,
)
from ._montecarlo import (
    PARAMETER_RANGES,
    MonteCarloError,
    MonteCarloResult,
    driveline_parameter_sets,
    monte_carlo,
)
from ._nonlinear import Verification, verify_disturbance, verify_tracking, window_excursions
from ._plants import (
    PlantSet,
    RobustStability,
    checked_plant_set,
    nominal_stability,
    robust_stability,
)
from ._vector_margin import VectorMargin, vector_margin
from ._violation import EnvelopeViolation, envelope_violation

__all__ = [
    "check_design",
    "DesignCheck",
    "checked_plant_set",
    "PlantSet",
    "nominal_stability",
    "robust_stability",
    "RobustStability",
    "closed_loop_step_responses",
    "StepEnvelopeCheck",
    "step_envelope_check",
    "EnvelopeViolation",
    "envelope_violation",
    "Verification",
    "verify_tracking",
    "verify_disturbance",
    "window_excursions",
    "diagnose_excursions",
    "ExcursionDiagnosis",
    "physical_floor",
    "PhysicalFloor",
    "time_scaled",
    "vector_margin",
    "VectorMargin",
    "monte_carlo",
    "MonteCarloResult",
    "MonteCarloError",
    "driveline_parameter_sets",
    "PARAMETER_RANGES",
]
