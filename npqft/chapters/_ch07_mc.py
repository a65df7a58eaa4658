"""Chapter 7: the Monte-Carlo section (extension of §7.9; see :mod:`.ch07`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

#: Fields varied by the section, their meaning for the text.
_VARIED = {
    "k_s": ("drive-shaft stiffness $k_s$", "N m/rad"),
    "alpha_bl": ("backlash half-gap $\\alpha_{bl}$", "rad"),
    "J_v": ("vehicle inertia $J_v$", "kg m²"),
    "tau_d": ("engine delay $\\tau_d$", "s"),
}


def mc_ranges(params: Any) -> dict[str, tuple[float, float]]:
    """The parameter ranges of the section: ±``mc_spread`` around Table 7.1 for k_s,
    alpha_bl and J_v, ``mc_delay_range`` for tau_d.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> r = mc_ranges(SimpleNamespace(mc_spread=0.2, mc_delay_range=[0.1, 0.2]))
    >>> [round(v, 1) for v in r["J_v"]], r["tau_d"]
    ([112.0, 168.0], (0.1, 0.2))
    """
    from ..plants.driveline import DrivelineParams

    p, s = DrivelineParams(), float(params.mc_spread)
    out = {
        k: ((1 - s) * getattr(p, k), (1 + s) * getattr(p, k)) for k in ("k_s", "alpha_bl", "J_v")
    }
    out["tau_d"] = (float(params.mc_delay_range[0]), float(params.mc_delay_range[1]))
    return out


def _client(workers: int):
    """A Dask LocalCluster client of ``workers`` processes (one thread each), or None."""
    if workers <= 0:
        return None, None
    import logging

    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.ERROR)  # fmt: skip
    return cluster, Client(cluster)


def _figures(mc: Any, ranges: dict, out: Path):
    import matplotlib.pyplot as plt

    from .. import report

    figs = {}
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    exc = mc.excursion.ravel()
    bins = np.linspace(0.0, max(float(exc.max()), 1e-3), 41)
    ax[0].hist(exc, bins=bins, color="C3")
    ax[0].set(xlabel="largest excursion outside the envelope [rad/s]", ylabel="runs",
              title=f"excursions of {mc.runs} runs")  # fmt: skip
    ax[1].hist(mc.margin.ravel(), bins=40, color="C0")
    ax[1].axvline(0.0, color="k", lw=0.8)
    ax[1].set(xlabel="margin to the envelope [rad/s] (< 0: outside)", ylabel="runs",
              title="margins")  # fmt: skip
    figs["mc_histograms"] = fig
    names = [k for k in ranges if k in mc.varied.columns]
    fig, axs = plt.subplots(1, len(names), figsize=(3.0 * len(names), 3.0), sharey=True,
                            constrained_layout=True, squeeze=False)  # fmt: skip
    worst_per_set = mc.excursion.max(axis=1)
    for a, k in zip(axs[0], names, strict=True):
        a.scatter(mc.varied[k], worst_per_set, s=14, color="C3")
        a.set(xlabel=f"{k} [{_VARIED[k][1]}]")
        a.locator_params(axis="x", nbins=4)
    axs[0, 0].set_ylabel("worst excursion of the set [rad/s]")
    fig.suptitle("worst excursion per parameter set against each varied parameter")
    figs["mc_parameters"] = fig
    for name, f in figs.items():
        report.save_figure(f, name, out)
    return figs


def _markdown(mc: Any, workers: int, ranges: dict, inputs: int) -> str:
    w = mc.worst
    rng_txt = "; ".join(
        f"{_VARIED[k][0]} {lo:.4g}–{hi:.4g} {_VARIED[k][1]}" for k, (lo, hi) in ranges.items()
    )
    where = "this process"
    if workers:
        where = f"a Dask LocalCluster of {workers} worker process" + ("es" if workers > 1 else "")
    n_out = int(np.count_nonzero(mc.excursion > 0))
    head = (
        f"**Monte-Carlo verification (extension of §7.9).** {mc.runs} nonlinear closed-loop "
        f"runs: the {inputs} driver demands crossed with {mc.excursion.shape[0]} driveline "
        f"parameter sets drawn uniformly from {rng_txt}; run on {where}. "
    )
    if mc.ok:
        res = (
            "Every run stays inside its tracking envelope; the smallest margin is "
            f"{w['margin']:.3g} rad/s (demand {w['input']}, set {w['parameter_set']})."
        )
    else:
        params = ", ".join(f"{k} = {v:.4g}" for k, v in w["parameters"].items())
        res = (
            f"{n_out} of {mc.runs} runs ({100 * n_out / mc.runs:.1f} %) leave the envelope; "
            f"the worst by {w['excursion']:.3f} rad/s {w['side']} it at t = {w['time']:.2f} s "
            f"(demand {w['input']}, parameter set {w['parameter_set']}: {params}); the median "
            f"excursion is {float(np.median(mc.excursion)):.3f} rad/s."
        )
    return head + res + " The wall-clock time is in `ch07_timings.json` (`monte_carlo`)."


def _runs(params: Any, design: dict, client: Any, progress: bool):
    """The section's runs: ``(MonteCarloResult, ranges, inputs, on_cluster)``."""
    from .. import verify

    n_sets = int(params.mc_parameter_sets)
    ref = np.asarray(design["reference"], float)
    if params.fast:
        n_sets, ref = min(n_sets, 2), ref[:8]
    ranges = mc_ranges(params)
    sets = verify.driveline_parameter_sets(ranges, n_sets, rng=int(params.seed))
    own = client is None
    cluster, client = _client(int(params.mc_workers)) if own else (None, client)
    try:
        mc = verify.monte_carlo(
            design["G"], design["F"], ref, sets, float(params.dt), design["tracking_upper"],
            design["tracking_lower"], executor=client, chunk_size=int(params.mc_chunk_size),
            rng=int(params.seed), progress=progress,
        )  # fmt: skip
    finally:
        if own and client is not None:
            client.close()
            cluster.close()
    return mc, ranges, ref.shape[0], client is not None


def start_monte_carlo(params: Any, design: dict, client: Any = None):
    """Start the section's runs now and return at once (a future for
    :func:`monte_carlo_section`'s ``started=``): a thread of this process submits them to
    ``client``'s workers and waits, while the page goes on (§7.9's tracking runs and
    diagnostics). The same runs and numbers as :func:`monte_carlo_section` alone."""
    from concurrent.futures import ThreadPoolExecutor

    pool = ThreadPoolExecutor(1, thread_name_prefix="npqft-ch07-mc")
    job = pool.submit(_runs, params, design, client, False)
    pool.shutdown(wait=False)
    return job


def monte_carlo_section(
    params: Any,
    design: dict | None,
    out: Any,
    progress: bool = False,
    client: Any = None,
    started: Any = None,
):
    """The Monte-Carlo section of Chapter 7: N demands x M parameter sets (extension).

    Parameters
    ----------
    params : checked Chapter 7 parameters
        Uses ``mc_parameter_sets``, ``mc_workers``, ``mc_chunk_size``, ``mc_spread``,
        ``mc_delay_range``, ``seed``, ``dt`` and ``fast`` (2 sets of the first 8 demands).
    design : dict
        ``G``, ``F`` (the design verified), ``reference`` (the driver speed demands,
        records x samples), ``tracking_upper``, ``tracking_lower`` (T_U, T_L).
    out : path
        Output directory (figures go to ``out/figures``).
    progress : bool
        tqdm bar (False in notebooks).
    client : distributed.Client, optional
        A running cluster to use (the one of the loop shaping, :func:`.start_cluster`;
        left open); by default a LocalCluster of ``mc_workers`` is started and closed here.
    started : future, optional
        The runs started earlier by :func:`start_monte_carlo` (then ``design`` and
        ``client`` are not used): waits for them.

    Returns
    -------
    summary : dict
        ``{"runs", "parameter_sets", "workers", "worst_excursion", "worst", ...}`` for
        ``ch07_summary.json["monte_carlo"]`` (no timing in it).
    figures : dict name -> matplotlib Figure
        ``mc_histograms`` and ``mc_parameters`` (saved under ``out/figures``).
    markdown : str
        The section's text, from the numbers.
    seconds : float
        Wall-clock time of the runs, for ``ch07_timings.json["monte_carlo"]["seconds"]``.
    """
    if started is not None:
        mc, ranges, inputs, on_cluster = started.result()
    else:
        mc, ranges, inputs, on_cluster = _runs(params, design, client, progress)
    s = mc.summary()
    summary = {
        "runs": s["runs"], "parameter_sets": s["parameter_sets"], "inputs": s["inputs"],
        "workers": max(1, s["workers"]),
        "executor": "dask LocalCluster" if on_cluster else "serial",
        "worst_excursion": s["worst_excursion"], "runs_outside": s["runs_outside"],
        "worst": s["worst"], "excursion_quantiles": s["excursion_quantiles"],
        "parameter_ranges": {k: list(v) for k, v in ranges.items()},
    }  # fmt: skip
    figs = _figures(mc, ranges, Path(out))
    return summary, figs, _markdown(mc, int(params.mc_workers), ranges, inputs), mc.seconds
