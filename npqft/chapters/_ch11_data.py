"""Chapter 11: the Chapter 7 and Chapter 9 LTIE sets the extensions work on."""

from __future__ import annotations

import warnings
from typing import Any, NamedTuple

import numpy as np

from ..fit import fit_frequency_response
from ..ident import estimate_frfset, smoothing_resolution
from ..templates import templates_from_frfset

__all__ = ["LTIE", "ch7_ltie", "ch9_ltie"]


class LTIE(NamedTuple):
    """An LTIE set with what the Chapter 11 sections need."""

    name: str
    u: np.ndarray  # records × samples
    y: np.ndarray
    dt: float
    freqs: np.ndarray  # design frequencies
    frfset: Any
    templates: Any
    estimate_options: dict  # the local-smoothing options used (for the swapped estimate)
    dense_freqs: np.ndarray
    dense_nominal: np.ndarray
    fit: Any  # rational fit of the dense nominal (delay estimated)
    notes: tuple  # warnings of the identification, as text


def _quiet(func, *args, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = func(*args, **kw)
    return out, [str(w.message).split(":")[0][:160] for w in caught]


def _finish(name, u, y, dt, freqs, opts, dense, dense_opts, orders):
    frfset, n1 = _quiet(estimate_frfset, u, y, dt, freqs, **opts)
    tpls = templates_from_frfset(frfset, nominal="centroid")
    frf_d, n2 = _quiet(estimate_frfset, u, y, dt, dense, **dense_opts)
    p0d = templates_from_frfset(frf_d, nominal="centroid").nominal
    fit, n3 = _quiet(fit_frequency_response, dense, p0d, *orders, delay="estimate", stable=True)
    notes = tuple(dict.fromkeys(n1 + n2 + n3))
    return LTIE(name, u, y, dt, freqs, frfset, tpls, opts, dense, p0d, fit, notes)


def ch7_ltie(levels, zeta0, omega0, freqs, *, dense=(0.2, 12.0, 120), orders=(3, 4)) -> LTIE:
    """The §7.3–7.4 LTIE set of the simulated driveline: driver torque demands on the
    nonlinear Chapter 4 model, local smoothing at Ω with N = 4096, T_s = 0.01 s."""
    from ..plants import driveline
    from ..signals import driver_demands

    dt, n = 0.01, 4096
    d = driver_demands(np.asarray(levels), np.asarray(zeta0), np.asarray(omega0), dt=dt,
                       n_samples=n, t_step_up=1.0, t_step_down=21.0)  # fmt: skip
    ol = driveline.simulate(None, d.torque, dt, progress=False)
    w = np.asarray(freqs, float)
    dense_w = np.geomspace(dense[0], dense[1], int(dense[2]))
    width = np.maximum(smoothing_resolution(dense_w), 2 * 2 * np.pi / (4 * n * dt))
    return _finish("Chapter 7 (simulated driveline)", d.torque, ol.wheel_speed, dt, w,
                   {"n_fft": n}, dense_w, {"n_fft": 4 * n, "width": width}, orders)  # fmt: skip


def ch9_ltie(fast: bool, *, orders=(1, 2)) -> LTIE:
    """The §9.4 LTIE set of the (stand-in) rig PRBS records, with the Chapter 9 notebook's
    preprocessing and frequencies (npqft.chapters.ch09 defaults)."""
    from . import ch09

    p = ch09.SCHEMA.check({"fast": bool(fast)})
    s = ch09.settings(p)
    prep = ch09.prepare(ch09.load(p), p, s.MAX_SECONDS)
    w = np.asarray(s.W, float)
    dense_w = np.asarray(s.DENSE, float)
    opts = {"width": np.maximum(smoothing_resolution(w), 0.1)}
    dopts = {"width": np.maximum(smoothing_resolution(dense_w), 0.1)}
    return _finish("Chapter 9 (stand-in rig)", prep.u, prep.y, prep.dt, w, opts, dense_w,
                   dopts, orders)  # fmt: skip
