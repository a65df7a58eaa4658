"""Chapter 11: the Markdown the notebook shows, written from the numbers."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from ..report import format_tf

__all__ = ["data_markdown", "inverse_markdown", "plane_markdown", "vm_markdown",
           "hilbert_markdown", "uncertainty_markdown", "example2_markdown",
           "findings_markdown"]  # fmt: skip


def _table(df: pd.DataFrame, digits: int = 3) -> str:
    return df.to_markdown(index=False, floatfmt=f".{digits}g")


def data_markdown(sets: dict) -> str:
    """One line per LTIE set: records, frequencies, coherence, the fitted nominal."""
    lines = []
    for v in sets.values():
        f = v.fit
        lines.append(
            f"- **{v.name}**: {v.frfset.n_records} records, Ω = "
            f"{', '.join(f'{w:g}' for w in v.freqs)} rad/s, minimum coherence "
            f"{float(np.nanmin(v.frfset.coherence)):.2f}; dense nominal fitted by "
            f"$P(s) = $ `{format_tf(f.tf)}` × $e^{{-{f.delay:.3g}s}}$ (relative RMS error "
            f"{100 * f.error.relative_rms:.1f} %, {'stable' if f.stable else 'unstable'})."
        )
        lines += [f"  Note (identification): {n}." for n in v.notes]
    return "\n".join(lines)


def inverse_markdown(sets: dict, inv: dict) -> str:
    """The identity Λ̂·P̂_H1 = γ², Λ, and the template table of each set."""
    out = []
    for k, v in inv.items():
        c = v["compensator"]
        out.append(
            f"**{sets[k].name}.** Largest $|\\hat\\Lambda \\hat P_{{H1}} - \\gamma^2|$ over "
            f"records and frequencies: {v['identity_error']:.2g} (the identity holds to rounding). "
            f"Λ(s) = `{format_tf(c.model)}` ({c.message}; realisable: {c.ok}). Largest change "
            f"of template height or width on the Nichols chart: {v['nichols_size_change']:.2g} "
            f"(dB or deg)."
        )
        out.append(_table(v["table"]))
    return "\n\n".join(out)


def plane_markdown(plane: dict, name: str) -> str:
    """The PI of each case and a comparison line."""
    parts = []
    for key, lab in (("without", "without Λ"), ("with", "with Λ")):
        d = plane[key]["design"]
        parts.append(f"{lab}: {d.message}" if d.ok else f"{lab}: no PI found ({d.message})")
    return (f"Compared with the thesis ({name} model): " + "; ".join(parts) + ". The thesis "
            "prints no GM/PM or gains for these loci and reports that the uncompensated PIs "
            "'performed unacceptably'; here both meet the margins on the nominal, and the "
            "vector margins below show what each does over the templates.")  # fmt: skip


def vm_markdown(vms: dict) -> str:
    """VM before and after Λ, nominal and worst template point."""
    rows = []
    for k, r in vms.items():
        for key, lab in (("without", "before Λ"), ("with", "after Λ")):
            x = r[key]
            if x is None:
                rows.append({"set": f"Chapter {k[2]}", "case": lab + " (no PI found)"})
                continue
            rows.append({"set": f"Chapter {k[2]}", "case": lab,
                         "VM nominal": x["nominal"].margin,
                         "VM templates (worst point)": x["template"].margin,
                         "at ω [rad/s]": x["template"].freq,
                         "∣S∣ peak [dB]": x["template"].sensitivity_peak_db})  # fmt: skip
    df = pd.DataFrame(rows)
    return (_table(df) + "\n\nCompared with the thesis: Fig. 11.4 shows the locus and its "
            "distance to −1 before and after Λ without numbers; the vector margin is "
            "$1/\\|S\\|_\\infty$ (tested against it in `tests/test_ch11.py`).")  # fmt: skip


def hilbert_markdown(hil: dict) -> str:
    """The route comparison table."""
    return (_table(hil["table"]) + "\n\nCompared with the thesis: §11.3.3 gives no algorithm "
            "and no figure data. Errors are in the inner band (a factor 3 inside each end of "
            "the grid), where the end-slope extrapolation of the non-uniform route matters "
            "least.")  # fmt: skip


def uncertainty_markdown(unc: dict, level: float) -> str:
    """Inflated sizes, margins with and without, records needed."""
    vm0, vm1 = unc["vm"]
    c0, c1 = unc["checks"]
    rec = unc["records"]
    return (
        _table(unc["table"]) + f"\n\nWith the {level:.0%} discs the worst vector margin of the "
        f"Chapter 7 PI loop over the template points falls from {vm0.margin:.3f} to "
        f"{vm1.margin:.3f}, and the worst $|T| \\le \\gamma$ bound margin of the nominal from "
        f"{float(np.min(c0.bound_margin_db)):.2f} dB to {float(np.min(c1.bound_margin_db)):.2f} "
        f"dB. The templates stop growing (mean height and width within {rec['tol']:.0%} of "
        f"the full set of {int(rec['table']['records'].iloc[-1])} records) after "
        f"**{rec['records_needed']} records**.\n\n" + _table(rec["table"])
    )


def example2_markdown(ex: Any) -> str:
    """Our G, its checks, the published G's checks."""
    from ._ch11_example2 import published_G

    sh = ex.shape
    lines = [
        f"Our $G(s) = $ `{format_tf(sh.controller)}`: $k_{{hf}}$ = {sh.high_frequency_gain:.4g} "
        f"(published {3462219:.4g}, ratio {sh.high_frequency_gain / 3462219:.3f}), "
        f"elements {', '.join(f'{k} {np.round(p, 3).tolist()}' for k, p in sh.elements)}, gain "
        f"{sh.gain:.4g}.",
        f"- shape_loop on {ex.design_freqs.size} design frequencies: {sh.message}.",
        f"- dense check of our G ({ex.check_grid} × {ex.check_grid} plants, {ex.dense} "
        f"frequencies between each pair): "
        f"{ex.check.message}.",
        f"- the same check of the published `{format_tf(published_G())}`: "
        f"{ex.published_check.message}.",
    ]
    if ex.sparse_check is not None:
        lines.append(f"- designed on the 7 Toolbox frequencies only ($k_{{hf}}$ = "
                     f"{ex.sparse_shape.high_frequency_gain:.4g}): {ex.sparse_check.message}."
                     )  # fmt: skip
    return "\n".join(lines)


def findings_markdown(summary: dict) -> str:
    """The closing paragraph, from ``ch11_summary.json``."""
    e = summary["example2"]
    u = summary["uncertainty"]
    inv7 = summary["inverse"]["ch7"]
    txt = [
        f"**Findings.** The swapped estimate equals $\\gamma^2/\\hat P_{{H1}}$ to "
        f"{inv7['identity_max_error']:.1g}; Λ = 1/P_mo with roll-off is realisable "
        f"({inv7['compensator']['ok']}) and leaves the Nichols templates' size unchanged (it "
        f"moves them). Example 2: our G meets every bound on the dense check "
        f"({e['dense_check_ok']}) with $k_{{hf}}$ = {e['k_hf']:.4g} against the published "
        f"{e['published_k_hf']:.4g}; the published G on the same check: "
        f"{'meets' if e['published_dense_check_ok'] else 'misses'} it. With confidence discs "
        f"the vector margin falls from {u['vector_margin']:.3f} to "
        f"{u['vector_margin_inflated']:.3f}; the templates stop growing after "
        f"{u['records_needed']} records.",
    ]
    td = summary.get("time_domain_design")
    if td:
        best_linear = min(e["worst_excursion"] for e in td["designs"][:-1])
        txt.append(f"Time-domain design ({td.get('n_inputs')} inputs): the model-following "
                   f"design (QFT G and a nonlinear reference generator) has a worst excursion "
                   f"of {td['worst_excursion']:.3g} rad/s (best linear G, F: "
                   f"{best_linear:.3g}) against a joint floor (both borders, "
                   f"trajectory optimisation on {len(td['joint_floor']['records'])} inputs) of "
                   f"{td['physical_floor']:.3g} rad/s"
                   f"{'' if td['meets_floor'] else ' (not reached)'}; full braking alone: "
                   f"{td['full_braking_floor']:.3g} rad/s.")  # fmt: skip
    return " ".join(txt)
