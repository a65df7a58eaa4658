"""Benchmark of npqft.plants.driveline.simulate (run by hand, not collected by pytest).

    .venv/bin/python tests/benchmarks/bench_driveline.py [--repeats 3] [--ref-records 3]

1. The Chapter 7 batch: 525 records x 4096 samples at dt = 0.01 s (target <= 5 s), with
   launch / tip-in / tip-out demands of 50-150 N m shaped by the second-order driver
   filters of Sect. 7.3 (including negative demands, so the restriction is exercised).
2. The per-record reference: scipy solve_ivp (Radau, rtol 1e-6, atol 1e-9) over each
   constant-demand interval, timed on a short horizon for a few records and scaled
   linearly in time (x 4096 / horizon samples) and in records (x 525). Linear scaling is
   optimistic for the reference: its cost grows with every backlash crossing and clutch
   stop contact, which are concentrated where the demand changes.

Prints medians over the repeats.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy import signal
from scipy.integrate import solve_ivp

from npqft.plants import driveline as dl


def driver_demands(records: int, samples: int, dt: float, rng: np.random.Generator) -> np.ndarray:
    """Step-up / step-down demands filtered by w0^2/(s^2 + 2 z0 w0 s + w0^2) (Sect. 7.3)."""
    t = np.arange(samples) * dt
    out = np.empty((records, samples))
    for i in range(records):
        z0 = rng.uniform(0.5912, 1.2)
        w0 = rng.uniform(2.6667, 3.3832)
        up = rng.uniform(50, 150)
        steps = np.where(t >= 0.5, up, 0.0)
        steps = np.where(t >= rng.uniform(10, 25), rng.uniform(-20, 0.5 * up), steps)
        sys = signal.TransferFunction([w0**2], [1, 2 * z0 * w0, w0**2])
        _, y, _ = signal.lsim(sys, steps, t)
        out[i] = y
    return out


def reference_record(p: dl.DrivelineParams, torque: np.ndarray, dt: float) -> float:
    """Seconds for one record with per-interval Radau (the demand is held per sample)."""
    evaluate, _ = dl._make_evaluate(p)
    n_delay = int(round(p.tau_d / dt))
    d = np.concatenate([np.zeros(n_delay), torque])[: torque.size]

    def rhs(t, x, u):
        xx = x[None, :]
        sw = dl._switches(p, xx, np.array([u]), True)
        return evaluate(xx, sw)[0][0]

    x = np.zeros(dl.N_STATES)
    start = time.perf_counter()
    for k in range(torque.size - 1):
        sol = solve_ivp(rhs, (k * dt, (k + 1) * dt), x, method="Radau", args=(d[k],),
                        rtol=1e-6, atol=1e-9)  # fmt: skip
        x = sol.y[:, -1]
    return time.perf_counter() - start


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--records", type=int, default=525)
    ap.add_argument("--samples", type=int, default=4096)
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ref-records", type=int, default=3)
    ap.add_argument("--ref-samples", type=int, default=200)
    ap.add_argument("--target", type=float, default=5.0, help="batch seconds (item 1)")
    args = ap.parse_args()

    rng = np.random.default_rng(0)
    p = dl.DrivelineParams()
    torque = driver_demands(args.records, args.samples, args.dt, rng)
    dl.simulate(p, torque[:4, :50], args.dt, progress=False)  # warm-up

    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        res = dl.simulate(p, torque, args.dt, progress=False)
        times.append(time.perf_counter() - start)
    batch = statistics.median(times)
    per_stage = res.meta["newton_iterations"] / (2 * (args.samples - 1))
    print(
        f"simulate: {args.records} records x {args.samples} samples at dt={args.dt}: "
        f"median {batch:.2f} s over {args.repeats} (min {min(times):.2f}, max {max(times):.2f}); "
        f"{per_stage:.2f} batch Newton iterations per stage, "
        f"{res.meta['corner_resolves']} record-stages resolved at a restriction/stop corner"
    )

    # the reference on a short horizon around the tip-in (samples 30 .. 30 + ref_samples)
    ref_times = []
    for i in range(args.ref_records):
        seg = torque[i, 30 : 30 + args.ref_samples]
        ref_times.append(reference_record(p, seg, args.dt))
    ref_med = statistics.median(ref_times)
    scaled = ref_med * (args.samples / args.ref_samples) * args.records
    print(
        f"solve_ivp Radau per record: median {ref_med:.2f} s for {args.ref_samples} samples "
        f"({args.ref_records} records) -> scaled to {args.records} x {args.samples}: "
        f"{scaled:.0f} s"
    )
    print(f"speed-up of the batch integrator: {scaled / batch:.0f}x")
    ok = batch <= args.target
    print(f"{'PASS' if ok else 'FAIL'}: batch median {batch:.2f} s, target <= {args.target:g} s")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
