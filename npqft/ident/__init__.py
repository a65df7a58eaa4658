"""Nonparametric identification of frequency responses from input/output records.

Chapter 3 of the thesis (Eq. 3.14–3.39) and §7.4 (Eq. 7.4–7.8).

Four estimators, all returning :class:`FRF` (one record) or, through
:func:`estimate_frfset`, an :class:`FRFSet` (many records at common frequencies):

- :func:`etfe` — the empirical transfer-function estimate Y/U (Eq. 3.8–3.11).
- :func:`direct` — Bartlett/Welch direct spectral estimation over frames (Eq. 3.14–3.18).
- :func:`blackman_tukey` — lag-windowed covariances (Eq. 3.21–3.28).
- :func:`local_smoothing` — cosine weighting of periodograms around arbitrary
  frequencies Ω (Eq. 3.31–3.39, as written for §7.4 in Eq. 7.4–7.8).

Spectral scaling convention (all estimators): for a record of ``N`` samples at interval
``dt`` the periodogram is ``P_xx(ω) = dt/N |X(ω)|²`` with ``X(ω) = Σ_n x[n] e^{-jωn dt}``,
so that the variance of a white sequence of variance σ² has ``Φ = σ² dt`` and
``var x = (1/2π) ∫_{-π/dt}^{π/dt} Φ(ω) dω`` (Ljung 1999, §6.2, with ``dt``). Weighted
averages divide by the sum of the weights. The ratio estimates ``G`` and the coherence do
not depend on this scaling; ``noise_spectrum`` is a two-sided power spectral density in
(output unit)² s / rad · 2π, i.e. the same units as ``Φ_yy``.

Frequencies: explicitly requested ``freqs`` must be positive, increasing and at most the
Nyquist frequency π/dt, and the input must have power there (else ``ValueError``). On a
default DFT-bin grid, bins where any record's input has no power (e.g. the empty bins of a
multisine) are dropped, so ``FRF.freqs`` says which frequencies were estimated.

Offsets: by default the sample means of ``u`` and ``y`` are removed first
(``remove_mean``; thesis §2.2.3) wherever a DC offset would bias the estimate: always for
:func:`direct` and :func:`blackman_tukey`, for :func:`local_smoothing` unless the record is
zero padded and for :func:`etfe` on the DFT bins. Rest-to-rest transient records (whose mean
is signal) keep their mean where it matters (zero padding, off-bin DFT).

Resolution: :func:`blackman_tukey` chooses its lag window from the lowest requested frequency
(:func:`default_max_lag`); :func:`local_smoothing` keeps the thesis' widths (the spacing of
``freqs``, Eq. 7.4). A :class:`ResolutionWarning` names the frequencies where a window cannot
resolve them (lag window wider than the frequency, smoothing window below two DFT bins or
reaching below DC).

:class:`FRF` and :class:`FRFSet` validate their fields on construction (shapes, strictly
increasing finite frequencies, finite response, coherence in [0, 1], non-negative noise).

Vectorised over records: every internal works on ``records × samples`` arrays with one
batched FFT (``numpy.fft.rfft`` along ``axis=-1``) or one DFT matrix product.

Package layout (thesis section -> function):

===========================  ==========================================================
§3.2, Eq. (3.8)-(3.11)        :func:`etfe` (``_estimators.py``)
§3.3, Eq. (3.14)-(3.20)       :func:`direct` (``_estimators.py``)
§3.4, Eq. (3.21)-(3.28)       :func:`blackman_tukey`, :func:`default_max_lag`
§3.5, §7.4, Eq. (7.4)-(7.8)   :func:`local_smoothing`, :func:`smoothing_weights`,
                              :func:`smoothing_resolution` (``_smoothing.py``)
§7.4 (the LTIE set)           :func:`estimate_frfset`, :class:`FRFSet`,
                              :func:`interpolate_frfset`, :func:`as_plant_set` (``_frf.py``)
DFT helpers                   :func:`dft_frequencies`, :func:`hann_window` (``_dft.py``)
§11.3.1 (NP inverse)          :func:`inverse_estimate`, :func:`inverse_frfset`,
                              :func:`inverse_compensator` (``_inverse.py``)
§2.2 parametric models        :func:`arx`, :func:`armax`, :func:`oe`, :func:`bj` →
(Ljung 1999, §4.2, §7, §10)   :class:`ParametricModel` (``_parametric.py``)
===========================  ==========================================================

Tolerances: record time vectors count as uniformly sampled when every interval is within
:data:`UNIFORM_RTOL` (relative) of the median, the same constant as
:func:`npqft.io.load_records` uses. An :class:`ExcitationWarning` names requested
frequencies where the input spectrum is below :data:`EXCITATION_RTOL` of its peak.
"""

from ..io import UNIFORM_RTOL
from ._dft import EXCITATION_RTOL, dft_frequencies, hann_window
from ._estimators import blackman_tukey, default_max_lag, direct, etfe
from ._frf import (
    FRF,
    ExcitationWarning,
    FRFSet,
    NegativeSpectrumWarning,
    ResolutionWarning,
    as_plant_set,
    interpolate_frfset,
)
from ._inverse import (
    InverseCompensator,
    inverse_compensator,
    inverse_estimate,
    inverse_frfset,
)
from ._parametric import ParametricModel, armax, arx, bj, oe
from ._smoothing import (
    METHODS,
    estimate_frfset,
    local_smoothing,
    smoothing_resolution,
    smoothing_weights,
)

__all__ = [
    "FRF",
    "FRFSet",
    "etfe",
    "direct",
    "blackman_tukey",
    "local_smoothing",
    "estimate_frfset",
    "interpolate_frfset",
    "as_plant_set",
    "smoothing_resolution",
    "smoothing_weights",
    "default_max_lag",
    "hann_window",
    "dft_frequencies",
    "METHODS",
    "UNIFORM_RTOL",
    "EXCITATION_RTOL",
    "ResolutionWarning",
    "ExcitationWarning",
    "NegativeSpectrumWarning",
    "inverse_estimate",
    "inverse_frfset",
    "inverse_compensator",
    "InverseCompensator",
    "ParametricModel",
    "arx",
    "armax",
    "oe",
    "bj",
]
