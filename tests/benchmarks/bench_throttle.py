"""Benchmark of npqft.plants.throttle (run by hand, not collected by pytest).

    .venv/bin/python tests/benchmarks/bench_throttle.py [--repeats 5] [--seconds 20]

The Chapter 10 batch: 14 records x 20 s at dt = 1 ms (20 000 samples), as the 14 PRBS
records of Sect. 10.3.1.

1. Open loop, ``simulate``: PRBS motor voltages switching between two levels per record
   (lower 0.5-2.5 V, upper 2.5-4.5 V, bit time 20 ms), default 4 substeps per sample.
2. Closed loop, ``simulate_closed_loop``: PRBS position demands in sensor volts between
   2.5 V and a record-specific upper level up to 4.5 V, discrete PI at 1 ms.

Prints the median wall time over the repeats for each.
"""

from __future__ import annotations

import argparse
import statistics
import time

import control
import numpy as np

from npqft.plants import throttle as th


def prbs_levels(records: int, samples: int, bit: int, lo, hi, rng) -> np.ndarray:
    """Records x samples of a random binary sequence held for ``bit`` samples."""
    bits = rng.integers(0, 2, size=(records, -(-samples // bit)))
    seq = np.repeat(bits, bit, axis=1)[:, :samples]
    return np.where(seq == 1, np.asarray(hi)[:, None], np.asarray(lo)[:, None])


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=20.0)
    # no target was set when the benchmark was written; these are 1.5x the single runs
    # measured on the shared 2-core machine under load (8.2 s and 11.5 s, 2026-12-16)
    ap.add_argument("--target-open", type=float, default=12.0, help="seconds, simulate")
    ap.add_argument("--target-closed", type=float, default=17.0, help="seconds, closed loop")
    args = ap.parse_args()
    rng = np.random.default_rng(10)
    dt, records = 1e-3, 14
    n = int(round(args.seconds / dt))
    volts = prbs_levels(
        records, n, 20, rng.uniform(0.5, 2.5, records), rng.uniform(2.5, 4.5, records), rng
    )
    refs = prbs_levels(records, n, 500, np.full(records, 2.5), np.linspace(3.0, 4.5, records), rng)
    pi = control.tf([5.0 + 20.0 * dt, -5.0], [1.0, -1.0], dt)
    x0 = np.stack([np.zeros(records), np.zeros(records), th.sensor_angle(refs[:, 0])], axis=1)

    t_open = median_time(lambda: th.simulate(None, volts, dt), args.repeats)
    t_closed = median_time(
        lambda: th.simulate_closed_loop(None, pi, refs, dt, initial_state=x0), args.repeats
    )
    print(f"{records} records x {args.seconds:g} s at {dt * 1e3:g} ms ({n} samples, 4 substeps)")
    print(f"simulate             median {t_open:.2f} s over {args.repeats} repeats")
    print(f"simulate_closed_loop median {t_closed:.2f} s over {args.repeats} repeats")
    ok = t_open <= args.target_open and t_closed <= args.target_closed
    print(f"{'PASS' if ok else 'FAIL'}: targets <= {args.target_open:g} s and "
          f"<= {args.target_closed:g} s")  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
