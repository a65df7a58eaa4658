"""Reporting for the chapter notebooks: thesis-vs-ours tables, verdict texts, files.

Every number a notebook recomputes is shown beside the thesis value with the difference
(:func:`compare`, :func:`compare_polynomial`, :func:`comparison_table`); transfer functions
are printed as the thesis prints them (:func:`format_tf`, :func:`monic_coefficients`);
every verdict a notebook prints is one ``describe_*`` function (loop checks and elements,
§7.7; prefilter bounds and fit, §7.8; step responses against the envelopes, §5.11; the
whole design, :func:`describe_design_check`, :func:`design_verdict`); every figure is
saved under ``output_dir`` (:func:`save_figure`) and every summary written as JSON
(:func:`write_json`; a chapter's summary with its thesis comparisons and verdicts,
and its wall-clock times in a separate file, :func:`write_summary`).

Private modules: ``_compare.py`` (rows), ``_format.py`` (text of TFs), ``_describe.py``
(every describe_* text), ``_files.py`` (figures, JSON).
"""

from __future__ import annotations

from ._compare import (
    FIGURE_STATUSES,
    VERDICTS,
    Comparison,
    agreement_verdict,
    compare,
    compare_polynomial,
    comparison_markdown,
    comparison_records,
    comparison_table,
    describe_agreement,
    figure_table,
)
from ._describe import (
    describe_design_check,
    describe_elements,
    describe_loop_check,
    describe_prefilter,
    describe_prefilter_bounds,
    describe_step_envelope_check,
    design_summary,
    design_verdict,
    worst_margins,
)
from ._files import TIMING_KEYS, save_figure, tf_to_json, to_jsonable, write_json, write_summary
from ._format import format_polynomial, format_tf, monic_coefficients

__all__ = [
    "Comparison",
    "compare",
    "comparison_table",
    "comparison_records",
    "agreement_verdict",
    "VERDICTS",
    "comparison_markdown",
    "figure_table",
    "FIGURE_STATUSES",
    "write_summary",
    "TIMING_KEYS",
    "describe_agreement",
    "format_polynomial",
    "format_tf",
    "monic_coefficients",
    "compare_polynomial",
    "worst_margins",
    "describe_design_check",
    "design_verdict",
    "describe_loop_check",
    "describe_elements",
    "describe_prefilter_bounds",
    "describe_prefilter",
    "describe_step_envelope_check",
    "tf_to_json",
    "design_summary",
    "save_figure",
    "write_json",
    "to_jsonable",
]
