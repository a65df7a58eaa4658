"""Polynomial kernels of the loop-shaping cost (private): the numbers of ``np.polymul``,
``np.roots`` and one ``np.polyval`` per polynomial, at a fraction of their overhead.

:func:`npqft.loopshape.shape_loop` evaluates its cost tens of thousands of times; the
same seed must give the same search path, so each kernel gives exactly the numbers of
the numpy routine it replaces (tests/test_loopshape_perf.py holds them to it bit for bit).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["polymul", "stacked_columns", "companion_roots"]


def polymul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.polymul`` of two 1-D coefficient arrays without its ``poly1d`` objects.

    The same numbers (leading zeros trimmed, then ``np.convolve``) at a fraction of the
    cost: :func:`npqft.loopshape.shape_loop` multiplies polynomials at every search point.

    Examples
    --------
    >>> polymul(np.array([0.0, 1.0, 2.0]), np.array([1.0, 3.0])).tolist()
    [1.0, 5.0, 6.0]
    """
    return np.convolve(_lead_trimmed(a), _lead_trimmed(b))


def stacked_columns(polys: Sequence[np.ndarray]) -> np.ndarray:
    """Coefficient arrays as the columns of one matrix, leading zeros padded, so that one
    ``np.polyval(matrix, s[:, None])`` evaluates them all (Horner's scheme on the padded
    zeros leaves exact zeros: the values of one ``np.polyval`` per polynomial).

    Examples
    --------
    >>> stacked_columns([np.array([1.0, 2.0]), np.array([3.0])]).tolist()
    [[1.0, 0.0], [2.0, 3.0]]
    """
    n = max(len(p) for p in polys)
    out = np.zeros((n, len(polys)))
    for j, p in enumerate(polys):
        out[n - len(p) :, j] = p
    return out


def _lead_trimmed(a: np.ndarray) -> np.ndarray:
    """``a`` without leading zeros (``[0.]`` if all zero), as ``np.poly1d`` stores it."""
    if a.ndim == 1 and a.size and a[0] != 0:
        return a
    a = np.atleast_1d(a)
    t = np.trim_zeros(a, "f")
    return t if t.size else np.zeros(1, a.dtype)


def companion_roots(p: np.ndarray) -> np.ndarray:
    """Roots of ``p`` (highest power first, ``p[0] != 0``) as the eigenvalues of its
    companion matrix: the computation of ``np.roots`` (Horn & Johnson, *Matrix Analysis*,
    pp. 146-7), the same numbers without its argument handling.

    Examples
    --------
    >>> np.sort(companion_roots(np.array([1.0, 3.0, 2.0]))).tolist()  # (s + 1)(s + 2)
    [-2.0, -1.0]
    """
    nz = np.flatnonzero(p)
    trailing = p.size - 1 - int(nz[-1])
    q = p[: int(nz[-1]) + 1]
    n = q.size
    if n > 1:
        A = np.diag(np.ones(n - 2, q.dtype), -1)
        A[0, :] = -q[1:] / q[0]
        r = np.linalg.eigvals(A)
    else:
        r = np.array([])
    return np.hstack((r, np.zeros(trailing, r.dtype))) if trailing else r
