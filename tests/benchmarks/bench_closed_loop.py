"""Benchmark of npqft.plants.driveline.simulate_closed_loop (run by hand, not by pytest).

    PYTHONPATH=. .venv/bin/python tests/benchmarks/bench_closed_loop.py [--repeats 3]

The Chapter 7 closed-loop batch: 525 wheel-speed demands x 4096 samples at dt = 0.01 s
(driver demands of 50-150 N m shaped by the second-order driver filters of Sect. 7.3,
scaled to wheel speed, with tip-outs so that the torque restriction acts), the thesis'
G (Eq. 7.21) and F (Eq. 7.28). Measures, side by side in one run, the numpy reference
(``engine="numpy"``: the code before the compiled kernel) and the compiled kernel
(``engine="numba"``; its compilation is done, or loaded from numba's cache, before the
timing), the median wall-clock and CPU seconds of each over the repeats, their ratio and
the largest difference of the wheel speed. Exits 1 when the compiled kernel's median wall
time misses 1 s or the two differ by more than 1e-6 rad/s.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import control
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from bench_driveline import driver_demands  # noqa: E402

from npqft.plants import driveline as dl  # noqa: E402

TARGET_S = 1.0
G = control.tf([15.01, 17.05, 305.7, 257.1], [0.1667, 1.051, 3.656, 20.1, -0.01156])
F = control.tf([1.0], [0.2, 1.0])


def timed(engine: str, ref: np.ndarray, repeats: int) -> tuple[float, float, object]:
    walls, cpus = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        res = dl.simulate_closed_loop(None, G, ref, 0.01, prefilter=F, engine=engine,
                                      progress=False)  # fmt: skip
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return statistics.median(walls), statistics.median(cpus), res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--records", type=int, default=525)
    ap.add_argument("--samples", type=int, default=4096)
    args = ap.parse_args(argv)
    ref = 0.12 * driver_demands(args.records, args.samples, 0.01, np.random.default_rng(0))
    dl.simulate_closed_loop(None, G, ref[:2, :50], 0.01, prefilter=F, engine="numba",
                            progress=False)  # compile / load from cache  # fmt: skip
    print(f"closed loop, {args.records} records x {args.samples} samples, "
          f"median of {args.repeats}")  # fmt: skip
    w_np, c_np, a = timed("numpy", ref, args.repeats)
    print(f"  numpy reference: {w_np:7.3f} s wall  {c_np:7.3f} s CPU")
    w_nb, c_nb, b = timed("numba", ref, args.repeats)
    print(f"  numba kernel   : {w_nb:7.3f} s wall  {c_nb:7.3f} s CPU")
    diff = float(np.max(np.abs(a.wheel_speed - b.wheel_speed)))
    print(f"  ratio numpy/numba: {w_np / w_nb:.1f}x wall, {c_np / c_nb:.1f}x CPU; "
          f"max |wheel speed difference| {diff:.2e} rad/s "
          f"(range {float(np.ptp(a.wheel_speed)):.1f} rad/s)")  # fmt: skip
    ok = w_nb <= TARGET_S and diff <= 1e-6
    print(f"  target <= {TARGET_S} s: {'met' if ok else 'MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
