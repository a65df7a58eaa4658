"""Mutation testing of one npqft module with mutmut 3 (``make mutate``; not part of ``make test``).

Usage (from the repository root)::

    python tests/mutation/run.py ident                      # every mutant of npqft/ident
    python tests/mutation/run.py ident --sample 0.3 --seed 17 --tests old
    python tests/mutation/run.py all --sample 0.3

For each module the repository's ``npqft/``, ``tests/`` and ``pyproject.toml`` are copied to
a scratch directory (``build/mutation/<module>-<tests>``), the ``[tool.mutmut]`` section of
``pyproject.toml`` is extended there with the module's files (``only_mutate``) and its own
fast tests (``pytest_add_cli_args_test_selection``), and ``mutmut run`` is started with one
worker (the machine is shared). ``--tests old`` runs the module's own test file only,
``--tests new`` adds the issue-17 tests (:data:`NEW_TESTS`), ``--tests issue17`` runs those
only (the driveline's *before*: the c_s tests of tests/test_mutants.py without its own
tests/test_driveline_rhs.py). ``--focus-only`` runs the :data:`FOCUS` functions only;
``--mode after --before <name>`` re-runs the survivors of run ``<name>`` with the new tests.

``--sample f`` runs every mutant of the functions named in :data:`FOCUS` plus a seeded
random fraction ``f`` of the rest (``random.Random(seed)``), and says so in its output (the
rest depends on FOCUS: the session-3 fit/nmp samples were drawn with an empty FOCUS). The
score is detected / (detected + alive): detected = killed, timeout (the tests hung past
mutmut's CPU limit) or segfault; alive = survived or suspicious; mutants no test reaches
("no tests") are listed apart. Prints one JSON line per module and writes
``build/mutation/<module>-<tests>.json`` with the surviving mutants' names.
"""

from __future__ import annotations

import argparse
import json
import random
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: module -> (files to mutate (globs, relative to the root), its own tests)
MODULES = {
    # ident: its own tests, and those of the inverse (§11.3.1) and parametric (Ch. 2) estimators
    "ident": (
        ["npqft/ident/*"],
        ["tests/test_ident.py", "tests/test_inverse.py", "tests/test_parametric.py"],
    ),
    "bounds": (["npqft/bounds/*"], ["tests/test_bounds.py"]),
    "fit": (["npqft/fit/*"], ["tests/test_fit.py"]),
    "nmp": (["npqft/nmp/*"], ["tests/test_nmp.py"]),
    "templates": (["npqft/templates/*"], ["tests/test_templates.py"]),
    # the right-hand side, its torques and the characteristic curves, against the fast
    # equation-by-equation tests (tests/test_driveline.py runs Radau references: 20-90 s each)
    "driveline": (
        ["npqft/plants/driveline/_simulate.py", "npqft/plants/driveline/_laws.py"],
        ["tests/test_driveline_rhs.py"],
    ),
}

#: the issue-17 tests added by ``--tests new`` (session 3: the first two; session 4: the
#: fit/nmp survivors' tests and tests/test_mutants_s4.py, the templates/ident/bounds gaps)
NEW_TESTS = [
    "tests/test_mutants.py",
    "tests/test_bounds_bruteforce.py",
    "tests/test_mutants_fit_nmp.py",
    "tests/test_mutants_s4.py",
]

#: functions whose every mutant runs under ``--sample`` (the ones issue 17 names): regular
#: expressions on mutmut's mangled names (``npqft.ident._smoothing.x__local_smoothing__mutmut_3``)
FOCUS = {
    "ident": [r"x__local_smoothing__"],
    # session 4 (mut2): the interval plants (Eq. 5.5 families), reached by no selected test
    # before tests/test_mutants_s4.py
    "templates": [r"x__polygon_centroid__", r"x_hull_centroid__", r"\._interval\."],
    # the right-hand side (Eq. 4.1-4.12) with its helpers and the curves of _laws.py
    "driveline": [
        r"x__make_evaluate__",
        r"x__outputs__",
        r"x__restriction_branch__",
        r"x__clutch_spring__",
        r"x__friction_torque__",
        r"x__restriction_violation__",
        r"x__switches__",
        r"\._laws\.",
    ],
    "bounds": [r"x_input_disturbance__", r"x_control_effort__"],
    # the numerical cores: Levi / Gauss-Newton (invfreqs), the discrete Hilbert transform
    # and the MP phase of a fit (issue 17 names none; session 4 chose these)
    "fit": [r"x__gauss_newton__", r"x__levi__", r"x__lstsq_real__", r"ǁ_Modelǁevaluate__"],
    "nmp": [
        r"x_discrete_hilbert__",
        r"x_hilbert_minimum_phase__",
        r"x__mp_phase_of_fit__",
        r"x__gain_sign__",
    ],
}

#: detected: a test failed, or the tests hung past mutmut's CPU limit (timeout) or crashed
DEAD = {"killed", "timeout", "segfault"}
ALIVE = {"survived", "suspicious"}


def _mutmut(workdir: Path, *args: str, check: bool = False) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("mutmut")
    return subprocess.run(
        [str(exe), *args], cwd=workdir, capture_output=True, text=True, check=check
    )


def _prepare(module: str, tests: str, workdir: Path) -> None:
    if workdir.exists():
        shutil.rmtree(workdir)
    workdir.mkdir(parents=True)
    shutil.copytree(ROOT / "npqft", workdir / "npqft", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(
        ROOT / "tests",
        workdir / "tests",
        ignore=shutil.ignore_patterns("__pycache__", "notebooks", "benchmarks", "mutation"),
    )
    globs, own = MODULES[module]
    selection = {"old": own, "new": own + NEW_TESTS, "issue17": NEW_TESTS}[tests]
    selection = [t for t in selection if (ROOT / t).exists()]
    text = (ROOT / "pyproject.toml").read_text()
    base = tomllib.loads(text).get("tool", {}).get("mutmut", {})
    cfg = dict(base)
    cfg["source_paths"] = ["npqft"]
    cfg["only_mutate"] = globs
    cfg["pytest_add_cli_args_test_selection"] = selection
    lines = [line for line in text.splitlines() if not line.startswith("[tool.mutmut]")]
    # drop the original section's body (keys up to the next table) and write ours
    out, skip = [], False
    for line in text.splitlines():
        if line.startswith("[tool.mutmut]"):
            skip = True
            continue
        if skip and line.startswith("["):
            skip = False
        if not skip:
            out.append(line)
    del lines
    out.append("[tool.mutmut]")
    for key, value in cfg.items():
        out.append(f"{key} = {json.dumps(value)}")
    (workdir / "pyproject.toml").write_text("\n".join(out) + "\n")


def _results(workdir: Path) -> dict[str, str]:
    proc = _mutmut(workdir, "results", "--all", "true")
    status = {}
    for line in proc.stdout.splitlines():
        m = re.match(r"\s*(\S+__mutmut_\d+):\s*(.+?)\s*$", line)
        if m:
            status[m.group(1)] = m.group(2)
    return status


def _summary(module, tests, note, status, tail, before=None) -> dict:
    if before is not None:  # --after: the BEFORE verdicts, survivors re-run with new tests
        status = {**before, **status}
    counts: dict[str, int] = {}
    for s in status.values():
        counts[s] = counts.get(s, 0) + 1
    killed = sum(v for k, v in counts.items() if k in DEAD)
    alive = sum(v for k, v in counts.items() if k in ALIVE)
    score = killed / (killed + alive) if killed + alive else float("nan")
    return {
        "module": module,
        "tests": tests,
        "selection": note,
        "counts": counts,
        "score": round(score, 4),
        "survived": sorted(n for n, s in status.items() if s in ALIVE),
        "no_tests": sorted(n for n, s in status.items() if s == "no tests"),
        "status": status,
        "mutmut_tail": tail,
    }


def run_module(
    module: str,
    tests: str,
    sample: float | None,
    seed: int,
    mode: str = "run",
    *,
    focus_only: bool = False,
    name: str | None = None,
    before: str | None = None,
    exclude: str | None = None,
    only: str | None = None,
) -> dict:
    """``mode``: "run" (a fresh run), "collect" (read an existing run's verdicts) or
    "after" (re-run the survivors of ``<module>-old.json``, or of ``before``, with the new
    tests; a test added cannot revive a killed mutant, so the others keep their verdicts).

    ``focus_only``: run only the mutants of the :data:`FOCUS` functions. ``name``: the
    scratch directory and JSON are ``<module>-<name>`` (default ``<module>-<tests>``).
    ``only`` (with ``focus_only``): the focus mutants whose name matches this regex.
    ``exclude`` (after mode): survivors not re-run (e.g. mutants whose function changed
    since, so that the name now denotes another mutant); they keep their old verdict.
    """
    tag = name or tests
    workdir = ROOT / "build" / "mutation" / f"{module}-{tag}"
    if mode == "collect":
        status = {n: s for n, s in _results(workdir).items() if s != "not checked"}
        out = _summary(module, tests, f"{len(status)} mutants checked (collected)", status, "")
        (workdir.parent / f"{module}-{tag}.json").write_text(json.dumps(out, indent=1))
        return out
    if mode == "after":
        src = workdir.parent / f"{module}-{before or 'old'}.json"
        old = json.loads(src.read_text())
        workdir = ROOT / "build" / "mutation" / f"{module}-{name or 'new'}"
        _prepare(module, "new", workdir)
        rerun = [
            n for n in old["survived"] + old["no_tests"] if not (exclude and re.search(exclude, n))
        ]
        if rerun:
            _mutmut(workdir, "run", "--max-children", "1", "__list_only__")
            proc = _mutmut(workdir, "run", "--max-children", "1", *rerun)
            status = {n: s for n, s in _results(workdir).items() if n in set(rerun)}
        else:
            proc, status = None, {}
        note = old["selection"] + f"; after: the {len(rerun)} survivors re-run with new tests"
        tail = proc.stdout[-400:] if proc else ""
        out = _summary(module, "new", note, status, tail, before=old["status"])
        (workdir.parent / f"{workdir.name}.json").write_text(json.dumps(out, indent=1))
        return out
    _prepare(module, tests, workdir)
    # generate the mutants and collect which tests reach which function (a filter that
    # matches nothing stops mutmut after that step)
    _mutmut(workdir, "run", "--max-children", "1", "__list_only__")
    names = sorted(_results(workdir))
    if not names:
        proc = _mutmut(workdir, "run", "--max-children", "1")
        raise RuntimeError(f"mutmut generated no mutants for {module}:\n{proc.stdout[-3000:]}")
    chosen = names
    note = f"all {len(names)} mutants"
    focus = [n for n in names if any(re.search(p, n) for p in FOCUS.get(module, []))]
    if focus_only:
        chosen = [n for n in focus if not only or re.search(only, n)]
        note = f"every mutant of the focus functions: {len(chosen)} of {len(names)}"
        if only:
            note += f" (those matching {only!r})"
    elif sample is not None:
        rest = [n for n in names if n not in set(focus)]
        k = round(sample * len(rest))
        picked = random.Random(seed).sample(rest, k)
        chosen = sorted(set(focus) | set(picked))
        note = (
            f"{len(focus)} mutants of the focus functions + {k} of the other {len(rest)} "
            f"(random {sample:.0%}, seed {seed}) = {len(chosen)} of {len(names)}"
        )
    proc = _mutmut(workdir, "run", "--max-children", "1", *chosen)
    status = {n: s for n, s in _results(workdir).items() if n in set(chosen)}
    out = _summary(module, tests, note, status, proc.stdout[-400:])
    (workdir.parent / f"{module}-{tag}.json").write_text(json.dumps(out, indent=1))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("module", choices=[*MODULES, "all", "report"])
    ap.add_argument(
        "--tests",
        choices=["old", "new", "issue17"],
        default="new",
        help="old: the module's own tests; new: + the issue-17 tests; issue17: those only",
    )
    ap.add_argument("--sample", type=float, default=None)
    ap.add_argument("--seed", type=int, default=17)
    ap.add_argument(
        "--mode",
        choices=["run", "collect", "after"],
        default="run",
        help="collect: read an existing run; after: re-run the old run's survivors with the "
        "new tests",
    )
    ap.add_argument("--focus-only", action="store_true", help="only the FOCUS functions")
    ap.add_argument("--name", default=None, help="run name (default: the --tests value)")
    ap.add_argument("--before", default=None, help="after mode: the run whose survivors re-run")
    ap.add_argument("--exclude", default=None, help="after mode: survivors (regex) not to re-run")
    ap.add_argument("--only", default=None, help="with --focus-only: a regex on the names")
    args = ap.parse_args(argv)
    if args.module == "report":
        print(report())
        return 0
    modules = list(MODULES) if args.module == "all" else [args.module]
    for m in modules:
        res = run_module(
            m,
            args.tests,
            args.sample,
            args.seed,
            args.mode,
            focus_only=args.focus_only,
            name=args.name,
            before=args.before,
            exclude=args.exclude,
            only=args.only,
        )
        brief = {k: res[k] for k in ("module", "tests", "selection", "counts", "score")}
        print(json.dumps(brief), flush=True)
    return 0


def _function_source(lines: list[str], head: str) -> list[str]:
    """The body lines of the (top-level or method) def named ``head``."""
    start = next(i for i, line in enumerate(lines) if line.lstrip().startswith(f"def {head}("))
    indent = len(lines[start]) - len(lines[start].lstrip())
    out = []
    for line in lines[start + 1 :]:
        if line.strip() and len(line) - len(line.lstrip()) <= indent:
            break
        out.append(line)
    return out


def mutant_diff(workdir: Path, name: str) -> tuple[str, str]:
    """The first changed line of a mutant, original and mutated, read from mutmut's copy."""
    import difflib

    mod, func = name.rsplit(".", 1)
    path = workdir / "mutants" / (mod.replace(".", "/") + ".py")
    if not path.exists():
        path = workdir / "mutants" / mod.replace(".", "/") / "__init__.py"
    lines = path.read_text().splitlines()
    base = func.rsplit("__mutmut_", 1)[0]
    try:
        orig = _function_source(lines, f"{base}__mutmut_orig")
        mut = _function_source(lines, func)
    except StopIteration:
        return "?", "?"
    minus = plus = ""
    for d in difflib.unified_diff(orig, mut, lineterm="", n=0):
        if d.startswith("-") and not d.startswith("---") and not minus:
            minus = d[1:].strip()
        if d.startswith("+") and not d.startswith("+++") and not plus:
            plus = d[1:].strip()
    return minus, plus


def _score(status: dict[str, str]) -> tuple[int, float, list[str]]:
    dead = sum(s in DEAD for s in status.values())
    alive = sorted(n for n, s in status.items() if s in ALIVE)
    return dead, dead / (dead + len(alive)) if dead + len(alive) else float("nan"), alive


def report(directory: Path | None = None) -> str:
    """Markdown: per module the BEFORE (own tests) and AFTER (+ issue-17 tests) scores and
    the mutants still alive after, each with its one-line diff (``mutmut show``)."""
    base = directory or ROOT / "build" / "mutation"
    lines = [
        "| module | mutants (selection) | detected before | score before | detected after | "
        "score after | alive after | no tests |",
        "|---|---|---|---|---|---|---|---|",
    ]
    alive_after: dict[str, list[str]] = {}
    for m in MODULES:
        old_p, new_p = base / f"{m}-old.json", base / f"{m}-new.json"
        if not old_p.exists():
            continue
        old = json.loads(old_p.read_text())
        new = json.loads(new_p.read_text()) if new_p.exists() else None
        n = len(old["status"])
        kb, sb, _ = _score(old["status"])
        ka, sa, alive = _score(new["status"]) if new else (None, None, _score(old["status"])[2])
        alive_after[m] = alive
        after = f"{ka} | {sa:.3f}" if new else "- | -"
        lines.append(
            f"| {m} | {n} ({old['selection']}) | {kb} | {sb:.3f} | {after} | "
            f"{len(alive)} | {len(old['no_tests'])} |"
        )
    for m, names in alive_after.items():
        wd = base / f"{m}-new"
        if not wd.exists():
            wd = base / f"{m}-old"
        lines += ["", f"### {m}: alive after ({len(names)})", ""]
        for name in names:
            minus, plus = mutant_diff(wd, name)
            short = name.replace("npqft.", "").replace("__mutmut_", "#")
            lines.append(f"- `{short}`: `{minus[:90]}` -> `{plus[:90]}`")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())
