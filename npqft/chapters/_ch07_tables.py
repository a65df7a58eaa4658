"""Chapter 7: the §7.5 specification rows, Table 7.2 and the §7.7-7.8 tables (see :mod:`.ch07`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import thesis
from ._ch07_report import tf_str


def spec_rows(tu_fit: Any, TU: Any, TL: Any, gamma: float, zeta_lower: float, e_ss: float):
    """Comparison rows of §7.5: the printed Eq. (7.11)-(7.12) and our T_U, T_L.

    Parameters
    ----------
    tu_fit : result of ``specs.upper_tracking_from_peak`` (``overshoot``, ``peak_time``,
        ``zeta``, ``wn``)
    TU, TL : control.TransferFunction
        Our tracking models.
    gamma, zeta_lower, e_ss : float
        γ used, ζ and e_ss of T_L.

    Returns
    -------
    list of dict
        Rows of ``report.compare``.
    """
    import control

    from .. import report, specs

    s75 = thesis.SECTION_7_5
    thesis_TU = thesis.tf(thesis.EQ_7_11_TU)
    os_printed, tp_printed = specs.step_peak(thesis_TU)
    info_u = control.step_info(TU, SettlingTimeThreshold=0.02)
    info_l = control.step_info(TL, SettlingTimeThreshold=0.02)
    w_b, w_h = specs.bandwidth(TU, -3.0), specs.bandwidth(TU, -12.0)
    num, den = thesis.EQ_7_11_TU.value
    c = report.compare
    return [
        c("printed Eq. 7.11: peak overshoot", s75["overshoot"].value, os_printed, "",
          "Eq. 7.11 as printed"),
        c("printed Eq. 7.11: peak time", s75["peak_time"].value, tp_printed, "s",
          "Eq. 7.11 peaks at 1.40 s; imposing 1.36 s (below) shifts ω_n by 4 %"),
        c("printed Eq. 7.11: ω_b (-3 dB)", s75["omega_b"].value,
          specs.bandwidth(thesis_TU, -3.0), "rad/s",
          "not reproduced; 3 dB below the 1.18 dB peak of |T_U| gives 3.025 rad/s"),
        c("printed Eq. 7.11: ω_h (-12 dB)", s75["omega_h"].value,
          specs.bandwidth(thesis_TU, -12.0), "rad/s", "reproduced"),
        c("our T_U: peak overshoot", s75["overshoot"].value, tu_fit.overshoot, "",
          "imposed (parameter overshoot)"),
        c("our T_U: peak time", s75["peak_time"].value, tu_fit.peak_time, "s",
          "imposed (parameter peak_time)"),
        c("our T_U: settling time (2 %)", s75["settling_time"].value, info_u["SettlingTime"],
          "s", "result of the Eq. 7.11 shape (not imposed)"),
        c("M_L = 20 log10(γ)", None, 20 * np.log10(gamma), "dB",
          "not printed in Ch. 7; γ = M_P = 1 + overshoot by default (§5.8.3)"),
        c("T_U ζ of the second-order part", s75["zeta_upper"].value, tu_fit.zeta, "",
          "Eq. 7.11 factored"),
        c("T_U ω_n of the second-order part", s75["wn_upper"].value, tu_fit.wn, "rad/s",
          "Eq. 7.11 factored"),
        c("T_U DC coefficient 8.399/2.128", num[-1] / den[0],
          float(np.real(TU.num[0][0][-1] / TU.den[0][0][0])), "", "Eq. 7.11"),
        c("T_L ω_n = 2ζ/e_ss", s75["wn_lower"].value, 2 * zeta_lower / e_ss, "rad/s", "§7.5"),
        c("T_L rise time", s75["rise_time_lower"].value, info_l["RiseTime"], "s",
          "not reproduced: 10–90 % rise of Eq. 7.12 is 2.23 s, 0–95 % is 3.12 s"),
        c("T_L overshoot", s75["overshoot_lower"].value, info_l["Overshoot"] / 100, "",
          "ζ = 0.9 < 1 overshoots by exp(-ζπ/√(1-ζ²)) = 0.15 %"),
        c("our T_U: ω_b (-3 dB)", s75["omega_b"].value, w_b, "rad/s",
          "T_U rebuilt from overshoot and peak_time"),
        c("our T_U: ω_h (-12 dB)", s75["omega_h"].value, w_h, "rad/s",
          "T_U rebuilt from overshoot and peak_time"),
    ]  # fmt: skip


def table72(W: Any, TU: Any, TL: Any, TD: Any):
    """Table 7.2 beside the printed models (Eq. 7.11-7.13) and ours.

    Returns
    -------
    table : pandas.DataFrame
        One row per design frequency.
    message : str
        The largest differences from the printed models.
    """
    import pandas as pd

    from .. import specs

    W = np.asarray(W, float)
    printed_TU, printed_TL = thesis.tf(thesis.EQ_7_11_TU), thesis.tf(thesis.EQ_7_12_TL)
    t72 = thesis.TABLE_7_2.value
    tab = pd.DataFrame(
        {
            "ω_i [rad/s]": W,
            "δT_R printed Eq. 7.11-7.12 [dB]": specs.tracking_spread_db(printed_TU, printed_TL, W),
            "L_D printed Eq. 7.13 [dB]": specs.disturbance_loop_db(thesis.tf(thesis.EQ_7_13_TD), W),
            "δT_R ours [dB]": specs.tracking_spread_db(TU, TL, W),
            "L_D ours [dB]": specs.disturbance_loop_db(TD, W),
        }
    )
    tab["δT_R thesis [dB]"] = [t72.get(float(w), (np.nan, np.nan))[0] for w in W]
    tab["L_D thesis [dB]"] = [t72.get(float(w), (np.nan, np.nan))[1] for w in W]
    tab["δT_R diff printed [dB]"] = tab["δT_R printed Eq. 7.11-7.12 [dB]"] - tab["δT_R thesis [dB]"]
    tab["L_D diff printed [dB]"] = tab["L_D printed Eq. 7.13 [dB]"] - tab["L_D thesis [dB]"]
    tab["δT_R diff ours [dB]"] = tab["δT_R ours [dB]"] - tab["δT_R thesis [dB]"]
    message = (
        "Table 7.2 (thesis) beside the printed models and ours; L_D is read as "
        "20 log10(1/|T_D| - 1). Largest difference from the printed models: δT_R "
        f"{tab['δT_R diff printed [dB]'].abs().max():.4f} dB, L_D "
        f"{tab['L_D diff printed [dB]'].abs().max():.4f} dB (rounding of the printed "
        "coefficients)."
    )
    return tab, message


def tuning_report(tuning, F_time, pf_check, *, structure, design, n_records, n_corners,
                  n_samples, seconds) -> str:  # fmt: skip
    """What the time-domain prefilter tuning did, in four lines (§7.8 extension)."""
    from ..prefilter import TIME_PREFILTER_STRUCTURES

    names = TIME_PREFILTER_STRUCTURES[structure]
    params = {k: round(float(v), 4) for k, v in zip(names, tuning.params, strict=True)}
    m = min(pf_check.upper_margin_db.min(), pf_check.lower_margin_db.min())
    return "\n".join(
        [
            f"tuning set: {n_records} records ({n_corners} corner driver inputs + 2 steps) of "
            f"{n_samples} samples; {tuning.evaluations} nonlinear closed-loop evaluations in "
            f"{seconds:.1f} s",
            "worst excursion on the tuning set: frequency-domain F "
            f"{max(tuning.initial_objective, 0):.3f} rad/s, time-tuned F "
            f"{tuning.tuning_excursion:.3f} rad/s",
            f"time-tuned F(s) = {tf_str(F_time)} | parameters {params}",
            "time-tuned F against the §7.8 frequency-domain band: smallest T margin "
            f"{m:.2f} dB ({'inside' if m >= 0 else 'outside'} the band); our design uses the "
            f"{design}-domain F",
        ]
    )


def margins_table(W, shaped, thesis_shape_check, design_check, ours_margin, thesis_margin):
    """The loop-shaping margins of our G and the thesis G per design frequency (§7.7)."""
    import pandas as pd

    d = design_check.is_design
    m = design_check.margins_db
    return pd.DataFrame(
        {
            "ω [rad/s]": np.asarray(W, float),
            "bounds margin (ours) [dB]": shaped.check.bound_margin_db,
            "binding bound": shaped.check.binding,
            "bounds margin (thesis G) [dB]": thesis_shape_check.bound_margin_db,
            "exact stability (ours) [dB]": m["stability"][d],
            "exact tracking (ours) [dB]": m["tracking"][d],
            "exact disturbance (ours) [dB]": m["output_disturbance"][d],
            "design margin, every point (ours) [dB]": ours_margin,
            "design margin, every point (thesis G) [dB]": thesis_margin,
        }
    )
