"""Benchmark: stability, tracking and output-disturbance bounds, 8 frequencies × 525 points.

Run by hand::

    .venv/bin/python tests/benchmarks/bench_bounds.py [--brute-step 0.1]

A driveline-like LTIE set of 525 plants (gain, pole, delay and lag spread; the size of the
thesis' §7.3 set) at the 8 design frequencies of §7.4, bounds on the default 1° phase grid
(−360..0, 361 phases), specs of §7.5 (γ = 1.2, δ_R of Table 7.2, |T_D| of Eq. 7.13).

Reported: the best of ``--repeat`` wall times for the closed-form bounds (hull mode, the
default, and all-points mode), and a brute-force magnitude scan that evaluates the spec on the
same points at every (phase, magnitude) grid node (``--brute-step`` dB over −40..40 dB), with
the largest disagreement of the bound edges (dB) against the scan and the speed ratio.
"""

from __future__ import annotations

import argparse
import time

import control
import numpy as np

from npqft import bounds as B
from npqft.specs import disturbance_loop_db, tracking_spread_db  # noqa: F401
from npqft.templates import templates_from_responses

W = np.array([0.5, 1, 2, 3, 4, 5, 6, 6.6])
TU = control.tf([21, 8.399], [2.128, 9.511, 21.87, 8.399])
TL = control.tf([1.653], [1, 2.314, 1.653])
TD = control.tf([1, 1.5, 0], [1, 3, 2.5])


def make_templates(n: int = 525, seed: int = 1):
    rng = np.random.default_rng(seed)
    k = rng.uniform(0.5, 2, n)
    a = rng.uniform(0.5, 3, n)
    tau = rng.uniform(0.05, 0.2, n)
    s = 1j * W
    resp = k[:, None] * np.exp(-tau[:, None] * s) / ((s + a[:, None]) * (0.2 * s + 1))
    return templates_from_responses(W, resp, "centroid")


def run_bounds(ts, points):
    delta = tracking_spread_db(TU, TL, W)
    td = np.abs(TD(1j * W))
    out = []
    for t, d, m in zip(ts, delta, td, strict=True):
        out.append(B.stability(t, 1.2, points=points))
        out.append(B.tracking(t, d, points=points))
        out.append(B.output_disturbance(t, m, points=points))
    return out


def brute_force(bounds, mags):
    """Spec evaluated at every grid node; returns the boolean grids and the time."""
    t0 = time.perf_counter()
    grids = []
    for b in bounds:
        P, M = np.meshgrid(b.phase_deg, mags, indexing="ij")
        grids.append(b.excess_db(P, M) <= 1e-9)
    return grids, time.perf_counter() - t0


def edge_error_db(bound, grid, mags, step):
    """Largest distance (dB) between a scan transition and the nearest closed-form edge."""
    worst = 0.0
    lo, hi = bound.edges_db()
    edges = [
        np.concatenate([lo[i][np.isfinite(lo[i])], hi[i][np.isfinite(hi[i])]])
        for i in range(lo.shape[0])
    ]
    for i in range(grid.shape[0]):
        flips = np.flatnonzero(grid[i, 1:] != grid[i, :-1])
        for f in flips:
            x = 0.5 * (mags[f] + mags[f + 1])
            e = edges[i]
            d = np.min(np.abs(e - x)) if e.size else np.inf
            worst = max(worst, d - step / 2)
    return max(worst, 0.0)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--brute-step", type=float, default=0.1, help="dB step of the scan")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    ts = make_templates()
    print(
        f"templates: {len(ts)} x {len(ts[0])} points; hull vertices "
        f"{[len(t.hull_indices) for t in ts]}; phase grid 361 x 1 deg"
    )
    times = {}
    for points in ("hull", "all"):
        best = np.inf
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            bs = run_bounds(ts, points)
            best = min(best, time.perf_counter() - t0)
        times[points] = best
        kinds = {}
        for b in bs:
            kinds.setdefault(b.kind, 0)
        print(
            f"closed-form bounds, points={points!r}: {best:.3f} s for 24 bounds "
            f"(stability, tracking, output disturbance at 8 frequencies)"
        )
    mags = np.arange(-40.0, 40.0 + 1e-9, args.brute_step)
    bs = run_bounds(ts, "hull")
    grids, tb = brute_force(bs, mags)
    err = max(edge_error_db(b, g, mags, args.brute_step) for b, g in zip(bs, grids, strict=True))
    agree = np.mean([np.mean(b.allows_on_grid(mags) == g) for b, g in zip(bs, grids, strict=True)])
    print(
        f"brute-force scan ({mags.size} magnitudes x 361 phases, hull points): {tb:.2f} s; "
        f"ratio scan/closed-form = {tb / times['hull']:.1f}"
    )
    print(
        f"grid agreement {100 * agree:.4f} %; largest edge disagreement beyond the scan "
        f"resolution: {err:.4f} dB"
    )
    # targets: the closed-form edges are exact (a disagreement beyond the scan resolution is
    # a wrong bound, 1e-6 dB allows round-off), and they beat the scan they replace
    ok = err <= 1e-6 and tb > times["hull"]
    print(f"{'PASS' if ok else 'FAIL'}: edge error {err:.2e} dB (<= 1e-6), closed-form "
          f"{times['hull']:.3f} s < scan {tb:.2f} s")  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
