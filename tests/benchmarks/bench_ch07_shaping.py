"""Chapter 7 loop shaping: the margins one after the other against side by side (by hand).

    PYTHONPATH=. .venv/bin/python tests/benchmarks/bench_ch07_shaping.py [--workers 2]

The notebook's §7.7 with full parameters (bench_shape_loop.ch07_frames): shape_loop with
the margins 1, 0.5 and 0 dB until a design is ok, and the direct design on P_o with the
margin kept. "sequential" is the notebook's loop before (:func:`ch07.shape_relaxed`
without a client: here, one after the other); "cluster" submits them to a Dask
LocalCluster of ``--workers`` processes (started and warmed up before the timing, as the
notebook starts it once for this and the Monte-Carlo section). Prints both wall times
(and the CPU time of this process for the sequential run), the ratio and whether every
design (the kept one, each failure message, the direct one) is the same, bit for bit.
Exits 1 when a design differs.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from bench_shape_loop import ch07_frames  # noqa: E402

from npqft.chapters import ch07  # noqa: E402


def same(a, b) -> bool:
    def nums(r):
        g = r.controller
        return np.r_[r.gain, [v for _, p in r.elements for v in p], g.num[0][0], g.den[0][0]]

    return bool(np.array_equal(nums(a), nums(b)) and a.ok == b.ok and a.message == b.message)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    structure, mp, direct, kw = ch07_frames()
    m = kw.pop("margin_db")
    margins = [m, m / 2, 0.0]
    w, c = time.perf_counter(), time.process_time()
    seq = ch07.shape_relaxed(structure, mp, direct, margins, **kw)
    w_seq, c_seq = time.perf_counter() - w, time.process_time() - c
    print(f"ch07 loop shaping, margins {margins} dB + the direct design")
    print(f"  sequential: {w_seq:6.1f} s wall, {c_seq:6.1f} s CPU; kept margin {seq.margin:g} "
          f"(ok {seq.shaped.ok}), {len(seq.failures)} failures")  # fmt: skip
    cluster, client = ch07.start_cluster(args.workers)
    try:
        client.run(lambda: __import__("npqft.loopshape"))  # warm up (the notebook's
        # workers import npqft for the loop shaping, then reuse it for the Monte-Carlo)
        w = time.perf_counter()
        par = ch07.shape_relaxed(structure, mp, direct, margins, client=client, **kw)
        w_par = time.perf_counter() - w
    finally:
        ch07.stop_cluster(cluster, client)
    ok = (
        seq.margin == par.margin
        and same(seq.shaped, par.shaped)
        and same(seq.direct, par.direct)
        and seq.failures == par.failures
    )
    print(f"  cluster of {args.workers}: {w_par:6.1f} s wall; kept margin {par.margin:g}")
    print(f"  ratio sequential/cluster {w_seq / w_par:.2f}x wall; same designs bit for bit "
          f"(kept, direct, failure messages): {ok}")  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
