"""Benchmark of npqft.plants.engine.simulate (run by hand, not collected by pytest).

    .venv/bin/python tests/benchmarks/bench_engine.py [--repeats 3] [--substeps 2]

24 records x 200 s of bounded random-walk ABV duty (within [0.2, 0.6], a new level every
0.5-2 s, as suggested for the Chapter 6 identification) at dt = 0.01 s (20 000 samples),
under the idle load, integrated at h = dt / substeps (default 2: h = 5 ms, the simulate
default and the coarsest allowed; 5 gives h = 2 ms). Prints the median wall time
over the repeats and the speed range reached.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from npqft.plants import engine


def random_walk_duty(records: int, samples: int, dt: float, rng: np.random.Generator):
    """Bounded random walk in duty: hold 0.5-2 s, steps of +-0.1, clipped to [0.2, 0.6]."""
    out = np.empty((records, samples))
    for i in range(records):
        k, level = 0, rng.uniform(0.2, 0.4)
        while k < samples:
            hold = int(rng.uniform(0.5, 2.0) / dt)
            out[i, k : k + hold] = level
            level = float(np.clip(level + rng.choice([-0.1, 0.1]), 0.2, 0.6))
            k += hold
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--substeps", type=int, default=2)
    ap.add_argument("--records", type=int, default=24)
    ap.add_argument("--seconds", type=float, default=200.0)
    # no target was set when the benchmark was written; 30 s is 1.4x the median measured on
    # the shared 2-core machine under load (21.7 s, 2026-12-16): a regression guard
    ap.add_argument("--target", type=float, default=30.0, help="median seconds allowed")
    args = ap.parse_args()
    dt = 0.01
    samples = int(round(args.seconds / dt))
    duty = random_walk_duty(args.records, samples, dt, np.random.default_rng(0))
    load = engine.EngineParams().idle_load
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        res = engine.simulate(None, duty, load, dt, substeps=args.substeps)
        times.append(time.perf_counter() - start)
    rpm = res.speed_rpm
    print(
        f"engine.simulate {args.records} x {samples} (dt={dt}, h={dt / args.substeps:g} s): "
        f"median {statistics.median(times):.2f} s over {args.repeats} "
        f"(min {min(times):.2f}); speed {rpm.min():.0f}-{rpm.max():.0f} RPM"
    )
    med = statistics.median(times)
    ok = med <= args.target and bool(np.all(np.isfinite(rpm)))
    print(f"{'PASS' if ok else 'FAIL'}: median {med:.2f} s, target <= {args.target:g} s")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
