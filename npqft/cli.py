"""The ``npqft`` command: run a chapter notebook with your parameters, list them, build the book.

::

    npqft list                                   # chapters and their parameters
    npqft run ch07 -p overshoot 0.05 -p fast True --output results/ch07.ipynb
    npqft run design -p data_file my_log.csv -p input torque -p output speed -p time t
    npqft book [--fast] [--no-execute]           # execute all notebooks, build the HTML book

Parameter names and values are checked against the chapter's schema
(``npqft.chapters.<chapter>.SCHEMA``), with the same messages as the notebook's own check;
for a notebook without a schema, names are checked against its ``parameters`` cell
(papermill) and values by the notebook itself. Values are parsed as Python literals
(``0.05``, ``True``, ``[0.5, 1, 2]``, ``"centroid"``; a bare word is a string).

A run is safe (:func:`run_chapter`): it executes in a hidden temporary folder and its
results are moved into place only when every cell succeeded; an earlier result is replaced
only with ``--force``; a failed run leaves ``<name>.FAILED.ipynb`` (its first cell says which
cell failed, with what error) and prints that in two lines; Ctrl-C or SIGTERM prints one
line and keeps nothing of the run. Exit codes: 0 done, 1 the notebook failed, 2 a bad
command line, 130 interrupted.
"""

from __future__ import annotations

import argparse
import ast
import logging
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ._run import (
    CLIError,
    RunFailed,
    RunInterrupted,
    failed_path,
    failure,
    hide_injected_parameters,
    mark_failed,
    move_into_place,
    output_path,
    remove_earlier,
    run_parameters,
    terminate_as_interrupt,
)
from .paths import book_dir, notebooks_dir, repo_root

__all__ = [
    "main",
    "CLIError",
    "RunFailed",
    "RunInterrupted",
    "failed_path",
    "chapters",
    "chapter_parameters",
    "chapter_schema",
    "resolve_chapter",
    "parse_parameters",
    "run_chapter",
    "build_book",
]


#: Notebooks that are not thesis chapters, by short name (``npqft run design``).
EXTRA_CHAPTERS = {"design": "design_from_data.ipynb"}


def chapters(folder: Path | None = None) -> dict[str, Path]:
    """Chapter notebooks by short name (``"ch03"`` → ``notebooks/ch03_....ipynb``,
    ``"design"`` → ``notebooks/design_from_data.ipynb``)."""
    folder = folder or notebooks_dir()
    out = {}
    for p in sorted(folder.glob("ch[0-9][0-9]_*.ipynb")):
        out[p.stem.split("_", 1)[0]] = p
    for key, name in EXTRA_CHAPTERS.items():
        if (folder / name).exists():
            out[key] = folder / name
    return out


def resolve_chapter(name: str, folder: Path | None = None) -> Path:
    """Find a chapter notebook from ``"7"``, ``"07"``, ``"ch07"``, its stem or a path."""
    p = Path(name)
    if p.suffix == ".ipynb" and p.exists():
        return p.resolve()
    known = chapters(folder)
    key = name.strip().lower()
    if key.isdigit():
        key = f"ch{int(key):02d}"
    if key in known:
        return known[key]
    for path in known.values():
        if path.stem == name:
            return path
    listing = ", ".join(f"{k} ({v.stem})" for k, v in known.items()) or "none found"
    raise CLIError(f"unknown chapter {name!r}; known chapters: {listing}")


def chapter_schema(path: Path):
    """The parameter schema of a chapter notebook (``npqft.chapters``), or None."""
    from . import chapters as _chapters

    return _chapters.schema(Path(path).stem.split("_", 1)[0])


def chapter_parameters(path: Path) -> dict[str, dict[str, Any]]:
    """The parameters of a notebook: name → {type, default, help}.

    From the chapter's schema if it has one, else from its ``parameters`` cell (papermill).
    """
    import papermill as pm

    schema = chapter_schema(path)
    if schema is not None:
        return {
            p.name: {"type": p.type, "default": p.default, "help": p.help} for p in schema.params
        }
    params = pm.inspect_notebook(str(path))
    return {
        k: {
            "type": v.get("inferred_type_name", "None"),
            "default": v.get("default"),
            "help": v.get("help", ""),
        }
        for k, v in params.items()
    }


def _literal(text: str) -> Any:
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


_CASTS = {"float": float, "int": int, "str": str, "bool": bool}


def _parse_with_schema(pairs: Sequence[Sequence[str]], schema) -> dict[str, Any]:
    from .chapters import ParameterError

    out: dict[str, Any] = {}
    try:
        for name, text in pairs:
            out[name] = schema.cli_parse(name, text)
        schema.check({**schema.defaults(), **out})  # the checks across parameters
    except ParameterError as exc:
        raise CLIError(str(exc)) from None
    return out


def parse_parameters(
    pairs: Sequence[Sequence[str]],
    known: Mapping[str, Mapping[str, Any]],
    chapter: str = "",
    *,
    schema: Any = None,
) -> dict[str, Any]:
    """Turn ``[(name, value_text), ...]`` into typed values, checking names against ``known``.

    With a ``schema`` (:class:`npqft.chapters.Schema`), names and values are checked by it,
    with the notebook's messages; ``known`` is then not used.

    Raises
    ------
    CLIError
        For an unknown name (listing the known ones) or a value of the wrong kind.
    """
    if schema is not None:
        return _parse_with_schema(pairs, schema)
    out: dict[str, Any] = {}
    for name, text in pairs:
        if name not in known:
            names = ", ".join(sorted(known)) or "(none)"
            raise CLIError(
                f"unknown parameter {name!r} for {chapter or 'this notebook'}; "
                f"known parameters: {names}"
            )
        value = _literal(text)
        typ = str(known[name].get("type", "None"))
        if isinstance(value, float) and math.isinf(value) and "inf" not in text.lower():
            raise CLIError(
                f"parameter {name!r} expects a finite {typ}, got {text!r}, beyond the float "
                "range (about 1.8e308)"
            )
        if typ == "float" and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        elif typ == "int" and isinstance(value, float):
            if not value.is_integer():
                raise CLIError(f"parameter {name!r} expects an int, got {text!r}")
            value = int(value)
        elif typ == "bool" and not isinstance(value, bool):
            low = str(text).strip().lower()
            if low in {"true", "yes", "1"}:
                value = True
            elif low in {"false", "no", "0"}:
                value = False
            else:
                raise CLIError(f"parameter {name!r} expects a bool (True/False), got {text!r}")
        elif typ in {"int", "float"} and (
            isinstance(value, bool) or not isinstance(value, (int, float))
        ):
            raise CLIError(f"parameter {name!r} expects a {typ}, got {text!r}")
        elif typ == "str" and not isinstance(value, str):
            value = str(text)
        elif typ.startswith(("list", "tuple")) and not isinstance(value, (list, tuple)):
            raise CLIError(f"parameter {name!r} expects a list such as [0.5, 1, 2], got {text!r}")
        out[name] = value
    return out


class _NoUnknownParameterNoise:
    """Drops papermill's "Passed unknown parameter" warnings while it runs a chapter.

    Papermill's own parameter inference cannot read annotations such as ``str|None`` (the
    data parameters), so it calls ``data_file``, ``input``, ... unknown although they are
    used; the names have already been checked against the chapter's schema (or its
    parameters cell), so that warning only misleads.
    """

    def filter(self, record) -> bool:
        return not str(record.getMessage()).startswith("Passed unknown parameter")


def run_chapter(
    chapter: str,
    parameters: Mapping[str, Any] | None = None,
    output: str | Path | None = None,
    *,
    progress: bool = True,
    force: bool = False,
) -> Path:
    """Execute a chapter notebook with papermill and return the executed notebook's path.

    The run is safe: the kernel works in a hidden temporary folder beside ``output``
    (``output_dir`` is ``"."`` there, so no page shows a build path) and its files (the
    notebook, ``figures/``, the summary JSON) are moved beside ``output`` only when every
    cell succeeded.

    Parameters
    ----------
    chapter : str
        ``"5"``, ``"ch05"``, the notebook's stem or its path.
    parameters : mapping, optional
        Parameter values (checked against the chapter's schema by the notebook).
    output : str or Path, optional
        The executed notebook (default ``results/<stem>/<stem>.ipynb``); missing parent
        folders are created.

        An ``output_dir`` parameter left out (the usual case) is ``"."``; a relative one, or
        an absolute one inside the folder of ``output``, is kept inside the run and moved
        with it; an absolute one elsewhere is written directly (not protected).
    progress : bool
        Papermill's progress bar.
    force : bool
        Replace an earlier result at ``output`` (its notebook and every file it wrote,
        as listed in the hidden ``.<name>.files.json``). Without it an existing result is
        an error.

    Returns
    -------
    Path
        ``output``.

    Raises
    ------
    CLIError
        A bad ``output`` (a folder, not ``.ipynb``, not writable) or an existing result
        without ``force``.
    RunFailed
        A cell raised: the partly executed notebook is left as ``<stem>.FAILED.ipynb``
        (first cell: which cell failed, with what error); no other file of the run is
        kept, and with ``force`` the earlier result is removed (it would look current).
    RunInterrupted
        Ctrl-C (or SIGTERM under ``npqft``): nothing of the run is kept; an earlier result
        stays as it was.
    """
    import papermill as pm

    path = resolve_chapter(chapter)
    known = chapter_parameters(path)
    params = dict(parameters or {})
    unknown = sorted(set(params) - set(known))
    schema = chapter_schema(path)
    if unknown and schema is not None:
        from .chapters import unknown_names

        raise CLIError(unknown_names(schema.chapter, unknown, known))
    if unknown:
        raise CLIError(
            f"unknown parameter(s) {unknown} for {path.stem}; known parameters: "
            f"{', '.join(sorted(known))}"
        )
    out = output_path(output, path)
    if out.exists() and not force:
        raise CLIError(
            f"{out} exists (an earlier run); pass --force to replace it and the files it "
            "wrote, or choose another --output"
        )
    params = run_parameters(params, known, out, schema.chapter if schema else path.stem)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.stem}.running-", dir=out.parent))
    except OSError as exc:
        raise CLIError(f"--output {out}: cannot write in {out.parent} ({exc.strerror})") from None
    # a non-interactive MPLBACKEND inherited by the kernel would hide every figure
    saved_backend = os.environ.pop("MPLBACKEND", None)
    quiet = _NoUnknownParameterNoise()
    pm_logger = logging.getLogger("papermill")
    pm_logger.addFilter(quiet)
    try:
        pm.execute_notebook(
            str(path),
            str(tmp / out.name),
            parameters=params,
            kernel_name="python3",
            cwd=str(tmp),
            progress_bar=progress,
            # the kernel's start-up warning about unencrypted local TCP is noise on stderr
            extra_arguments=["--IPKernelApp.log_level=ERROR"],
        )
        hide_injected_parameters(tmp / out.name)
        remove_earlier(out)
        move_into_place(tmp, out)
    except KeyboardInterrupt:
        kept = f"the earlier result {out} is untouched" if out.exists() else "no files written"
        raise RunInterrupted(
            f"interrupted: {path.stem} stopped before it finished; nothing of this run was "
            f"kept ({kept})"
        ) from None
    except Exception as exc:
        if isinstance(exc, CLIError):
            raise
        remove_earlier(out)
        failed = mark_failed(tmp / out.name, out, path.stem, exc)
        where, error = failure(exc)
        raise RunFailed(
            f"{path.stem} FAILED at {where}: {error}\n"
            f"npqft: its notebook is {failed}; no figures or summary of this run were kept",
            failed,
        ) from None
    finally:
        pm_logger.removeFilter(quiet)
        shutil.rmtree(tmp, ignore_errors=True)
        if saved_backend is not None:
            os.environ["MPLBACKEND"] = saved_backend
    return out


def build_book(*, execute: bool = True, fast: bool = False, strict: bool = True) -> Path:
    """Execute every chapter into ``book/chapters/`` (unless ``execute=False``) and build HTML.

    The build is strict: Sphinx warnings (including a notebook that failed, or stderr in
    its outputs) fail it. Returns the path of the built ``index.html``.
    """
    book = book_dir()
    target = book / "chapters"
    target.mkdir(parents=True, exist_ok=True)
    if execute:
        for key, path in chapters().items():
            t0 = time.perf_counter()
            params = {"fast": True} if fast else {}
            run_chapter(key, params, target / path.name, progress=False, force=True)
            print(f"executed {path.name} in {time.perf_counter() - t0:.1f} s", flush=True)
    missing = [p.name for p in chapters().values() if not (target / p.name).exists()]
    if missing:
        raise CLIError(
            f"executed notebooks missing from {target}: {missing}; run `npqft book` "
            "(or the notebook tests with NPQFT_BOOK_OUT set) first"
        )
    exe = Path(sys.executable).with_name("jupyter-book")
    cmd = [
        str(exe) if exe.exists() else (shutil.which("jupyter-book") or "jupyter-book"),
        "build",
        str(book),
        "--path-output",
        str(book),
    ]
    if strict:
        cmd += ["-W", "--keep-going"]
    env = dict(os.environ, PYDEVD_DISABLE_FILE_VALIDATION="1")
    result = subprocess.run(cmd, cwd=repo_root(), env=env)
    if result.returncode != 0:
        raise CLIError(f"book build failed (exit code {result.returncode}): {' '.join(cmd)}")
    index = book / "_build" / "html" / "index.html"
    print(f"book built: {index}")
    return index


def _cmd_list(args) -> int:
    for key, path in chapters().items():
        print(f"{key}  {path.name}")
        schema = chapter_schema(path)
        if schema is not None:
            for line in schema.parameters_cell().splitlines():
                print(f"    {line}")
            continue
        for name, info in chapter_parameters(path).items():
            help_text = f"  # {info['help']}" if info["help"] else ""
            print(f"    {name}: {info['type']} = {info['default']}{help_text}")
    return 0


def _cmd_run(args) -> int:
    path = resolve_chapter(args.chapter)
    params = parse_parameters(
        args.parameter or [], chapter_parameters(path), path.stem, schema=chapter_schema(path)
    )
    out = run_chapter(str(path), params, args.output, progress=not args.quiet, force=args.force)
    print(f"executed notebook: {out}")
    verdict = _summary_verdict(out, path)
    if verdict:  # the design page runs to the end on bad data: say what it concluded
        print(verdict if verdict.lower().startswith("verdict") else f"verdict: {verdict}")
    return 0


def _summary_verdict(out: Path, path: Path) -> str | None:
    """First line of the ``verdict`` of the run's ``<chapter>_summary.json``, if it has one."""
    import json

    schema = chapter_schema(path)
    key = schema.chapter if schema is not None else path.stem.split("_")[0]
    summary = Path(out).parent / f"{key}_summary.json"
    try:
        text = json.loads(summary.read_text()).get("verdict")
    except (OSError, ValueError, AttributeError):
        return None
    if not isinstance(text, str) or not text.strip():
        return None
    return text.strip().splitlines()[0].replace("**", "")


def _cmd_book(args) -> int:
    build_book(execute=not args.no_execute, fast=args.fast)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``npqft`` console command."""
    parser = argparse.ArgumentParser(
        prog="npqft", description="Nonparametric QFT: run the thesis chapters on your own data."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p_list = sub.add_parser("list", help="list chapters and their parameters")
    p_list.set_defaults(func=_cmd_list)
    p_run = sub.add_parser("run", help="execute a chapter notebook with papermill")
    p_run.add_argument("chapter", help="chapter: 3, ch03, or a notebook path")
    p_run.add_argument(
        "-p",
        "--parameter",
        nargs=2,
        action="append",
        metavar=("NAME", "VALUE"),
        help="set a parameter (repeatable); VALUE is a Python literal",
    )
    p_run.add_argument(
        "--output", help="executed notebook path (default results/<chapter>/<chapter>.ipynb)"
    )
    p_run.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p_run.add_argument(
        "--force",
        action="store_true",
        help="replace an earlier result at --output (its notebook and the files it wrote)",
    )
    p_run.set_defaults(func=_cmd_run)
    p_book = sub.add_parser("book", help="execute all chapters and build the HTML book strictly")
    p_book.add_argument("--fast", action="store_true", help="execute with fast=True")
    p_book.add_argument(
        "--no-execute",
        action="store_true",
        help="build from notebooks already executed into book/chapters/",
    )
    p_book.set_defaults(func=_cmd_book)
    args = parser.parse_args(argv)
    previous = terminate_as_interrupt()
    try:
        return int(args.func(args))
    except CLIError as exc:
        print(f"npqft: error: {exc}" if type(exc) is CLIError else f"npqft: {exc}", file=sys.stderr)
        return getattr(exc, "exit_code", 2)
    except KeyboardInterrupt:
        print("npqft: interrupted; nothing of this run was kept", file=sys.stderr)
        return 130
    except Exception as exc:
        from .chapters import ParameterError

        if isinstance(exc, ParameterError):
            print(f"npqft: error: {exc}", file=sys.stderr)
            return 2
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
            signal.signal(signal.SIGINT, signal.default_int_handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
