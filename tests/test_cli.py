"""The npqft console command: chapter lookup, parameter checking, errors."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from npqft import cli


@pytest.fixture
def nbdir(tmp_path, monkeypatch):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.metadata["language_info"] = {"name": "python"}
    p = nbformat.v4.new_code_cell(
        "fast: bool = False  # small run\n"
        "gain: float = 1.5  # loop gain\n"
        "freqs: list = [0.5, 1.0]  # design frequencies, rad/s\n"
        'output_dir: str = "."  # where results go\n'
    )
    p.metadata["tags"] = ["parameters"]
    body = nbformat.v4.new_code_cell(
        "import json, pathlib\n"
        "if gain <= 0:\n    raise ValueError(f'gain must be > 0, got {gain}')\n"
        "pathlib.Path(output_dir, 'out.json').write_text(json.dumps([fast, gain, freqs]))\n"
    )
    nb.cells = [nbformat.v4.new_markdown_cell("# Chapter 9"), p, body]
    nbformat.write(nb, tmp_path / "ch12_demo.ipynb")
    monkeypatch.setenv("NPQFT_NOTEBOOKS", str(tmp_path))
    return tmp_path


def test_resolve_and_list(nbdir, capsys):
    assert cli.resolve_chapter("12").name == "ch12_demo.ipynb"
    assert cli.resolve_chapter("ch12") == cli.resolve_chapter("ch12_demo")
    with pytest.raises(
        cli.CLIError, match=r"unknown chapter 'ch42'; known chapters: ch12 \(ch12_demo\)"
    ):
        cli.resolve_chapter("ch42")
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out
    assert "gain: float = 1.5  # loop gain" in out


def test_parse_parameters_types(nbdir):
    known = cli.chapter_parameters(nbdir / "ch12_demo.ipynb")
    got = cli.parse_parameters([("gain", "2"), ("fast", "true"), ("freqs", "[1, 2]")], known)
    assert got == {"gain": 2.0, "fast": True, "freqs": [1, 2]}
    assert isinstance(got["gain"], float)
    with pytest.raises(
        cli.CLIError,
        match=r"unknown parameter 'gian' .* known parameters: fast, freqs, gain, output_dir",
    ):
        cli.parse_parameters([("gian", "2")], known)
    with pytest.raises(cli.CLIError, match="expects a float, got 'True'"):
        cli.parse_parameters([("gain", "True")], known)
    with pytest.raises(cli.CLIError, match="expects a float, got 'big'"):
        cli.parse_parameters([("gain", "big")], known)
    with pytest.raises(cli.CLIError, match="expects a list"):
        cli.parse_parameters([("freqs", "3")], known)
    with pytest.raises(cli.CLIError, match="expects a bool"):
        cli.parse_parameters([("fast", "maybe")], known)


def test_run_writes_beside_output_and_reports_errors(nbdir, tmp_path, capsys):
    out = tmp_path / "res" / "x.ipynb"
    assert cli.main(["run", "12", "-p", "gain", "3", "-q", "--output", str(out)]) == 0
    assert (out.parent / "out.json").read_text() == "[false, 3.0, [0.5, 1.0]]"
    assert cli.main(["run", "12", "-p", "nope", "1"]) == 2
    assert "unknown parameter 'nope'" in capsys.readouterr().err
    args = ["run", "12", "-q", "-p", "gain", "-1", "--output", str(out), "--force"]
    assert cli.main(args) == 1
    assert "ValueError: gain must be > 0, got -1.0" in capsys.readouterr().err


def test_design_notebook_is_a_chapter(tmp_path):
    (tmp_path / "ch03_x.ipynb").write_text("{}")
    (tmp_path / "design_from_data.ipynb").write_text("{}")
    found = cli.chapters(tmp_path)
    assert list(found) == ["ch03", "design"]
    assert cli.resolve_chapter("design", tmp_path).name == "design_from_data.ipynb"
    assert "design (design_from_data)" in str(
        pytest.raises(cli.CLIError, cli.resolve_chapter, "nope", tmp_path).value
    )


def test_design_schema_is_used_by_the_cli():
    path = cli.resolve_chapter("design")
    schema = cli.chapter_schema(path)
    assert schema is not None and schema.chapter == "design"
    known = cli.chapter_parameters(path)
    assert {"data_file", "input", "output", "time", "dt", "record", "segments"} <= set(known)
    with pytest.raises(cli.CLIError, match="design: parameter dt must be a float > 0"):
        cli.parse_parameters([("dt", "-1")], known, schema=schema)
    assert cli.parse_parameters([("input", "2")], known, schema=schema) == {"input": 2}
    assert cli.parse_parameters([("input", "torque")], known, schema=schema) == {"input": "torque"}


def test_run_makes_a_relative_data_file_absolute(tmp_path, monkeypatch):
    import papermill as pm

    seen = {}
    monkeypatch.setattr(
        pm, "execute_notebook", lambda src, out, parameters, **kw: seen.update(parameters)
    )
    (tmp_path / "log.csv").write_text("t,u,y\n")
    monkeypatch.chdir(tmp_path)
    cli.run_chapter("design", {"data_file": "log.csv"}, tmp_path / "out" / "d.ipynb")
    assert seen["data_file"] == str(tmp_path / "log.csv")
    assert seen["output_dir"] == "."  # the kernel's folder: no build path on the page


def test_run_passes_a_project_data_file_relative_to_the_data_folder(tmp_path, monkeypatch):
    import papermill as pm

    from npqft.paths import data_dir

    seen = {}
    monkeypatch.setattr(
        pm, "execute_notebook", lambda src, out, parameters, **kw: seen.update(parameters)
    )
    monkeypatch.chdir(data_dir())
    cli.run_chapter("design", {"data_file": "testdrive/testdrive.csv"}, tmp_path / "d.ipynb")
    assert seen["data_file"] == "testdrive/testdrive.csv"


# ---- safe outputs (issue 15): a failed, interrupted or repeated run -----------------------


def _run(*args):
    """``python -m npqft.cli`` in a subprocess: (exit code, stderr)."""
    env = dict(os.environ, PYTHONPATH=str(Path(cli.__file__).parents[1]))
    r = subprocess.run(
        [sys.executable, "-m", "npqft.cli", *args], capture_output=True, text=True, env=env
    )
    return r.returncode, r.stderr


def _files(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


@pytest.mark.parametrize(
    ("where", "message"),
    [
        ("folder", r"--output .*/res is a folder; give the executed notebook's file name"),
        ("file_parent", r"--output .*/note.txt/x.ipynb: .*note.txt is a file, not a folder"),
        ("read_only", r"--output /sys/npqft-x/x.ipynb: cannot create the folder /sys/npqft-x"),
        ("not_ipynb", r"--output .*/x.html: expected a notebook file name ending in .ipynb"),
    ],
)
def test_run_bad_output_is_one_line(nbdir, tmp_path, capsys, where, message):
    (tmp_path / "res").mkdir()
    (tmp_path / "note.txt").write_text("x")
    target = {
        "folder": tmp_path / "res",
        "file_parent": tmp_path / "note.txt" / "x.ipynb",
        "read_only": Path("/sys/npqft-x/x.ipynb"),
        "not_ipynb": tmp_path / "x.html",
    }[where]
    assert cli.main(["run", "12", "-q", "--output", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("npqft: error: ")
    assert re.search(message, err), err


def test_run_missing_parent_is_created(nbdir, tmp_path):
    out = tmp_path / "a" / "b" / "x.ipynb"
    assert cli.main(["run", "12", "-q", "--output", str(out)]) == 0
    assert _files(out.parent) == [".x.ipynb.files.json", "out.json", "x.ipynb"]


def test_rerun_needs_force_and_replaces_everything(nbdir, tmp_path, capsys):
    out = tmp_path / "res" / "x.ipynb"
    assert cli.main(["run", "12", "-q", "--output", str(out)]) == 0
    first = out.read_text()
    assert cli.main(["run", "12", "-q", "-p", "gain", "2", "--output", str(out)]) == 2
    err = capsys.readouterr().err
    assert "exists (an earlier run); pass --force to replace it" in err
    assert out.read_text() == first  # untouched
    assert cli.main(["run", "12", "-q", "-p", "gain", "2", "--output", str(out), "--force"]) == 0
    assert json.loads((out.parent / "out.json").read_text())[1] == 2.0
    assert _files(out.parent) == [".x.ipynb.files.json", "out.json", "x.ipynb"]
    nb = nbformat.read(out, as_version=4)
    injected = [c.source for c in nb.cells if "injected-parameters" in c.metadata.get("tags", [])]
    assert 'output_dir = "."' in injected[0] and str(tmp_path) not in injected[0]


def test_failed_run_is_marked_and_leaves_nothing_that_looks_current(nbdir, tmp_path, capsys):
    out = tmp_path / "res" / "x.ipynb"
    assert cli.main(["run", "12", "-q", "--output", str(out)]) == 0
    assert cli.main(["run", "12", "-q", "-p", "gain", "-1", "--output", str(out), "--force"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2, err
    assert re.match(
        r"npqft: ch12_demo FAILED at cell In \[\d\] \(`import json, pathlib`\): "
        r"ValueError: gain must be > 0, got -1.0$",
        err[0],
    ), err
    assert "x.FAILED.ipynb; no figures or summary of this run were kept" in err[1]
    # the earlier run's notebook and out.json are gone: only the failed notebook is left
    assert _files(out.parent) == ["x.FAILED.ipynb"]
    first = nbformat.read(out.parent / "x.FAILED.ipynb", as_version=4).cells[0]
    assert first.cell_type == "markdown" and first.source.startswith("# This run FAILED")
    assert "ValueError: gain must be > 0, got -1.0" in first.source and "In [" in first.source
    # a successful re-run removes the failed notebook
    assert cli.main(["run", "12", "-q", "--output", str(out)]) == 0
    assert _files(out.parent) == [".x.ipynb.files.json", "out.json", "x.ipynb"]


def test_sigterm_ends_with_one_line_and_nothing_kept(nbdir, tmp_path):
    nb = nbformat.read(nbdir / "ch12_demo.ipynb", as_version=4)
    nb.cells.insert(
        2,
        nbformat.v4.new_code_cell(
            "import pathlib, time\npathlib.Path('started').touch()\ntime.sleep(60)"
        ),
    )
    nbformat.write(nb, nbdir / "ch13_slow.ipynb")
    out = tmp_path / "res" / "x.ipynb"
    env = dict(os.environ, PYTHONPATH=str(Path(cli.__file__).parents[1]))
    proc = subprocess.Popen(
        [sys.executable, "-m", "npqft.cli", "run", "13", "-q", "--output", str(out)],
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 60
    while not list((tmp_path / "res").glob(".x.running-*/started")):
        assert proc.poll() is None and time.monotonic() < deadline, "the run did not start"
        time.sleep(0.2)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130
    lines = err.strip().splitlines()
    assert lines == [
        "npqft: interrupted: ch13_slow stopped before it finished; nothing of this run was "
        "kept (no files written)"
    ], lines
    assert _files(tmp_path / "res") == [] and list((tmp_path / "res").iterdir()) == []


def test_injected_parameters_cell_is_hidden_on_the_page(nbdir, tmp_path):
    # papermill inserts an "injected-parameters" cell after the parameters cell; the book
    # shows it one click away (hide-input), like the parameters cell itself
    out = tmp_path / "res" / "x.ipynb"
    assert cli.main(["run", "12", "-p", "gain", "3", "-q", "--output", str(out)]) == 0
    nb = nbformat.read(out, as_version=4)
    injected = [c for c in nb.cells if "injected-parameters" in c.metadata.get("tags", [])]
    assert len(injected) == 1
    assert "hide-input" in injected[0].metadata["tags"]
    assert "gain = 3.0" in injected[0].source
