"""The chapters' data parameters turned into records: :func:`load_data` (issue 9).

Every chapter that reads measured data takes the same parameters (:data:`DATA_PARAMS`,
declared by :func:`npqft.chapters.data_params`) with one meaning everywhere:

``data_file``
    CSV, Parquet, MAT or NPZ file. A relative path is looked up in the working directory
    first, then in the project's ``data/`` folder (``npqft.paths.data_dir``).
``input``, ``output``
    Column (CSV/Parquet) or variable (MAT/NPZ) name, or an integer column: of the one
    matrix of a MAT/NPZ file, or the position of a CSV/Parquet column.
``time`` or ``dt``
    The time column (name), or the sample interval in seconds. With neither, the chapter
    works in normalised frequency: ``dt = 1`` and every label says *rad/sample*.
``record``
    Column whose values tell records apart (optional).
``segments``
    Split each record into this many records of equal length (optional).
``freqs``
    Frequencies to estimate at (used by the chapter, not by the loader).
``detrend``
    ``"mean"``, ``"linear"`` or None: removed from ``u`` and ``y`` of each record.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._params import ParameterError, bad_value

__all__ = ["ChapterData", "load_data", "resolve_data_file"]


def _get(params: Any, name: str, default: Any = None) -> Any:
    if isinstance(params, Mapping):
        return params.get(name, default)
    return getattr(params, name, default)


def resolve_data_file(data_file: str | Path, chapter: str = "data") -> Path:
    """The path of ``data_file``: as given, else relative to the project's ``data/``.

    Raises
    ------
    ParameterError
        If the file is in neither place (the message says where it was looked for).

    Examples
    --------
    >>> resolve_data_file("daisy/robot_arm_dat.mat").name
    'robot_arm_dat.mat'
    """
    from ..paths import data_dir

    p = Path(str(data_file)).expanduser()
    if p.exists():
        return p.resolve()
    if not p.is_absolute() and (data_dir() / p).exists():
        return (data_dir() / p).resolve()
    raise ParameterError(
        bad_value(
            chapter,
            "data_file",
            str(data_file),
            f"an existing file (looked in {Path.cwd()} and in the project's data folder "
            f"{data_dir()})",
        )
    )


@dataclass(frozen=True)
class ChapterData:
    """Records of a chapter, loaded from its data parameters.

    Attributes
    ----------
    records : list of npqft.io.Record
        After ``segments`` and ``detrend``.
    dt : float
        Sample interval: seconds, or 1 in normalised frequency.
    normalised : bool
        True without ``time`` and ``dt``: frequencies are in rad/sample.
    freq_unit, time_unit : str
        ``"rad/s"``/``"s"`` or ``"rad/sample"``/``"samples"``: put them in every label.
    input_name, output_name : str
        What the input and output are (column names, or ``column i``).
    units : dict
        Units found in the column names (``"u"``, ``"y"``, ``"t"``).
    source : Path
    description : str
        One line: file, records, samples, sampling, what was removed.
    """

    records: list
    dt: float
    normalised: bool
    freq_unit: str
    time_unit: str
    input_name: str
    output_name: str
    source: Path
    description: str
    units: dict = field(default_factory=dict)

    @property
    def n_records(self) -> int:
        """Number of records."""
        return len(self.records)

    @property
    def n_samples(self) -> int:
        """Samples of the shortest record."""
        return min(r.n_samples for r in self.records)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(u, y)``, records × samples, each record cut to the shortest one."""
        n = self.n_samples
        return (
            np.stack([r.u[:n] for r in self.records]),
            np.stack([r.y[:n] for r in self.records]),
        )

    @property
    def names(self) -> list[str]:
        """Record names."""
        return [r.name for r in self.records]

    def nyquist(self) -> float:
        """The Nyquist frequency ``π / dt`` (in :attr:`freq_unit`)."""
        return float(np.pi / self.dt)


def _column_names(path: Path, fmt: str) -> list[str]:
    import pandas as pd

    if fmt == "csv":
        from ..io._load import _other_separator

        head = pd.read_csv(path, nrows=0)
        sep = _other_separator(head)  # a ';' or tab file, as load_records reads it
        return [str(c) for c in (pd.read_csv(path, nrows=0, sep=sep) if sep else head).columns]
    return [str(c) for c in pd.read_parquet(path).columns]


def _pick(chapter: str, name: str, value: Any, columns: list[str]) -> str:
    """A CSV/Parquet column named by ``value`` (name, or integer position)."""
    if isinstance(value, int):
        if not 0 <= value < len(columns):
            raise ParameterError(
                bad_value(
                    chapter,
                    name,
                    value,
                    f"a column index 0..{len(columns) - 1} or a name "
                    f"(the file has columns {columns})",
                )
            )
        return columns[value]
    return str(value)


def _names_in_file(path: Path, fmt: str) -> list[str]:
    """Column names (CSV, Parquet) or top-level variable names (NPZ, MAT) of a file."""
    if fmt in {"csv", "parquet"}:
        return _column_names(path, fmt)
    try:
        if fmt == "npz":
            with np.load(path, allow_pickle=False) as z:
                return list(z.files)
        from scipy import io as sio

        return [name for name, _, _ in sio.whosmat(path)]
    except Exception:  # an unreadable file is reported by load_records with its reason
        return []


def _time_column(path: Path, fmt: str) -> str | None:
    """A column or variable named like a time axis (``t``, ``time``, ``Time [s]``), if any."""
    from ..io._load import _split_unit

    names = _names_in_file(path, fmt)
    return next((n for n in names if _split_unit(n)[0].strip().lower() in {"t", "time"}), None)


def _load(chapter: str, path: Path, params: Any):
    from ..io import load_records
    from ..io._load import _infer_format

    inp, out = _get(params, "input", 0), _get(params, "output", 1)
    time, dt, record = _get(params, "time"), _get(params, "dt"), _get(params, "record")
    normalised = time is None and dt is None
    dt_load = 1.0 if normalised else dt
    fmt = _infer_format(path, None)
    found = _time_column(path, fmt) if normalised else None
    if found is not None and found not in {str(inp), str(out)}:
        # the file says how it was sampled: working in rad/sample would put every
        # frequency of the page off by the sampling rate without a word
        raise ParameterError(
            f"{chapter}: parameter time is None and dt is None, but {path.name} has a time "
            f"{'column' if fmt in {'csv', 'parquet'} else 'variable'} {found!r}: pass "
            f"-p time {found!r} (or -p dt <seconds>) to use it; to ignore it, pass -p dt 1 "
            f"(one sample taken as 1 s)"
        )
    if fmt in {"csv", "parquet"}:
        cols = _column_names(path, fmt)
        u, y = _pick(chapter, "input", inp, cols), _pick(chapter, "output", out, cols)
        recs = load_records(
            path, t=time, u=u, y=y, record=record, dt=dt_load if time is None else dt
        )
        return recs, u, y, normalised
    if isinstance(inp, int) != isinstance(out, int):
        raise ParameterError(
            bad_value(
                chapter,
                "output",
                out,
                "of the same kind as input (both names of "
                "variables, or both column indices of the file's one matrix)",
            )
        )
    if isinstance(inp, int):
        recs = load_records(path, t=time, dt=dt_load if time is None else dt, columns=(inp, out))
        return recs, f"column {inp}", f"column {out}", normalised
    recs = load_records(path, t=time, u=inp, y=out, dt=dt_load if time is None else dt)
    return recs, inp, out, normalised


def _segment(records: list, n: int | None) -> list:
    from ..io import Record

    if not n or n == 1:
        return records
    out = []
    for r in records:
        m = r.n_samples // n
        for k in range(n):
            s = slice(k * m, (k + 1) * m)
            out.append(
                Record(
                    r.t[s],
                    r.u[s],
                    r.y[s],
                    name=f"{r.name}#{k + 1}",
                    units=r.units,
                    meta=r.meta,
                    min_length=8,
                )
            )
    return out


def _detrend(records: list, how: str | None) -> list:
    from scipy import signal

    from ..io import Record

    if how is None:
        return records
    kind = "constant" if how == "mean" else "linear"
    return [
        Record(
            r.t,
            signal.detrend(r.u, type=kind),
            signal.detrend(r.y, type=kind),
            name=r.name,
            units=r.units,
            meta=r.meta,
            min_length=8,
        )
        for r in records
    ]


def load_data(params: Any, chapter: str | None = None) -> ChapterData:
    """Load a chapter's records from its data parameters (one meaning in every chapter).

    Parameters
    ----------
    params : npqft.chapters.Params or mapping
        Holds ``data_file``, ``input``, ``output``, ``time``, ``dt``, ``record``,
        ``segments``, ``detrend`` (missing ones take the :func:`data_params` defaults).
    chapter : str, optional
        Start of the messages (default ``"data"``).

    Returns
    -------
    ChapterData

    Raises
    ------
    ParameterError
        ``data_file`` missing, a column index out of range, ``segments`` leaving records
        shorter than 8 samples; file problems (:class:`npqft.io.RecordError`, naming the
        variables or columns of the file) are re-raised as ParameterError with the
        chapter in front.

    Examples
    --------
    >>> d = load_data({"data_file": "daisy/robot_arm_dat.mat", "input": 0, "output": 1})
    >>> d.n_records, d.n_samples, d.freq_unit
    (1, 1024, 'rad/sample')
    """
    from ..io import RecordError

    chapter = chapter or "data"
    data_file = _get(params, "data_file")
    if data_file is None:
        raise ParameterError(
            bad_value(chapter, "data_file", None, "a data file (CSV, Parquet, MAT or NPZ)")
        )
    path = resolve_data_file(data_file, chapter)
    try:
        recs, u_name, y_name, normalised = _load(chapter, path, params)
        segments = _get(params, "segments")
        if segments and recs[0].n_samples // segments < 8:
            raise ParameterError(
                bad_value(
                    chapter,
                    "segments",
                    segments,
                    f"at most {recs[0].n_samples // 8} "
                    f"(records of {recs[0].n_samples} samples, >= 8 per segment)",
                )
            )
        recs = _detrend(_segment(recs, segments), _get(params, "detrend", "mean"))
    except (RecordError, ValueError, TypeError, KeyError) as exc:
        if isinstance(exc, ParameterError):
            raise
        # the library's keyword names (t=, u=, y=) are the chapter parameters time, input,
        # output here
        text = str(exc).replace(
            "Pass t=, u=, y= to name", "Pass -p time, -p input, -p output to name"
        )
        raise ParameterError(
            f"{chapter}: cannot load data_file {str(data_file)!r}: {text}"
        ) from None
    dt = recs[0].dt
    freq_unit, time_unit = ("rad/sample", "samples") if normalised else ("rad/s", "s")
    n = [r.n_samples for r in recs]
    sampling = (
        "no time column or dt given: normalised frequency (rad/sample)"
        if normalised
        else f"sampled every {dt:g} s"
    )
    removed = {"mean": "means removed", "linear": "linear trends removed"}.get(
        _get(params, "detrend", "mean"), "nothing removed"
    )
    desc = (
        f"{path.name}: input {u_name}, output {y_name}; {len(recs)} record(s) of "
        f"{min(n)}{'' if min(n) == max(n) else f'-{max(n)}'} samples, {sampling}; {removed}"
    )
    return ChapterData(
        records=recs,
        dt=float(dt),
        normalised=normalised,
        freq_unit=freq_unit,
        time_unit=time_unit,
        input_name=str(u_name),
        output_name=str(y_name),
        source=path,
        description=desc,
        units=dict(recs[0].units),
    )
