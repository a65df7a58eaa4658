"""Chapter 7: why Fig. 7.7's all-pass phase and Fig. 7.9's fit error look as they do.

Two questions the page answers by computation, not by guessing (issue 16):

* Fig. 7.7: the all-pass phase at 6.6 rad/s is about -187° where the 0.15 s delay alone gives
  -57°, and the minimum-phase (MP) phase rises to +20°. Candidates: the backlash, the 7/7
  rational fit (with right-half-plane zeros), the band cut at 12 rad/s.
* Fig. 7.9: the 7/7 fit misses the dense nominal by up to 12 % inside the design band.

:func:`allpass_causes` re-runs the identification and the NMP split (§7.4, §7.6) on the same
driver inputs with one candidate removed at a time (the backlash gap, the torque
restriction, every nonlinearity: the linearised model of Sect. 4.3 with the delay), and on
the exact frequency response of the linearised model over the 0.2-12 rad/s grid and over a
wide one (the band cut alone). :func:`allpass_text` and :func:`fit_error_text` say what the
numbers show.
"""

from __future__ import annotations

import warnings
from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "linear_wheel_speed",
    "nominal_split",
    "allpass_causes",
    "allpass_text",
    "input_power_db",
    "fit_error_text",
    "AllpassCauses",
]


def linear_wheel_speed(torque: Any, dt: float, operating_point: float = 100.0, params=None):
    """Wheel speed of the linearised driveline (Sect. 4.3, Eq. 4.13-4.15) with the delay.

    The model of :func:`npqft.plants.driveline.linearise` (deviations about
    ``operating_point``, which only sets the drag slope), discretised with a zero-order
    hold like the nonlinear simulation's torque, the demand delayed by
    ``round(tau_d / dt)`` samples; all records at once, starting at rest.

    Parameters
    ----------
    torque : array_like, records x samples
        Engine torque demands, N m.
    dt : float
        Sample time, s.

    Returns
    -------
    ndarray, records x samples
        Wheel speed, rad/s.

    Examples
    --------
    >>> y = linear_wheel_speed(np.full((1, 3000), 100.0), 0.01)
    >>> round(float(y[0, -1]), 3)  # the DC gain 0.0818 rad/s per N m times 100 N m
    8.179
    """
    import control

    from ..plants import driveline

    p = params or driveline.DrivelineParams()
    sysd = control.c2d(driveline.linearise(p, operating_point), dt, "zoh")
    a, b = np.asarray(sysd.A), np.asarray(sysd.B)[:, 0]
    c = np.asarray(sysd.C)[0]
    u = np.atleast_2d(np.asarray(torque, dtype=float))
    k = int(round(p.tau_d / dt))
    u = np.hstack([np.zeros((u.shape[0], k)), u[:, : u.shape[1] - k]])
    x = np.zeros((u.shape[0], a.shape[0]))
    y = np.empty_like(u)
    for i in range(u.shape[1]):
        y[:, i] = x @ c
        x = x @ a.T + u[:, i, None] * b[None, :]
    return y


def nominal_split(torque, wheel_speed, dt, freqs, dense, n_fft, fit_order, nominal="centroid"):
    """The §7.4 and §7.6 chain on records: nominal, 7/7 fit and both NMP routes.

    As the notebook runs it: the nominal at ``freqs`` and on the dense grid (DFT of
    ``4 n_fft`` points, half widths of at least two bins), a ``fit_order``/``fit_order``
    fit, the fit route and the Bode route of :func:`npqft.nmp.nmp_decomposition`.
    ExcitationWarnings are silenced here (the notebook shows them for the main run).

    Returns
    -------
    dict
        ``P0`` (at freqs), ``P0_dense``, ``fit``, ``allpass_fit``, ``allpass_bode`` (rad, at
        freqs), ``mp_phase_dense`` (rad, fit route), ``coherence`` (records x dense).
    """
    from .. import fit, nmp, templates
    from ..ident import ExcitationWarning, estimate_frfset, smoothing_resolution

    freqs, dense = np.asarray(freqs, float), np.asarray(dense, float)
    width = np.maximum(smoothing_resolution(dense), 2 * 2 * np.pi / (4 * n_fft * dt))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExcitationWarning)
        frf = estimate_frfset(torque, wheel_speed, dt, freqs, n_fft=n_fft)
        frd = estimate_frfset(torque, wheel_speed, dt, dense, n_fft=4 * n_fft, width=width)
    P0 = templates.templates_from_frfset(frf, nominal=nominal).nominal
    P0d = np.array([t.nominal for t in templates.templates_from_frfset(frd, nominal=nominal)])
    f = fit.fit_frequency_response(dense, P0d, fit_order, fit_order)
    s_fit = nmp.nmp_decomposition(dense, P0d, method="fit", fit=f)
    s_at = nmp.nmp_decomposition(dense, P0d, method="fit", fit=f, at=freqs, edge_factor=1.0)
    s_bode = nmp.nmp_decomposition(dense, P0d, method="bode")
    return {
        "P0": np.asarray(P0),
        "P0_dense": P0d,
        "fit": f,
        "allpass_fit": s_at.allpass_phase,
        "allpass_bode": np.interp(freqs, dense, s_bode.allpass_phase),
        "mp_phase_dense": s_fit.mp_phase,
        "coherence": frd.coherence,
    }


class AllpassCauses(NamedTuple):
    """Result of :func:`allpass_causes`: the table and each case's split."""

    table: Any
    splits: dict
    records: int
    every: int


def _row(case, split, freqs, dense, tau):
    f, P0, w = split["fit"], split["P0"], freqs[-1]
    band = dense <= w
    err = np.abs(f.fitted - split["P0_dense"]) / np.abs(split["P0_dense"])
    k = int(np.argmax(np.where(band, err, -1)))
    return {
        "case": case,
        f"|P0({w:g})| [dB]": 20 * np.log10(abs(P0[-1])),
        f"∠P0({w:g}) [deg]": float(np.degrees(np.unwrap(np.angle(P0)))[-1]),
        "∠A fit route [deg]": float(np.degrees(split["allpass_fit"][-1])),
        "∠A Bode route [deg]": float(np.degrees(split["allpass_bode"][-1])),
        "delay alone [deg]": float(-np.degrees(tau * w)),
        "highest MP phase [deg]": float(np.degrees(np.max(split["mp_phase_dense"]))),
        "RHP zeros of the fit": int(np.sum(f.zeros.real > 0)),
        "largest fit error in the band [%]": float(100 * err[k]),
        "at [rad/s]": float(dense[k]),
    }


def _exact_rows(freqs, dense, tau, operating_point):
    """∠A of the linearised model's exact FRF by the Bode route: the band cut alone."""
    from .. import nmp
    from ..lti import freqresp
    from ..plants import driveline

    lin = driveline.linearise(None, operating_point)
    w = freqs[-1]
    rows = []
    for what, grid in (
        (f"dense grid ({dense[0]:g}–{dense[-1]:g} rad/s)", dense),
        ("0.02–1000 rad/s", np.geomspace(0.02, 1000.0, 600)),
    ):
        P = np.asarray(freqresp(lin, grid)) * np.exp(-1j * grid * tau)
        s = nmp.nmp_decomposition(grid, P, method="bode", at=freqs, edge_factor=1.0)
        Pw = complex(np.asarray(freqresp(lin, [w]))[0] * np.exp(-1j * w * tau))
        rows.append(
            {
                "case": f"linearised model, exact, {what}",
                f"|P0({w:g})| [dB]": 20 * np.log10(abs(Pw)),
                f"∠P0({w:g}) [deg]": float(np.degrees(np.angle(Pw)) - 360 * (np.angle(Pw) > 0)),
                "∠A fit route [deg]": np.nan,
                "∠A Bode route [deg]": float(np.degrees(s.allpass_phase[-1])),
                "delay alone [deg]": float(-np.degrees(tau * w)),
                "highest MP phase [deg]": float(np.degrees(np.max(s.mp_phase))),
                "RHP zeros of the fit": np.nan,
                "largest fit error in the band [%]": np.nan,
                "at [rad/s]": np.nan,
            }
        )
    return rows


def allpass_causes(torque, dt, freqs, dense, n_fft, fit_order, *, nominal="centroid",
                   wheel_speed=None, max_records=None,
                   operating_point=100.0) -> AllpassCauses:  # fmt: skip
    """Fig. 7.7 and 7.9 with one cause removed at a time (see the module docstring).

    The driver inputs are every record of ``torque`` (or every ``every``-th, at most
    ``max_records``, to keep it cheap). Cases: as simulated; without the backlash gap
    (``alpha_bl = 0``); without the negative torque restriction; the linearised model with
    the delay, through the same estimator; and the linearised model's exact FRF on the
    dense grid and on a wide grid.

    Parameters
    ----------
    torque : array_like, records x samples
        The §7.3 engine torque demands.
    dt, freqs, dense, n_fft, fit_order, nominal :
        As in the notebook (sample time, design and dense grids, DFT length, fit order,
        template nominal).
    wheel_speed : array_like, optional
        The run's own simulated wheel speeds (same records), reused for "as simulated".

    Returns
    -------
    AllpassCauses
        ``table`` (DataFrame, one row per case), ``splits`` (case -> :func:`nominal_split`
        dict), ``records`` and ``every``.
    """
    import pandas as pd

    from ..plants import driveline

    torque = np.atleast_2d(np.asarray(torque, dtype=float))
    freqs, dense = np.asarray(freqs, float), np.asarray(dense, float)
    every = 1 if max_records is None else max(1, int(np.ceil(torque.shape[0] / max_records)))
    u = torque[::every]
    p = driveline.DrivelineParams()
    as_simulated = (
        driveline.simulate(p, u, dt, progress=False).wheel_speed
        if wheel_speed is None
        else np.atleast_2d(np.asarray(wheel_speed, float))[::every]
    )
    outputs = {
        "as simulated": as_simulated,
        "no backlash gap (α_bl = 0)": driveline.simulate(
            p.replace(alpha_bl=0.0), u, dt, progress=False
        ).wheel_speed,
        "no torque restriction": driveline.simulate(
            p, u, dt, torque_restriction=False, progress=False
        ).wheel_speed,
        "linearised model + delay, estimated": linear_wheel_speed(u, dt, operating_point, p),
    }
    splits = {
        case: nominal_split(u, y, dt, freqs, dense, n_fft, fit_order, nominal)
        for case, y in outputs.items()
    }
    rows = [_row(case, s, freqs, dense, p.tau_d) for case, s in splits.items()]
    rows += _exact_rows(freqs, dense, p.tau_d, operating_point)
    return AllpassCauses(pd.DataFrame(rows), splits, u.shape[0], every)


def _get(table, case, col):
    r = table[table.case.str.startswith(case)]
    return float(r[col].iloc[0])


def _which(causes: AllpassCauses) -> str:
    if causes.every == 1:
        return f"the same {causes.records} driver inputs"
    return f"{causes.records} of the driver inputs (every {causes.every}th)"


def input_power_db(torque, dt, freqs, n_fft):
    """Median over records of the input power at ``freqs`` relative to its peak, dB.

    The measure of :class:`npqft.ident.ExcitationWarning` (which warns below -30 dB):
    ``|U(ω)|²`` of a ``n_fft``-point DFT, divided by its maximum over frequency, median over
    records, linearly interpolated at ``freqs``.

    Examples
    --------
    >>> u = np.sin(2 * np.pi * np.arange(1024) / 64)[None, :]
    >>> p = input_power_db(u, 1.0, [2 * np.pi / 64, 1.0], 1024)
    >>> bool(abs(p[0]) < 1e-9), bool(p[1] < -100)
    (True, True)
    """
    u = np.atleast_2d(np.asarray(torque, dtype=float))
    spec = np.abs(np.fft.rfft(u, n=n_fft, axis=1)) ** 2
    rel = np.median(spec / spec.max(axis=1, keepdims=True), axis=0)
    grid = 2 * np.pi * np.fft.rfftfreq(n_fft, dt)
    return 10 * np.log10(np.maximum(np.interp(np.asarray(freqs, float), grid, rel), 1e-300))


def allpass_text(causes: AllpassCauses, freqs, *, main_allpass_fit, main_allpass_bode,
                 main_mp_max, shuffle=None) -> str:  # fmt: skip
    """What :func:`allpass_causes` shows about Fig. 7.7, as Markdown (numbers from the table).

    ``main_*`` are the run's own values (degrees) at the top design frequency; ``shuffle``
    the (ω_n, ζ) of the linearised shuffle mode.
    """
    t, w = causes.table, float(np.asarray(freqs)[-1])
    mag, fitc, bode = f"|P0({w:g})| [dB]", "∠A fit route [deg]", "∠A Bode route [deg]"
    mp = "highest MP phase [deg]"
    delay = _get(t, "as simulated", "delay alone [deg]")
    n_rhp = _get(t, "linearised model +", "RHP zeros of the fit")

    def g(case, col):
        return _get(t, case, col)

    excess = g("as simulated", bode) - delay
    backlash = abs(g("no backlash", bode) - delay) < 0.5 * abs(excess)
    cut = abs(g("linearised model, exact, 0.02", bode) - g("linearised model, exact, dense", bode))
    shuffle_txt = (
        f" (the shuffle mode of the linearised driveline, {shuffle[0]:.1f} rad/s, ζ = "
        f"{shuffle[1]:.3f})"
        if shuffle
        else ""
    )
    return (
        f"**Why the all-pass phase is so large.** At {w:g} rad/s our all-pass phase is "
        f"{main_allpass_fit:.0f}° (fit route) / {main_allpass_bode:.0f}° (Bode route), where the "
        f"0.15 s delay alone gives {delay:.0f}°, and the MP phase rises to {main_mp_max:+.0f}°. "
        f"Re-running §7.4–7.6 on {_which(causes)} with one cause removed at a time "
        + (
            "(table below) finds the **backlash** responsible: without the backlash gap the "
            if backlash
            else "(table below) does not single out the backlash: without the backlash gap the "
        )
        + f"all-pass phase is {g('no backlash', fitc):.0f}° / {g('no backlash', bode):.0f}° and "
        f"the MP phase stays below {g('no backlash', mp):+.0f}°; the nominal magnitude at "
        f"{w:g} rad/s falls from {g('as simulated', mag):.1f} dB to "
        f"{g('no backlash', mag):.1f} dB, the linearised model's "
        f"{g('linearised model, exact, dense', mag):.1f} dB. Each step up and down "
        "closes the backlash gap with an impact that rings the driveline's lightly damped "
        f"resonance{shuffle_txt}; the driver inputs have almost no power above about 4 rad/s "
        "(the ExcitationWarning of §7.4), so there the ratio Y/U is dominated by that ringing "
        "and its magnitude climbs towards the resonance. A magnitude that rises with frequency "
        "is, for a minimum-phase system, phase lead (Bode's gain–phase relation): the Hilbert "
        "transform turns the rise into the MP phase's climb to positive values, and the "
        "all-pass phase, the measured phase minus the MP phase, takes the difference as extra "
        f"lag. Without the torque restriction it is {g('no torque restriction', fitc):.0f}° "
        f"(fit route). The **band cut** at the top of the dense grid "
        + ("is not the cause" if cut < 0.25 * abs(excess) else "contributes")
        + ": on the linearised model's exact response the Bode route gives "
        f"{g('linearised model, exact, dense', bode):.0f}° on the dense grid "
        f"and {g('linearised model, exact, 0.02', bode):.0f}° on a 0.02–1000 rad/s "
        "grid. The **7/7 fit** adds lag of its own: on the linearised model simulated through "
        f"the same estimator the Bode route gives {g('linearised model +', bode):.0f}° (the "
        f"delay) but the fit route {g('linearised model +', fitc):.0f}°, a 7/7 model without a "
        f"delay term approximating the delay with {n_rhp:.0f} "
        "right-half-plane zeros and a flat magnitude above the band."
    )


def fit_error_text(dense, err, power_db, causes: AllpassCauses, top: float) -> str:
    """What makes Fig. 7.9's fit error large inside the design band, as Markdown.

    ``err`` is the relative error of the fit on ``dense``, ``power_db`` the input power
    there (:func:`input_power_db`), ``top`` the highest design frequency.
    """
    dense, err = np.asarray(dense, float), np.asarray(err, float)
    band = dense <= top
    k = int(np.argmax(np.where(band, err, -1)))
    power_db = np.asarray(power_db, float)
    good = band & (power_db >= -30)
    poor = band & (power_db < -30)
    t = causes.table
    col = "largest fit error in the band [%]"
    nb = _get(t, "no backlash", col)
    at_nb = _get(t, "no backlash", "at [rad/s]")
    lin = _get(t, "linearised model +", col)

    def mx(m):
        return f"{100 * err[m].max():.1f} %" if m.any() else "—"

    if not poor.any() or err[poor].max() <= err[good].max():
        return (
            f"**The fit error inside the design band** peaks at {100 * err[k]:.1f} % at "
            f"{dense[k]:.2f} rad/s, where the input is well excited (at most {mx(poor)} where "
            f"the input power is more than 30 dB below its peak); without the backlash gap the "
            f"same fit misses the nominal by at most {nb:.1f} % in the band, on the linearised "
            f"model by {lin:.1f} %."
        )
    return (
        f"**Why the fit error reaches {100 * err[k]:.0f} % inside the design band.** The "
        f"largest error, at {dense[k]:.2f} rad/s, is where the nominal estimate itself is "
        f"ragged, not where the 7/7 model is too stiff: inside the band the error is at most "
        f"{mx(good)} where the input power is within 30 dB of its peak and {mx(poor)} where "
        "it is lower (the ExcitationWarning's threshold; there the output is mostly backlash "
        "ringing, not the response to the input: see above). Without the backlash gap the "
        f"same fit misses the nominal by at most {nb:.1f} % in the band (at {at_nb:.2f} "
        "rad/s), and on the "
        f"linearised model by {lin:.1f} %: the ripple of Fig. 7.9 is the backlash's, seen "
        "through an input that hardly excites those frequencies; a smooth rational model "
        "cannot, and should not, follow it."
    )
