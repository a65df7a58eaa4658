"""Chapter 10 on the page: the summary JSON, transfer functions as text, the figure table.

Private: the public names are re-exported by :mod:`npqft.chapters.ch10`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["FIGURES", "tf_str", "summary"]

#: The thesis' figures of Chapter 10 and what the page does with each
#: (rows of :func:`npqft.report.figure_table`).
FIGURES = [
    ("10.1", "Bosch DV-E5 electronic throttle valve", "not reproducible", "a photograph"),
    ("10.2", "QFT structure", "redrawn", "§10.3, block diagram"),
    ("10.3", "Typical elements of the input data set", "stand-in", "§10.3.1"),
    ("10.4", "Typical elements of the output data set", "stand-in", "§10.3.1"),
    ("10.5", "Plant templates in the Nichols chart", "stand-in", "§10.3.2"),
    (
        "10.6",
        "System time domain tracking performance specifications",
        "reproduced",
        "§10.3.3, from Eq. 10.4-10.6",
    ),
    ("10.7", "Nichols chart with QFT bounds", "stand-in", "§10.3.4"),
    ("10.8", "Response to a fully open demand", "stand-in", "§10.4"),
    ("10.9", "Response to a fully closed demand", "stand-in", "§10.4"),
    ("10.10", "Response to a random demand", "stand-in", "§10.4"),
    ("10.11", "Response to a 0.5 rad/s sinusoidal demand", "stand-in", "§10.4"),
    (
        "10.12",
        "Response to external disturbance",
        "stand-in",
        "§10.4 (a torque pulse for the manual push)",
    ),
    ("10.13", "Overshoot, rise time & settling time compromise", "stand-in", "γ trade-off"),
]


def tf_str(sys: Any) -> str:
    """One-line ``(num) / (den)`` in s, or in z for a discrete system.

    Examples
    --------
    >>> import control
    >>> tf_str(control.tf([1.0], [1.0, -0.5], 0.001))
    '(1) / (z - 0.5)'
    """
    from ..report import format_tf

    text = format_tf(sys)
    return text.replace("s", "z") if sys.isdtime(strict=True) else text


def _tf_json(sys: Any) -> dict:
    from ..report import tf_to_json

    out = tf_to_json(sys)
    out["dt"] = sys.dt
    return out


def summary(**kw: Any) -> dict:
    """``ch10_summary.json``: records, bound_margin_db, G_z, F_z, thesis_G_z_F_z, step
    metrics for ours and the thesis', the γ sweep table (no timings: write them with
    ``npqft.report.write_summary(..., timings=)``)."""
    ours, thesis_c = kw["ours"], kw["thesis"]
    return {
        "chapter": 10,
        "data": "simulated stand-in (npqft.plants.throttle)" if kw["stand_in"] else "data_file",
        "records": {"count": kw["n_records"], "names": kw["names"]},
        "freqs": list(map(float, kw["freqs"])),
        "gamma": ours.gamma,
        "shaping_ok": bool(ours.shape.ok),
        "shaping_message": ours.shape.message,
        "bound_margin_db": [float(m) for m in ours.margin_db],
        "bound_margin_db_full": [float(m) for m in kw["full_margin_db"]],
        "G_s": _tf_json(ours.G_s),
        "G_z": _tf_json(ours.G_z),
        "G_z_fit_max_rel_error": float(np.max(ours.fit_err)),
        "F_s": _tf_json(ours.prefilter.prefilter),
        "F_z": _tf_json(ours.F_z),
        "prefilter_ok": bool(ours.prefilter.ok),
        "thesis_G_z_F_z": {k: _tf_json(v) for k, v in thesis_c.items()},
        "step_metrics": kw["metrics"],
        "gamma_sweep": kw["sweep"].to_dict(orient="records"),
    }
