"""Benchmark of npqft.verify.monte_carlo on a Dask LocalCluster (run by hand).

    PYTHONPATH=. .venv/bin/python tests/benchmarks/bench_montecarlo.py [--sets 20]

10^4 closed-loop runs (525 driver demands x 20 driveline parameter sets drawn from
npqft.verify.PARAMETER_RANGES, 4096 samples at dt = 0.01 s, the thesis' G and F) on a
LocalCluster of 1 worker and of 2 workers (processes, one thread each). Each cluster is
started and warmed up (numba kernel loaded in every worker) before the timing. Prints
both wall times, the speed-up and whether the two results are identical; exits 1 when
the speed-up is below 1.7 or the results differ.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from bench_closed_loop import F, G  # noqa: E402
from bench_driveline import driver_demands  # noqa: E402

from npqft.specs import QFTSpecs  # noqa: E402
from npqft.verify import driveline_parameter_sets, monte_carlo  # noqa: E402

SPEEDUP = 1.7


def run(workers: int, ref, sets, specs, chunk_size: int):
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as client:  # fmt: skip
        monte_carlo(G, F, ref[:2, :64], sets[:workers], 0.01, specs=specs, executor=client,
                    chunk_size=1, progress=False)  # warm up every worker  # fmt: skip
        start = time.perf_counter()
        mc = monte_carlo(G, F, ref, sets, 0.01, specs=specs, executor=client,
                         chunk_size=chunk_size, progress=False)  # fmt: skip
        return time.perf_counter() - start, mc


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--records", type=int, default=525)
    ap.add_argument("--samples", type=int, default=4096)
    ap.add_argument("--sets", type=int, default=20)
    ap.add_argument(
        "--chunk-size", type=int, default=525
    )  # one task per plant: 1.67x with 105, 2.10x with 525 (2026-12-16)
    args = ap.parse_args(argv)
    import control

    ref = 0.12 * driver_demands(args.records, args.samples, 0.01, np.random.default_rng(0))
    sets = driveline_parameter_sets(n=args.sets, rng=0)
    specs = QFTSpecs(1.2, control.tf([1], [0.25, 1]), control.tf([1], [2.0, 1]))
    runs = args.records * args.sets
    print(f"Monte-Carlo: {runs} closed-loop runs ({args.records} inputs x {args.sets} sets, "
          f"{args.samples} samples), chunks of {args.chunk_size}")  # fmt: skip
    t1, a = run(1, ref, sets, specs, args.chunk_size)
    print(f"  LocalCluster 1 worker : {t1:7.2f} s")
    t2, b = run(2, ref, sets, specs, args.chunk_size)
    print(f"  LocalCluster 2 workers: {t2:7.2f} s")
    same = all(np.array_equal(getattr(a, k), getattr(b, k))
               for k in ("excursion", "margin", "time", "side"))  # fmt: skip
    print(f"  speed-up {t1 / t2:.2f}x (target >= {SPEEDUP}); results identical: {same}; "
          f"worst excursion {a.summary()['worst_excursion']:.4g} rad/s")  # fmt: skip
    return 0 if same and t1 / t2 >= SPEEDUP else 1


if __name__ == "__main__":
    sys.exit(main())
