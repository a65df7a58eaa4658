"""Chapter 9 report helpers: the summary JSON, comparison rows and the findings text.

Re-exported from :mod:`npqft.chapters.ch09` (the notebook calls them there).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "FIGURES",
    "SWING_RPM",
    "late_swing",
    "spec_rows",
    "summary",
    "tf_line",
    "final_rows",
    "findings",
]

_SI = "stand-in"
#: The thesis' figures of Chapter 9 and what the page does with each
#: (rows of :func:`npqft.report.figure_table`).
FIGURES = [
    ("9.1", "Input data set (ABV duty PRBS, 24 records)", _SI, "§9.3"),
    ("9.2", "Wheel speed responses as an output data set", _SI, "§9.3"),
    ("9.3", "Time domain specifications", "reproduced", "§9.4, from Eq. 9.1-9.3"),
    (
        "9.4",
        "Tracking and disturbance rejection boundary widths",
        "reproduced",
        "§9.4, from Eq. 9.1-9.3",
    ),
    ("9.5", "Tracking boundaries down to -12 dB", "reproduced", "§9.4, from Eq. 9.1-9.2"),
    ("9.6", "Nyquist plot of the driveline uncertainty templates [RPM]", _SI, "§9.5"),
    ("9.7", "Driveline uncertainty templates in Nichols chart", _SI, "§9.5"),
    ("9.8", "Fitted nominal plant in Nyquist plot", _SI, "§9.6"),
    ("9.9", "NMP NP fitting error", _SI, "§9.6"),
    ("9.10", "All-pass phase shift locus", _SI, "§9.6"),
    ("9.11", "Open loop shaping of the MP NP L_mo in the Nichols chart", _SI, "§9.7-9.8"),
    ("9.12", "Prefilter F design in the Nichols chart", _SI, "§9.7-9.8"),
    ("9.13", "Prefilter F design frequency domain boundaries", _SI, "§9.7-9.8"),
    ("9.14", "Controller tracking performance testing", _SI, "§9.9, on the stand-in rig"),
    ("9.15", "Controlled system step response", _SI, "§9.9, on the stand-in rig"),
    (
        "9.16",
        "Disturbance rejection response in the controlled system",
        _SI,
        "§9.9, on the stand-in rig",
    ),
]


def spec_rows(TU, TL, TD) -> list:
    """Printed §9.4 numbers beside what Eq. (9.1)-(9.3) give, with the reason they differ."""
    import control

    from ..report import compare
    from .ch09 import SECTION_9_4

    iu = control.step_info(TU, SettlingTimeThreshold=0.02)
    il2 = control.step_info(TL, SettlingTimeThreshold=0.02)
    il5 = control.step_info(TL, SettlingTimeThreshold=0.05)
    t = np.linspace(0, 30, 30001)
    _, yd = control.step_response(TD, t)
    t2 = float(t[np.nonzero(np.abs(yd) > 0.02)[0][-1]])
    s = SECTION_9_4
    return [
        compare(
            "overshoot of T_U step (Eq. 9.1)",
            s["overshoot"].value,
            iu["Overshoot"],
            "%",
            "Eq. 9.1 gives 15.6 %: the printed 16 % is the rounded design value",
        ),
        compare(
            "settling time of T_L, 2 % (Eq. 9.2)",
            s["settling_time"].value,
            il2["SettlingTime"],
            "s",
            f"20 s fits T_L on the 5 % criterion ({il5['SettlingTime']:.2f} s) or T_U on 2 % "
            f"({iu['SettlingTime']:.2f} s)",
        ),
        compare(
            "disturbance decay to 2 % (Eq. 9.3)",
            s["disturbance_time"].value,
            t2,
            "s",
            "T_D = s(s+0.55)/(s+0.55)^2 decays as e^(-0.55 t); the printed 14 s does not "
            "follow from Eq. 9.3 (at 14 s the response is 4.5e-4)",
        ),
    ]


def _tf_dict(sys) -> dict:
    return {
        "num": np.ravel(sys.num[0][0]).tolist(),
        "den": np.ravel(sys.den[0][0]).tolist(),
    }


#: Peak-to-peak wheel speed (RPM) at the end of the steps above which the page calls the
#: loop oscillating (the encoder counts 0.3 RPM; its noise adds a few tenths).
SWING_RPM = 2.0


def late_swing(test) -> float:
    """Largest peak-to-peak wheel speed (RPM) over the last fifth of the step tests, about
    its linear trend.

    A loop that meets every bound at the template frequencies can still limit-cycle on
    the nonlinear rig (duty saturation, backlash); this is what the steps show of it.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> t = np.linspace(0, 10, 1001)
    >>> steps = SimpleNamespace(wheel_rpm=np.array([150 + 3 * np.sin(12 * t)]))
    >>> bool(5.5 < late_swing(SimpleNamespace(steps=steps)) < 6.5)  # ±3 RPM
    True
    >>> ramp = SimpleNamespace(steps=SimpleNamespace(wheel_rpm=150 + t))  # still converging
    >>> round(late_swing(ramp), 6)
    0.0
    """
    from scipy import signal

    y = np.atleast_2d(np.asarray(test.steps.wheel_rpm, float))
    tail = y[:, -max(y.shape[-1] // 5, 2) :]
    # the linear trend of a response still converging is not a swing
    return float(np.max(np.ptp(signal.detrend(tail, axis=-1), axis=-1)))


def summary(
    *,
    n_records,
    W,
    W_design,
    design_check,
    thesis_check,
    tests,
    G,
    F,
    thesis_G,
    thesis_F,
    shaped_ok,
) -> dict:
    """The ``ch09_summary.json`` content (JSON-ready; the wall-clock times and the thesis
    comparisons are passed to :func:`npqft.report.write_summary` separately)."""
    from .ch09 import SECTION_9_7

    ours, th = tests["ours"], tests["thesis"]
    return {
        "records": int(n_records),
        "design_freqs": list(map(float, W)),
        "our_design_freqs": list(map(float, W_design)),
        "bound_margin_db": {
            "ours": float(np.min(design_check.worst_margin_db)),
            "thesis_G_F": float(np.min(thesis_check.worst_margin_db)),
            "ours_ok": bool(design_check.ok),
            # what a plant inside the estimates' confidence discs may miss ('' if nothing)
            "ours_undecided": design_check.undecided,
            "loop_shaping_ok": bool(shaped_ok),
        },
        "envelope_violation": {
            "tracking": {
                "ours": float(ours.tracking_violation.max()),
                "thesis_G_F": float(th.tracking_violation.max()),
                "unit": "RPM outside the Eq. 9.1-9.2 envelope",
            },
            "disturbance": {
                "ours": ours.disturbance_violation,
                "thesis_G_F": th.disturbance_violation,
                "unit": "RPM outside +-band later than 14 s",
            },
        },
        "late_swing_rpm": {
            "ours": late_swing(ours),
            "thesis_G_F": late_swing(th),
            "unit": "RPM peak to peak about the trend, last fifth of the step tests",
        },
        "G": _tf_dict(G),
        "F": _tf_dict(F),
        "thesis_G_F": {"G": _tf_dict(thesis_G), "F": _tf_dict(thesis_F)},
        "disturbance_recovery_s": {
            "ours": ours.recovery_s,
            "thesis_G_F": th.recovery_s,
            "thesis": SECTION_9_7["recovery_time"].value,
        },
    }


def tf_line(sys, digits: int = 4) -> str:
    """A transfer function on one line, ``(b0 s^2 + ...)/(a0 s^2 + ...)``.

    Examples
    --------
    >>> import control
    >>> tf_line(control.tf([1, 2], [1, 0.5, 0]))
    '(s + 2)/(s^2 + 0.5 s)'
    """

    def poly(c):
        c = np.ravel(c)
        n = c.size - 1
        terms = []
        for i, a in enumerate(c):
            if a == 0:
                continue
            p = n - i
            mag = f"{abs(a):.{digits}g}"
            s = "" if p == 0 else ("s" if p == 1 else f"s^{p}")
            body = s if (mag == "1" and s) else (f"{mag} {s}".strip())
            terms.append(("- " if a < 0 else "+ ") + body)
        out = " ".join(terms) or "0"
        return out[2:] if out.startswith("+ ") else "-" + out[2:]

    return f"({poly(sys.num[0][0])})/({poly(sys.den[0][0])})"


def final_rows(n_records: int, tests: dict) -> list:
    """Comparison rows of the records and the §9.9 disturbance test."""
    from ..report import compare
    from .ch09 import SECTION_9_7

    s7 = SECTION_9_7
    return [
        compare(
            "PRBS records (Sect. 9.3)",
            s7["records"].value,
            n_records,
            "",
            "stand-in records from npqft.plants.rig",
        ),
        compare(
            "back within ±5 RPM after the 450 N m load, ours (Sect. 9.9)",
            s7["recovery_time"].value,
            tests["ours"].recovery_s["load"],
            "s",
            "stand-in rig, our G and F",
        ),
        compare(
            "back within ±5 RPM after the 450 N m load, thesis G, F",
            s7["recovery_time"].value,
            tests["thesis"].recovery_s["load"],
            "s",
            "thesis' G (Eq. 9.6) and F (Eq. 9.12) on the stand-in rig",
        ),
    ]


def findings(summary: dict) -> str:
    """The "findings" paragraph, written from the summary numbers."""
    bm, ev, rec = (
        summary["bound_margin_db"],
        summary["envelope_violation"],
        summary["disturbance_recovery_s"],
    )
    tr, di = ev["tracking"], ev["disturbance"]

    def inside(v):
        return "inside the envelopes" if v <= 0.5 else f"up to {v:.2f} RPM outside the envelopes"

    if di["ours"] is None or di["thesis_G_F"] is None:
        late = "The test is too short to check the printed 14 s (fast run)."
    else:
        late = (
            f"Later than 14 s the speed is {di['ours']:.2f} RPM (ours) and "
            f"{di['thesis_G_F']:.2f} RPM (thesis) outside the band."
        )
    ours_ok = "meet" if bm["ours_ok"] else "do NOT meet"
    sw = summary["late_swing_rpm"]
    if sw["ours"] > SWING_RPM:
        swing = (
            f"- **But our loop oscillates on the rig.** At the end of the steps the wheel "
            f"speed still swings by {sw['ours']:.1f} RPM peak to peak (the thesis' G, F: "
            f"{sw['thesis_G_F']:.1f} RPM): a limit cycle of the nonlinear rig that the check "
            "at the template frequencies does not see (Fig. 9.14-9.16)."
        )
    else:
        swing = (
            f"- **Settling.** At the end of the steps the wheel speed varies by "
            f"{sw['ours']:.2f} RPM peak to peak about its trend with ours and "
            f"{sw['thesis_G_F']:.2f} RPM with the thesis' G, F: no limit cycle."
        )
    return "\n".join(
        [
            f"- **Design.** On the {summary['records']} stand-in records our G and F "
            f"{ours_ok} every specification on every template point (worst margin "
            f"{bm['ours']:.2f} dB, at the thesis' Ω plus {summary['our_design_freqs'][0]:g} and "
            f"{summary['our_design_freqs'][1]:g} rad/s); the thesis' G (Eq. 9.6) and F "
            f"(Eq. 9.12) on the same templates have worst margin {bm['thesis_G_F']:.2f} dB"
            + (
                f"; but {bm['ours_undecided']}: the estimates alone cannot promise it."
                if bm.get("ours_undecided")
                else "."
            ),
            f"- **Tracking on the rig.** The steps stay {inside(tr['ours'])} with our G, F and "
            f"{inside(tr['thesis_G_F'])} with the thesis' G, F (0.5 RPM allows for the "
            "discrete envelope and the encoder counts).",
            swing,
            f"- **Roller disturbance.** Back within ±5 RPM {rec['ours']['load']:.1f} s after "
            f"the load is applied and {rec['ours']['unload']:.1f} s after it is removed (ours), "
            f"{rec['thesis_G_F']['load']:.1f} s and {rec['thesis_G_F']['unload']:.1f} s (thesis' "
            f"G, F); the thesis reports about {rec['thesis']:g} s. {late}",
            "- **Not reproduced, and why.** The printed 16 % overshoot is Eq. 9.1's 15.6 % "
            "rounded; the 14 s disturbance time does not follow from Eq. 9.3 (its response "
            "e^(-0.55 t) is below 2 % after 7.1 s); the fit error < 9e-10 % cannot be of "
            "measured data. The data are simulated stand-ins, so the rig numbers test the "
            "method, not the thesis' car.",
        ]
    )
