"""Figures and JSON files of the chapter notebooks (private)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "save_figure",
    "write_json",
    "write_summary",
    "to_jsonable",
    "tf_to_json",
    "TIMING_KEYS",
]

#: Key names that hold wall-clock times; they belong in ``<name>_timings.json``, never in a
#: summary, so that the same parameters give the same summary byte for byte.
TIMING_KEYS = frozenset(
    {"seconds", "timings", "runtime_s", "run_time_s", "wall_time_s", "elapsed_s", "time_s"}
)


def tf_to_json(tf: Any) -> dict[str, list[float]]:
    """``{"num": [...], "den": [...]}``: a SISO transfer function's coefficients as plain lists.

    Examples
    --------
    >>> import control
    >>> tf_to_json(control.tf([2.0], [1.0, 3.0]))
    {'num': [2.0], 'den': [1.0, 3.0]}
    """
    return {
        "num": np.asarray(tf.num[0][0], float).tolist(),
        "den": np.asarray(tf.den[0][0], float).tolist(),
    }


def save_figure(fig, name: str, output_dir: str | Path) -> Path:
    """Save ``fig`` as ``<output_dir>/figures/<name>.png`` and return the path."""
    out = Path(output_dir) / "figures"
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.png"
    fig.savefig(path)
    return path


def to_jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and Paths into plain JSON types."""
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, Path):
        return str(value)
    return value


def write_json(data: Mapping[str, Any], path: str | Path) -> Path:
    """Write ``data`` (numpy values allowed) as indented JSON; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(to_jsonable(data), indent=2) + "\n")
    return path


def _timing_key_paths(data: Any, prefix: str = "") -> list[str]:
    if isinstance(data, Mapping):
        found = []
        for k, v in data.items():
            path = f"{prefix}.{k}" if prefix else str(k)
            if str(k) in TIMING_KEYS:
                found.append(path)
            found.extend(_timing_key_paths(v, path))
        return found
    if isinstance(data, (list, tuple)):
        return [p for i, v in enumerate(data) for p in _timing_key_paths(v, f"{prefix}[{i}]")]
    return []


def write_summary(
    summary: Mapping[str, Any],
    output_dir: str | Path,
    name: str,
    *,
    comparisons: Any = None,
    timings: Mapping[str, Any] | None = None,
) -> Path:
    """Write a chapter's ``<name>_summary.json`` (and ``<name>_timings.json``); return its path.

    The summary holds only what the parameters and data determine, so a re-run with the same
    parameters writes the same file byte for byte; wall-clock times go to the separate
    timings file (same key layout, e.g. ``{"monte_carlo": {"seconds": 12.3}}``).

    Parameters
    ----------
    summary : mapping
        The chapter's results (numpy values allowed). Must not contain a timing key
        (:data:`TIMING_KEYS`) or a ``"comparisons"`` key.
    output_dir : str or Path
        The chapter's output folder.
    name : str
        File stem, e.g. ``"ch07"`` gives ``ch07_summary.json``.
    comparisons : iterable of comparison rows, optional
        The chapter's thesis comparisons (:func:`npqft.report.compare` rows), stored as
        ``summary["comparisons"]`` by :func:`npqft.report.comparison_records` with their
        verdicts.
    timings : mapping, optional
        Wall-clock seconds, written to ``<name>_timings.json``.

    Raises
    ------
    ValueError
        If ``summary`` carries a timing key or its own ``"comparisons"``.
    """
    from ._compare import comparison_records

    bad = _timing_key_paths(summary)
    if bad:
        raise ValueError(
            f"summary: wall-clock keys {bad} make re-runs differ; pass them as timings= "
            f"(written to {name}_timings.json)"
        )
    data = dict(summary)
    if comparisons is not None:
        if "comparisons" in data:
            raise ValueError("summary: has its own 'comparisons'; pass the rows as comparisons=")
        data["comparisons"] = comparison_records(comparisons)
    out = Path(output_dir)
    path = write_json(data, out / f"{name}_summary.json")
    timing_path = out / f"{name}_timings.json"
    if timings is not None:
        write_json(timings, timing_path)
    elif timing_path.exists():
        timing_path.unlink()
    return path
