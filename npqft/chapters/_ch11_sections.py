"""Chapter 11 sections: NP inverse compensation, vector margin, parameter plane, the
non-uniform Hilbert route and estimator uncertainty (the computations; plots in
``_ch11_plots``)."""

from __future__ import annotations

from typing import Any

import control
import numpy as np
import pandas as pd

from ..bounds import compute_bounds
from ..ident import inverse_compensator, inverse_frfset
from ..loopshape import check_loop
from ..lti import freqresp
from ..nmp import nmp_decomposition
from ..paramspace import pi_design
from ..templates import Template, TemplateSet, inflate_templates, templates_from_frfset
from ..verify import vector_margin
from ._ch11_data import _quiet

__all__ = ["inverse_section", "parameter_plane", "vm_section", "hilbert_section",
           "uncertainty_section", "records_needed"]  # fmt: skip


def _compensated(tpls: TemplateSet, lam: Any) -> TemplateSet:
    lw = freqresp(lam, tpls.freqs)
    ph = np.degrees(np.unwrap(np.angle(lw)))
    return TemplateSet(
        [
            Template(t.freq, t.points * lw[k], t.nominal * lw[k], t.nominal_phase_deg + ph[k])
            for k, t in enumerate(tpls)
        ]
    )


def _sizes(tpls: TemplateSet) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    h = np.array([np.ptp(t.mag_db) for t in tpls])
    wd = np.array([np.ptp(t.phase_deg) for t in tpls])
    r = np.array([np.max(np.abs(t.points - t.nominal)) for t in tpls])
    return h, wd, r


def inverse_section(ltie: Any, rolloff: float) -> dict:
    """§11.3.1 on one LTIE set: the swapped estimate, Λ = 1/P_mo with roll-off, and the
    templates before and after (sizes on the Nichols chart and in the complex plane)."""
    # the swapped estimate's 'input' is the plant output: its weak-excitation warning is
    # about y, and the same frequencies are already noted for the forward estimate
    inv_set, _ = _quiet(
        inverse_frfset, ltie.u, ltie.y, ltie.dt, ltie.freqs, **ltie.estimate_options
    )
    product = inv_set.response * ltie.frfset.response
    identity_err = float(np.max(np.abs(product - ltie.frfset.coherence)))
    comp = inverse_compensator(ltie.fit, rolloff)
    after = _compensated(ltie.templates, comp.model)
    h0, w0, r0 = _sizes(ltie.templates)
    h1, w1, r1 = _sizes(after)
    h1_inv = np.abs(1 / inv_set.response).mean(axis=0)
    table = pd.DataFrame({
        "ω [rad/s]": ltie.freqs,
        "∣P0∣ [dB]": 20 * np.log10(np.abs(ltie.templates.nominal)),
        "∣P0 Λ∣ [dB]": 20 * np.log10(np.abs(after.nominal)),
        "height [dB] before = after": h0,
        "width [deg] before = after": w0,
        "radius ∣P−P0∣ before": r0,
        "radius ∣PΛ−P0Λ∣ after": r1,
        "mean ∣1/Λ̂∣ / mean ∣P̂∣ (H1)": h1_inv / np.abs(ltie.frfset.response).mean(axis=0),
    })  # fmt: skip
    return {"inverse_set": inv_set, "identity_error": identity_err, "compensator": comp,
            "after": after, "table": table,
            "nichols_size_change": float(max(np.max(np.abs(h1 - h0)), np.max(np.abs(w1 - w0)))),
            "radius_ratio": r1 / r0}  # fmt: skip


def parameter_plane(ltie: Any, comp: Any, gm_db: float, pm_deg: float) -> dict:
    """Eq. (11.1) on the dense NP nominal of an LTIE set, without and with Λ: the PI of
    largest Ki meeting GM and PM (Sect. 6.4), and the worst margins over every template
    point at the design frequencies."""
    w = ltie.dense_freqs
    out = {}
    for key, g in (("without", ltie.dense_nominal),
                   ("with", ltie.dense_nominal * freqresp(comp.model, w))):  # fmt: skip
        d = pi_design(w, g, gm_db=gm_db, pm_deg=pm_deg, grid=41)
        out[key] = {"design": d, "freqs": w, "response": g}
    return out


def vm_section(ltie: Any, comp: Any, plane: dict) -> dict:
    """Fig. 11.4: the vector margin |1 + L| of the open-loop loci, before and after Λ, with
    the parameter-plane PI of each case, worst over the template points."""
    w = ltie.freqs
    lw = freqresp(comp.model, w)
    res = {}
    for key, scale in (("without", np.ones_like(lw)), ("with", lw)):
        d = plane[key]["design"]
        if not d.ok:
            res[key] = None
            continue
        K = freqresp(d.controller, w)
        pts = ltie.frfset.response * (K * scale)[None, :]
        res[key] = {"template": vector_margin(pts, w),
                    "nominal": vector_margin(plane[key]["response"] *
                                             freqresp(d.controller, plane[key]["freqs"]),
                                             plane[key]["freqs"]),
                    "points": pts}  # fmt: skip
    return res


def _exact_allpass(w: np.ndarray, delay: float, zeros: list) -> np.ndarray:
    ap = -w * delay
    for z in zeros:
        ap = ap - 2 * np.arctan(w / z)
    return ap


def hilbert_section(ltie: Any) -> dict:
    """Fig. 11.7: the all-pass phase by the non-uniform Bode route (no fit) against the fit
    route, on the Chapter 7 nominal and on a delay and an RHP-zero plant with known phase."""
    w = ltie.dense_freqs
    # (response, exact all-pass phase or None, options of the fit route)
    cases = {
        "Chapter 7 nominal (NP)": (ltie.dense_nominal, None, {"fit": ltie.fit}),
        "delay: e^{-0.15 s}/(s+1)": (
            np.exp(-0.15j * w) / (1j * w + 1),
            _exact_allpass(w, 0.15, []),
            {"orders": (0, 1), "delay": "estimate"},
        ),
        "RHP zero: (2-s)/((s+1)(s+3))": (
            (2 - 1j * w) / ((1j * w + 1) * (1j * w + 3)),
            _exact_allpass(w, 0.0, [2.0]),
            {"orders": (1, 2), "delay": 0.0},
        ),
    }
    rows, curves = [], {}
    for name, (h, exact, opts) in cases.items():
        fit = nmp_decomposition(w, h, method="fit", **opts)
        bode = nmp_decomposition(w, h, method="bode")
        mid = (w > 3 * w[0]) & (w < w[-1] / 3)
        d = np.degrees(np.abs(bode.allpass_phase - fit.allpass_phase))[mid]
        row = {"plant": name, "fit route NMP": fit.is_nmp, "Bode route NMP": bode.is_nmp,
               "max ∣Bode − fit∣ [deg] (inner band)": float(d.max())}  # fmt: skip
        if exact is not None:
            row["fit error [deg]"] = float(np.degrees(np.abs(fit.allpass_phase - exact))[mid].max())
            row["Bode error [deg]"] = float(
                np.degrees(np.abs(bode.allpass_phase - exact))[mid].max()
            )
        rows.append(row)
        curves[name] = (fit.allpass_phase, bode.allpass_phase, exact)
    return {"freqs": w, "table": pd.DataFrame(rows), "curves": curves}


def uncertainty_section(ltie: Any, G: Any, gamma: float, level: float) -> dict:
    """Confidence discs of each local-smoothing estimate inflating the templates; the
    margins of the loop ``G·P`` with and without them: the |T| <= γ bound margin of the
    nominal (Eq. 7.1) and the vector margin over every template point."""
    from ..specs import QFTSpecs

    big = inflate_templates(ltie.templates, ltie.frfset, level, n_points=8)
    specs = QFTSpecs(gamma, freqs=ltie.freqs)
    c0 = check_loop(G, ltie.templates, compute_bounds(ltie.templates, specs))
    c1 = check_loop(G, big, compute_bounds(big, specs))
    g = freqresp(G, ltie.freqs)
    vm0 = vector_margin(_points(ltie.templates) * g, ltie.freqs)
    vm1 = vector_margin(_points(big) * g, ltie.freqs)
    h0, w0, _ = _sizes(ltie.templates)
    h1, w1, _ = _sizes(big)
    table = pd.DataFrame({"ω [rad/s]": ltie.freqs, "height [dB]": h0, "inflated height [dB]": h1,
                          "width [deg]": w0, "inflated width [deg]": w1,
                          "∣T∣<=γ margin [dB]": c0.bound_margin_db,
                          "inflated [dB]": c1.bound_margin_db,
                          "∣1+L∣ worst": vm0.distance,
                          "inflated ∣1+L∣ worst": vm1.distance})  # fmt: skip
    return {"templates": big, "checks": (c0, c1), "vm": (vm0, vm1), "table": table}


def _points(tpls: TemplateSet) -> np.ndarray:
    """points × freqs with each template's nominal in place of the NaN padding."""
    r = tpls.response
    return np.where(np.isnan(r), tpls.nominal[None, :], r)


def records_needed(ltie: Any, counts: Any, tol: float = 0.05, rng: Any = 0) -> dict:
    """Template growth with the number of records: height (dB) and width (deg) of the
    templates of the first ``n`` records (in a random order), and the smallest ``n`` after
    which neither grows by more than ``tol`` (relative) to the full set."""
    order = np.random.default_rng(rng).permutation(ltie.frfset.n_records)
    resp = ltie.frfset.response[order]
    rows = []
    for n in counts:
        t = templates_from_frfset(type(ltie.frfset)(ltie.freqs, resp[:n]))
        h, wd, _ = _sizes(t)
        rows.append({"records": int(n), "max height [dB]": float(h.max()),
                     "max width [deg]": float(wd.max()), "mean height [dB]": float(h.mean()),
                     "mean width [deg]": float(wd.mean())})  # fmt: skip
    df = pd.DataFrame(rows)
    full = df.iloc[-1]
    close = ((df["mean height [dB]"] >= (1 - tol) * full["mean height [dB]"])
             & (df["mean width [deg]"] >= (1 - tol) * full["mean width [deg]"]))  # fmt: skip
    n_needed = int(df["records"][close.values.argmax()]) if close.any() else int(full["records"])
    return {"table": df, "records_needed": n_needed, "tol": tol}


def example_tf(num, den) -> control.TransferFunction:
    """A transfer function from coefficient lists (for the summary round trip)."""
    return control.tf(list(num), list(den))
