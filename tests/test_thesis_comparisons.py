"""The notebooks' thesis comparisons, asserted (issue 17).

Every ``<chapter>_summary.json`` under ``NPQFT_BOOK_OUT`` (``make test`` writes them there
when it executes the notebooks, into ``book/chapters/<notebook stem>/``) carries
``"comparisons"``: the chapter's :func:`npqft.report.compare` rows with their verdict. A row
that ``"differs"`` must be explained in ``tests/known_differences/<chapter>.py`` (``KNOWN``
for the full run, ``KNOWN_FAST`` for differences of the fast run only), an explained row
that agrees again is a stale entry, and a chapter that compares with the thesis must have
comparisons. See tests/known_differences/README.md.

Without summaries (a plain ``pytest``) the test skips, unless ``NPQFT_REQUIRE_BOOK=1``.
"""

from __future__ import annotations

import importlib.util
import json
import os
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
KNOWN_DIR = Path(__file__).resolve().parent / "known_differences"
NOTEBOOKS = ROOT / "notebooks"


# --------------------------------------------------------------------------------------
# the checker
# --------------------------------------------------------------------------------------


def load_known(chapter: str, directory: Path = KNOWN_DIR) -> dict[str, Any]:
    """``KNOWN``, ``KNOWN_FAST`` and ``THESIS_NUMBERS`` of ``<directory>/<chapter>.py``.

    A chapter without a file has no known differences (empty dicts, ``THESIS_NUMBERS``
    None: decided from its notebook).
    """
    path = directory / f"{chapter}.py"
    out: dict[str, Any] = {"KNOWN": {}, "KNOWN_FAST": {}, "THESIS_NUMBERS": None}
    if not path.exists():
        return out
    spec = importlib.util.spec_from_file_location(f"known_differences_{chapter}", path)
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(mod)
    for key in out:
        if hasattr(mod, key):
            out[key] = getattr(mod, key)
    for key in ("KNOWN", "KNOWN_FAST"):
        value = out[key]
        if not isinstance(value, dict) or not all(
            isinstance(k, str) and isinstance(v, str) and v.strip() for k, v in value.items()
        ):
            raise TypeError(f"{path}: {key} must be a dict of quantity -> non-empty reason")
    both = set(out["KNOWN"]) & set(out["KNOWN_FAST"])
    if both:
        raise ValueError(f"{path}: {sorted(both)} in both KNOWN and KNOWN_FAST; keep one")
    return out


def check_comparisons(
    chapter: str,
    summary: dict[str, Any],
    *,
    known: dict[str, str],
    known_fast: dict[str, str],
    fast: bool,
    has_thesis_numbers: bool,
) -> list[str]:
    """The problems of one chapter's summary (empty when its verdicts are as listed).

    Parameters
    ----------
    chapter : str
        ``ch07``, ``design``, ...; named in the messages.
    summary : dict
        The parsed ``<chapter>_summary.json``.
    known, known_fast : dict
        Quantity -> reason for the rows that differ in the full run / only in the fast run.
    fast : bool
        Whether the summary comes from a fast run.
    has_thesis_numbers : bool
        Whether the chapter compares with the thesis (then it must have comparisons).

    Examples
    --------
    >>> rows = [{"quantity": "zeta", "verdict": "differs"}]
    >>> check_comparisons("ch00", {"comparisons": rows}, known={}, known_fast={},
    ...                   fast=False, has_thesis_numbers=True)  # doctest: +ELLIPSIS
    ["ch00: 'zeta' differs from the thesis in the full run and is not a known ..."]
    """
    mode = "fast run" if fast else "full run"
    rows = summary.get("comparisons")
    if rows is None or len(rows) == 0:
        if has_thesis_numbers:
            return [
                f"{chapter}: the notebook compares with thesis numbers but its summary has no "
                f"'comparisons'; pass the rows to report.write_summary(..., comparisons=rows)"
            ]
        return []
    problems = []
    verdicts: dict[str, str] = {}
    for i, row in enumerate(rows):
        if not isinstance(row, dict) or "quantity" not in row or "verdict" not in row:
            problems.append(f"{chapter}: comparisons[{i}] has no 'quantity' and 'verdict'")
            continue
        q = str(row["quantity"])
        if q in verdicts:
            problems.append(f"{chapter}: quantity {q!r} appears twice in the comparisons")
        verdicts[q] = str(row["verdict"])
    allowed = {**known, **known_fast} if fast else dict(known)
    for q, v in verdicts.items():
        if v == "differs" and q not in allowed:
            where = "KNOWN_FAST (fast run only)" if fast else "KNOWN"
            problems.append(
                f"{chapter}: {q!r} differs from the thesis in the {mode} and is not a known "
                f"difference; fix it or explain it in tests/known_differences/{chapter}.py "
                f"{where}"
            )
    # stale entries: the dict that governs this mode must still differ
    governing = {"KNOWN_FAST": known_fast} if fast else {"KNOWN": known, "KNOWN_FAST": {}}
    for name, entries in governing.items():
        for q in entries:
            if q not in verdicts:
                problems.append(
                    f"{chapter}: known difference {q!r} ({name}) is not among the {mode}'s "
                    f"comparisons (renamed or dropped?); update "
                    f"tests/known_differences/{chapter}.py"
                )
            elif verdicts[q] != "differs":
                problems.append(
                    f"{chapter}: known difference {q!r} ({name}) now {verdicts[q]} in the "
                    f"{mode}: a stale entry; remove it from tests/known_differences/{chapter}.py"
                )
    if fast:
        for q in known:
            if q not in verdicts:
                problems.append(
                    f"{chapter}: known difference {q!r} (KNOWN) is not among the fast run's "
                    f"comparisons (renamed or dropped?)"
                )
    return problems


def notebook_compares(stem: str, notebooks: Path = NOTEBOOKS) -> bool:
    """Whether ``notebooks/<stem>.ipynb`` compares with thesis numbers (calls compare)."""
    path = notebooks / f"{stem}.ipynb"
    if not path.exists():
        return False
    nb = json.loads(path.read_text())
    src = "".join("".join(c.get("source", "")) for c in nb.get("cells", []))
    return "compare(" in src or "compare_polynomial(" in src


def run_was_fast(summary: dict[str, Any], run_dir: Path) -> bool:
    """``summary["params"]["fast"]``, else the papermill parameters of the executed notebook
    ``<run_dir>.ipynb`` beside the run folder, else True (``make test`` runs fast)."""
    params = summary.get("params")
    if isinstance(params, dict) and "fast" in params:
        return bool(params["fast"])
    executed = run_dir.parent / f"{run_dir.name}.ipynb"
    if executed.exists():
        meta = json.loads(executed.read_text()).get("metadata", {})
        injected = meta.get("papermill", {}).get("parameters", {})
        if "fast" in injected:
            return bool(injected["fast"])
    return True


def book_summaries(book_out: Path) -> list[tuple[str, str, Path]]:
    """(chapter, notebook stem, path) of every ``*_summary.json`` under ``book_out``."""
    found = []
    for path in sorted(book_out.glob("*/*_summary.json")):
        chapter = path.name[: -len("_summary.json")]
        found.append((chapter, path.parent.name, path))
    return found


def check_book(book_out: Path, known_dir: Path = KNOWN_DIR) -> list[str]:
    """All problems of all summaries under ``book_out``."""
    problems = []
    for chapter, stem, path in book_summaries(book_out):
        summary = json.loads(path.read_text())
        k = load_known(chapter, known_dir)
        has = notebook_compares(stem) if k["THESIS_NUMBERS"] is None else bool(k["THESIS_NUMBERS"])
        problems += check_comparisons(
            chapter,
            summary,
            known=k["KNOWN"],
            known_fast=k["KNOWN_FAST"],
            fast=run_was_fast(summary, path.parent),
            has_thesis_numbers=has,
        )
    return problems


# --------------------------------------------------------------------------------------
# the test of the book
# --------------------------------------------------------------------------------------


def test_thesis_comparisons_of_the_executed_notebooks():
    book_out = os.environ.get("NPQFT_BOOK_OUT")
    required = bool(os.environ.get("NPQFT_REQUIRE_BOOK"))
    found = book_summaries(Path(book_out)) if book_out else []
    if not found:
        why = (
            "NPQFT_BOOK_OUT is not set"
            if not book_out
            else f"no */*_summary.json under NPQFT_BOOK_OUT={book_out}"
        )
        if required:
            pytest.fail(f"NPQFT_REQUIRE_BOOK=1 but {why}: run the notebooks first")
        pytest.skip(f"{why} (the notebooks write them in make test)")
    problems = check_book(Path(book_out))
    if required:
        stems = {stem for _, stem, _ in found}
        for nb in sorted(NOTEBOOKS.glob("*.ipynb")):
            if nb.stem not in stems and notebook_compares(nb.stem):
                problems.append(f"{nb.stem}: no *_summary.json under {book_out}/{nb.stem}/")
    assert not problems, "\n".join(problems)


def test_known_difference_files_load():
    """Every file in tests/known_differences/ has the documented shape."""
    for path in sorted(KNOWN_DIR.glob("*.py")):
        k = load_known(path.stem)
        assert isinstance(k["KNOWN"], dict) and isinstance(k["KNOWN_FAST"], dict), path


# --------------------------------------------------------------------------------------
# the checker on made-up summaries
# --------------------------------------------------------------------------------------


def _rows(**verdicts):
    return {"comparisons": [{"quantity": q, "verdict": v} for q, v in verdicts.items()]}


def _check(summary, known=None, known_fast=None, fast=False, has=True):
    return check_comparisons(
        "ch99",
        summary,
        known=known or {},
        known_fast=known_fast or {},
        fast=fast,
        has_thesis_numbers=has,
    )


def test_checker_passes_agreeing_and_explained_rows():
    s = _rows(a="agrees", b="differs", c="no thesis value")
    assert _check(s, known={"b": "misprint"}) == []
    assert _check(s, known={"b": "misprint"}, fast=True) == []


def test_checker_fails_an_unexplained_difference():
    (msg,) = _check(_rows(a="differs"))
    assert "'a' differs" in msg and "full run" in msg and "known_differences/ch99.py" in msg
    (msg,) = _check(_rows(a="differs"), fast=True)
    assert "fast run" in msg and "KNOWN_FAST" in msg


def test_checker_fast_only_differences_are_allowed_only_in_fast_runs():
    s = _rows(a="differs")
    assert _check(s, known_fast={"a": "coarser grid"}, fast=True) == []
    (msg,) = _check(s, known_fast={"a": "coarser grid"}, fast=False)
    assert "'a' differs" in msg


def test_checker_flags_stale_entries():
    (msg,) = _check(_rows(a="agrees"), known={"a": "misprint"})
    assert "stale" in msg and "now agrees" in msg
    (msg,) = _check(_rows(a="agrees"), known_fast={"a": "coarse"}, fast=True)
    assert "stale" in msg and "KNOWN_FAST" in msg
    # a full-run difference that agrees by chance in a fast run is left to the full run
    assert _check(_rows(a="agrees"), known={"a": "misprint"}, fast=True) == []
    (msg,) = _check(_rows(b="agrees"), known={"a": "misprint"})
    assert "not among" in msg and "renamed" in msg


def test_checker_requires_comparisons_where_the_thesis_has_numbers():
    (msg,) = _check({"params": {"fast": True}})
    assert "no 'comparisons'" in msg
    (msg,) = _check({"comparisons": []})
    assert "no 'comparisons'" in msg
    assert _check({"x": 1}, has=False) == []


def test_checker_rejects_malformed_rows():
    probs = _check({"comparisons": [{"quantity": "a"}, {"quantity": "b", "verdict": "agrees"}]})
    assert probs == ["ch99: comparisons[0] has no 'quantity' and 'verdict'"]
    dup = {"comparisons": [{"quantity": "a", "verdict": "agrees"}] * 2}
    assert "appears twice" in _check(dup)[0]


def test_check_book_on_a_made_up_book(tmp_path):
    book, known = tmp_path / "book", tmp_path / "known"
    (book / "ch98_x").mkdir(parents=True)
    known.mkdir()
    summary = {"params": {"fast": False}, **_rows(p="differs", q="agrees")}
    (book / "ch98_x" / "ch98_summary.json").write_text(json.dumps(summary))
    assert book_summaries(book) == [("ch98", "ch98_x", book / "ch98_x" / "ch98_summary.json")]
    (known / "ch98.py").write_text('KNOWN = {"p": "misprint"}\nKNOWN_FAST = {}\n')
    assert check_book(book, known) == []
    (known / "ch98.py").write_text('KNOWN = {}\nKNOWN_FAST = {"p": "coarse"}\n')
    assert len(check_book(book, known)) == 1  # full run: p is not a fast-only difference
    (known / "ch98.py").write_text('KNOWN = {"p": ""}\n')
    with pytest.raises(TypeError, match="non-empty reason"):
        check_book(book, known)


def test_fast_is_read_from_params_or_the_executed_notebook(tmp_path):
    run = tmp_path / "ch97_y"
    run.mkdir()
    assert run_was_fast({"params": {"fast": False}}, run) is False
    nb = {"metadata": {"papermill": {"parameters": {"fast": False}}}, "cells": []}
    (tmp_path / "ch97_y.ipynb").write_text(json.dumps(nb))
    assert run_was_fast({}, run) is False
    nb["metadata"]["papermill"]["parameters"]["fast"] = True
    (tmp_path / "ch97_y.ipynb").write_text(json.dumps(nb))
    assert run_was_fast({}, run) is True


def test_notebook_compares_detects_compare_calls(tmp_path):
    nb = {"cells": [{"source": ["rows = [report.compare('x', 1.0, 1.0)]"]}]}
    (tmp_path / "a.ipynb").write_text(json.dumps(nb))
    (tmp_path / "b.ipynb").write_text(json.dumps({"cells": [{"source": "print(1)"}]}))
    assert notebook_compares("a", tmp_path) and not notebook_compares("b", tmp_path)
    assert notebook_compares("ch07_simulation_driveline_npqft")  # a real one
