"""Chapter support: one parameter schema per notebook, the thesis numbers, chapter helpers.

============================  ==========================================================
Name                          What
============================  ==========================================================
:func:`schema`                the :class:`Schema` of a chapter (None if it has none)
:func:`check`                 ``params = chapters.check("ch07", globals())``: the one call
                              after a notebook's ``parameters`` cell
:class:`Param`, :class:`Schema`, :func:`data_params`   declarations (``_params``)
:func:`load_data`             the records of a chapter from its data parameters
                              (``_data``; :class:`ChapterData`)
``chapters.thesis``           every thesis number the notebooks print, with its source
``chapters.ch03`` ... ``ch07``  each chapter's ``SCHEMA`` and helpers
============================  ==========================================================

Chapter modules are imported on demand from :data:`REGISTRY`; a chapter whose module does
not exist (yet) simply has no schema. ``python -m npqft.chapters write-cells`` rewrites the
notebooks' ``parameters`` cells from the schemas.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._data import ChapterData, load_data, resolve_data_file
from ._params import (
    DATA_PARAMS,
    Param,
    ParameterError,
    Params,
    Schema,
    bad_value,
    data_params,
    unknown_names,
)

__all__ = [
    "REGISTRY",
    "ChapterData",
    "load_data",
    "resolve_data_file",
    "DATA_PARAMS",
    "Param",
    "Params",
    "Schema",
    "ParameterError",
    "bad_value",
    "check",
    "data_params",
    "schema",
    "unknown_names",
]

REGISTRY = {
    "ch01": "npqft.chapters.ch01",
    "ch02": "npqft.chapters.ch02",
    "ch03": "npqft.chapters.ch03",
    "ch04": "npqft.chapters.ch04",
    "ch05": "npqft.chapters.ch05",
    "ch06": "npqft.chapters.ch06",
    "ch07": "npqft.chapters.ch07",
    "ch08": "npqft.chapters.ch08",
    "ch09": "npqft.chapters.ch09",
    "ch10": "npqft.chapters.ch10",
    "ch11": "npqft.chapters.ch11",
    "design": "npqft.chapters.design",
}


def schema(chapter: str) -> Schema | None:
    """The parameter schema of a chapter (``"ch07"``), or None if it has no module yet.

    Examples
    --------
    >>> schema("ch04").chapter
    'ch04'
    >>> schema("ch10") is None or isinstance(schema("ch10"), Schema)
    True
    """
    module_name = REGISTRY.get(chapter)
    if module_name is None:
        return None
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name == module_name:
            return None
        raise
    return getattr(module, "SCHEMA", None)


def check(chapter: str, namespace: Any) -> Params:
    """``schema(chapter).check(namespace)``: the checked parameters of a notebook.

    Raises
    ------
    ParameterError
        An unknown name (papermill injected it) or a bad value; the same message as
        ``npqft run``.
    """
    s = schema(chapter)
    if s is None:
        raise ValueError(f"chapter {chapter!r} has no parameter schema; known: {sorted(REGISTRY)}")
    return s.check(namespace)
