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

import numpy as np

__all__ = ["ShapeRun", "start_cluster", "stop_cluster", "shape_relaxed", "side_job"]


class ShapeRun(NamedTuple):
    """The result of :func:`shape_relaxed`."""

    shaped: Any  #: LoopShape of the MP route (the first ok margin, else the last margin)
    margin: float  #: the margin kept, dB
    failures: list  #: (margin, message) of every margin tried before it that was not ok
    direct: Any  #: LoopShape of the direct design on P_o with that margin


def _warm() -> None:
    """What the workers' tasks import (a worker imports it once, while the page goes on)."""
    import npqft.chapters._ch07_explain  # noqa: F401
    import npqft.loopshape  # noqa: F401
    import npqft.verify  # noqa: F401


def start_cluster(workers: int):
    """``(cluster, client)``: a Dask LocalCluster of ``workers`` processes (one thread
    each), or ``(None, None)`` for ``workers == 0``. Close it with :func:`stop_cluster`.

    The workers start importing what their tasks need at once, without waiting."""
    from ._ch07_mc import _client

    cluster, client = _client(int(workers))
    if client is not None:
        from distributed import fire_and_forget

        for addr in client.scheduler_info()["workers"]:
            fire_and_forget(client.submit(_warm, pure=False, workers=[addr]))
    return cluster, client


class _Here:
    """A job run here when its result is asked for (no cluster)."""

    def __init__(self, fn, args, kwargs):
        self._call = (fn, args, kwargs)

    def result(self):
        fn, args, kwargs = self._call
        return fn(*args, **kwargs)


def side_job(client: Any, fn: Any, *args: Any, **kwargs: Any) -> Any:
    """``fn(*args, **kwargs)`` on a worker of ``client`` (a future), or here, when its
    ``.result()`` is asked for, without one: for a computation the page shows later (the
    causes of the all-pass phase, §7.6) that can run while the page goes on."""
    if client is None:
        return _Here(fn, args, kwargs)
    if _is_dask(client):  # large arrays go to the workers first (not inside the task)

        def ship(v):
            return client.scatter(v) if isinstance(v, np.ndarray) and v.nbytes > 2**20 else v

        args = tuple(ship(v) for v in args)
        kwargs = {k: ship(v) for k, v in kwargs.items()}
        return client.submit(fn, *args, pure=False, **kwargs)
    return client.submit(fn, *args, **kwargs)


def _is_dask(client: Any) -> bool:
    return type(client).__module__.split(".")[0] == "distributed"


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
    dask = _is_dask(client)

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
