"""Monte-Carlo verification of a design on the nonlinear closed loop (extension of §7.9).

The thesis checks its design on a handful of nonlinear closed-loop runs (§7.9, Figures
7.21-7.22). :func:`monte_carlo` crosses N driver inputs with M plant parameter sets
(:func:`driveline_parameter_sets`: stiffness, backlash, vehicle inertia, delay drawn or
gridded from stated ranges), splits the N x M runs into chunks and runs them through any
executor with a ``submit`` method: a :class:`concurrent.futures.ThreadPoolExecutor` or
``ProcessPoolExecutor``, or a Dask ``distributed.Client`` (a ``LocalCluster`` or an
existing cluster). The answer does not depend on the executor or the chunking: every run
is a deterministic function of its input, its parameter set and its own seed (spawned
from one :class:`numpy.random.SeedSequence` by the run's (set, input) index), and the
closed-loop kernel integrates record by record.
"""

from __future__ import annotations

import collections
import dataclasses
import hashlib
import itertools
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from .._validate import as_2d_float, check_int, check_nonnegative, check_positive, describe
from ._nonlinear import _tracking_models
from ._violation import envelope_violation

__all__ = [
    "MonteCarloError",
    "MonteCarloResult",
    "driveline_parameter_sets",
    "monte_carlo",
    "PARAMETER_RANGES",
]

#: Default variation ranges (a +-20 % band around Table 7.1, the delay 0.10-0.20 s):
#: drive-shaft stiffness k_s [N m/rad], backlash half-gap alpha_bl [rad], vehicle inertia
#: J_v [kg m^2], engine delay tau_d [s].
PARAMETER_RANGES: dict[str, tuple[float, float]] = {
    "k_s": (0.8 * 1.0e4, 1.2 * 1.0e4),
    "alpha_bl": (0.8 * 0.0646, 1.2 * 0.0646),
    "J_v": (0.8 * 140.0, 1.2 * 140.0),
    "tau_d": (0.10, 0.20),
}


class MonteCarloError(RuntimeError):
    """A chunk of a Monte-Carlo run failed; no (partial) result is returned."""


def driveline_parameter_sets(
    ranges: Mapping[str, tuple[float, float]] | None = None,
    n: int = 20,
    *,
    method: str = "random",
    base: Any = None,
    rng: Any = None,
) -> list:
    """Driveline parameter sets drawn or gridded from stated ranges (Table 7.1 varied).

    Parameters
    ----------
    ranges : mapping name -> (low, high), optional
        Fields of :class:`npqft.plants.driveline.DrivelineParams` to vary and their
        ranges; default :data:`PARAMETER_RANGES` (stiffness ``k_s``, backlash
        ``alpha_bl``, vehicle inertia ``J_v``, delay ``tau_d``).
    n : int
        ``method="random"``: the number of sets. ``method="grid"``: points per range
        (``n ** len(ranges)`` sets, the full factorial grid).
    method : {"random", "grid"}
        Independent uniform draws, or the grid of ``n`` equally spaced values per range.
    base : DrivelineParams, optional
        The parameters not varied (Table 7.1 by default).
    rng : int, numpy.random.Generator or None
        Seed of the random draws.

    Returns
    -------
    list of DrivelineParams

    Examples
    --------
    >>> sets = driveline_parameter_sets({"tau_d": (0.1, 0.2)}, 3, method="grid")
    >>> [round(p.tau_d, 3) for p in sets]
    [0.1, 0.15, 0.2]
    >>> len(driveline_parameter_sets(n=5, rng=1))
    5
    """
    from ..plants.driveline import DrivelineParams

    ranges = dict(PARAMETER_RANGES if ranges is None else ranges)
    base = DrivelineParams() if base is None else base
    if not isinstance(base, DrivelineParams):
        raise TypeError(f"base must be a DrivelineParams, got {describe(base)}")
    n = check_int(n, "n", minimum=1)
    fields = {f.name for f in dataclasses.fields(DrivelineParams)}
    for name, rg in ranges.items():
        if name not in fields:
            raise ValueError(f"ranges: {name!r} is not a DrivelineParams field")
        lo, hi = (float(v) for v in rg)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise ValueError(f"ranges[{name!r}] must be finite (low, high), got {rg!r}")
    if method == "grid":
        axes = [np.linspace(float(lo), float(hi), n) for lo, hi in ranges.values()]
        rows = list(itertools.product(*axes))
    elif method == "random":
        gen = np.random.default_rng(rng)
        lo = np.array([float(v[0]) for v in ranges.values()])
        hi = np.array([float(v[1]) for v in ranges.values()])
        rows = [tuple(r) for r in lo + (hi - lo) * gen.random((n, len(ranges)))]
    else:
        raise ValueError(f"method must be 'random' or 'grid', got {method!r}")
    return [base.replace(**dict(zip(ranges, map(float, r), strict=True))) for r in rows]


# ---------------------------------------------------------------------------------------
# The chunk task (top level: picklable for process pools and Dask workers)
# ---------------------------------------------------------------------------------------


#: Tracking envelopes of the last chunks run in this process (a worker), by their inputs:
#: every parameter set of a Monte-Carlo run checks the same inputs against the same models
#: from the same initial output, so a worker computes each envelope once, not once per set.
_ENVELOPES: collections.OrderedDict = collections.OrderedDict()
_ENVELOPES_KEPT = 2


def _digest(*arrays: Any) -> bytes:
    h = hashlib.blake2b(digest_size=20)
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.data)
    return h.digest()


def _model_key(sys: Any) -> bytes:
    """The coefficients of a SISO transfer function (what the envelope depends on)."""
    import control

    tf = control.tf(sys)
    return _digest(np.asarray(tf.num[0][0], float), np.asarray(tf.den[0][0], float))


def cached_tracking_envelope(ref: np.ndarray, dt: float, models: tuple, initial: np.ndarray):
    """:func:`npqft.specs.tracking_envelope` of ``ref`` from ``initial``, remembered for the
    last :data:`_ENVELOPES_KEPT` distinct (inputs, dt, T_U, T_L, initial output): the same
    arrays, bit for bit, as computing it again (it is a deterministic function of them)."""
    from ..specs import tracking_envelope

    key = _digest(ref, np.asarray(initial, float)) + repr(float(dt)).encode()
    key += b"".join(_model_key(m) for m in models)
    env = _ENVELOPES.get(key)
    if env is None:
        env = tracking_envelope(ref, dt, *models, initial=initial)
        _ENVELOPES[key] = env
        while len(_ENVELOPES) > _ENVELOPES_KEPT:
            _ENVELOPES.popitem(last=False)
    else:
        _ENVELOPES.move_to_end(key)
    return env


def _run_chunk(task: dict, inputs: np.ndarray | None = None) -> dict:
    """One chunk: parameter set ``task['set']``, inputs ``task['lo']:task['hi']``.

    Returns per-run excursion, margin, side and time (small arrays, not the signals).
    """
    ref = np.asarray(inputs if inputs is not None else task["inputs"], float)
    ref = ref[task["lo"] : task["hi"]]
    kw = dict(task["sim_kwargs"])
    if task["noise"] > 0:
        rows = []
        for i in range(task["lo"], task["hi"]):
            key = (task["set"], task.get("offset", 0) + i)  # the run's index, not the chunk's
            seed = np.random.SeedSequence(task["entropy"], spawn_key=key)
            rows.append(task["noise"] * np.random.default_rng(seed).standard_normal(ref.shape[1]))
        kw["output_disturbance"] = np.vstack(rows)
    res = task["simulate"](task["params"], task["G"], ref, task["dt"], prefilter=task["F"], **kw)
    y = np.atleast_2d(np.asarray(getattr(res, "output", None) if getattr(res, "output", None)
                                 is not None else res, float))  # fmt: skip
    if task["envelope"] is None:
        env = cached_tracking_envelope(ref, task["dt"], task["models"], y[:, 0])
    else:
        env = task["envelope"](ref, task["dt"], y[:, 0])
    v = envelope_violation(y, env, kind="tracking")
    sign = {"above": 1, "below": -1, "inside": 0}
    return {
        "chunk": task["chunk"],
        "set": task["set"],
        "lo": task["lo"],
        "hi": task["hi"],
        "excursion": np.asarray(v.excursion, float),
        "margin": np.asarray(v.margin, float),
        "time": np.asarray(v.time, float),
        "side": np.array([sign[s] for s in v.side], np.int8),
    }


# ---------------------------------------------------------------------------------------
# Result
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MonteCarloResult:
    """N inputs x M parameter sets of nonlinear closed-loop runs against an envelope.

    Attributes
    ----------
    excursion : ndarray, shape (M, N)
        Largest excursion outside the envelope per run (0 inside) [output units].
    margin : ndarray, shape (M, N)
        Smallest distance to a border per run (negative of the excursion outside).
    side : ndarray of int8, shape (M, N)
        +1 above the upper border, -1 below the lower one, 0 inside.
    time : ndarray, shape (M, N)
        Time of the largest excursion (closest approach when inside) [s].
    parameter_sets : list of DrivelineParams
        The M plant parameter sets.
    varied : DataFrame
        The values of the varied fields, one row per set.
    chunks, workers : int
        How the runs were split, and on how many workers they ran.
    seconds : float
        Wall-clock time of the runs (not in :meth:`summary`: timings go elsewhere).
    """

    excursion: np.ndarray
    margin: np.ndarray
    side: np.ndarray
    time: np.ndarray
    parameter_sets: list
    varied: pd.DataFrame
    chunks: int
    workers: int
    seconds: float = 0.0
    meta: dict = field(default_factory=dict)

    @property
    def runs(self) -> int:
        """Number of closed-loop runs (N x M)."""
        return int(self.excursion.size)

    @property
    def ok(self) -> bool:
        """Every run inside its envelope."""
        return bool(np.all(self.excursion <= 0.0))

    @property
    def worst(self) -> dict:
        """The worst run: input, parameter set (and its varied values), side, excursion."""
        if np.any(self.excursion > 0):
            j, i = np.unravel_index(int(np.argmax(self.excursion)), self.excursion.shape)
        else:
            j, i = np.unravel_index(int(np.argmin(self.margin)), self.margin.shape)
        side = {1: "above", -1: "below", 0: "inside"}[int(self.side[j, i])]
        return {
            "input": int(i),
            "parameter_set": int(j),
            "parameters": {k: float(v) for k, v in self.varied.iloc[j].items()},
            "side": side,
            "excursion": float(self.excursion[j, i]),
            "margin": float(self.margin[j, i]),
            "time": float(self.time[j, i]),
        }

    @property
    def message(self) -> str:
        """One line: all inside, or how many runs leave the envelope and the worst one."""
        w = self.worst
        if self.ok:
            return (f"all {self.runs} runs inside the envelope (smallest margin "
                    f"{w['margin']:.4g} at input {w['input']}, parameter set "
                    f"{w['parameter_set']})")  # fmt: skip
        n_out = int(np.count_nonzero(self.excursion > 0))
        return (
            f"{n_out} of {self.runs} runs leave the envelope; worst {w['excursion']:.4g} "
            f"{w['side']} at t = {w['time']:.2f} s (input {w['input']}, parameter set "
            f"{w['parameter_set']}: {_fmt_params(w['parameters'])}); retune F/G for that "
            "plant or narrow the parameter ranges"
        )

    def table(self) -> pd.DataFrame:
        """One row per run: set, input, excursion, margin, side, time and the varied values."""
        m, n = self.excursion.shape
        df = pd.DataFrame(
            {
                "parameter_set": np.repeat(np.arange(m), n),
                "input": np.tile(np.arange(n), m),
                "excursion": self.excursion.ravel(),
                "margin": self.margin.ravel(),
                "side": pd.Categorical.from_codes(
                    self.side.ravel() + 1, ["below", "inside", "above"]
                ),  # fmt: skip
                "time": self.time.ravel(),
            }
        )
        return df.join(self.varied, on="parameter_set")

    def summary(self) -> dict:
        """JSON-ready: runs, parameter sets, workers, worst case, excursion/margin quantiles."""
        q = [0.5, 0.9, 0.99, 1.0]
        return {
            "ok": self.ok,
            "runs": self.runs,
            "inputs": int(self.excursion.shape[1]),
            "parameter_sets": int(self.excursion.shape[0]),
            "chunks": int(self.chunks),
            "workers": int(self.workers),
            "worst_excursion": float(np.max(self.excursion)),
            "worst": self.worst,
            "runs_outside": int(np.count_nonzero(self.excursion > 0)),
            "excursion_quantiles": {str(k): float(v) for k, v in
                                    zip(q, np.quantile(self.excursion, q), strict=True)},
            "margin_quantiles": {str(k): float(v) for k, v in
                                 zip(q, np.quantile(self.margin, [0.0, 0.01, 0.1, 0.5]),
                                     strict=True)},
            "parameter_ranges": {c: [float(self.varied[c].min()), float(self.varied[c].max())]
                                 for c in self.varied.columns},
        }  # fmt: skip


def _fmt_params(d: Mapping[str, float]) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in d.items())


def _varied(sets: Sequence[Any]) -> pd.DataFrame:
    """The fields that differ between the sets (all fields if there is one set)."""
    rows = [dataclasses.asdict(p) for p in sets]
    df = pd.DataFrame(rows)
    keep = [c for c in df.columns if df[c].nunique() > 1]
    return df[keep] if keep else df.iloc[:, :0]


# ---------------------------------------------------------------------------------------
# Executors
# ---------------------------------------------------------------------------------------


def _is_dask(executor: Any) -> bool:
    return type(executor).__module__.split(".")[0] == "distributed"


def _workers_of(executor: Any) -> int:
    if executor is None:
        return 1
    if _is_dask(executor):
        return len(executor.scheduler_info().get("workers", {}))
    return int(getattr(executor, "_max_workers", 1))


def _as_completed(executor: Any, futures: list):
    if _is_dask(executor):
        from distributed import as_completed

        return as_completed(futures)
    from concurrent.futures import as_completed

    return as_completed(futures)


def _execute(tasks: list[dict], inputs: np.ndarray, executor: Any, bar: Any) -> list[dict]:
    """Run every task; a failure raises :class:`MonteCarloError` naming its chunk."""

    def failed(task: dict, exc: BaseException) -> MonteCarloError:
        return MonteCarloError(
            f"Monte-Carlo chunk {task['chunk']} of {len(tasks)} (parameter set "
            f"{task['set']}, inputs {task['lo']}..{task['hi'] - 1}) failed: "
            f"{type(exc).__name__}: {exc}; no result is returned"
        )

    out = []
    if executor is None:
        for task in tasks:
            try:
                out.append(_run_chunk(task, inputs))
            except Exception as exc:
                raise failed(task, exc) from exc
            if bar is not None:
                bar.update(task["hi"] - task["lo"])
        return out
    if not callable(getattr(executor, "submit", None)):
        raise TypeError(
            "executor must have a submit method (a concurrent.futures executor or a "
            f"dask.distributed Client), got {describe(executor)}"
        )
    data = executor.scatter(inputs, broadcast=True) if _is_dask(executor) else None
    futures, owner = [], {}
    for task in tasks:
        if data is None:  # ship each chunk its own rows only
            t = {**task, "inputs": inputs[task["lo"] : task["hi"]], "lo": 0,
                 "hi": task["hi"] - task["lo"], "offset": task["lo"]}  # fmt: skip
            fut = executor.submit(_run_chunk, t)
        else:
            fut = executor.submit(_run_chunk, task, data, pure=False)
        futures.append(fut)
        owner[id(fut)] = task
    try:
        for fut in _as_completed(executor, futures):
            task = owner[id(fut)]
            try:
                res = fut.result()
            except Exception as exc:
                raise failed(task, exc) from exc
            res["lo"], res["hi"] = task["lo"], task["hi"]
            out.append(res)
            if bar is not None:
                bar.update(task["hi"] - task["lo"])
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return out


def monte_carlo(
    G: Any,
    F: Any,
    inputs: Any,
    param_sets: Sequence[Any],
    dt: float,
    tracking_upper: Any = None,
    tracking_lower: Any = None,
    *,
    specs: Any = None,
    envelope: Callable[[np.ndarray, float, np.ndarray], Any] | None = None,
    executor: Any = None,
    chunk_size: int = 128,
    rng: Any = None,
    noise: float = 0.0,
    progress: bool = True,
    simulate: Callable[..., Any] | None = None,
    **sim_kwargs: Any,
) -> MonteCarloResult:
    """Check a design (G, F) on N inputs x M plant parameter sets of the nonlinear loop.

    Every input (a wheel-speed demand) is run in closed loop (Fig. 7.1, §7.9) on every
    parameter set, and the measured wheel speed is compared with the tracking envelope
    of the input (Eq. 7.2, :func:`npqft.specs.tracking_envelope`; the thesis' check of
    Figure 7.21, here on N x M runs instead of a handful). The runs are split into
    chunks of at most ``chunk_size`` inputs of one parameter set and run on
    ``executor``; the result is the same for every executor and chunking.

    Parameters
    ----------
    G, F : control.TransferFunction
        Controller and prefilter (F may be None: F = 1).
    inputs : array_like, shape (N, samples)
        Wheel-speed demands [rad/s].
    param_sets : sequence of DrivelineParams
        The M plants (e.g. from :func:`driveline_parameter_sets`).
    dt : float
        Sample interval [s].
    tracking_upper, tracking_lower : control.TransferFunction, optional
        T_U, T_L (Eq. 7.11-7.12); or give ``specs``.
    specs : npqft.specs.QFTSpecs, optional
        Specs with the tracking models.
    envelope : callable, optional
        ``envelope(reference, dt, y0) -> npqft.specs.Envelope``, instead of the tracking
        envelope of T_U, T_L (must be picklable for process pools and Dask).
    executor : None, concurrent.futures.Executor or distributed.Client
        None runs the chunks here, one after the other. Anything with ``submit`` runs
        them concurrently; with a Dask client the inputs are scattered to the workers
        once.
    chunk_size : int
        Inputs per chunk (default 128; a chunk holds one parameter set).
    rng : int, SeedSequence or None
        Seed of the measurement noise (``noise > 0``): run (set j, input i) draws from
        ``SeedSequence(entropy, spawn_key=(j, i))``, whatever the chunking.
    noise : float
        Standard deviation of white noise added to the measured wheel speed [rad/s].
    progress : bool
        tqdm progress bar over the runs (pass False in notebooks).
    simulate : callable, optional
        Closed-loop simulator (default :func:`npqft.plants.driveline.simulate_closed_loop`).
    **sim_kwargs
        Passed on to ``simulate`` (``operating_point=``, ``torque_restriction=``, ...).

    Returns
    -------
    MonteCarloResult
        ``.ok``, ``.message``, ``.worst``, distributions, ``.table()``, ``.summary()``.

    Raises
    ------
    MonteCarloError
        A chunk failed (the message names it); no partial result is returned.

    Examples
    --------
    >>> import control, numpy as np
    >>> from npqft.specs import QFTSpecs
    >>> G = control.tf([10.0, 10.0], [1.0, 0.0])
    >>> t = np.arange(300) * 0.01
    >>> r = np.vstack([a * (t >= 0.1) for a in (2.0, 4.0)])
    >>> specs = QFTSpecs(1.2, control.tf([1], [0.05, 1]), control.tf([1], [5, 1]))
    >>> sets = driveline_parameter_sets({"J_v": (120.0, 160.0)}, 2, method="grid")
    >>> mc = monte_carlo(G, None, r, sets, 0.01, specs=specs, progress=False)
    >>> mc.runs, mc.excursion.shape
    (4, (2, 2))
    """
    from ..plants.driveline import DrivelineParams

    models = (None, None) if envelope is not None else _tracking_models(
        tracking_upper, tracking_lower, specs)  # fmt: skip
    ref = as_2d_float(inputs, "inputs")
    dt = check_positive(dt, "dt")
    chunk_size = check_int(chunk_size, "chunk_size", minimum=1)
    noise = check_nonnegative(noise, "noise")
    sets = list(param_sets)
    if not sets:
        raise ValueError("param_sets must hold at least one DrivelineParams, got none")
    for k, p in enumerate(sets):
        if simulate is None and not isinstance(p, DrivelineParams):
            raise TypeError(f"param_sets[{k}] must be a DrivelineParams, got {describe(p)}")
    if simulate is None:
        from ..plants.driveline import simulate_closed_loop as simulate

        # one thread per chunk: the executor's workers are the parallelism; the output
        # alone (no states or torques stored: a quarter of the memory traffic)
        sim_kwargs = {"threads": 1, "output_only": True, **sim_kwargs}
    seq = rng if isinstance(rng, np.random.SeedSequence) else np.random.SeedSequence(rng)
    n = ref.shape[0]
    tasks = []
    for j, p in enumerate(sets):
        for lo in range(0, n, chunk_size):
            tasks.append({
                "chunk": len(tasks), "set": j, "lo": lo, "hi": min(n, lo + chunk_size),
                "params": p, "G": G, "F": F, "dt": dt, "models": models,
                "envelope": envelope, "noise": noise, "entropy": seq.entropy,
                "simulate": simulate, "sim_kwargs": {"progress": False, **sim_kwargs},
            })  # fmt: skip
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n * len(sets), desc="Monte-Carlo", unit="run")
    start = time.perf_counter()
    try:
        parts = _execute(tasks, ref, executor, bar)
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - start
    shape = (len(sets), n)
    arrays = {k: np.full(shape, np.nan) for k in ("excursion", "margin", "time")}
    side = np.zeros(shape, np.int8)
    seen = np.zeros(shape, bool)
    for part in parts:
        sl = (part["set"], slice(part["lo"], part["hi"]))
        for k in arrays:
            arrays[k][sl] = part[k]
        side[sl] = part["side"]
        seen[sl] = True
    if not seen.all():  # every chunk reported, or _execute raised
        raise MonteCarloError(f"{int((~seen).sum())} runs missing from the chunks' results")
    return MonteCarloResult(
        arrays["excursion"], arrays["margin"], side, arrays["time"], sets, _varied(sets),
        chunks=len(tasks), workers=_workers_of(executor), seconds=seconds,
        meta={"chunk_size": chunk_size, "dt": dt, "noise": noise, "entropy": seq.entropy},
    )  # fmt: skip
