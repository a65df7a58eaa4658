"""Execute every chapter notebook with its fast parameters (papermill).

With ``NPQFT_BOOK_OUT`` set (``make test`` does), the executed notebooks are written
there (``book/chapters/``) so that the strict book build that follows renders them.
"""

import json
import os
from pathlib import Path

import nbformat
import papermill as pm
import pytest

from npqft._run import hide_injected_parameters
from npqft.cli import chapter_parameters, chapters

NOTEBOOKS = chapters()
FAST = {"fast": True}


def test_there_are_chapter_notebooks():
    assert NOTEBOOKS, "no notebooks/chNN_*.ipynb found"


@pytest.mark.notebook
@pytest.mark.parametrize("key", sorted(NOTEBOOKS))
def test_notebook_runs_fast(key, tmp_path, monkeypatch):
    # an inherited MPLBACKEND=Agg would stop the kernel from displaying figures inline
    monkeypatch.delenv("MPLBACKEND", raising=False)
    src = NOTEBOOKS[key]
    params = chapter_parameters(src)
    assert "fast" in params and params["fast"]["type"] == "bool", f"{src.name}: no fast: bool"
    assert "output_dir" in params, f"{src.name}: no output_dir parameter"
    for name, info in params.items():
        assert info["help"], f"{src.name}: parameter {name!r} has no '# help' text"
    book_out = os.environ.get("NPQFT_BOOK_OUT")
    out_dir = Path(book_out).resolve() if book_out else tmp_path
    out_dir.mkdir(parents=True, exist_ok=True)
    out_nb = out_dir / src.name
    run_dir = out_dir / src.stem
    run_dir.mkdir(exist_ok=True)
    pm.execute_notebook(
        str(src),
        str(out_nb),
        # relative to the kernel's folder (cwd): no page of the book shows a build path
        parameters=dict(FAST, output_dir="."),
        kernel_name="python3",
        cwd=str(run_dir),
        progress_bar=False,
    )
    # as `npqft run` does: the book shows papermill's injected cell one click away
    assert hide_injected_parameters(out_nb), f"{src.name}: no injected-parameters cell"
    nb = nbformat.read(out_nb, as_version=4)
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        for out in cell.get("outputs", []):
            assert out.get("output_type") != "error", f"{src.name}: error output"
            if out.get("output_type") == "stream" and out.get("name") == "stderr":
                pytest.fail(f"{src.name}: stderr output in a cell: {out.get('text', '')[:300]!r}")
    figures = sorted((run_dir / "figures").glob("*.png"))
    assert figures, f"{src.name}: saved no figures under output_dir/figures"
    shown = sum(
        "image/png" in out.get("data", {})
        for cell in nb.cells
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
    )
    assert shown >= len(figures), (
        f"{src.name}: {len(figures)} figures saved but only {shown} shown in the notebook"
    )
    for summary in run_dir.glob("*_summary.json"):
        json.loads(summary.read_text())


@pytest.mark.parametrize("key", sorted(NOTEBOOKS))
def test_notebook_source_is_clean(key):
    nb = nbformat.read(NOTEBOOKS[key], as_version=4)
    tagged = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, "exactly one cell tagged 'parameters'"
    # the settings are one click away on the page, not the first thing a reader meets
    assert {"hide-input", "remove-input"} & set(tagged[0].metadata["tags"]), (
        "the parameters cell is tagged hide-input (or remove-input)"
    )
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith("#")
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, "commit without outputs"
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"
