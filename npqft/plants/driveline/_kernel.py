"""Compiled (numba) per-record kernel of the driveline batch simulation.

The same method as the numpy reference (``npqft.plants._batch.ModeNewtonSDIRK2`` driven
by ``_simulate._run``): Alexander's L-stable SDIRK2 with mode-exact Newton on the
tabulated inverse Newton matrices, the Sherman-Morrison update for the drag term, the
backlash contact damping frozen per step, the torque restriction implicit and the corner
fallback of ``_simulate._make_resolve``. It differs in one respect, by design: it runs
record by record, so a record's Newton iterations stop when *that* record has converged
(the batch reference iterates a stage until every record of the batch has), and its
result does not depend on which other records share the batch (chunking-independent to
the last bit). Where both converge, the two agree to the Newton tolerance (``_ATOL``);
tests/test_driveline.py compares them.

Why numba: the batch is 525 records x 4096 samples x 2 stages of a 7-state piecewise-
linear map; numpy spends its time in ~100 small-array calls per stage (interpreter and
dispatch overhead, not arithmetic), which no vectorisation across records removes. A
per-record loop compiled by numba (LLVM) does the same arithmetic ~10-30 times faster. It
is an optional dependency: without numba, ``engine="auto"`` falls back to numpy.

Parameters are packed into one float array (``_pack``) so that one compiled function
serves every :class:`DrivelineParams` (Monte-Carlo parameter sets need no recompilation).
"""

from __future__ import annotations

import math

import numpy as np

from .._batch import GAMMA
from ._params import N_STATES

try:  # optional: numba is the fast engine, numpy the reference
    import numba as _numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only without numba
    _numba = None
    HAVE_NUMBA = False

ENGINES = ("auto", "numpy", "numba")

# Newton limits of the reference stepper (ModeNewtonSDIRK2 defaults used by _run).
_MAX_ITER = 25
_RESOLVE_AFTER = 6


def check_engine(engine: str) -> str:
    """The engine to use: ``"numpy"`` or ``"numba"`` (``"auto"``: numba when installed)."""
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    if engine == "auto":
        return "numba" if HAVE_NUMBA else "numpy"
    if engine == "numba" and not HAVE_NUMBA:
        raise ImportError(
            "engine='numba' needs the numba package (pip install numba); "
            "engine='numpy' runs without it"
        )
    return engine


def _pack(p) -> np.ndarray:
    """Parameters of the right-hand side as one float64 vector (order used by the kernel)."""
    return np.array(
        [
            p.k_cl1, p.k_cl2, p.k_cl3, p.alpha_cl1, p.alpha_cl2, p.alpha_bl, p.t_r,
            p.drag_coefficient, p.c_bl, p.c_cl, p.k_bl, p.k_s, p.c_s, p.b_e, p.b_t, p.b_co,
            p.b_eq, 1.0 / p.J_e, 1.0 / p.J_t, 1.0 / p.J_co, 1.0 / p.J_v,
        ],
        dtype=float,
    )  # fmt: skip


def _jit(func=None, *, inline="never"):
    """``numba.njit`` (cached; helpers inlined into the kernel, which lets numba drop the
    reference counting of the array arguments) or the plain function without numba."""
    if func is None:
        return lambda f: _jit(f, inline=inline)
    if _numba is None:  # pragma: no cover
        return func
    return _numba.njit(cache=True, nogil=True, error_model="numpy", inline=inline)(func)


@_jit(inline="always")
def _branch(u, minus_tf, code):
    # code 0: branch 0; 1: decided here (u < 0); 2 / 3: branch 1 / 2 frozen
    if code == 0:
        return 0
    if code == 1:
        if minus_tf > u:
            return 2 if minus_tf >= 0.0 else 1
        return 0
    return code - 1


@_jit(inline="always")
def _clutch_spring(P, dcl):
    a = abs(dcl)
    mag = P[0] * min(a, P[3])
    mag += P[1] * max(min(a, P[4]) - P[3], 0.0)
    mag += P[2] * max(a - P[4], 0.0)
    return math.copysign(mag, dcl)


@_jit(inline="always")
def _evaluate(P, x, u, damp, code, f):
    """Right-hand side into ``f``; returns (mode, drag derivative)."""
    dcl, dbl, ds, we, wt, wco, ww = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
    a = abs(dcl)
    t_cl = _clutch_spring(P, dcl) + P[9] * (we - wt)
    rate_bl = wt / P[6] - wco
    pen = abs(dbl) - P[5]
    t_ts = P[10] * math.copysign(max(pen, 0.0), dbl) + P[8] * damp * rate_bl
    t_w = P[11] * ds + P[12] * (wco - ww)
    mode = int(a > P[3]) + int(a > P[4]) + 3 * int(pen > 0.0) + 6 * damp
    t_e = u
    if code != 0:
        minus_tf = -(t_cl + P[13] * we)
        br = _branch(u, minus_tf, code)
        if br == 1:
            t_e = minus_tf
        elif br == 2:
            t_e = 0.0
        mode += 12 * br
    f[0] = we - wt
    f[1] = rate_bl
    f[2] = wco - ww
    f[3] = (t_e - t_cl - P[13] * we) * P[17]
    f[4] = (t_cl - t_ts / P[6] - P[14] * wt) * P[18]
    f[5] = (t_ts - t_w - P[15] * wco) * P[19]
    f[6] = (t_w - (P[7] * abs(ww) + P[16]) * ww) * P[20]
    return mode, (-2.0 * P[7] * P[20]) * abs(ww)


@_jit(inline="always")
def _friction(P, x):
    return _clutch_spring(P, x[0]) + P[9] * (x[3] - x[4]) + P[13] * x[3]


@_jit(inline="always")
def _mode_of(P, x, u, damp, code):
    a = abs(x[0])
    mode = int(a > P[3]) + int(a > P[4]) + 3 * int(abs(x[1]) > P[5]) + 6 * damp
    if code != 0:
        mode += 12 * _branch(u, -_friction(P, x), code)
    return mode


@_jit(inline="always")
def _newton_step(inv, mode, extra, hg, r, s):
    m = inv[mode]
    n = r.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += m[i, j] * r[j]
        s[i] = acc
    w = hg * extra
    fac = w * s[6] / (1.0 - w * m[6, 6])
    for i in range(n):
        s[i] += m[i, 6] * fac


@_jit(inline="always")
def _newton(P, inv, hg, atol, base, y0, u, damp, code, resolve_at, y, f, r, s):
    """Stage Newton from ``y0`` into ``y``: returns (status, iterations).

    status 0 converged, 1 still stuck at iteration ``resolve_at`` (caller resolves),
    2 not converged in ``_MAX_ITER`` iterations.
    """
    n = y.shape[0]
    mode, extra = _evaluate(P, y0, u, damp, code, f)
    for i in range(n):
        r[i] = y0[i] - base[i] - hg * f[i]
    _newton_step(inv, mode, extra, hg, r, s)
    for i in range(n):
        y[i] = y0[i] - s[i]
    iters = 1
    if _mode_of(P, y, u, damp, code) == mode:
        return 0, iters
    mode, extra = _evaluate(P, y, u, damp, code, f)
    for i in range(n):
        r[i] = y[i] - base[i] - hg * f[i]
    for it in range(1, _MAX_ITER):
        _newton_step(inv, mode, extra, hg, r, s)
        fac = 1.0 if it < 8 else 0.5
        for i in range(n):
            y[i] -= fac * s[i]
        iters += 1
        mode, extra = _evaluate(P, y, u, damp, code, f)
        ok = True
        for i in range(n):
            r[i] = y[i] - base[i] - hg * f[i]
            if not abs(r[i]) <= atol[i]:
                ok = False
        if ok:
            return 0, iters
        if it == resolve_at:
            return 1, iters
    return 2, iters


@_jit(inline="always")
def _violation(u, minus_tf, branch):
    if branch == 0:
        return max(min(minus_tf, 0.0) - u, 0.0)
    if branch == 1:
        return max(u - minus_tf, 0.0) + max(minus_tf, 0.0)
    return max(-minus_tf, 0.0) + max(u, 0.0)


@_jit(inline="always")
def _stage(P, inv, hg, atol, base, y0, u, damp, code, y, f, r, s, cand, start, stats):
    """One stage with the corner fallback; returns False when no branch converges."""
    status, it = _newton(P, inv, hg, atol, base, y0, u, damp, code, _RESOLVE_AFTER, y, f, r, s)
    stats[0] += it
    if status == 0:
        return True
    if status == 2:
        return False
    # cycling around a corner of restriction and clutch stop: freeze each branch in turn
    start[:] = y
    best_v = math.inf
    for branch in range(3):
        frozen = (0, 2, 3)[branch]
        c = frozen if code == 1 else code
        st, it = _newton(P, inv, hg, atol, base, start, u, damp, c, -1, cand, f, r, s)
        stats[0] += it
        if st != 0:
            continue
        v = _violation(u, -_friction(P, cand), branch)
        if math.isfinite(v) and v < best_v:
            best_v = v
            y[:] = cand
    stats[1] += 1
    return best_v < math.inf


@_jit
def _stage_again(P, inv, hg, atol, base, y0, u, damp, code, y, f, r, s, cand, start, stats):
    """:func:`_stage` from the start, compiled on its own: the kernel calls it for the few
    stages (~0.2 %) whose first Newton iteration changed the mode.

    Why the kernel does that first iteration itself: numba inlines ``inline="always"``
    helpers one level deep well, but a helper that calls other array-taking helpers (as
    ``_stage`` -> ``_newton`` -> ``_evaluate``) costs ~4x as much per call (array
    reference counting and calls left in the hot loop; measured 2.9x on the whole kernel,
    tests/benchmarks/bench_kernel.py). Recomputing the first iteration here repeats the
    same arithmetic, so the result is the same to the last bit.
    """
    return _stage(P, inv, hg, atol, base, y0, u, damp, code, y, f, r, s, cand, start, stats)


@_jit
def _kernel(
    lo, hi, P, inv, h, atol, substeps, restriction, x0, n, n_delay, t0, w0,
    closed, drive, d_o, d_i, Ag, Bg, Cg, Dg, has_f, Af, Bf, Cf, Df, keep,
    states, applied, demand, output, stats,
):  # fmt: skip
    """Integrate every record; ``closed`` selects the loop of Fig. 7.1 (``drive`` = r - w0)
    or the open loop (``drive`` = the delayed demand). ``keep`` False: ``states`` and
    ``applied`` have one sample per record and keep the last state and torque only (the
    closed loop's ``output`` and ``demand`` are complete). Returns (record, sample) of a
    failure, or (-1, -1)."""
    ns = x0.shape[1]
    hg = h * GAMMA
    f = np.empty(ns)
    r = np.empty(ns)
    s = np.empty(ns)
    cand = np.empty(ns)
    start = np.empty(ns)
    x = np.empty(ns)
    y1 = np.empty(ns)
    y2 = np.empty(ns)
    base2 = np.empty(ns)
    ng = Ag.shape[0]
    nf = Af.shape[0]
    xg = np.empty(ng)
    xf = np.empty(nf)
    tmp_g = np.empty(ng)
    tmp_f = np.empty(nf)
    for rec in range(lo, hi):
        for i in range(ns):
            x[i] = x0[rec, i]
        xg[:] = 0.0
        xf[:] = 0.0
        for i in range(ns):
            states[i, rec, 0] = x[i]
        for k in range(n):
            if closed:
                y = x[6] + d_o[rec, k]
                output[rec, k] = y
                rd = drive[rec, k]
                if has_f:
                    rf = Df * rd
                    for i in range(nf):
                        rf += Cf[i] * xf[i]
                    for i in range(nf):
                        acc = Bf[i] * rd
                        for j in range(nf):
                            acc += Af[i, j] * xf[j]
                        tmp_f[i] = acc
                    for i in range(nf):
                        xf[i] = tmp_f[i]
                else:
                    rf = rd
                e = rf - (y - w0)
                u = t0 + Dg * e + d_i[rec, k]
                for i in range(ng):
                    u += Cg[i] * xg[i]
                for i in range(ng):
                    acc = Bg[i] * e
                    for j in range(ng):
                        acc += Ag[i, j] * xg[j]
                    tmp_g[i] = acc
                for i in range(ng):
                    xg[i] = tmp_g[i]
                demand[rec, k] = u
                ua = demand[rec, k - n_delay] if k >= n_delay else t0
            else:
                ua = drive[rec, k]
            applied[rec, k if keep else 0] = ua
            if k == n - 1:
                break
            for _ in range(substeps):
                damp = 1 if abs(x[1]) > P[5] else 0
                code = 1 if (restriction and ua < 0.0) else 0
                # each stage: the first Newton iteration here (flat: see _stage_again),
                # accepted when the mode holds, as _newton accepts it
                mode, extra = _evaluate(P, x, ua, damp, code, f)
                for i in range(ns):
                    r[i] = x[i] - x[i] - hg * f[i]
                _newton_step(inv, mode, extra, hg, r, s)
                for i in range(ns):
                    y1[i] = x[i] - s[i]
                if _mode_of(P, y1, ua, damp, code) == mode:
                    stats[0] += 1
                elif not _stage_again(
                    P, inv, hg, atol, x, x, ua, damp, code, y1, f, r, s, cand, start, stats
                ):
                    return rec, k
                for i in range(ns):
                    base2[i] = x[i] + (h - h * GAMMA) * ((y1[i] - x[i]) / hg)
                mode, extra = _evaluate(P, y1, ua, damp, code, f)
                for i in range(ns):
                    r[i] = y1[i] - base2[i] - hg * f[i]
                _newton_step(inv, mode, extra, hg, r, s)
                for i in range(ns):
                    y2[i] = y1[i] - s[i]
                if _mode_of(P, y2, ua, damp, code) == mode:
                    stats[0] += 1
                elif not _stage_again(
                    P, inv, hg, atol, base2, y1, ua, damp, code, y2, f, r, s, cand, start, stats
                ):
                    return rec, k
                for i in range(ns):
                    x[i] = y2[i]
            kk = k + 1 if keep else 0
            for i in range(ns):
                states[i, rec, kk] = x[i]
    return -1, -1


def resolve_threads(threads: int | None, records: int) -> int:
    """Threads for a batch: ``None`` uses every core this process may run on (its CPU
    affinity, which a container or ``taskset`` narrows; ``os.cpu_count()`` where the platform
    has none), at most one per 16 records; an int is checked (>= 1)."""
    import os

    if threads is None:
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
        return max(1, min(cores or os.cpu_count() or 1, records // 16))
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads must be an integer >= 1 or None (every core), got {threads!r}")
    return int(min(threads, max(1, records)))


def run(
    p, x0, n, dt, substeps, restriction, *, jacobians, atol, drive, closed=None,
    progress=None, threads=None, keep=True,
):  # fmt: skip
    """Run the compiled kernel; same returns as ``_simulate._run`` plus ``demand`` and
    ``output`` of the closed loop (None in the open loop).

    ``closed`` is None (open loop: ``drive`` is the delayed demand) or a dict with
    ``n_delay, t0, w0, d_o, d_i, g=(A, B, C, D), f=(A, B, C, D) or None`` (``drive`` is
    r - w0). ``keep=False`` (closed loop only) keeps the last state and engine torque of
    each record only (``states`` 7 x records x 1, ``applied`` records x 1, ``outputs``
    None): ``output`` and ``demand`` are the same to the last bit, with a quarter of the
    memory written (the Monte-Carlo runs need the output only).
    """
    records = x0.shape[0]
    h = dt / substeps
    hg = h * GAMMA
    inv = np.linalg.inv(np.eye(N_STATES)[None, :, :] - hg * np.asarray(jacobians, float))
    P = _pack(p)
    keep = bool(keep) or closed is None  # the open loop has no output but the states
    states = np.empty((N_STATES, records, n if keep else 1))
    applied = np.empty((records, n if keep else 1))
    empty2 = np.zeros((1, 1))
    if closed is None:
        demand = output = empty2
        d_o = d_i = empty2
        g = f = (np.zeros((0, 0)), np.zeros(0), np.zeros(0), 0.0)
        has_f = False
        n_delay, t0, w0 = 0, 0.0, 0.0
    else:
        demand = np.empty((records, n))
        output = np.empty((records, n))
        d_o, d_i = closed["d_o"], closed["d_i"]
        g = closed["g"]
        has_f = closed["f"] is not None
        f = closed["f"] if has_f else (np.zeros((0, 0)), np.zeros(0), np.zeros(0), 0.0)
        n_delay, t0, w0 = closed["n_delay"], closed["t0"], closed["w0"]
    stats = np.zeros(2, dtype=np.int64)

    # C-contiguous, writeable float64 only: numba compiles one specialisation per array
    # type, and a read-only (broadcast) input would be a second one (a second compile)
    def c(a, dtype):
        return np.require(a, dtype, ["C_CONTIGUOUS", "WRITEABLE"])

    args = (
        P, inv, h, c(atol, float), int(substeps), bool(restriction), c(x0, float), int(n),
        int(n_delay), float(t0), float(w0), closed is not None, c(drive, float), c(d_o, float),
        c(d_i, float), c(g[0], float), c(g[1], float), c(g[2], float), float(g[3]), has_f,
        c(f[0], float), c(f[1], float), c(f[2], float), float(f[3]), keep, states, applied,
        demand, output, stats,
    )  # fmt: skip
    n_threads = resolve_threads(threads, records)
    block = records if not progress else max(1, min(64, records // 20 or 1))
    if n_threads > 1:  # the kernel releases the GIL: blocks of records run side by side
        block = min(block, -(-records // (4 * n_threads)))
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=records, desc="driveline (numba)", unit="record")
    blocks = [(lo, min(records, lo + block)) for lo in range(0, records, block)]
    failure = None

    def run_block(lo: int, hi: int) -> tuple[int, int, np.ndarray]:
        own = np.zeros(2, dtype=np.int64)  # per-block counters: no shared writes
        rec, k = _kernel(lo, hi, *args[:-1], own)
        return rec, k, own

    try:
        if n_threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            with ThreadPoolExecutor(n_threads) as pool:
                futures = [pool.submit(run_block, lo, hi) for lo, hi in blocks]
                results = []
                for fut, (lo, hi) in zip(futures, blocks, strict=True):
                    results.append(fut.result())
                    if bar is not None:
                        bar.update(hi - lo)
        else:
            results = []
            for lo, hi in blocks:
                results.append(run_block(lo, hi))
                if bar is not None:
                    bar.update(hi - lo)
                if results[-1][0] >= 0:
                    break
    finally:
        if bar is not None:
            bar.close()
    for rec, k, own in results:
        stats += own
        if rec >= 0 and failure is None:
            failure = (rec, k)
    if failure is not None:
        raise RuntimeError(
            f"implicit stage did not converge for record {failure[0]} at sample {failure[1]} "
            "(numba engine); reduce dt or raise substeps"
        )
    iters = (int(stats[0]), int(stats[1]))
    outputs = _outputs(P, states, applied, bool(restriction)) if keep else None
    if closed is None:
        return states, applied, iters, None, None, outputs
    return states, applied, iters, demand, output, outputs


@_jit
def _outputs_kernel(P, states, applied, restriction, t_cl, t_ts, t_w, t_l, t_e):
    k1, k2, k3, a1, a2, abl = P[0], P[1], P[2], P[3], P[4], P[5]
    t1 = k1 * a1
    t2 = t1 + k2 * (a2 - a1)
    records, n = applied.shape
    for r in range(records):
        for k in range(n):
            dcl = states[0, r, k]
            dbl = states[1, r, k]
            we, wt, wco, ww = states[3, r, k], states[4, r, k], states[5, r, k], states[6, r, k]
            a = abs(dcl)
            if a <= a1:
                mag = k1 * a
            elif a <= a2:
                mag = t1 + k2 * (a - a1)
            else:
                mag = t2 + k3 * (a - a2)
            sgn = 1.0 if dcl > 0 else (-1.0 if dcl < 0 else 0.0)
            tc = P[9] * (we - wt) + sgn * mag
            t_cl[r, k] = tc
            if abs(dbl) > abl:
                sb = 1.0 if dbl > 0 else -1.0
                t_ts[r, k] = P[10] * (dbl - sb * abl) + P[8] * (wt / P[6] - wco)
            else:
                t_ts[r, k] = 0.0
            t_w[r, k] = P[12] * (wco - ww) + P[11] * states[2, r, k]
            t_l[r, k] = P[7] * ww * abs(ww)
            u = applied[r, k]
            if restriction:
                t_e[r, k] = max(u, -max(tc + P[13] * we, 0.0))
            else:
                t_e[r, k] = u


def _outputs(P, states, applied, restriction):
    """(T_cl, T_ts, T_w, T_l, T_e), records x samples, as ``_simulate._outputs``."""
    out = tuple(np.empty(applied.shape) for _ in range(5))
    _outputs_kernel(P, states, applied, restriction, *out)
    return out
