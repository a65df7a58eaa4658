"""Loaders: CSV, Parquet, MATLAB (v5/v7, dSPACE ControlDesk) and NPZ files to records."""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ._record import Record, RecordError

__all__ = ["load_records"]


_UNIT_RE = re.compile(r"^\s*(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")


def _split_unit(column: str) -> tuple[str, str | None]:
    m = _UNIT_RE.match(column)
    return (m.group("name"), m.group("unit")) if m else (column.strip(), None)


def _infer_format(path: Path, fmt: str | None) -> str:
    if fmt is not None:
        f = fmt.lower().lstrip(".")
        if f not in {"csv", "parquet", "mat", "npz"}:
            raise ValueError(f"format must be one of 'csv', 'parquet', 'mat', 'npz', got {fmt!r}")
        return f
    ext = path.suffix.lower().lstrip(".")
    table = {
        "csv": "csv",
        "txt": "csv",
        "parquet": "parquet",
        "pq": "parquet",
        "mat": "mat",
        "npz": "npz",
    }
    if ext not in table:
        raise ValueError(
            f"{path}: cannot tell the format from the extension {path.suffix!r}; "
            "pass format='csv' | 'parquet' | 'mat' | 'npz'"
        )
    return table[ext]


def load_records(
    path: str | Path,
    *,
    format: str | None = None,
    t: str | None = "t",
    u: str = "u",
    y: str = "y",
    record: str | None = None,
    dt: float | None = None,
    units: Mapping[str, str] | None = None,
    columns: tuple[int, int] | None = None,
    layout: str = "auto",
    min_length: int = 8,
) -> list[Record]:
    """Read and validate input/output records from a file.

    Parameters
    ----------
    path : str or Path
        A ``.csv``, ``.parquet``, ``.mat`` or ``.npz`` file.
    format : {"csv", "parquet", "mat", "npz"}, optional
        Overrides the format inferred from the extension.
    t, u, y : str
        Column (CSV/Parquet) or variable (MAT/NPZ) names of time, input and output.
        Column names may carry units in brackets, ``"u [N m]"``; give either the bare
        name (``"u"``) or the whole header. ``t=None`` means there is no time column:
        then ``dt`` is required.
    record : str, optional
        CSV/Parquet: name of a column whose values split the rows into records. By
        default a column named ``"record"`` is used if there is one, else the file is
        one record; a name given explicitly must exist. Ignored for MAT/NPZ, where a 2-D
        ``u`` and ``y`` hold many records (see ``layout``).
    dt : float, optional
        Sampling interval in seconds when there is no time series (or to override it).
    units : dict, optional
        Units for ``"t"``, ``"u"``, ``"y"``; those found in column names are kept too.
    columns : (int, int), optional
        MAT/NPZ: read u and y as these columns of the single 2-D matrix in the file
        (e.g. ``(0, 1)`` for a DaISy data set stored as one samples × 2 matrix).
    layout : {"auto", "records_x_samples", "samples_x_records"}
        MAT/NPZ: orientation of 2-D ``u`` and ``y``. ``"auto"`` uses the length of ``t``
        when there is one, and otherwise takes the longer axis as samples (a file of
        fewer samples than records must say so explicitly).
    min_length : int
        Minimum number of samples per record.

    Returns
    -------
    list of Record
        One per record, named ``<file stem>`` or ``<file stem>/<record id>``.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    RecordError
        If a record fails validation; the message names the file and the record.

    Examples
    --------
    >>> recs = load_records("data/daisy/robot_arm_dat.mat", t=None, dt=1.0,
    ...                     columns=(0, 1))  # doctest: +SKIP
    """
    if not isinstance(path, (str, Path)):
        raise TypeError(f"path must be a str or pathlib.Path, got {type(path).__name__}")
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"data file not found: {p}")
    fmt = _infer_format(p, format)
    if dt is not None:
        try:
            dt = float(dt)
        except (TypeError, ValueError):
            raise TypeError(f"dt must be a number of seconds, got {dt!r}") from None
        if not np.isfinite(dt) or dt <= 0:
            raise ValueError(f"dt must be a finite number > 0 s, got {dt!r}")
    if columns is not None:
        ok = (
            isinstance(columns, (tuple, list))
            and len(columns) == 2
            and all(isinstance(c, (int, np.integer)) and not isinstance(c, bool) for c in columns)
        )
        if not ok:
            raise TypeError(f"columns must be a pair of column indices (i, j), got {columns!r}")
        columns = (int(columns[0]), int(columns[1]))
    if layout not in {"auto", "records_x_samples", "samples_x_records"}:
        raise ValueError(
            f"layout must be 'auto', 'records_x_samples' or 'samples_x_records', got {layout!r}"
        )
    unit_map = dict(units or {})
    kw = dict(
        t=t, u=u, y=y, dt=dt, units=unit_map, min_length=min_length, columns=columns, layout=layout
    )
    if fmt in {"csv", "parquet"}:
        return _load_table(p, fmt, record=record, **kw)
    if fmt == "npz":
        return _from_arrays(p, _read_npz(p), **kw)
    return _from_arrays(p, _read_mat(p, t=t, u=u, y=y), **kw)


def _load_table(p: Path, fmt: str, *, record, t, u, y, dt, units, min_length, columns, layout):
    import pandas as pd

    try:
        df = pd.read_csv(p) if fmt == "csv" else pd.read_parquet(p)
        sep = _other_separator(df) if fmt == "csv" else None
        if sep is not None:  # e.g. a European spreadsheet export: ';' and decimal commas
            df = pd.read_csv(p, sep=sep, decimal="," if sep == ";" else ".")
    except Exception as exc:
        raise RecordError(f"{p}: cannot read {fmt.upper()} file ({exc})") from None
    bare = {}
    for col in df.columns:
        name, unit = _split_unit(str(col))
        bare[name] = col
        bare.setdefault(str(col), col)
        if unit is not None:
            for key, want in (("t", t), ("u", u), ("y", y)):
                if want in (name, str(col)):
                    units.setdefault(key, unit)
    need = [c for c in (t, u, y) if c is not None]
    missing = [c for c in need if c not in bare]
    if missing:
        raise RecordError(
            f"{p}: column(s) {missing} not found; the file has columns "
            f"{[str(c) for c in df.columns]}. "
            "Pass t=, u=, y= to name the right ones"
        )
    if t is None and dt is None:
        raise ValueError(f"{p}: t=None needs dt (the sampling interval in seconds)")
    if record is not None and record not in bare:
        raise RecordError(
            f"{p}: record column {record!r} not found; the file has columns "
            f"{[str(c) for c in df.columns]}"
        )
    rec_col = record if record is not None else ("record" if "record" in bare else None)
    groups = (
        [(str(k), g) for k, g in df.groupby(bare[rec_col], sort=False)]
        if rec_col is not None
        else [(None, df)]
    )
    out = []
    for key, g in groups:
        name = p.stem if key is None else f"{p.stem}/{key}"
        uu = _numeric(p, name, g, bare[u], "u")
        yy = _numeric(p, name, g, bare[y], "y")
        if t is not None and dt is None:
            tt = _numeric(p, name, g, bare[t], "t")
        else:
            tt = np.arange(uu.size) * dt
        out.append(_record(p, name, tt, uu, yy, units, min_length))
    return out


def _other_separator(df) -> str | None:
    """';' or a tab when a CSV read with ',' came out as one column whose header has it."""
    if df.shape[1] != 1:
        return None
    head = str(df.columns[0])
    return next((c for c in (";", "\t") if c in head), None)


def _numeric(p: Path, name: str, g, col, key: str) -> np.ndarray:
    """Column ``col`` of group ``g`` as floats; text that is not a number is an error naming
    the text and the sample (not a NaN reported as "non-finite")."""
    import pandas as pd

    raw = g[col]
    out = pd.to_numeric(raw, errors="coerce")
    text = out.isna().to_numpy() & raw.notna().to_numpy()
    if text.any():
        k = int(np.flatnonzero(text)[0])
        raise RecordError(
            f"{p}: record {name!r}: {key} (column {str(col)!r}) holds text that is not a "
            f"number, {str(raw.iloc[k])!r} at sample {k}"
            f"{f' and {int(text.sum()) - 1} more' if text.sum() > 1 else ''}; a decimal "
            f"comma? save the file with decimal points, or fix the entries"
        )
    return out.to_numpy(float)


def _record(p, name, tt, uu, yy, units, min_length):
    return Record(
        t=tt,
        u=uu,
        y=yy,
        name=name,
        units=dict(units),
        meta={"source": str(p)},
        min_length=min_length,
    )


def _read_npz(p: Path) -> dict[str, np.ndarray]:
    """The arrays of an NPZ file, or a RecordError naming the file and what it is instead."""
    import zipfile

    with open(p, "rb") as fh:
        head = fh.read(4)
    if head != b"PK\x03\x04":
        what = "an empty file" if not head else f"a file starting with {head!r}"
        raise RecordError(
            f"{p}: not an NPZ file (an NPZ is a zip archive of .npy arrays, written by "
            f"numpy.savez; this is {what}); for a text table name it .csv or pass format='csv'"
        )
    try:
        with np.load(p, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (zipfile.BadZipFile, EOFError, OSError) as exc:
        raise RecordError(
            f"{p}: damaged or truncated NPZ file ({exc}); write it again with numpy.savez"
        ) from None
    except ValueError as exc:
        if "pickle" in str(exc):
            raise RecordError(
                f"{p}: the NPZ holds Python objects (object arrays), which are not read for "
                f"safety; save the signals as numeric arrays (numpy.savez(path, u=u, y=y))"
            ) from None
        raise RecordError(f"{p}: cannot read NPZ file ({exc})") from None


def _read_mat(p: Path, *, t, u, y) -> dict[str, np.ndarray]:
    from scipy import io as sio

    try:
        raw = sio.loadmat(p, squeeze_me=True, struct_as_record=False)
    except NotImplementedError:
        raise RecordError(
            f"{p}: MATLAB v7.3 (HDF5) files are not supported; save with -v7 or export CSV"
        ) from None
    except Exception as exc:
        raise RecordError(f"{p}: cannot read MAT file ({exc})") from None
    data = {k: v for k, v in raw.items() if not k.startswith("__")}
    # dSPACE ControlDesk export: a struct with X (time) and Y (array of structs Name/Data).
    for value in list(data.values()):
        if hasattr(value, "X") and hasattr(value, "Y"):
            x = value.X[0] if np.ndim(value.X) and np.size(value.X) > 1 else value.X
            ys = np.atleast_1d(value.Y)
            flat = {"t": np.asarray(x.Data)}
            for entry in ys:
                nm = str(entry.Name).split("/")[-1].strip('"')
                flat[nm] = np.asarray(entry.Data)
                flat[str(entry.Name)] = flat[nm]
            if t is not None and t not in flat:
                flat[t] = flat["t"]
            return flat
    out = {}
    for k, v in data.items():  # every variable: messages can say what a wrong one is
        try:
            out[k] = v if isinstance(v, np.ndarray) else np.asarray(v)
        except (TypeError, ValueError):
            out[k] = np.asarray(None, dtype=object)
    return out


def _kind(value) -> str:
    """How a file variable can be used: "signal", "scalar", "complex" or "non-numeric"."""
    a = np.asarray(value) if not isinstance(value, np.ndarray) else value
    if a.dtype == object or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        return "non-numeric"
    if np.iscomplexobj(a):
        return "complex"
    return "scalar" if a.size <= 1 else "signal"


def _inventory(data) -> str:
    """The variables of a file with their shape or kind, for messages."""
    parts = []
    for k in sorted(data):
        kind = _kind(data[k])
        what = str(np.shape(data[k])) if kind == "signal" else kind
        if kind == "complex":
            what = f"complex {np.shape(data[k])}"
        parts.append(f"{k} {what}")
    return ", ".join(parts) if parts else "no variables"


def _variable(p: Path, data, name: str, role: str) -> np.ndarray:
    """The real numeric array ``data[name]`` or a RecordError saying what it is instead."""
    hint = "Pass u=, y= (and t=) to name the right ones, or columns=(i, j) for one matrix"
    if name not in data:
        raise RecordError(
            f"{p}: {role} variable {name!r} not found; the file holds {_inventory(data)}. {hint}"
        )
    kind = _kind(data[name])
    v = np.asarray(data[name])
    if kind == "non-numeric":
        raise RecordError(
            f"{p}: {role} variable {name!r} is not numeric (it holds {v.dtype} data, e.g. "
            f"text or a struct); the file holds {_inventory(data)}. {hint}"
        )
    if kind == "complex":
        raise RecordError(
            f"{p}: {role} variable {name!r} holds complex values; records are real "
            f"time-domain signals (nothing is truncated silently: save the real signal, or "
            f"load it yourself and pass its real part to Record)"
        )
    if kind == "scalar":
        raise RecordError(
            f"{p}: {role} variable {name!r} is a scalar ({v.ravel()[0]!r}), not a signal; "
            f"the file holds {_inventory(data)}. {hint}"
        )
    return v.astype(float)


def _time_variable(p: Path, data, t, dt, matrix: str | None = None):
    """The time variable, None when dt is given (it overrides), or an error listing variables.

    ``matrix``: the name of the one matrix ``columns=`` reads, whose time column (if any)
    cannot be named: the message then says to pass ``dt``.
    """
    if dt is not None:
        return None
    if t is None:
        raise ValueError(f"{p}: t=None needs dt (the sampling interval in seconds)")
    if t not in data:
        how = (
            f"a time column of the matrix {matrix!r} cannot be named: read its sampling "
            f"interval off that column and pass it as dt"
            if matrix is not None
            else "or t= to name it"
        )
        raise ValueError(
            f"{p}: no time variable {t!r} in the file; pass dt (seconds), {how} "
            f"(the file holds {_inventory(data)})"
        )
    return _variable(p, data, t, "time")


def _from_arrays(p: Path, data, *, t, u, y, dt, units, min_length, columns, layout):
    if columns is not None:
        mats = {k: v for k, v in data.items() if _kind(v) == "signal" and np.ndim(v) == 2}
        if len(mats) != 1:
            raise RecordError(
                f"{p}: columns= needs exactly one real 2-D matrix in the file, found "
                f"{ {k: v.shape for k, v in mats.items()} }; the file holds {_inventory(data)}"
            )
        ((mname, mat),) = mats.items()
        mat = np.asarray(mat, dtype=float)
        ncol = mat.shape[1]
        if not all(0 <= c < ncol for c in columns):
            raise RecordError(
                f"{p}: columns={columns} out of range for {mname!r} of shape {mat.shape}"
            )
        uu, yy = mat[:, columns[0]], mat[:, columns[1]]
        tt = _time_variable(p, data, t, dt, matrix=mname)
        return _records_from_2d(p, tt, uu[None, :], yy[None, :], dt, units, min_length)
    missing = [n for n in (u, y) if n not in data]
    if missing:
        raise RecordError(
            f"{p}: variable(s) {missing} not found; the file holds {sorted(data)} "
            f"({_inventory(data)}). Pass u=, y= (and t=) to name the right ones, or "
            f"columns=(i, j) for one matrix"
        )
    uu = _variable(p, data, u, "input")
    yy = _variable(p, data, y, "output")
    tt = _time_variable(p, data, t, dt)
    if uu.shape != yy.shape:
        raise RecordError(
            f"{p}: {u!r} and {y!r} must have the same shape, got {uu.shape} and {yy.shape}"
        )
    if uu.ndim == 1:
        uu, yy = uu[None, :], yy[None, :]
    elif uu.ndim == 2:
        if layout == "samples_x_records":
            flip = True
        elif layout == "records_x_samples":
            flip = False
        elif tt is not None and np.size(tt) in uu.shape:
            flip = np.size(tt) == uu.shape[0] != uu.shape[1]
        else:
            flip = uu.shape[0] > uu.shape[1]  # the longer axis holds the samples
        if flip:
            uu, yy = uu.T, yy.T
    else:
        raise RecordError(
            f"{p}: {u!r} must be 1-D or 2-D (records × samples), got shape {uu.shape}"
        )
    return _records_from_2d(p, tt, uu, yy, dt, units, min_length)


def _records_from_2d(p, tt, uu, yy, dt, units, min_length):
    n_rec, n = uu.shape
    if dt is not None or tt is None:
        tt = np.arange(n) * dt
    tt = np.asarray(tt, dtype=float).ravel()
    out = []
    for i in range(n_rec):
        name = p.stem if n_rec == 1 else f"{p.stem}/{i}"
        out.append(_record(p, name, tt, uu[i], yy[i], units, min_length))
    return out


# --------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------
