"""Chapter 2 (background): worked, seeded examples of the chapter's identities and methods.

Chapter 2 is a survey without examples; this page supplies them.

==============================  ==========================================================
Name                            What (thesis)
==============================  ==========================================================
:data:`SCHEMA`                  the notebook's parameters
:func:`sensitivity_example`     S, T, S_u of a FOPDT plant with its IMC-PI (Eq. 2.21-2.25),
                                the weighted checks (2.34-2.37), the Bode integral
:func:`imc_example`             IMC (Eq. 2.26-2.33), exact and mismatched model, IMC-PI
:func:`identification_example`  ARX, ARMAX, OE, BJ (Eq. 2.1-2.14) against the NP local
                                smoothing estimate (§3.5, Eq. 7.4-7.8) on the same data
:func:`prbs`                    a seeded full-band two-level input
:func:`sensitivity_figure`,     the page's figures
:func:`imc_figure`,
:func:`identification_figure`
:func:`rows_and_summary`        the comparison rows and ``ch02_summary.json``
:data:`FIGURES`                 the chapter's (schematic) figures and their status
==============================  ==========================================================
"""

from __future__ import annotations

from typing import Any

import control
import numpy as np

from ._params import Param, Schema, run_params

__all__ = [
    "SCHEMA",
    "FIGURES",
    "prbs",
    "sensitivity_example",
    "imc_example",
    "identification_example",
    "sensitivity_figure",
    "imc_figure",
    "identification_figure",
    "rows_and_summary",
    "identification_verdict",
]

SCHEMA = Schema(
    "ch02",
    [
        Param("plant_gain", "float", 1.0, "FOPDT plant gain K (S, T, S_u and IMC examples)",
              low=0, strict=True),
        Param("plant_tau", "float", 1.0, "FOPDT time constant τ, s", low=0, strict=True),
        Param("plant_delay", "float", 0.2, "FOPDT delay θ, s", low=0, strict=True),
        Param("imc_lambda", "float", 0.2, "IMC filter time constant λ, s (SIMC takes λ equal to θ)",
              low=0, strict=True),
        Param("mismatch", "float", 1.5,
              "model mismatch of the IMC example: the true delay is mismatch × model delay", low=0,
              strict=True),
        Param("n_samples", "int", 2555,
              "samples of each identification record (fast: 800)", low=100),
        Param("noise_variance", "float", 0.1, "variance of the white noise e(t)", low=0),
        Param("seed", "int", 0, "seed of the input and noise"),
        *run_params(),
    ],
)  # fmt: skip


def _fopdt(K: float, tau: float, theta: float, w: np.ndarray) -> np.ndarray:
    return K * np.exp(-1j * w * theta) / (1j * w * tau + 1)


def _imc_pi(K: float, tau: float, theta: float, lam: float) -> tuple[float, float]:
    """IMC-PI tuning of a FOPDT plant: ``K_c = τ / (K (λ + θ))``, ``τ_I = τ``
    (Rivera, Morari & Skogestad 1986; Skogestad 2003, SIMC)."""
    return tau / (K * (lam + theta)), tau


def sensitivity_example(K: float, tau: float, theta: float, lam: float, freqs: Any) -> dict:
    """S, T, S_u of ``P = K e^{-θs}/(τs + 1)`` with the IMC-PI controller (Eq. 2.21-2.25).

    ``S = 1/(1 + L)``, ``T = L/(1 + L)``, ``S_u = K_ctrl/(1 + L)`` with ``L = K_ctrl P``;
    the identities ``S + T = 1`` (2.24) and ``S K_ctrl = S_u`` (2.25) are checked to
    machine precision. The weighted checks (2.35)/(2.37) use
    ``W_S = (s/M + ω_B)/(s + ω_B A)`` (M = 2, A = 1e-4, ω_B = 1/(2(λ + θ))) and
    ``W_T = (s + ω_T/M)/(A s + ω_T)`` (ω_T = 4/θ) (Skogestad & Postlethwaite 2005, §2.8).
    The Bode sensitivity integral ``∫_0^∞ ln|S| dω = -π/2 lim_{s→∞} s L(s)`` is evaluated for
    the loop with a roll-off ``1/(0.02 s + 1)`` on the controller (relative degree 2, so the
    limit is 0 and the integral vanishes: the waterbed).

    Examples
    --------
    >>> ex = sensitivity_example(1.0, 1.0, 0.2, 0.2, np.geomspace(0.01, 100, 200))
    >>> ex["identity_S_plus_T"] < 1e-14, ex["identity_SK_Su"] < 1e-14
    (True, True)
    """
    from ..lti import closed_loop, freqresp

    w = np.asarray(freqs, float)
    kc, ti = _imc_pi(K, tau, theta, lam)
    C = control.tf([kc * ti, kc], [ti, 0.0])
    Cw, P = freqresp(C, w), _fopdt(K, tau, theta, w)
    T, S = closed_loop(Cw * P)
    Su = Cw / (1 + Cw * P)
    wb, wt, M, A = 1 / (2 * (lam + theta)), 4 / theta, 2.0, 1e-4
    WS = (1j * w / M + wb) / (1j * w + wb * A)
    WT = (1j * w + wt / M) / (A * 1j * w + wt)
    # Bode integral with a roll-off (relative degree 2): dense grid to 1e4 rad/s
    wi = np.r_[np.linspace(1e-6, 200, 400001), np.geomspace(200, 1e4, 20001)[1:]]
    Li = freqresp(C * control.tf([1.0], [0.02, 1.0]), wi) * _fopdt(K, tau, theta, wi)
    bode = float(np.trapezoid(np.log(np.abs(1 / (1 + Li))), wi))
    return {
        "freqs": w, "S": S, "T": T, "Su": Su, "WS": WS, "WT": WT, "kc": kc, "ti": ti,
        "identity_S_plus_T": float(np.max(np.abs(S + T - 1))),
        "identity_SK_Su": float(np.max(np.abs(S * Cw - Su))),
        "peak_S_db": float(20 * np.log10(np.max(np.abs(S)))),
        "peak_T_db": float(20 * np.log10(np.max(np.abs(T)))),
        "max_WS_S": float(np.max(np.abs(WS * S))), "max_WT_T": float(np.max(np.abs(WT * T))),
        "bode_integral": bode,
    }  # fmt: skip


def imc_example(K: float, tau: float, theta: float, lam: float, mismatch: float, freqs: Any):
    """IMC (Eq. 2.26-2.33) for the FOPDT plant, ``Q = (τs + 1)/(K(λs + 1))``.

    With ``P̄ = P`` the loop through ``K = Q/(1 - P̄Q)`` (2.26) gives ``Y/R = PQ`` and
    ``Y/D = 1 - P̄Q`` (2.33); with the true delay ``mismatch × θ`` the loop is compared
    with Eq. (2.33) itself (both computed independently). Step responses use a 6th-order
    Padé delay; the IMC-PI of the same λ is :func:`_imc_pi`.

    Examples
    --------
    >>> ex = imc_example(1.0, 1.0, 0.2, 0.2, 1.5, np.geomspace(0.01, 100, 50))
    >>> ex["exact_T_vs_PQ"] < 1e-12, ex["mismatch_vs_eq_2_33"] < 1e-12
    (True, True)
    """
    w = np.asarray(freqs, float)
    Q = (1j * w * tau + 1) / (K * (lam * 1j * w + 1))
    Pbar = _fopdt(K, tau, theta, w)
    Kimc = Q / (1 - Pbar * Q)  # Eq. 2.26

    def loop(P):
        L = Kimc * P
        return L / (1 + L), 1 / (1 + L)  # Y/R, Y/D of the classical loop

    T0, S0 = loop(Pbar)
    Pm = _fopdt(K, tau, mismatch * theta, w)
    Tm, Sm = loop(Pm)
    den = 1 + (Pm - Pbar) * Q  # Eq. 2.33
    pade = control.tf(*control.pade(theta, 6))
    pade_m = control.tf(*control.pade(mismatch * theta, 6))
    P_tf = control.tf([K], [tau, 1.0])
    Q_tf = control.tf([tau, 1.0], [K * lam, K])
    t = np.linspace(0, 4 * (tau + theta), 400)
    Kc_tf = control.feedback(Q_tf, -P_tf * pade)  # Q/(1 - P̄Q), Eq. 2.26
    steps = {
        "IMC, model exact": control.step_response(Q_tf * P_tf * pade, t).outputs,
        f"IMC, true delay {mismatch:g} θ": control.step_response(
            control.feedback(Kc_tf * P_tf * pade_m, 1), t).outputs,
    }  # fmt: skip
    kc, ti = _imc_pi(K, tau, theta, lam)
    pi = control.tf([kc * ti, kc], [ti, 0.0])
    steps["IMC-PI, true delay θ"] = control.step_response(
        control.feedback(pi * P_tf * pade, 1), t
    ).outputs
    return {
        "exact_T_vs_PQ": float(np.max(np.abs(T0 - Pbar * Q))),
        "exact_S_vs_1_minus_PQ": float(np.max(np.abs(S0 - (1 - Pbar * Q)))),
        "mismatch_vs_eq_2_33": float(max(np.max(np.abs(Tm - Q * Pm / den)),
                                         np.max(np.abs(Sm - (1 - Q * Pbar) / den)))),
        "kc": kc, "ti": ti, "t": t, "steps": steps,
    }  # fmt: skip


def prbs(n: int, rng: Any) -> np.ndarray:
    """A seeded full-band two-level (±1) random binary input of ``n`` samples."""
    return np.where(np.random.default_rng(rng).random(n) < 0.5, -1.0, 1.0)


def identification_example(
    n: int, noise_variance: float, seed: int, freqs: Any, width: float = 0.1
) -> dict:
    """ARX, ARMAX, OE, BJ and the NP local-smoothing estimate on the same data (dt = 1 s).

    Two known systems with the plant ``G = (0.6 q^-2 - 0.2 q^-3)/(1 - 0.5 q^-1)``: an
    ARMAX system with noise ``(1 - 0.3 q^-1)/(1 - 0.5 q^-1) e`` and a BJ system with noise
    ``(1 + 0.2 q^-1)/(1 - 0.3 q^-1) e`` (e white, variance ``noise_variance``), PRBS input.
    Each model's frequency response is compared with the true ``G`` at ``freqs`` (largest
    relative error); ARX is biased on the BJ data (its noise is not ``1/A``-coloured). The NP
    estimate smooths over ``±width`` rad/s around each frequency (no model order to choose).

    Returns
    -------
    dict
        ``freqs``, ``truth``, ``fits`` (name -> ParametricModel), ``np`` (name -> FRF),
        ``errors`` (name -> largest relative error).
    """
    from scipy import signal

    from ..ident import armax, arx, bj, local_smoothing, oe

    rng = np.random.default_rng(seed)
    b, a = [0.0, 0.0, 0.6, -0.2], [1.0, -0.5]
    w = np.asarray(freqs, float)
    z = np.exp(1j * w)
    truth = (0.6 * z**-2 - 0.2 * z**-3) / (1 - 0.5 / z)
    sd = np.sqrt(noise_variance)
    u1, u2 = prbs(n, rng), prbs(n, rng)
    y1 = signal.lfilter(b, a, u1) + signal.lfilter([1.0, -0.3], a, sd * rng.standard_normal(n))
    y2 = signal.lfilter(b, a, u2) + signal.lfilter([1.0, 0.2], [1.0, -0.3],
                                                   sd * rng.standard_normal(n))  # fmt: skip
    fits = {
        "ARX(1,2,2), ARMAX data": arx(u1, y1, 1.0, na=1, nb=2, nk=2),
        "ARMAX(1,2,1,2), ARMAX data": armax(u1, y1, 1.0, na=1, nb=2, nc=1, nk=2),
        "ARX(1,2,2), BJ data": arx(u2, y2, 1.0, na=1, nb=2, nk=2),
        "OE(2,1,2), BJ data": oe(u2, y2, 1.0, nb=2, nf=1, nk=2),
        "BJ(2,1,1,1,2), BJ data": bj(u2, y2, 1.0, nb=2, nc=1, nd=1, nf=1, nk=2),
    }
    nps = {
        "NP local smoothing, ARMAX data": local_smoothing(u1, y1, 1.0, w, width=width),
        "NP local smoothing, BJ data": local_smoothing(u2, y2, 1.0, w, width=width),
    }
    errors = {k: float(np.max(np.abs(m.freqresp(w) / truth - 1))) for k, m in fits.items()}
    errors.update({k: float(np.max(np.abs(f.response / truth - 1))) for k, f in nps.items()})
    return {"freqs": w, "truth": truth, "fits": fits, "np": nps, "errors": errors}


#: The chapter's figures (all schematics) and what this page does with them
FIGURES = [
    ("2.1", "Flow chart illustrating the system identification process", "not reproducible",
     "a schematic; §2.2 below runs the loop (experiment, structure, estimate, validate)"),
    ("2.2–2.4", "Pass filters; band filters; non-causal filtering", "not reproducible",
     "schematics of standard filters (scipy.signal), not needed by the book"),
    ("2.5–2.8", "Polynomial, Box–Jenkins, ARMAX and ARX model structures", "not reproducible",
     "block diagrams; the models are fitted below (npqft.ident.arx/armax/oe/bj)"),
    ("2.9", "NARX model structure", "not reproducible", "no NARX fit in npqft"),
    ("2.10", "Flyball governor", "not reproducible", "a photograph"),
    ("2.11", "Closed loop system with disturbance and sensor noise", "redrawn",
     "§2.4, with S, T, S_u computed below it"),
    ("2.12", "Internal model control structure", "redrawn", "§2.4.2"),
    ("2.13", "Evaluation of the IMC structure", "redrawn", "§2.4.2 (Eq. 2.26)"),
    ("2.14", "Nyquist plot with unstructured uncertainty", "not reproducible",
     "a sketch; the vector margin |1 + L| is in Chapter 11"),
    ("2.15", "Simplified torque model", "not reproducible", "a look-up-table sketch"),
]  # fmt: skip


def sensitivity_figure(ex: dict) -> Any:
    """|S|, |T|, |S_u| of :func:`sensitivity_example` with the bounds 1/|W_S|, 1/|W_T|."""
    from .. import plot as nplot

    fig, ax = nplot.new_figure(figsize=(7, 3.6))
    w = ex["freqs"]
    for key, label, ls in (("S", "$|S|$", "-"), ("T", "$|T|$", "-"), ("Su", "$|S_u|$", "-"),
                           ("WS", "$1/|W_S|$", "--"), ("WT", "$1/|W_T|$", "--")):  # fmt: skip
        v = np.abs(ex[key]) if key not in ("WS", "WT") else 1 / np.abs(ex[key])
        ax.semilogx(w, 20 * np.log10(v), ls=ls, label=label)
    ax.axhline(0, color="k", lw=0.5)
    ax.set(xlabel="frequency [rad/s]", ylabel="magnitude [dB]", ylim=(-40, 20))
    ax.legend(fontsize=7, ncol=2)
    return fig


def imc_figure(ex: dict) -> Any:
    """Step responses of the IMC loop (exact and mismatched model) and of the IMC-PI."""
    from .. import plot as nplot

    fig, ax = nplot.new_figure(figsize=(7, 3.4))
    for label, y in ex["steps"].items():
        ax.plot(ex["t"], np.squeeze(y), label=label)
    ax.axhline(1.0, color="k", lw=0.5)
    ax.set(xlabel="time [s]", ylabel="output y (unit step in r)")
    ax.legend(fontsize=7)
    return fig


def identification_figure(ex: dict) -> Any:
    """Bode magnitude and phase: the true G, the parametric fits and the NP estimates."""
    from .. import plot as nplot

    fig, (a1, a2) = nplot.new_figure(2, 1, sharex=True, figsize=(7, 5))
    w = ex["freqs"]
    wd = np.linspace(w[0], w[-1], 300)
    zd = np.exp(1j * wd)
    g = (0.6 * zd**-2 - 0.2 * zd**-3) / (1 - 0.5 / zd)
    a1.plot(wd, 20 * np.log10(np.abs(g)), "k", lw=2, label="true G")
    a2.plot(wd, np.degrees(np.unwrap(np.angle(g))), "k", lw=2)
    for name, m in ex["fits"].items():
        r = m.freqresp(wd)
        a1.plot(wd, 20 * np.log10(np.abs(r)), lw=0.9, label=name)
        a2.plot(wd, np.degrees(np.unwrap(np.angle(r))), lw=0.9)
    for (name, f), mk in zip(ex["np"].items(), ("o", "s"), strict=True):
        a1.plot(w, 20 * np.log10(np.abs(f.response)), mk, mfc="none", ms=5, label=name)
        ph = np.degrees(np.unwrap(np.angle(f.response)))
        a2.plot(w, ph, mk, mfc="none", ms=5)
    a1.set_ylabel("|G| [dB]")
    a2.set(xlabel="frequency [rad/s] (T_s = 1 s)", ylabel="∠G [deg]")
    a1.legend(fontsize=6, ncol=2)
    return fig


def identification_verdict(errors: dict) -> str:
    """One Markdown sentence on the identification errors, written from the numbers."""
    arx, oe_, bj_ = (errors[k] for k in ("ARX(1,2,2), BJ data", "OE(2,1,2), BJ data",
                                         "BJ(2,1,1,1,2), BJ data"))  # fmt: skip
    np1, np2 = errors["NP local smoothing, ARMAX data"], errors["NP local smoothing, BJ data"]
    if arx > max(oe_, bj_):
        bias = (f"ARX's error {arx:.3f} is larger than OE's {oe_:.3f} and BJ's {bj_:.3f}, the "
                "bias of a wrong noise model")  # fmt: skip
    else:
        bias = (f"ARX's error {arx:.3f} is not larger than OE's {oe_:.3f} and BJ's "
                f"{bj_:.3f} here: at this record length the variance hides ARX's bias")  # fmt: skip
    return (
        f"Compared with the thesis (which gives no numbers): on the BJ data {bias}; the NP "
        f"estimates ({np1:.3f}, {np2:.3f}) need no structure or order, at the price of "
        "variance: the reason Chapter 3 averages records."
    )


def rows_and_summary(sens: dict, imc: dict, ident: dict, params: Any) -> tuple[list, dict]:
    """The comparison rows (the chapter's identities, thesis value: exact) and the summary.

    The identification errors have no thesis value; they are in the summary (and in the
    page's own table), not in the rows.
    """
    from .. import report

    rows = [
        report.compare("S + T = 1 (Eq. 2.24): largest |S + T − 1|", 0.0,
                       sens["identity_S_plus_T"], "", "identity", rel=False, atol=1e-12),
        report.compare("S K = S_u (Eq. 2.25): largest |S K − S_u|", 0.0,
                       sens["identity_SK_Su"], "", "identity", rel=False, atol=1e-12),
        report.compare("IMC, P̄ = P: largest |Y/R − P Q| (Eq. 2.33)", 0.0,
                       imc["exact_T_vs_PQ"], "", "identity", rel=False, atol=1e-12),
        report.compare("IMC, P̄ = P: largest |Y/D − (1 − P̄ Q)| (Eq. 2.33)", 0.0,
                       imc["exact_S_vs_1_minus_PQ"], "", "identity", rel=False, atol=1e-12),
        report.compare("IMC, P̄ ≠ P: loop against Eq. 2.33", 0.0, imc["mismatch_vs_eq_2_33"],
                       "", "identity", rel=False, atol=1e-12),
        report.compare("Bode sensitivity integral ∫ ln|S| dω (roll-off loop)", None,
                       sens["bode_integral"], "", "textbook value 0 (Bode 1945)", rel=False),
    ]  # fmt: skip
    keep = ("identity_S_plus_T", "identity_SK_Su", "peak_S_db", "peak_T_db", "max_WS_S",
            "max_WT_T", "bode_integral", "kc", "ti")  # fmt: skip
    summary = {
        "sensitivity": {k: sens[k] for k in keep},
        "imc": {
            k: imc[k]
            for k in ("exact_T_vs_PQ", "exact_S_vs_1_minus_PQ", "mismatch_vs_eq_2_33", "kc", "ti")
        },  # fmt: skip
        "identification": {
            "n_samples": int(params["n_samples"]),
            "errors": ident["errors"],
            "models": {k: m.summary() for k, m in ident["fits"].items()},
        },
    }
    return rows, summary


def diagrams() -> dict[str, Any]:
    """Fig. 2.11 (loop with disturbance and noise), 2.12 (IMC) and 2.13 (IMC as a classical
    controller K = Q/(1 − P̄Q), Eq. 2.26), drawn with :func:`npqft.plot.block_diagram`."""
    from ..plot import Arrow, Block, Point, Sum, block_diagram

    loop = {
        "r": Point((0, 0)), "e": Sum((1.0, 0)), "K": Block("$K$", (2.2, 0)),
        "G": Block("$G$", (3.6, 0)), "s": Sum((4.8, 0)), "Gd": Block("$G_d$", (4.8, 1.2)),
        "d": Point((3.6, 1.2)), "b": Point((5.7, 0), dot=True), "y": Point((6.6, 0)),
        "m": Sum((5.7, -1.2)), "n": Point((6.6, -1.2)),
    }  # fmt: skip
    loop_links = [
        ("r", "e", "$r$"), ("e", "K", ""), ("K", "G", "$u$"), Arrow("G", "s", sign="+"),
        ("d", "Gd", "$d$"), Arrow("Gd", "s", sign="+"), Arrow("s", "b", head=False),
        ("b", "y", "$y$"), Arrow("b", "m", sign="+"), Arrow("n", "m", "$n$", sign="+"),
        Arrow("m", "e", via=[(1.0, -1.2)], sign="-"),
    ]  # fmt: skip
    imc = {
        "r": Point((0, 0)), "e": Sum((1.0, 0)), "Q": Block("$Q$", (2.2, 0)),
        "bu": Point((3.2, 0), dot=True), "P": Block("$P$", (4.4, 0)), "s": Sum((5.6, 0)),
        "d": Point((5.6, 1.1)), "by": Point((6.5, 0), dot=True), "y": Point((7.3, 0)),
        "M": Block("$\\bar P$", (4.4, -1.3)), "c": Sum((6.5, -1.3)),
    }  # fmt: skip
    imc_links = [
        ("r", "e", "$r$"), ("e", "Q", ""), Arrow("Q", "bu", "$u$", head=False), ("bu", "P", ""),
        Arrow("P", "s", sign="+"), Arrow("d", "s", "$d$", sign="+"), Arrow("s", "by", head=False),
        ("by", "y", "$y$"), Arrow("bu", "M", via=[(3.2, -1.3)]), Arrow("M", "c", sign="-"),
        Arrow("by", "c", sign="+"), Arrow("c", "e", "$\\bar d$", via=[(6.5, -2.2), (1.0, -2.2)],
                                          sign="-"),
    ]  # fmt: skip
    k_imc = {
        "r": Point((0, 0)), "e": Sum((1.0, 0)), "i": Sum((2.1, 0)), "Q": Block("$Q$", (3.2, 0)),
        "bu": Point((4.2, 0), dot=True), "P": Block("$P$", (5.4, 0)),
        "by": Point((6.4, 0), dot=True), "y": Point((7.2, 0)), "M": Block("$\\bar P$", (3.2, -1.1)),
    }  # fmt: skip
    k_links = [
        ("r", "e", "$r$"), Arrow("e", "i", sign="+"), ("i", "Q", ""),
        Arrow("Q", "bu", "$u$", head=False), ("bu", "P", ""), Arrow("P", "by", head=False),
        ("by", "y", "$y$"), Arrow("bu", "M", via=[(4.2, -1.1)]),
        Arrow("M", "i", via=[(2.1, -1.1)], sign="+"),
        Arrow("by", "e", via=[(6.4, -2.0), (1.0, -2.0)], sign="-"),
    ]  # fmt: skip
    out = {}
    for name, (nodes, links) in {"fig2_11": (loop, loop_links), "fig2_12": (imc, imc_links),
                                 "fig2_13": (k_imc, k_links)}.items():  # fmt: skip
        out[name] = block_diagram(nodes, links)[0]
    return out
