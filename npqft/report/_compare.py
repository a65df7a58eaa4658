"""Thesis-vs-ours rows: every recomputed number beside the printed one (private)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ._format import format_polynomial  # noqa: F401  (compare_polynomial labels)

__all__ = [
    "Comparison",
    "compare",
    "describe_agreement",
    "agreement_verdict",
    "compare_polynomial",
    "comparison_table",
    "comparison_records",
    "VERDICTS",
    "comparison_markdown",
    "figure_table",
    "FIGURE_STATUSES",
]

#: The verdicts a comparison row can carry (``row["verdict"]``).
VERDICTS = ("agrees", "differs", "no thesis value")


class Comparison(dict):
    """One row of a thesis-vs-ours table (a dict with fixed keys)."""


def compare(
    quantity: str,
    thesis: float | None,
    ours: float,
    unit: str = "",
    note: str | None = "",
    *,
    rel: bool = True,
    describe: bool = False,
    atol: float | None = None,
) -> Comparison:
    """A row comparing a printed thesis number with our recomputation.

    Parameters
    ----------
    quantity : str
        What the number is, in the thesis' words (e.g. "ζ from OS = 0.1 (Eq. 5.6)").
    thesis : float or None
        The value printed in the thesis (None when the thesis prints none).
    ours : float
        Our value.
    unit : str
        Unit of both values.
    note : str or None
        How they compare and, where they differ, why (misprint, other reading, ...).
        ``None`` uses the words of :func:`describe_agreement` as the note.
    rel : bool
        Also report the relative difference in percent.
    describe : bool
        Start the note with :func:`describe_agreement` (then ``"; "`` and ``note`` when
        ``note`` is not empty). Default False (the note is used as given).
    atol : float, optional
        Absolute tolerance passed to :func:`describe_agreement`.

    Examples
    --------
    >>> compare("zeta (Eq. 5.7)", 0.5912, 0.59116, describe=True, note="OS = 0.1")["note"]
    'agrees to 4 significant digits (relative difference 6.8e-05); OS = 0.1'
    """
    if note is None or describe:
        words = describe_agreement(thesis, ours, atol=atol)
        note = words + (f"; {note}" if note else "")
    ours_f = float(ours)
    row = Comparison(quantity=quantity, unit=unit, thesis=thesis, ours=ours_f)
    if thesis is None or (isinstance(thesis, float) and math.isnan(thesis)):
        row["difference"] = float("nan")
        row["difference_%"] = float("nan")
    else:
        row["difference"] = ours_f - float(thesis)
        row["difference_%"] = (
            100.0 * (ours_f - float(thesis)) / abs(float(thesis))
            if rel and float(thesis) != 0
            else float("nan")
        )
    row["note"] = note
    row["verdict"] = agreement_verdict(thesis, ours_f, atol=atol)
    return row


def agreement_verdict(thesis: float | None, ours: float, *, atol: float | None = None) -> str:
    """One word for a comparison: ``"agrees"``, ``"differs"`` or ``"no thesis value"``.

    The same rule as :func:`describe_agreement` (agreement to at least two significant
    digits, i.e. a relative difference of at most 1 %, or ``|difference| <= atol``), without
    the note, so that a test can assert each thesis comparison's verdict.

    Examples
    --------
    >>> agreement_verdict(2.2555, 2.25546), agreement_verdict(0.9, 1.0)
    ('agrees', 'differs')
    >>> agreement_verdict(None, 1.0), agreement_verdict(0.0, 3e-7, atol=1e-6)
    ('no thesis value', 'agrees')
    """
    if thesis is None or (isinstance(thesis, float) and math.isnan(thesis)):
        return "no thesis value"
    words = describe_agreement(thesis, ours, atol=atol)
    return "differs" if words.startswith("DIFFERS") else "agrees"


def describe_agreement(thesis: float | None, ours: float, *, atol: float | None = None) -> str:
    """Words for how a recomputed number compares with the value the thesis prints.

    The wording depends only on the difference ``d = ours - thesis``:

    * ``thesis is None``: ``"thesis prints no value"``;
    * ``atol`` given and ``|d| <= atol``: ``"agrees (|difference| ... <= atol)"``;
    * ``thesis == 0`` (and not within ``atol``): ``"DIFFERS by <d>"``;
    * ``d == 0``: ``"identical"``;
    * relative difference ``r = |d|/|thesis|`` with ``n = floor(-log10 r) >= 2``:
      ``"agrees to n significant digits (relative difference r)"``;
    * otherwise ``"DIFFERS: ours is <100 r> % higher|lower"``.

    Parameters
    ----------
    thesis : float or None
        The printed value (None when the thesis prints none).
    ours : float
        Our value.
    atol : float, optional
        Absolute tolerance under which the two are said to agree (for values printed
        with a known resolution, or compared with zero).

    Returns
    -------
    str
        One phrase, starting with ``"agrees"``, ``"identical"``, ``"DIFFERS"`` or
        ``"thesis prints no value"``.

    Examples
    --------
    >>> describe_agreement(2.2555, 2.25546)
    'agrees to 4 significant digits (relative difference 1.8e-05)'
    >>> describe_agreement(0.9, 1.0)
    'DIFFERS: ours is 11.1 % higher'
    >>> describe_agreement(0.0, 3e-7, atol=1e-6)
    'agrees (|difference| 3e-07 <= 1e-06)'
    """
    if thesis is None:
        return "thesis prints no value"
    d = float(ours) - float(thesis)
    if atol is not None and abs(d) <= atol:
        return f"agrees (|difference| {abs(d):.2g} <= {atol:g})"
    if thesis == 0:
        return f"DIFFERS by {d:+.3g}"
    r = abs(d) / abs(float(thesis))
    if r == 0:
        return "identical"
    digits = int(np.floor(-np.log10(r)))
    if digits >= 2:
        return f"agrees to {digits} significant digits (relative difference {r:.1e})"
    return f"DIFFERS: ours is {100 * r:.3g} % {'higher' if d > 0 else 'lower'}"


_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def compare_polynomial(
    name: str,
    thesis: Any,
    ours: Any,
    *,
    source: str = "",
    note: str = "",
    unit: str = "",
) -> list[Comparison]:
    """Rows comparing printed polynomial coefficients with ours, one per power of ``s``.

    Row ``i`` is :func:`compare` (with ``describe=True``) of the coefficient of
    ``s^(n-1-i)``, labelled ``"<name> s<power> (<source>)"`` with a superscript power
    (``"T_RU denominator s¹ (Eq. 5.25)"``).

    Parameters
    ----------
    name : str
        What the polynomial is.
    thesis, ours : array_like
        Coefficients of equal length, highest power first (leave out a monic leading 1
        from both to compare the remaining ones).
    source : str
        Where the thesis prints them (e.g. ``"Eq. 5.25"``); added in brackets.
    note : str
        Appended to the agreement words of every row.
    unit : str
        Unit of the coefficients.

    Returns
    -------
    list of Comparison

    Examples
    --------
    >>> [r["quantity"] for r in compare_polynomial("den", [4.0, 19.75], [4.0, 19.7],
    ...                                            source="Eq. 5.25")]
    ['den s¹ (Eq. 5.25)', 'den s⁰ (Eq. 5.25)']
    """
    t = np.asarray(thesis, float).reshape(-1)
    o = np.asarray(ours, float).reshape(-1)
    if t.shape != o.shape:
        raise ValueError(
            f"thesis and ours must have the same number of coefficients, got {t.size} and {o.size}"
        )
    n = t.size
    suffix = f" ({source})" if source else ""
    return [
        compare(
            f"{name} s{str(n - 1 - i).translate(_SUPERSCRIPT)}{suffix}",
            float(tv),
            ov,
            unit,
            note,
            describe=True,
        )
        for i, (tv, ov) in enumerate(zip(t, o, strict=True))
    ]


def comparison_table(rows: Iterable[Mapping[str, Any]]) -> pd.DataFrame:
    """A DataFrame of :func:`compare` rows, in a fixed column order."""
    cols = ["quantity", "unit", "thesis", "ours", "difference", "difference_%", "note"]
    return pd.DataFrame(list(rows), columns=cols)


def comparison_records(rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The :func:`compare` rows as JSON-ready records for a chapter's summary JSON.

    Each record keeps ``quantity``, ``unit``, ``thesis``, ``ours``, ``difference``,
    ``note`` and ``verdict`` (one of :data:`VERDICTS`); a test of the chapter asserts the
    verdicts. Rows made before ``verdict`` existed get it computed here.

    Raises
    ------
    ValueError
        If two rows have the same ``quantity`` (a test could not tell them apart).

    Examples
    --------
    >>> comparison_records([compare("zeta", 0.5912, 0.59116)])[0]["verdict"]
    'agrees'
    """
    out: list[dict[str, Any]] = []
    seen: set[str] = set()
    for row in rows:
        q = str(row["quantity"])
        if q in seen:
            raise ValueError(f"comparison rows: quantity {q!r} appears twice; name each row once")
        seen.add(q)
        thesis = row.get("thesis")
        verdict = row.get("verdict") or agreement_verdict(thesis, float(row["ours"]))
        out.append(
            {
                "quantity": q,
                "unit": row.get("unit", ""),
                "thesis": thesis,
                "ours": float(row["ours"]),
                "difference": row.get("difference"),
                "note": row.get("note", ""),
                "verdict": verdict,
            }
        )
    return out


def _fmt_number(value: Any, digits: int) -> str:
    if value is None:
        return "—"
    v = float(value)
    if math.isnan(v):
        return "—"
    if v == 0:
        return "0"
    if 1e-3 <= abs(v) < 1e5:
        text = f"{v:.{digits}g}"
    else:
        mant, exp = f"{v:.{max(digits - 1, 0)}e}".split("e")
        text = f"{mant} × 10{str(int(exp)).translate(_SUPERSCRIPT)}"
    return text


def _printed_digits(value: Any) -> int:
    """Significant digits of a printed thesis number (1.00048 -> 6), at most 8."""
    if value is None or not math.isfinite(float(value)) or float(value) == 0:
        return 0
    mantissa = f"{abs(float(value)):.8g}".split("e")[0].replace(".", "").lstrip("0")
    return len(mantissa.rstrip("0")) or 1


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def comparison_markdown(rows: Iterable[Mapping[str, Any]], *, digits: int = 4) -> str:
    """A Markdown table of :func:`compare` rows, for the book page (no truncated notes).

    Columns: quantity, thesis, ours (with the unit), difference (with the relative
    difference in percent where it exists), verdict, note. Numbers are printed with
    ``digits`` significant digits, or as many as the thesis prints when it prints more
    (1.00048 stays 1.00048, and ours is shown to the same digits), never
    ``1.010101e+00``; very small or large ones
    as ``1.2 × 10⁻⁵`` (Unicode superscripts: a notebook's Markdown output is CommonMark).
    Rows without a thesis value come last, under their own verdict, so the table never
    reads as if they were checked against the thesis.

    Examples
    --------
    >>> print(comparison_markdown([compare("ζ", 0.5912, 0.59116, note="OS = 0.1")]))
    | Quantity | Thesis | Ours | Difference | Verdict | Note |
    |---|---|---|---|---|---|
    | ζ | 0.5912 | 0.5912 | -4.0 × 10⁻⁵ (-0.0068 %) | agrees | OS = 0.1 |
    """
    rows = list(rows)
    rows = [r for r in rows if r.get("thesis") is not None] + [
        r for r in rows if r.get("thesis") is None
    ]
    lines = [
        "| Quantity | Thesis | Ours | Difference | Verdict | Note |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        unit = f" {r['unit']}" if r.get("unit") else ""
        thesis = r.get("thesis")
        diff = r.get("difference")
        if thesis is None or diff is None or math.isnan(float(diff)):
            diff_text = "—"
        else:
            diff_text = _fmt_number(diff, 2)
            pct = r.get("difference_%")
            if pct is not None and not math.isnan(float(pct)):
                diff_text += f" ({float(pct):+.2g} %)".replace("+", "")
        verdict = r.get("verdict") or agreement_verdict(thesis, float(r["ours"]))
        row_digits = max(digits, _printed_digits(thesis))
        lines.append(
            "| "
            + " | ".join(
                [
                    _cell(r["quantity"]),
                    _fmt_number(thesis, row_digits) + (unit if thesis is not None else ""),
                    _fmt_number(r["ours"], row_digits) + unit,
                    diff_text,
                    verdict,
                    _cell(r.get("note") or ""),
                ]
            )
            + " |"
        )
    return "\n".join(lines)


def figure_table(rows: Iterable[Sequence[str]]) -> str:
    """A Markdown table of a chapter's thesis figures and what this book does with each.

    Parameters
    ----------
    rows : iterable of (figure, caption, status, where_or_why)
        ``figure`` is the thesis number ("7.11"); ``status`` one of ``"reproduced"``
        (recomputed from our models or data), ``"redrawn"`` (a diagram or a figure drawn
        again from the thesis' own numbers), ``"stand-in"`` (the same computation on our
        simulated stand-in data, because the thesis' measurements are not available) or
        ``"not reproducible"``; the last column says where on the page, or why not.

    Raises
    ------
    ValueError
        On an unknown status.

    Examples
    --------
    >>> print(figure_table([("3.1", "Open-loop identification", "redrawn", "§3.2")]))
    | Thesis figure | Caption | In this book | Where / why |
    |---|---|---|---|
    | Fig. 3.1 | Open-loop identification | redrawn | §3.2 |
    """
    lines = [
        "| Thesis figure | Caption | In this book | Where / why |",
        "|---|---|---|---|",
    ]
    for row in rows:
        fig, caption, status, where = (str(x) for x in row)
        if status not in FIGURE_STATUSES:
            raise ValueError(
                f"figure_table: status {status!r} of Fig. {fig} is not one of {FIGURE_STATUSES}"
            )
        lines.append(f"| Fig. {fig} | {_cell(caption)} | {status} | {_cell(where)} |")
    return "\n".join(lines)


#: What a chapter's figure table may say about a thesis figure.
FIGURE_STATUSES = ("reproduced", "redrawn", "stand-in", "not reproducible")
