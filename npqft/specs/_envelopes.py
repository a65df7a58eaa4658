"""Time-domain envelopes of the specifications (Eq. 7.2, 7.3, 7.10–7.13, Fig. 7.4).

- Tracking (Eq. 7.2, 7.11–7.12): every change of the reference is a step, and the step
  responses of the upper and lower tracking models :math:`T_U` and :math:`T_L` bound the
  response to it. For a reference made of many steps (a sampled signal is a sum of steps,
  one per sample) the envelope is the interval superposition

  .. math:: y_{lo}(t) = r_0 + \\sum_k \\min(\\Delta r_k s_U, \\Delta r_k s_L)(t - t_k),
            \\quad y_{hi}(t) = r_0 + \\sum_k \\max(\\Delta r_k s_U, \\Delta r_k s_L)(t - t_k),

  which for one step is exactly the scaled step responses (the thesis' Figure 7.4) and for
  a step-down swaps the roles of :math:`T_U` and :math:`T_L` (:func:`tracking_envelope`).
- Output disturbance (Eq. 7.10, 7.13): the deviation caused by a step :math:`\\Delta d` must
  stay within :math:`\\pm|\\Delta d|\\,e(t)` for a non-negative per-unit shape :math:`e(t)`;
  :func:`decay_shape` is the thesis' time-domain wording ("decay to less than 3 % of its
  magnitude within 4 s") and :func:`disturbance_step_shape` the monotone hull of
  :math:`|y_d(t)|` for the step response of :math:`T_D` (:func:`disturbance_envelope`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import control
import numpy as np
from scipy.signal import fftconvolve

from .._validate import (
    as_1d_float,
    as_2d_float,
    as_increasing,
    check_int,
    check_nonnegative,
    check_positive,
)
from ..lti import check_tf


def step_envelope(model: control.TransferFunction, t) -> np.ndarray:
    """Unit-step response of a specification model on the time grid ``t`` (the envelope).

    Parameters
    ----------
    model : control.TransferFunction
        T_U, T_L or T_D.
    t : array_like
        Strictly increasing, uniformly spaced times starting at 0, in seconds.

    Returns
    -------
    ndarray
        y(t), same length as ``t``.
    """
    tt = as_increasing(t, "t", positive=False)
    resp = control.step_response(model, T=tt)
    return np.asarray(resp.outputs, dtype=float).reshape(-1)


@dataclass(frozen=True)
class Envelope:
    """A time-domain envelope, one row per record.

    Attributes
    ----------
    t : ndarray, shape (n_samples,)
        Sample times in s (starting at 0).
    lower, upper : ndarray, shape (n_records, n_samples)
        The band the response (or deviation) must stay inside; ``lower <= upper``.
    kind : str
        ``"tracking"`` or ``"disturbance"`` (free text).
    """

    t: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    kind: str = ""

    @property
    def n_records(self) -> int:
        return int(self.lower.shape[0])


def _time_vector(n: int, dt: float) -> np.ndarray:
    return dt * np.arange(n)


def step_response_samples(
    sys: control.TransferFunction, n: int, dt: float, *, name: str = "sys"
) -> np.ndarray:
    """Unit step response of a stable continuous system at ``t = 0, dt, ..., (n-1) dt``.

    The response is computed exactly at the samples (zero-order hold of a step is the
    step itself) by ``control.step_response`` on the given time grid.

    Parameters
    ----------
    sys : control.TransferFunction
        Continuous-time single-input single-output system.
    n : int
        Number of samples.
    dt : float
        Sample time in s (> 0).
    name : str
        What ``sys`` is called in error messages (e.g. ``"tracking_upper"``).

    Returns
    -------
    ndarray, shape (n,)

    Examples
    --------
    >>> import control
    >>> s = step_response_samples(control.tf([1], [1, 1]), 3, 1.0)
    >>> [round(float(v), 4) for v in s]
    [0.0, 0.6321, 0.8647]
    """
    sys = check_tf(sys, name)
    if control.isdtime(sys, strict=True):
        raise ValueError(f"{name} must be a continuous-time model, got one with dt = {sys.dt}")
    n = check_int(n, "n", minimum=1)
    dt = check_positive(dt, "dt")
    t = _time_vector(n, dt)
    resp = control.step_response(sys, T=t)
    return np.asarray(resp.outputs, dtype=float).reshape(-1)[: t.size]


def _increments(signal: np.ndarray) -> np.ndarray:
    """Per-sample step sizes of ``signal`` (records × samples); the first column is 0."""
    inc = np.zeros_like(signal)
    inc[:, 1:] = np.diff(signal, axis=1)
    return inc


def _causal_conv(inc: np.ndarray, shape: np.ndarray) -> np.ndarray:
    """``out[:, k] = sum_j inc[:, j] * shape[k - j]`` for ``j <= k`` (vectorised, FFT)."""
    n = inc.shape[1]
    if not np.any(inc):
        return np.zeros_like(inc)
    return fftconvolve(inc, shape[None, :], axes=1)[:, :n]


def tracking_envelope(
    reference: Any,
    dt: float,
    tracking_upper: control.TransferFunction,
    tracking_lower: control.TransferFunction,
    *,
    initial: Any = None,
) -> Envelope:
    """Time-domain tracking envelope for arbitrary references (Eq. 7.2, 7.11–7.12).

    The reference is read as a sum of steps (one per sample change). Each step
    :math:`\\Delta r_k` at :math:`t_k` contributes between
    :math:`\\min(\\Delta r_k s_U, \\Delta r_k s_L)(t-t_k)` and the corresponding maximum, where
    :math:`s_U, s_L` are the unit step responses of :math:`T_U` and :math:`T_L`; the
    envelope is the sum of these intervals plus the initial output (the loop is assumed
    to start in equilibrium at ``initial``). For a single step this is the thesis'
    Figure 7.4 scaled by the step; for a step down the lower model bounds from above.

    Parameters
    ----------
    reference : array_like, shape (n_samples,) or (n_records, n_samples)
        Reference (demand) signal in output units, sampled every ``dt``.
    dt : float
        Sample time in s.
    tracking_upper, tracking_lower : control.TransferFunction
        :math:`T_U(s)` and :math:`T_L(s)` (unit DC gain for tracking models).
    initial : float or array_like (n_records,), optional
        Output at ``t = 0``; defaults to the first reference sample of each record.

    Returns
    -------
    Envelope

    Examples
    --------
    >>> import control, numpy as np
    >>> tu = control.tf([1], [0.5, 1]); tl = control.tf([1], [2, 1])
    >>> env = tracking_envelope(np.r_[0.0, np.full(400, 2.0)], 0.01, tu, tl)
    >>> round(float(env.upper[0, 101]), 3), round(float(env.lower[0, 101]), 3)
    (1.729, 0.787)
    """
    dt = check_positive(dt, "dt")
    ref = as_2d_float(reference, "reference")
    n = ref.shape[1]
    if n < 2:
        raise ValueError(f"reference must have at least 2 samples, got {n}")
    s_u = step_response_samples(tracking_upper, n, dt, name="tracking_upper")
    s_l = step_response_samples(tracking_lower, n, dt, name="tracking_lower")
    s_min, s_max = np.minimum(s_u, s_l), np.maximum(s_u, s_l)
    inc = _increments(ref)
    up, down = np.maximum(inc, 0.0), np.minimum(inc, 0.0)
    if initial is None:
        base = ref[:, :1]
    else:
        base = np.broadcast_to(as_1d_float(initial, "initial"), (ref.shape[0],)).reshape(-1, 1)
    lower = base + _causal_conv(up, s_min) + _causal_conv(down, s_max)
    upper = base + _causal_conv(up, s_max) + _causal_conv(down, s_min)
    return Envelope(_time_vector(n, dt), lower, upper, kind="tracking")


def decay_shape(
    t: Any, decay_time: float = 4.0, fraction: float = 0.03, peak: float = 1.0
) -> np.ndarray:
    """Per-unit output-disturbance envelope of the thesis' time-domain wording (§7.5).

    "|y_d(t)| decays to less than ``fraction`` of its magnitude within ``decay_time``":
    the deviation after a unit output step may be up to ``peak`` (1: the step itself
    appears at the output before the loop reacts) until ``decay_time`` and must be
    below ``fraction`` afterwards.

    Parameters
    ----------
    t : array_like
        Times since the step, s (non-negative).
    decay_time : float
        s; 4 in the thesis.
    fraction : float
        Allowed residue after ``decay_time``; 0.03 in the thesis.
    peak : float
        Allowed deviation before ``decay_time`` per unit step.

    Returns
    -------
    ndarray, same shape as ``t``

    Examples
    --------
    >>> decay_shape([0.0, 3.99, 4.0, 10.0]).tolist()
    [1.0, 1.0, 0.03, 0.03]
    """
    t = as_1d_float(t, "t")
    decay_time = check_positive(decay_time, "decay_time")
    fraction = check_nonnegative(fraction, "fraction")
    peak = check_positive(peak, "peak")
    if fraction > peak:
        raise ValueError(f"fraction must not exceed peak ({peak}), got {fraction}")
    return np.where(t < decay_time, peak, fraction)


def disturbance_step_shape(
    disturbance_model: control.TransferFunction, n: int, dt: float, *, hold: float = 0.0
) -> np.ndarray:
    """Per-unit envelope from the disturbance model: the monotone hull of :math:`|y_d|`.

    :math:`y_d` is the unit step response of :math:`T_D(s)` (Eq. 7.13), i.e.
    :math:`e^{-at}\\cos(bt)` for Eq. 7.10; the shape is
    :math:`e(t) = \\max_{\\tau \\ge t} |y_d(\\tau)|`, non-increasing. ``hold`` keeps it at its
    initial value for the first ``hold`` seconds (e.g. a transport delay inside the loop
    during which no feedback can act).

    Parameters
    ----------
    disturbance_model : control.TransferFunction
        :math:`T_D(s)`, the bound on :math:`Y/D`.
    n : int
        Number of samples.
    dt : float
        Sample time in s.
    hold : float
        s, default 0.

    Returns
    -------
    ndarray, shape (n,)
    """
    dt = check_positive(dt, "dt")
    hold = check_nonnegative(hold, "hold")
    y = np.abs(step_response_samples(disturbance_model, n, dt, name="disturbance_model"))
    hull = np.maximum.accumulate(y[::-1])[::-1]
    k = int(round(hold / dt))
    if k > 0:
        shift = np.concatenate([np.full(k, hull[0]), hull[: max(n - k, 0)]])
        hull = shift[:n]
    return hull


def disturbance_envelope(disturbance: Any, dt: float, shape: Any) -> Envelope:
    """Envelope of the output deviation caused by output-disturbance steps (Eq. 7.3, 7.13).

    Each change :math:`\\Delta d_k` of the disturbance at :math:`t_k` may move the output
    by at most :math:`|\\Delta d_k| e(t - t_k)`; the envelope is
    :math:`\\pm\\sum_k |\\Delta d_k| e(t - t_k)` around zero deviation.

    Parameters
    ----------
    disturbance : array_like, shape (n_samples,) or (n_records, n_samples)
        Output disturbance in output units (starts at its value at ``t = 0``, which is
        taken as already settled).
    dt : float
        Sample time in s.
    shape : array_like, shape (n_samples,)
        Non-negative per-unit-step envelope (:func:`decay_shape`,
        :func:`disturbance_step_shape`).

    Returns
    -------
    Envelope
    """
    dt = check_positive(dt, "dt")
    d = as_2d_float(disturbance, "disturbance")
    e = as_1d_float(shape, "shape")
    if e.size != d.shape[1]:
        raise ValueError(
            f"shape must have one value per disturbance sample ({d.shape[1]}), got {e.size}"
        )
    if np.any(e < 0):
        raise ValueError("shape must be non-negative")
    half = _causal_conv(np.abs(_increments(d)), e)
    return Envelope(_time_vector(d.shape[1], dt), -half, half, kind="disturbance")
