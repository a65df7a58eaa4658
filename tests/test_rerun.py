"""Byte-identical re-runs (issue 15): the same parameters give the same results, byte for byte.

``npqft run ch04 -p fast True`` twice, into two folders (at the same time: the two runs must
not share anything), then every summary JSON and every figure is compared byte for byte.
Wall-clock times go to ``chNN_timings.json`` (``report.write_summary``), which may differ and
is not compared; nor is the executed notebook (papermill stamps its own times in it).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import npqft
from npqft.report import TIMING_KEYS

CHAPTER = "ch04"  # the quickest chapter in fast mode (about 8 s of CPU)


def _results(folder: Path) -> dict[str, bytes]:
    """Every result file of a run: summaries and figures, by path relative to ``folder``."""
    files = [*folder.glob("*_summary.json"), *(folder / "figures").rglob("*")]
    return {str(f.relative_to(folder)): f.read_bytes() for f in files if f.is_file()}


def _timing_keys(files: dict[str, bytes]) -> dict[str, list[str]]:
    """Summaries that still hold wall-clock keys (:data:`npqft.report.TIMING_KEYS`)."""

    def keys(data, path=""):
        if isinstance(data, dict):
            for k, v in data.items():
                here = f"{path}.{k}" if path else k
                yield from [here] if k in TIMING_KEYS else []
                yield from keys(v, here)
        elif isinstance(data, list):
            for i, v in enumerate(data):
                yield from keys(v, f"{path}[{i}]")

    found = {n: list(keys(json.loads(d))) for n, d in files.items() if n.endswith("_summary.json")}
    return {n: k for n, k in found.items() if k}


@pytest.mark.notebook
def test_same_parameters_give_the_same_bytes(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(Path(npqft.__file__).parents[1]))
    env.pop("MPLBACKEND", None)
    runs = []
    for k in (1, 2):
        out = tmp_path / f"run{k}" / f"{CHAPTER}.ipynb"
        cmd = [sys.executable, "-m", "npqft.cli", "run", CHAPTER, "-q", "-p", "fast", "True"]
        proc = subprocess.Popen(
            [*cmd, "--output", str(out)], stderr=subprocess.PIPE, text=True, env=env
        )
        runs.append((out, proc))
    for _out, proc in runs:
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err[-2000:]
    first, second = (_results(out.parent) for out, _ in runs)
    assert any(name.endswith("_summary.json") for name in first), sorted(first)
    assert any(name.startswith("figures") for name in first), sorted(first)
    assert sorted(first) == sorted(second)
    differ = [name for name in first if first[name] != second[name]]
    clocks = _timing_keys(first)
    if clocks and set(differ) <= set(clocks):
        # an old notebook (before report.write_summary): the lead's merge brings the new one
        pytest.xfail(f"{CHAPTER}: wall-clock keys in the summary {clocks}: use write_summary")
    assert not differ, f"{CHAPTER}: re-run with the same parameters changed {differ}"
    for name, data in first.items():
        if name.endswith(".png"):
            assert b"Matplotlib version" not in data, f"{name}: version in the PNG metadata"
