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
    "FIGURE_DPI",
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


#: Resolution of every saved figure (dots per inch), whatever the backend's default.
FIGURE_DPI = 150

#: ``savefig`` metadata per format: no software version or date, so that the same figure
#: gives the same file byte for byte on every run (and every matplotlib release of a run).
_NO_METADATA = {
    "png": {"Software": None},
    "svg": {"Creator": None, "Date": None, "Format": None, "Type": None},
    "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
}


def save_figure(fig, name: str, output_dir: str | Path, *, format: str = "png") -> Path:
    """Save ``fig`` as ``<output_dir>/figures/<name>.<format>`` and return the path.

    The file is deterministic: a fixed resolution (:data:`FIGURE_DPI`), no version or date
    in its metadata and, for SVG, a fixed ``svg.hashsalt`` (the ids of its elements), so a
    re-run with the same parameters writes the same bytes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    name : str
        File stem, e.g. ``"fig10_5"`` (no folder, no extension).
    output_dir : str or Path
        The chapter's output folder; the figure goes into its ``figures/`` subfolder.
    format : {"png", "svg", "pdf"}

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile, matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots(); _ = ax.plot([0, 1], [0, 1])
    >>> d = tempfile.mkdtemp()
    >>> a = save_figure(fig, "line", d).read_bytes(); b = save_figure(fig, "line", d).read_bytes()
    >>> a == b, b"Matplotlib" in a
    (True, False)
    >>> plt.close(fig)
    """
    import matplotlib

    if format not in _NO_METADATA:
        raise ValueError(f"format must be one of {sorted(_NO_METADATA)}, got {format!r}")
    if not isinstance(name, str) or not name or Path(name).name != name:
        raise ValueError(f"name must be a file stem such as 'fig10_5' (no folder), got {name!r}")
    if not hasattr(fig, "savefig"):
        raise TypeError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")
    out = Path(output_dir) / "figures"
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.{format}"
    with matplotlib.rc_context({"svg.hashsalt": "npqft", "pdf.compression": 6}):
        fig.savefig(path, format=format, dpi=FIGURE_DPI, metadata=_NO_METADATA[format])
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
    path.write_text(json.dumps(to_jsonable(data), indent=2) + "\n", encoding="utf-8")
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
