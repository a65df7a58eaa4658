"""Shared kernels of the estimators: record validation, DFTs, excitation, ratio statistics."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._validate import as_1d_float, as_2d_float, as_increasing, check_int, check_positive, describe
from ..io import UNIFORM_RTOL, sampling_jitter
from ._frf import ExcitationWarning

#: An explicitly requested frequency where the input spectrum is below this fraction of its
#: peak (-30 dB) gets an :class:`ExcitationWarning`.
EXCITATION_RTOL = 1e-3

#: Width (DFT bins) of the blocks whose mean gives the input spectrum's peak, and the
#: number of (evenly spaced) records the excitation check looks at (its cost stays small).
_PEAK_BINS = 8
_PEAK_ROWS = 16

# --------------------------------------------------------------------------- helpers


def dft_frequencies(n: int, dt: float) -> np.ndarray:
    """Positive DFT bin frequencies ``2πk/(N dt)``, ``k = 1 .. N//2`` in rad/s (Eq. 3.9–3.10).

    Examples
    --------
    >>> dft_frequencies(4, 0.5)
    array([3.14159265, 6.28318531])
    """
    n = check_int(n, "n", minimum=2)
    dt = check_positive(dt, "dt")
    return 2.0 * np.pi * np.arange(1, n // 2 + 1) / (n * dt)


def hann_window(n: int) -> np.ndarray:
    """The Hann data window of Eq. (3.13), ``w(t_k) = 0.5 (1 - cos(2π t_k / N))``, t_k = 1..N.

    Examples
    --------
    >>> hann_window(4)
    array([0.5, 1. , 0.5, 0. ])
    """
    n = check_int(n, "n", minimum=1)
    tk = np.arange(1, n + 1)
    return 0.5 * (1.0 - np.cos(2.0 * np.pi * tk / n))


def _records(
    u: Any, y: Any, dt: Any, min_samples: int = 4, remove_mean: Any = True, auto: Any = None
) -> tuple[np.ndarray, np.ndarray, float]:
    """Validated records × samples arrays; ``remove_mean=None`` asks ``auto(n_samples)``."""
    dt = check_positive(dt, "dt")
    if remove_mean is not None and not isinstance(remove_mean, (bool, np.bool_)):
        raise TypeError(f"remove_mean must be True, False or None, got {describe(remove_mean)}")
    u2 = as_2d_float(u, "u")
    y2 = as_2d_float(y, "y")
    if u2.shape != y2.shape:
        raise ValueError(
            f"u and y must have the same shape (records x samples), got u {u2.shape} "
            f"and y {y2.shape}"
        )
    if u2.shape[-1] < min_samples:
        raise ValueError(
            f"records are too short: need at least {min_samples} samples, got {u2.shape[-1]}"
        )
    _check_magnitude(u2, "u")
    _check_magnitude(y2, "y")
    scale = np.max(np.abs(u2), axis=-1, keepdims=True)
    if np.any(scale == 0):
        i = int(np.flatnonzero(scale.ravel() == 0)[0])
        raise ValueError(f"u has zero power (all samples zero) in record {i}; nothing excites y")
    u_unit = u2 / scale  # scaled before squaring: no overflow or underflow of the power
    constant = np.all(u2 == u2[:, :1], axis=-1)
    if np.any(constant):
        i = int(np.flatnonzero(constant)[0])
        raise ValueError(
            f"u is constant in record {i}: it has no power once its mean is removed (every "
            f"sample is {float(u2[i, 0]):g}: it excites only DC, so nothing at freqs > 0 can be "
            f"estimated); excite the plant, e.g. with a PRBS"
        )
    power = np.sum(u_unit * u_unit, axis=-1)
    if remove_mean is None:
        remove_mean = True if auto is None else bool(auto(u2.shape[-1]))
    if remove_mean:
        # a DC offset (sensor bias, operating point) leaks into the estimates through the
        # data window (direct), the lag window (Blackman-Tukey), zero padding or a smoothing
        # window reaching DC (local smoothing) and the off-bin DFT (ETFE at given freqs)
        u2 = u2 - u2.mean(axis=-1, keepdims=True)
        y2 = y2 - y2.mean(axis=-1, keepdims=True)
        centred = u2 / scale
        flat = np.sum(centred * centred, axis=-1) <= 1e-24 * power
        if np.any(flat):
            i = int(np.flatnonzero(flat)[0])
            raise ValueError(
                f"u is constant in record {i}: it has no power once its mean is removed "
                f"(remove_mean=True), so nothing excites y"
            )
    return u2, y2, dt


#: Largest and smallest nonzero sample magnitudes the spectra can hold: the estimators
#: square the signals (power, cross spectra), and float64 overflows above ~1.8e308.
_MAX_MAGNITUDE, _MIN_MAGNITUDE = 1e150, 1e-150


def _check_magnitude(a: np.ndarray, name: str) -> None:
    """A ValueError when the spectra of ``a`` would overflow or underflow in float64."""
    peak = float(np.max(np.abs(a))) if a.size else 0.0
    if peak > _MAX_MAGNITUDE or 0 < peak < _MIN_MAGNITUDE:
        raise ValueError(
            f"{name} has samples of magnitude up to {peak:.3g}: its power spectrum (|{name}|^2) "
            f"would {'overflow' if peak > 1 else 'underflow'} in float64; expected magnitudes "
            f"between {_MIN_MAGNITUDE:g} and {_MAX_MAGNITUDE:g}: rescale {name} (change its "
            f"unit) and scale the FRF back"
        )


def _check_freqs(freqs: Any, dt: float) -> np.ndarray:
    w = as_increasing(freqs, "freqs", positive=True)
    nyq = np.pi / dt
    if w[-1] > nyq * (1 + 1e-12):
        raise ValueError(
            f"freqs must not exceed the Nyquist frequency pi/dt = {nyq:.6g} rad/s, "
            f"got freqs[-1] = {float(w[-1])!r}"
        )
    return w


def _dft_at(x: np.ndarray, freqs: np.ndarray, dt: float) -> np.ndarray:
    """``X(ω) = Σ_n x[..., n] e^{-jω n dt}`` at arbitrary ``freqs`` (one matrix product)."""
    n = x.shape[-1]
    e = np.exp(-1j * np.outer(np.arange(n) * dt, freqs))  # (n, n_freq)
    return x @ e


def _excited(phi_uu: np.ndarray, freqs: np.ndarray, explicit: bool, what: str) -> np.ndarray:
    """Mask of frequencies where every record's input has power.

    For explicitly requested ``freqs`` an unexcited frequency is an error; on a default
    (DFT-bin) grid the unexcited bins are dropped (e.g. the empty bins of a multisine).
    """
    scale = np.max(np.abs(phi_uu), axis=-1, keepdims=True)
    bad = np.abs(phi_uu) <= 1e-13 * scale
    if explicit and np.any(bad):
        r, k = np.argwhere(bad)[0]
        raise ValueError(
            f"the input u has no power at freqs[{k}] = {freqs[k]:.6g} rad/s (record {r}) "
            f"for the {what}; choose frequencies the input excites"
        )
    keep = ~np.any(bad, axis=0)
    if not np.any(keep):
        raise ValueError(f"the input u has no power at any frequency of the {what}")
    return keep


def _sample_rows(n_rows: int) -> np.ndarray:
    """Up to ``_PEAK_ROWS`` evenly spaced record indices (the excitation check's sample)."""
    return np.unique(np.linspace(0, n_rows - 1, min(n_rows, _PEAK_ROWS)).astype(int))


def _input_peak(u2: np.ndarray, dt: float, uf: np.ndarray | None = None) -> np.ndarray:
    """Peak of the input spectral density of the sampled records (:func:`_sample_rows`).

    ``P_uu = dt/N |U|²`` summed over blocks of ``_PEAK_BINS`` DFT bins (bin 0 excluded),
    the largest block mean per record. ``uf`` optionally holds ``rfft(u2, n_fft)`` already
    computed by the estimator (zero padding keeps the density scale ``dt/N``).
    """
    rows = _sample_rows(u2.shape[0])
    n = u2.shape[-1]
    f = np.fft.rfft(u2[rows], axis=-1) if uf is None else uf[rows]
    v = np.ascontiguousarray(f).view(float).reshape(rows.size, -1, 2)
    p = np.einsum("ijk,ijk->ij", v, v)[:, 1:] * (dt / n)  # one pass, no temporaries
    b = max(1, min(_PEAK_BINS, p.shape[-1]))
    m = p.shape[-1] // b * b
    return p[:, :m].reshape(rows.size, -1, b).mean(axis=-1).max(axis=-1)


def _warn_weak_input(phi_uu: np.ndarray, freqs: np.ndarray, peak: np.ndarray, what: str) -> None:
    """:class:`ExcitationWarning` where the input's Φ_uu(Ω) is below EXCITATION_RTOL of its peak.

    The ratio is the median over the sampled records (:func:`_sample_rows`: up to 16, evenly
    spaced), so one weak record among many is not flagged and a set recorded with one
    excitation is flagged at the frequencies it misses.
    """
    rows = _sample_rows(phi_uu.shape[0])
    ratio = np.median(np.abs(phi_uu[rows]) / peak[:, np.newaxis], axis=0)
    weak = ratio < EXCITATION_RTOL
    if not np.any(weak):
        return
    shown = ", ".join(
        f"{w:.4g} rad/s ({10 * np.log10(max(r, 1e-300)):.1f} dB)"
        for w, r in zip(freqs[weak][:8], ratio[weak][:8], strict=True)
    )
    more = "" if weak.sum() <= 8 else f" (and {int(weak.sum()) - 8} more)"
    warnings.warn(
        f"the input u has almost no power at freqs {shown}{more} for the {what}: its spectrum "
        f"there is below {10 * np.log10(EXCITATION_RTOL):.0f} dB of its peak (the median "
        f"over records of Phi_uu(freq)/max Phi_uu, given in brackets), so the estimate is "
        f"dominated by noise; choose frequencies the input excites or re-run the experiment "
        f"with an input that covers them",
        ExcitationWarning,
        stacklevel=4,
    )


def _ratio_stats(
    phi_uu: np.ndarray, phi_yy: np.ndarray, phi_yu: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """G = Φ_yu/Φ_uu, coherence |Φ_yu|²/(Φ_uu Φ_yy), noise Φ_yy − |Φ_yu|²/Φ_uu (≥ 0)."""
    g = phi_yu / phi_uu
    cross2 = np.abs(phi_yu) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        coh = cross2 / (phi_uu * phi_yy)
    coh = np.where(np.isfinite(coh), coh, np.nan)
    coh = np.clip(coh, 0.0, 1.0)
    noise = np.clip(np.real(phi_yy - cross2 / phi_uu), 0.0, None)
    return g, coh, noise


# --------------------------------------------------------------------------- sets


def _from_records(records: Sequence[Any], dt: Any) -> tuple[np.ndarray, np.ndarray, float, list]:
    recs = list(records)
    if not recs:
        raise ValueError("records must not be empty")
    for i, r in enumerate(recs):
        if not all(hasattr(r, a) for a in ("u", "y", "t")):
            raise TypeError(
                f"records[{i}] must have attributes .u, .y and .t (an npqft.io.Record), got "
                f"{type(r).__name__}"
            )
    lengths = [np.asarray(r.u).size for r in recs]
    if len(set(lengths)) != 1:
        j = next(i for i, n in enumerate(lengths) if n != lengths[0])

        def label(i):
            return f"records[{i}] ({str(getattr(recs[i], 'name', i))!r})"

        raise ValueError(
            f"records must all have the same number of samples, got lengths "
            f"{sorted(set(lengths))}: {label(0)} has {lengths[0]} but {label(j)} has "
            f"{lengths[j]}; trim or split them first"
        )
    steps = []
    for i, r in enumerate(recs):
        t = as_1d_float(r.t, f"records[{i}].t", min_length=2)
        step, jitter, k = sampling_jitter(t)
        if jitter > UNIFORM_RTOL and dt is None:
            raise ValueError(
                f"records[{i}].t ({str(getattr(r, 'name', i))!r}) is not uniformly sampled: "
                f"interval {float(np.diff(t)[k])!r} s at sample {k} differs from the median "
                f"interval {step!r} s by {100 * jitter:.3g} % (tolerance UNIFORM_RTOL = "
                f"{100 * UNIFORM_RTOL:g} %); resample the record onto a uniform grid "
                f"(npqft.preprocess), or pass dt= (seconds) to treat the samples as "
                f"uniformly spaced"
            )
        steps.append(step)
    rec_dt = float(np.median(steps))
    spread = float(np.max(np.abs(np.asarray(steps) - rec_dt)) / rec_dt)
    if spread > UNIFORM_RTOL and dt is None:
        raise ValueError(
            f"records must share one sampling interval (within UNIFORM_RTOL = "
            f"{100 * UNIFORM_RTOL:g} %), got intervals from {min(steps)!r} to {max(steps)!r} s "
            f"({100 * spread:.3g} % apart); resample them to one interval"
        )
    if dt is not None and abs(check_positive(dt, "dt") - rec_dt) > UNIFORM_RTOL * rec_dt:
        raise ValueError(
            f"dt = {dt!r} disagrees with the records' sampling interval {rec_dt!r} s by more "
            f"than UNIFORM_RTOL = {100 * UNIFORM_RTOL:g} %; omit dt to use the records' own"
        )
    if dt is not None:
        rec_dt = float(dt)
    u2 = np.stack([as_1d_float(r.u, f"records[{i}].u") for i, r in enumerate(recs)])
    y2 = np.stack([as_1d_float(r.y, f"records[{i}].y") for i, r in enumerate(recs)])
    names = [str(getattr(r, "name", f"record_{i}")) for i, r in enumerate(recs)]
    return u2, y2, rec_dt, names


def _stack_rows(x: Any, name: str, names: Any) -> Any:
    """A list of 1-D records of unequal length gets a message naming them."""
    if isinstance(x, np.ndarray) or not isinstance(x, (list, tuple)) or not x:
        return x
    if not all(np.ndim(r) == 1 for r in x):
        return x
    lengths = [len(r) for r in x]
    if len(set(lengths)) > 1:
        j = next(i for i, n in enumerate(lengths) if n != lengths[0])

        def label(i):
            if names is not None and len(names) == len(x):
                return f"{name}[{i}] ({names[i]!r})"
            return f"{name}[{i}]"

        raise ValueError(
            f"{name} records must all have the same number of samples: {label(0)} has "
            f"{lengths[0]} but {label(j)} has {lengths[j]} (lengths {lengths}); trim them to "
            f"a common length or estimate them separately"
        )
    return x
