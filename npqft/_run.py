"""Safe runs of a chapter notebook (private; used by :func:`npqft.cli.run_chapter`).

A run executes in a hidden temporary folder beside its target; its files are moved into
place only when every cell succeeded. A failed run leaves ``<stem>.FAILED.ipynb`` (first cell:
which cell failed, with what error) and nothing else; the files of a run are listed in the
hidden ``.<name>.files.json`` so that the next run with ``--force`` (or a failed one) removes
them and no earlier file beside a notebook looks current.
"""

from __future__ import annotations

import json
import os
import signal
from collections.abc import Mapping
from pathlib import Path

__all__ = [
    "CLIError",
    "RunFailed",
    "RunInterrupted",
    "failed_path",
    "failure",
    "mark_failed",
    "move_into_place",
    "output_path",
    "remove_earlier",
    "run_parameters",
    "terminate_as_interrupt",
    "kill_kernels",
]


class CLIError(Exception):
    """A user error reported as one line by the command (exit code 2)."""


def output_path(output: str | Path | None, source: Path) -> Path:
    """The executed notebook's path, checked: a file name, in a folder we can write."""
    out = Path(output).expanduser() if output else Path("results") / source.stem / source.name
    out = Path(os.path.abspath(out))
    if out.is_dir():
        raise CLIError(
            f"--output {out} is a folder; give the executed notebook's file name, "
            f"e.g. {out / source.name}"
        )
    if out.suffix != ".ipynb":
        raise CLIError(f"--output {out}: expected a notebook file name ending in .ipynb")
    folder = out.parent
    existing = next(a for a in [folder, *folder.parents] if a.exists())
    if not existing.is_dir():
        raise CLIError(f"--output {out}: {existing} is a file, not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CLIError(
            f"--output {out}: cannot create the folder {folder} ({exc.strerror or exc})"
        ) from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise CLIError(f"--output {out}: the folder {folder} is not writable")
    return out


def manifest(out: Path) -> Path:
    """The hidden list of the files a run wrote beside its notebook (for the next run)."""
    return out.with_name(f".{out.name}.files.json")


def failed_path(out: str | Path) -> Path:
    """Where a failed run leaves its notebook: ``x.ipynb`` -> ``x.FAILED.ipynb``."""
    out = Path(out)
    return out.with_name(f"{out.stem}.FAILED.ipynb")


def remove_earlier(out: Path) -> None:
    """Remove the earlier run's notebook, its failed notebook and the files it listed."""
    folder, listed = out.parent, manifest(out)
    names = json.loads(listed.read_text()) if listed.exists() else []
    for rel in names:
        f = folder / rel
        if f.is_file() and folder in f.resolve().parents:
            f.unlink()
            for d in f.parents:  # folders the earlier run left empty
                if d == folder or any(d.iterdir()):
                    break
                d.rmdir()
    for f in (out, failed_path(out), listed):
        f.unlink(missing_ok=True)


def move_into_place(tmp: Path, out: Path) -> list[str]:
    """Move every file of the finished run from ``tmp`` beside ``out``, the notebook last."""
    nb = tmp / out.name
    files = sorted(f.relative_to(tmp) for f in tmp.rglob("*") if f.is_file() and f != nb)
    for rel in files:
        dest = out.parent / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        os.replace(tmp / rel, dest)
    names = [str(rel) for rel in files]
    manifest(out).write_text(json.dumps(names, indent=1) + "\n")
    if nb.exists():
        os.replace(nb, out)
    return names


def hide_injected_parameters(nb_path: Path) -> bool:
    """Tag papermill's ``injected-parameters`` cell ``hide-input``, like the parameters cell.

    The book shows it one click away ("Show code cell source") instead of a bare
    ``output_dir = "."`` between the introduction and the first section. Returns True when
    the notebook had such a cell.
    """
    import nbformat

    if not Path(nb_path).exists():
        return False
    nb = nbformat.read(nb_path, as_version=4)
    found = False
    for cell in nb.cells:
        tags = cell.get("metadata", {}).get("tags", [])
        if "injected-parameters" in tags:
            found = True
            if "hide-input" not in tags:
                cell.metadata["tags"] = [*tags, "hide-input"]
    if found:
        nbformat.write(nb, nb_path)
    return found


def mark_failed(tmp_nb: Path, out: Path, chapter: str, exc: BaseException) -> Path:
    """Write the partly executed notebook as ``*.FAILED.ipynb`` with a first cell saying so."""
    import nbformat

    where, error = failure(exc)
    target = failed_path(out)
    text = (
        f"# This run FAILED\n\n`npqft run {chapter}` stopped at {where} with\n\n"
        f"```\n{error}\n```\n\nNothing of this run was kept: no figures, no summary. "
        "The cells below show the run up to the failure."
    )
    if tmp_nb.exists():
        nb = nbformat.read(tmp_nb, as_version=4)
    else:
        nb = nbformat.v4.new_notebook()
    nb.cells.insert(0, nbformat.v4.new_markdown_cell(text))
    nbformat.write(nb, target)
    return target


def failure(exc: BaseException) -> tuple[str, str]:
    """``(where, "Error: message")`` of a failed run, for the CLI line and the first cell."""
    if type(exc).__name__ == "PapermillExecutionError":
        first = next((ln.strip() for ln in str(exc.source).splitlines() if ln.strip()), "")
        first = first if len(first) <= 60 else first[:57] + "..."
        where = f"cell In [{exc.exec_count}] (`{first}`)"
        return where, f"{exc.ename}: {str(exc.evalue).splitlines()[0] if exc.evalue else ''}"
    message = str(exc).strip().splitlines()
    return "the kernel", f"{type(exc).__name__}: {message[0] if message else ''}"


class RunFailed(CLIError):
    """The notebook raised: ``.notebook`` is the ``*.FAILED.ipynb`` it left (exit code 1)."""

    exit_code = 1

    def __init__(self, message: str, notebook: Path):
        super().__init__(message)
        self.notebook = notebook


class RunInterrupted(CLIError):
    """Ctrl-C or SIGTERM during a run: nothing of it was written (exit code 130)."""

    exit_code = 130


def run_parameters(params: dict, known: Mapping, out: Path, chapter: str = "run") -> dict:
    """``output_dir`` relative to the kernel's folder; ``data_file`` checked, usable from there.

    A ``data_file`` is looked up as the notebook would (here, then in the project's data
    folder) before any kernel starts: a missing file is one line, not a run that says
    "no data". It is passed relative to the data folder when it is there, else absolute.
    """
    from .chapters import ParameterError
    from .chapters._data import resolve_data_file
    from .paths import data_dir

    params = dict(params)
    if "output_dir" in known and "output_dir" not in params:
        params["output_dir"] = "."  # the kernel's folder: no build path on the page
    elif isinstance(params.get("output_dir"), str) and Path(params["output_dir"]).is_absolute():
        od = Path(params["output_dir"])
        if od == out.parent or out.parent in od.parents:
            params["output_dir"] = str(od.relative_to(out.parent)) or "."
    data_file = params.get("data_file")
    if isinstance(data_file, str):
        try:
            full = resolve_data_file(data_file, chapter)
        except ParameterError as exc:
            raise CLIError(str(exc)) from None
        base = data_dir().resolve()
        params["data_file"] = str(full.relative_to(base)) if base in full.parents else str(full)
    return params


def terminate_as_interrupt():
    """Make SIGTERM (and Ctrl-C) stop a run: its kernel first, then one line; the old handler.

    The kernel runs in its own session, so a signal to ``npqft`` does not reach it; it is
    killed here (it is our child) before the interrupt unwinds the run, so that it does not
    print tracebacks about the closed connection.
    """
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        kill_kernels()
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    return signal.signal(signal.SIGTERM, handler)


def kill_kernels() -> None:
    """SIGKILL this process's child Jupyter kernels (Linux ``/proc``; elsewhere nothing)."""
    for children in Path(f"/proc/{os.getpid()}/task").glob("*/children"):
        try:
            pids = [int(p) for p in children.read_text().split()]
        except OSError:
            continue
        for pid in pids:
            try:
                cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
                if b"ipykernel" in cmd:
                    os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
