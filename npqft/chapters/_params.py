"""Parameter schemas of the chapter notebooks: one declaration per notebook (issue 9).

A :class:`Schema` is the list of a notebook's parameters (:class:`Param`: name, type,
default, help and the check of its meaning). It is used three times, with the same
messages (all made by :func:`bad_value` and :func:`unknown_names`):

* by the notebook, in the cell right after its ``parameters`` cell
  (``params = chapters.check("ch07", globals())``),
* by ``npqft list`` (the types, defaults and help) and ``npqft run`` (names and values),
* by ``python -m npqft.chapters write-cells``, which writes the ``parameters`` cell from
  :meth:`Schema.parameters_cell`.
"""

from __future__ import annotations

import ast
import math
import types
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "Param",
    "Params",
    "Schema",
    "ParameterError",
    "DATA_PARAMS",
    "data_params",
    "run_params",
    "bad_value",
    "unknown_names",
    "increasing",
    "grid3",
    "pair",
]

TYPES = ("float", "int", "bool", "str", "list", "int|str")
OPTIONAL = ("float|None", "int|None", "str|None", "list|None")
_IPYTHON = frozenset({"In", "Out", "get_ipython", "exit", "quit", "open"})


class ParameterError(ValueError):
    """A chapter parameter with an unknown name or a value of the wrong type or meaning."""


def bad_value(chapter: str, name: str, value: Any, expected: str) -> str:
    """The one message for a bad value (used by the notebooks and the CLI alike).

    Examples
    --------
    >>> bad_value("ch07", "dt", 2.5, "a float > 0")
    'ch07: parameter dt must be a float > 0, got 2.5'
    """
    return f"{chapter}: parameter {name} must be {expected}, got {value!r}"


def unknown_names(chapter: str, names: Iterable[str], known: Iterable[str]) -> str:
    """The one message for unknown parameter names, listing the known ones.

    Examples
    --------
    >>> unknown_names("ch04", ["dtt"], ["dt", "fast"])
    "ch04: unknown parameter 'dtt'; known parameters: dt, fast"
    """
    names = sorted(names)
    what = "parameter" if len(names) == 1 else "parameters"
    listed = ", ".join(repr(n) for n in names)
    return f"{chapter}: unknown {what} {listed}; known parameters: {', '.join(sorted(known))}"


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


@dataclass(frozen=True)
class Param:
    """One notebook parameter.

    Parameters
    ----------
    name : str
        Python name of the parameter (a global of the notebook).
    type : str
        ``"float"``, ``"int"``, ``"bool"``, ``"str"``, ``"list"``, ``"int|str"`` or an
        optional form ``"float|None"``, ``"int|None"``, ``"str|None"``, ``"list|None"``.
    default : object
        Default value (written into the ``parameters`` cell).
    help : str
        One-line meaning (the comment in the ``parameters`` cell).
    low, high : float, optional
        Bounds of a number (inclusive; exclusive with ``strict=True``).
    choices : sequence, optional
        Allowed values.
    check : callable, optional
        ``check(value) -> str | None``: what was expected (``"increasing positive
        numbers"``) if the value is wrong, else None. For lists it sees the whole list.
    items : str, optional
        Element type of a list (``"float"``, ``"int"``, ``"str"``), checked element-wise.
    strict : bool
        Exclusive bounds.
    finite : bool
        Floats reject inf and nan (default).

    Examples
    --------
    >>> p = Param("dt", "float", 0.01, "sample time, s", low=0, strict=True)
    >>> p.validate("ch", 1)
    1.0
    >>> p.validate("ch", -1.0)
    Traceback (most recent call last):
    ...
    npqft.chapters._params.ParameterError: ch: parameter dt must be a float > 0, got -1.0
    """

    name: str
    type: str
    default: Any
    help: str
    low: float | None = None
    high: float | None = None
    choices: Sequence[Any] | None = None
    check: Callable[[Any], str | None] | None = None
    items: str | None = None
    strict: bool = False
    finite: bool = True

    def __post_init__(self) -> None:
        if self.type not in TYPES + OPTIONAL:
            raise ValueError(f"Param {self.name}: type must be one of {TYPES + OPTIONAL}")
        if not self.name.isidentifier():
            raise ValueError(f"Param name must be a Python identifier, got {self.name!r}")

    # -- the expected-value phrase of the messages ------------------------------------
    def expected(self) -> str:
        """What a valid value is, in words (the end of every message about this name)."""
        base = self.type.removesuffix("|None")
        if self.choices is not None:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        elif base == "int|str":
            text = "an integer or a name"
        elif base == "list":
            text = f"a list of {self.items}s" if self.items else "a list"
        else:
            text = {"float": "a float", "int": "an integer", "bool": "True or False"}.get(
                base, "a string"
            )
        lo, hi = self.low, self.high
        ge, le = (">", "<") if self.strict else (">=", "<=")
        if lo is not None and hi is not None:
            text += f" in {'(' if self.strict else '['}{lo:g}, {hi:g}{')' if self.strict else ']'}"
        elif lo is not None:
            text += f" {ge} {lo:g}"
        elif hi is not None:
            text += f" {le} {hi:g}"
        if self.type.endswith("|None"):
            text += " (or None)"
        return text

    def _scalar(self, base: str, v: Any) -> tuple[bool, Any]:
        if base == "bool":
            return isinstance(v, bool), v
        if base == "int":
            return _is_int(v), v
        if base == "float":
            ok = _is_number(v) and (not self.finite or math.isfinite(v))
            return ok, float(v) if ok else v
        if base == "str":
            return isinstance(v, str), v
        if base == "int|str":
            return _is_int(v) or isinstance(v, str), v
        return True, v

    def _in_bounds(self, v: Any) -> bool:
        if not _is_number(v):
            return True
        if self.low is not None and (v <= self.low if self.strict else v < self.low):
            return False
        return not (self.high is not None and (v >= self.high if self.strict else v > self.high))

    def validate(self, chapter: str, value: Any) -> Any:
        """The value, converted (ints to float for a float, tuples to lists), or raise.

        Raises
        ------
        ParameterError
            With :func:`bad_value`'s message.
        """

        def fail(expected: str | None = None):
            return ParameterError(bad_value(chapter, self.name, value, expected or self.expected()))

        if value is None and self.type.endswith("|None"):
            return None
        base = self.type.removesuffix("|None")
        if base == "list":
            if not isinstance(value, list | tuple):
                raise fail()
            out = list(value)
            if self.items:
                conv = []
                for v in out:
                    ok, c = self._scalar(self.items, v)
                    if not ok or not self._in_bounds(c):
                        raise fail()
                    conv.append(c)
                out = conv
        else:
            ok, out = self._scalar(base, value)
            if not ok or not self._in_bounds(out):
                raise fail()
        if self.choices is not None and out not in self.choices:
            raise fail()
        if self.check is not None:
            problem = self.check(out)
            if problem:
                raise fail(problem)
        return out

    def cli_parse(self, chapter: str, text: str) -> Any:
        """Parse a command-line value (a Python literal; a bare word is a string)."""
        base = self.type.removesuffix("|None")
        try:
            value = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            value = text
        if base == "bool" and not isinstance(value, bool):
            low = str(text).strip().lower()
            words = {"true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}
            value = words.get(low, value)
        if base == "float" and str(text).strip().lower() in {"inf", "+inf", "-inf", "nan"}:
            value = float(text)
        elif _overflows(value, text):
            raise ParameterError(
                bad_value(chapter, self.name, text, self.expected())
                + " (the number is beyond the float range, about 1.8e308: it would be read as"
                " inf)"
            )
        if base == "str" and not isinstance(value, str) and value is not None:
            value = str(text)
        return self.validate(chapter, value)

    def cell_line(self) -> str:
        """``name: type = default  # help``, the line of the ``parameters`` cell.

        The type is written as papermill's parameter inspector reads it
        (``papermill --help-notebook``; it cannot read ``str|None``): ``Optional[str]``,
        ``Union[int, str]``.

        Examples
        --------
        >>> Param("f", "float|None", None, "optional").cell_line()
        'f: Optional[float] = None  # optional'
        """
        return f"{self.name}: {_annotation(self.type)} = {_literal(self.default)}  # {self.help}"


def _annotation(type_: str) -> str:
    """``"str|None"`` -> ``"Optional[str]"``, ``"int|str"`` -> ``"Union[int, str]"``."""
    parts = type_.split("|")
    rest = [t for t in parts if t != "None"]
    inner = rest[0] if len(rest) == 1 else f"Union[{', '.join(rest)}]"
    return f"Optional[{inner}]" if "None" in parts else inner


def _overflows(value: Any, text: str) -> bool:
    """True when ``text`` is a finite-looking number that parsed to inf (``1e400``)."""
    values = value if isinstance(value, list | tuple) else [value]
    low = str(text).lower()
    return "inf" not in low and any(isinstance(v, float) and math.isinf(v) for v in values)


def _literal(value: Any) -> str:
    """Python source of a default, strings in double quotes (as the notebooks have them)."""
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_literal(v) for v in value) + "]"
    return repr(value)


class Params(types.SimpleNamespace):
    """The checked parameters of a chapter: attributes, read-only, ``.as_dict()``."""

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"checked parameters are read-only (tried to set {name!r})")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"checked parameters are read-only (tried to delete {name!r})")

    def as_dict(self) -> dict[str, Any]:
        """The parameters as a plain dict (name -> value), in schema order."""
        return dict(vars(self))


def _injected(name: str, value: Any) -> bool:
    """True for a global that can only have come from papermill (or the user)."""
    if name.startswith("_") or name in _IPYTHON:
        return False
    return not isinstance(value, types.ModuleType | types.FunctionType | type) and not callable(
        value
    )


@dataclass(frozen=True)
class Schema:
    """The parameters of one chapter notebook.

    Parameters
    ----------
    chapter : str
        Short name (``"ch07"``), the start of every message.
    params : sequence of Param
    checks : sequence of callable, optional
        Checks across parameters: ``check(values: dict) -> (name, expected) | None``.

    Examples
    --------
    >>> s = Schema("demo", [Param("gain", "float", 1.5, "loop gain", low=0, strict=True),
    ...                     Param("fast", "bool", False, "quick run")])
    >>> print(s.parameters_cell())
    gain: float = 1.5  # loop gain
    fast: bool = False  # quick run
    >>> s.check({"gain": 2, "fast": True}).as_dict()
    {'gain': 2.0, 'fast': True}
    >>> s.check({"gian": 2})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    npqft.chapters._params.ParameterError: demo: unknown parameter 'gian'; known ...: fast, gain
    """

    chapter: str
    params: tuple[Param, ...]
    checks: tuple[Callable[[dict[str, Any]], tuple[str, str] | None], ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", tuple(self.params))
        object.__setattr__(self, "checks", tuple(self.checks))
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"schema {self.chapter}: duplicate parameter names in {names}")

    @property
    def names(self) -> list[str]:
        """Parameter names in declaration order."""
        return [p.name for p in self.params]

    def __getitem__(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise ParameterError(unknown_names(self.chapter, [name], self.names))

    def defaults(self) -> dict[str, Any]:
        """name -> default."""
        return {p.name: p.default for p in self.params}

    def check(self, namespace: Mapping[str, Any]) -> Params:
        """Check a notebook's globals (or any mapping of values) and return :class:`Params`.

        Names of the schema missing from ``namespace`` take their defaults. Any other
        global that is not a module, function, class or one of IPython's (``In``, ``Out``,
        ``get_ipython``, ``exit``, ``quit``, ``_*``) was injected by papermill under a
        name the chapter does not know: that fails, listing the known names. Call it in
        the cell right after the ``parameters`` cell, before any other variable exists.

        Raises
        ------
        ParameterError
            Unknown name, bad value (:func:`unknown_names`, :func:`bad_value`).
        """
        known = set(self.names)
        unknown = [k for k, v in namespace.items() if k not in known and _injected(k, v)]
        if unknown:
            raise ParameterError(unknown_names(self.chapter, unknown, self.names))
        values = {
            p.name: p.validate(self.chapter, namespace.get(p.name, p.default)) for p in self.params
        }
        for rule in self.checks:
            problem = rule(values)
            if problem:
                name, expected = problem
                raise ParameterError(bad_value(self.chapter, name, values[name], expected))
        return Params(**values)

    def cli_parse(self, name: str, text: str) -> Any:
        """Parse and check one ``-p NAME VALUE`` of the command line."""
        return self[name].cli_parse(self.chapter, text)

    def parameters_cell(self) -> str:
        """The source of the notebook's ``parameters`` cell (one line per parameter).

        Preceded by ``from typing import ...`` when an annotation needs ``Optional`` or
        ``Union`` (a module-level annotation is evaluated when the cell runs).
        """
        lines = [p.cell_line() for p in self.params]
        names = [
            n
            for n in ("Optional", "Union")
            if any(f": {n}[" in ln or f"[{n}[" in ln for ln in lines)
        ]
        head = (
            [f"from typing import {', '.join(names)}  # for the annotations", ""] if names else []
        )
        return "\n".join(head + lines)


# ---------------------------------------------------------------------------------------
# reusable checks
# ---------------------------------------------------------------------------------------


def increasing(*, min_size: int = 1, positive: bool = True) -> Callable[[list], str | None]:
    """Check: at least ``min_size`` strictly increasing (positive) numbers."""
    what = f"{'>= ' + str(min_size) + ' ' if min_size > 1 else ''}increasing"
    what += " positive numbers" if positive else " numbers"

    def rule(v: list) -> str | None:
        ok = len(v) >= min_size and all(_is_number(x) and math.isfinite(x) for x in v)
        ok = ok and all(b > a for a, b in zip(v, v[1:], strict=False))
        ok = ok and (not positive or all(x > 0 for x in v))
        return None if ok else what

    return rule


def grid3(*, positive: bool = True) -> Callable[[list], str | None]:
    """Check: ``[min, max, count]`` with min <= max (positive) and an integer count >= 1."""
    what = f"[min, max, count] with {'0 < ' if positive else ''}min <= max and a count >= 1"

    def rule(v: list) -> str | None:
        if len(v) != 3 or not all(_is_number(x) and math.isfinite(x) for x in v):
            return what
        lo, hi, n = v
        ok = lo <= hi and (not positive or lo > 0) and float(n).is_integer() and n >= 1
        return None if ok else what

    return rule


def pair(*, positive: bool = True) -> Callable[[list], str | None]:
    """Check: ``[low, high]`` with (0 <) low < high."""
    what = f"[low, high] with {'0 < ' if positive else ''}low < high"

    def rule(v: list) -> str | None:
        ok = len(v) == 2 and all(_is_number(x) and math.isfinite(x) for x in v)
        ok = ok and v[0] < v[1] and (not positive or v[0] > 0)
        return None if ok else what

    return rule


# ---------------------------------------------------------------------------------------
# the data parameters (DESIGN.md, "The public contract", Chapters)
# ---------------------------------------------------------------------------------------

DATA_PARAMS = (
    "data_file",
    "input",
    "output",
    "time",
    "dt",
    "record",
    "segments",
    "freqs",
    "detrend",
)


def run_params(fast_help: str = "small, quick run (used by the tests)") -> list[Param]:
    """``fast`` and ``output_dir``, the two parameters every chapter has (the notebook tests
    run each chapter with ``fast=True`` into an ``output_dir``)."""
    return [
        Param("fast", "bool", False, fast_help),
        Param(
            "output_dir",
            "str",
            ".",
            "where figures/ and the summary JSON go",
            check=lambda v: None if v else "a non-empty path string",
        ),
    ]


def data_params(**defaults: Any) -> list[Param]:
    """The data parameters, same meaning in every chapter that reads measured data.

    Parameters
    ----------
    **defaults
        The chapter's defaults (those that reproduce its page), by name; names must be
        in :data:`DATA_PARAMS`.

    Returns
    -------
    list of Param
        In the order of :data:`DATA_PARAMS`.

    Examples
    --------
    >>> [p.name for p in data_params(data_file="daisy/robot_arm_dat.mat")][:3]
    ['data_file', 'input', 'output']
    """
    wrong = sorted(set(defaults) - set(DATA_PARAMS))
    if wrong:
        raise ValueError(f"data_params: unknown names {wrong}; known: {list(DATA_PARAMS)}")
    d = {
        "data_file": None,
        "input": 0,
        "output": 1,
        "time": None,
        "dt": None,
        "record": None,
        "segments": None,
        "freqs": None,
        "detrend": "mean",
    }
    d.update(defaults)
    return [
        Param("data_file", "str|None", d["data_file"], "CSV, Parquet, MAT or NPZ file of records"),
        Param("input", "int|str", d["input"], "input column or variable (name, or index)"),
        Param("output", "int|str", d["output"], "output column or variable (name, or index)"),
        Param("time", "str|None", d["time"], "time column (None: use dt)"),
        Param(
            "dt",
            "float|None",
            d["dt"],
            "sample interval in s (None with no time: rad/sample)",
            low=0,
            strict=True,
        ),
        Param("record", "str|None", d["record"], "column that tells records apart (optional)"),
        Param("segments", "int|None", d["segments"], "split each record into N records", low=1),
        Param(
            "freqs",
            "list|None",
            d["freqs"],
            "frequencies to estimate at, rad/s (rad/sample without dt or time)",
            items="float",
            check=increasing(),
        ),
        Param(
            "detrend",
            "str|None",
            d["detrend"],
            "remove from each record: mean, linear or None",
            choices=("mean", "linear", None),
        ),
    ]
