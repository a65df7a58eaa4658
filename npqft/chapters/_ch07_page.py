"""Chapter 7: the page's text: the headline from the summary, the figure table, Fig. 7.1.

:func:`headline` writes the "what this chapter shows, and what it found" paragraph from the
numbers of ``ch07_summary.json`` (never typed in by hand), so a re-run with other parameters
says what that run found. :data:`FIGURES` lists the thesis' figures of Chapter 7 and what the
page does with each (:func:`npqft.report.figure_table`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = [
    "FIGURES",
    "headline",
    "fig7_1",
    "tf_markdown",
    "short_table",
    "warnings_as_markdown",
    "glue_markdown",
]

_STAND_IN = "stand-in"
#: The thesis' figures of Chapter 7 and what the page does with each.
FIGURES = [
    ("7.1", "QFT structure", "redrawn", "§7.2, with npqft.plot.block_diagram"),
    ("7.2", "I/O data sets for typical inputs with acceptable outputs", _STAND_IN,
     "§7.3: our model's responses to the 525 driver inputs"),
    ("7.3", "Nichols chart of the NP plant templates [rad/s/Nm]", _STAND_IN, "§7.4"),
    ("7.4", "System time domain tracking performance specifications", "reproduced",
     "§7.5, Eq. 7.11-7.13"),
    ("7.5", "System frequency domain tracking performance specifications", "reproduced",
     "§7.5"),
    ("7.6", "Nyquist plot of the nominal plant", _STAND_IN, "§7.4"),
    ("7.7", "Bode plot of the phase shift determination", _STAND_IN,
     "§7.6, with the causes of its large all-pass phase"),
    ("7.8", "Nyquist plot of fitting a transfer function to the NMP locus", _STAND_IN,
     "§7.6, with Eq. 7.19 beside it"),
    ("7.9", "Equivalent plant fitting error", _STAND_IN, "§7.6, with its cause"),
    ("7.10", "Using discrete Hilbert transform to determine a MP equivalent plant",
     "redrawn", "§7.6, as the flow of calls (a flow chart in the thesis)"),
    ("7.11", "Shaping the loop transmission function in Nichols chart", _STAND_IN, "§7.7"),
    ("7.12–7.19", "Shaping the template of ω = 0.5, 1, 2, 3, 4, 5, 6, 6.6 rad/s", _STAND_IN,
     "§7.7, zoomed insets where the template is small"),
    ("7.20", "Prefilter design requirements", _STAND_IN, "§7.8"),
    ("7.21", "Controlled system response to input demand", _STAND_IN,
     "§7.9: zoomed step up and step down, each run's envelope"),
    ("7.22", "Controlled system response to output disturbance", _STAND_IN, "§7.9"),
]  # fmt: skip


def fig7_1():
    """Fig. 7.1: the two-degree-of-freedom QFT structure (prefilter F, controller G, plant P
    with the delay inside, output disturbance d), drawn with :func:`npqft.plot.block_diagram`.

    Returns
    -------
    fig, ax
    """
    from ..plot import Arrow, Block, Point, Sum, block_diagram

    nodes = {
        "r": Point((0, 0), label="$r$", label_side="left"),
        "F": Block("$F(s)$", (1.2, 0)),
        "e": Sum((2.4, 0)),
        "G": Block("$G(s)$", (3.6, 0)),
        "P": Block("nonlinear\ndriveline $P$\n(0.15 s delay)", (5.7, 0), width=1.7, height=1.0),
        "s": Sum((7.3, 0)),
        "d": Point((7.3, 1.1), label="$d$", label_side="above"),
        "b": Point((8.1, 0), dot=True),
        "y": Point((9.0, 0), label="$\\omega_w$", label_side="right"),
    }
    links = [
        ("r", "F", ""),
        Arrow("F", "e", sign="+"),
        ("e", "G", "$e$"),
        ("G", "P", "$u$"),
        Arrow("P", "s", sign="+"),
        Arrow("d", "s", sign="+"),
        Arrow("s", "b", head=False),
        ("b", "y", ""),
        Arrow("b", "e", via=[(8.1, -1.2), (2.4, -1.2)], sign="-"),
    ]
    return block_diagram(nodes, links)


def tf_markdown(name: str, sys: Any) -> str:
    """``name(s) = (num) / (den)`` in Markdown code style (no python-control repr).

    Examples
    --------
    >>> import control
    >>> tf_markdown("F", control.tf([1.0], [0.2, 1.0]))
    '$F(s)$ = `(1) / (0.2 s + 1)`'
    """
    from ..report import format_tf

    return f"${name}(s)$ = `{format_tf(sys)}`"


def glue_markdown(name: str, text: str) -> bool:
    """Store Markdown ``text`` under ``name`` for the book's ``{glue:md}`` directive.

    The page's first paragraph quotes the run's headline, which only exists at the end of
    the run: myst-nb's ``glue`` stores it in the cell output (not displayed) and the book
    renders it where the first cell says ``{glue:md} name``. Without myst-nb (a plain
    install, no book) nothing is stored and False is returned; the text is shown where it
    is computed anyway.
    """
    try:
        from myst_nb import glue
    except ImportError:
        return False
    from IPython.display import Markdown

    glue(name, Markdown(text), display=False)
    return True


def warnings_as_markdown(func: Any, *args: Any, **kwargs: Any) -> Any:
    """``func(*args, **kwargs)``, showing any warning it issues as a Markdown paragraph.

    A notebook cell must not write to stderr; a warning the reader should see (an
    :class:`npqft.ident.ExcitationWarning`) is shown on purpose, wrapped to the page.
    """
    import warnings

    from IPython.display import Markdown, display

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = func(*args, **kwargs)
    for w in caught:
        display(Markdown(f"**Warning** ({w.category.__name__}): {w.message}"))
    return out


def short_table(df: Any, n: int = 12) -> Any:
    """The first ``n`` rows of a long table for the page (the full table is in the JSON)."""
    return df if len(df) <= n else df.head(n)


def _detail(summary: Mapping[str, Any], key: str) -> Mapping[str, Any] | None:
    return summary.get("envelope_violation_detail", {}).get(key)


def _diag(summary: Mapping[str, Any], design: str, kind: str, window: str, case: str) -> float:
    """One excursion of the diagnosis (``kind`` "driver" or "step"), NaN if absent."""
    for r in summary.get("tracking_diagnostics", []):
        is_step = str(r.get("record", "")).startswith("step to")
        if (
            r.get("design") == design
            and r.get("window") == window
            and r.get("case") == case
            and is_step == (kind == "step")
        ):
            v = r.get("excursion [rad/s]")
            return float("nan") if v is None else float(v)
    return float("nan")


def _runs_line(summary: Mapping[str, Any], key: str, title: str) -> str | None:
    drv, stp = _detail(summary, f"{key}_driver"), _detail(summary, f"{key}_step")
    if drv is None or stp is None:
        return None
    return (
        f"{title}: {drv['n_violating']}/{drv['n_records']} driver runs and "
        f"{stp['n_violating']}/{stp['n_records']} steps outside, worst "
        f"{max(drv['worst_excursion'], stp['worst_excursion']):.2f} rad/s"
    )


def _all_outside(summary: Mapping[str, Any]) -> bool:
    det = summary.get("envelope_violation_detail", {})
    return bool(det) and all(d["n_violating"] == d["n_records"] for d in det.values())


def _every(summary: Mapping[str, Any]) -> str:
    det = summary.get("envelope_violation_detail", {})
    drv = {d["n_records"] for k, d in det.items() if k.endswith("_driver")}
    stp = {d["n_records"] for k, d in det.items() if k.endswith("_step")}
    if _all_outside(summary) and len(drv) == 1 and len(stp) == 1:
        return (
            f"**all {drv.pop()} driver runs and all {stp.pop()} plain steps leave the tracking "
            "envelope, for every design**"
        )
    return "**runs leave the tracking envelope** (counts per design below)"


def _linear_and_f1(summary: Mapping[str, Any]) -> list[str]:
    out = []
    lin = [
        _diag(summary, "ours", k, w, "none of the three")
        for k in ("driver", "step")
        for w in ("step up", "step down")
    ]
    if np.any(np.isfinite(lin)):
        out.append(
            "**The linear loop fails too**: our $G$, $F$ on the driveline without the delay, "
            "the backlash gap and the torque restriction still leave the envelope by up to "
            f"{np.nanmax(lin):.2f} rad/s, so the misses are not the nonlinearity's alone: the "
            "QFT bounds constrain only $|T(j\\omega)|$ at the design frequencies, not the "
            "phase or the time response."
        )
    parts = []
    for kind, what in (("driver", "worst driver run"), ("step", "worst plain step")):
        f1 = _diag(summary, "ours", kind, "step down", "F = 1")
        asv = _diag(summary, "ours", kind, "step down", "as verified")
        if np.isfinite(f1) and np.isfinite(asv):
            parts.append(f"{f1:.2f} against {asv:.2f} rad/s on the {what}")
    if parts:
        beats = all(
            _diag(summary, "ours", k, "step down", "F = 1")
            < _diag(summary, "ours", k, "step down", "as verified")
            for k in ("driver", "step")
            if np.isfinite(_diag(summary, "ours", k, "step down", "F = 1"))
        )
        verb = (
            "**no prefilter at all ($F = 1$) beats the designed $F$**"
            if beats
            else ("$F = 1$ compares with the designed $F$")
        )
        out.append(
            f"After the step down {verb} with our $G$: worst excursion " + "; ".join(parts) + "."
        )
    return out


def headline(summary: Mapping[str, Any]) -> str:
    """The "what this chapter shows, and what it found" paragraph, from ``ch07_summary.json``.

    Parameters
    ----------
    summary : mapping
        The chapter summary (:func:`npqft.chapters.ch07.summary`), or the JSON read back.

    Returns
    -------
    str
        MyST Markdown (math in ``$...$``).
    """
    s = summary
    lines = [
        _runs_line(s, "ours", f"our $G$ with the {s.get('prefilter_design', '')}-domain $F$"),
        _runs_line(s, "ours_time_F", "our $G$ with the time-tuned $F$ (extension)"),
        _runs_line(s, "ours_frequency_F", "our $G$ with the frequency-domain $F$"),
        _runs_line(s, "thesis", "the thesis' $G$, $F$ (Eq. 7.21, 7.28) on our model"),
    ]
    lines = [x for x in lines if x]
    text = [
        "**The thesis' closed-loop result is not reproduced on our model.** The thesis "
        'says the controlled response is "always within the desired boundaries" (§7.9). '
        f"Here, on {s['records']} simulated driver demands, {_every(s)} — "
        + "; ".join(lines)
        + ".",
        *_linear_and_f1(s),
    ]
    if s.get("design_check_ok") is False:
        msg = str(s.get("design_check_message", "")).removeprefix("check_design: FAILED — ")
        text.append(
            "Our frequency-domain design itself misses specifications in the direct check on "
            f"every template point ({msg.strip()}), though its nominal closed "
            "loop is stable and it meets every bound it was shaped against at the design "
            "frequencies."
        )
    dist = s.get("envelope_violation", {}).get("disturbance", float("nan"))
    dist_th = s.get("thesis_envelope_violation", {}).get("disturbance", float("nan"))
    text.append(
        "Output disturbances are rejected much as the thesis reports (§7.9, Fig. 7.22): the "
        f"worst deviation outside their decay envelope is {dist:.4f} rad/s with our $G$ and "
        f"{dist_th:.4f} rad/s with the thesis' $G$."
    )
    return "\n\n".join(text)
