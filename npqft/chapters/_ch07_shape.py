"""Chapter 7: the §7.7 loop shaping with margin relaxation, on a Dask cluster (see :mod:`.ch07`).

The notebook shapes the loop with the margin ``design_margin_db``, then half of it, then 0
until a design is ok (the last one is kept otherwise), and shapes the direct design on
``P_o`` with the margin it kept (§7.7, the NMP route checked). Each ``shape_loop`` is a
deterministic function of its arguments (``rng`` is an int seed), so they can run side by
side on the workers of the cluster the Monte-Carlo section uses afterwards:
:func:`shape_relaxed` submits them all, in the order of the sequential loop, with the
direct design of the last margin as well (it is needed whenever the earlier margins fail,
as in the full run), and keeps exactly the designs the sequential loop keeps.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, NamedTuple

__all__ = ["ShapeRun", "start_cluster", "stop_cluster", "shape_relaxed"]


class ShapeRun(NamedTuple):
    """The result of :func:`shape_relaxed`."""

    shaped: Any  #: LoopShape of the MP route (the first ok margin, else the last margin)
    margin: float  #: the margin kept, dB
    failures: list  #: (margin, message) of every margin tried before it that was not ok
    direct: Any  #: LoopShape of the direct design on P_o with that margin


def start_cluster(workers: int):
    """``(cluster, client)``: a Dask LocalCluster of ``workers`` processes (one thread
    each), or ``(None, None)`` for ``workers == 0``. Close it with :func:`stop_cluster`."""
    from ._ch07_mc import _client

    return _client(int(workers))


def stop_cluster(cluster: Any, client: Any) -> None:
    """Close what :func:`start_cluster` opened (nothing for ``None``)."""
    if client is not None:
        client.close()
    if cluster is not None:
        cluster.close()


def _shape(structure, templates, bounds, margin, kw):
    from .. import loopshape

    return loopshape.shape_loop(structure, templates, bounds, margin_db=margin, **kw)


def shape_relaxed(
    structure: Sequence[Any],
    mp: tuple[Any, Any],
    direct: tuple[Any, Any],
    margins: Sequence[float],
    *,
    client: Any = None,
    **shape_kw: Any,
) -> ShapeRun:
    """The §7.7 loop shaping with the margin relaxed until a design is ok, and the direct
    design on ``P_o`` with the margin kept; on ``client``'s workers when given.

    Parameters
    ----------
    structure : list
        Controller elements (:func:`npqft.loopshape.shape_loop`).
    mp : (TemplateSet, BoundSet)
        Templates with the minimum-phase nominal and the bounds shifted by ``-∠A`` (the
        thesis' route, Eq. 5.34-5.35).
    direct : (TemplateSet, BoundSet)
        Templates and bounds of the direct design on ``P_o``.
    margins : sequence of float
        Margins to try in order, dB (repeats dropped).
    client : distributed.Client or concurrent.futures.Executor, optional
        Runs the designs side by side (None: one after the other, here).
    **shape_kw
        The other keywords of ``shape_loop`` (``rng`` an int: the same designs anywhere).

    Returns
    -------
    ShapeRun
        The same designs as the sequential loop, bit for bit.
    """
    margins = list(dict.fromkeys(float(m) for m in margins))
    if not margins:
        raise ValueError("margins must hold at least one margin in dB")
    if client is None:
        failures = []
        for m in margins:
            shaped = _shape(structure, *mp, m, shape_kw)
            if shaped.ok:
                break
            failures.append((m, shaped.message))
        return ShapeRun(shaped, m, failures, _shape(structure, *direct, m, shape_kw))
    n = len(margins)
    dask = type(client).__module__.split(".")[0] == "distributed"

    def submit(frame, m, order):  # in the order of the sequential loop
        opts = {"pure": False, "priority": -order} if dask else {}
        return client.submit(_shape, structure, *frame, m, shape_kw, **opts)

    futs = [submit(mp, m, i) for i, m in enumerate(margins)]
    last = submit(direct, margins[-1], n)
    failures = []
    try:
        for m, fut in zip(margins, futs, strict=True):
            shaped = fut.result()
            if shaped.ok:
                break
            failures.append((m, shaped.message))
        if m == margins[-1]:
            direct_shape = last.result()
        else:
            last.cancel()
            direct_shape = submit(direct, m, 0).result()
    finally:
        for fut in (*futs, last):
            fut.cancel()
    return ShapeRun(shaped, m, failures, direct_shape)
