"""Monte-Carlo chunks: lean runs + remembered envelopes against full runs (run by hand).

    PYTHONPATH=. .venv/bin/python tests/benchmarks/bench_mc_chunks.py [--sets 4]

The work of one Dask worker in the Chapter 7 Monte-Carlo section, on this process (no
executor): 525 driver demands x ``--sets`` parameter sets, 4096 samples, the thesis' G and
F, one chunk of 525 per set. "full" is the code before the change: every run stores its
states and torques (``output_only=False``) and every chunk recomputes the tracking
envelope of its inputs; "lean" is the default now (the output only, the envelope computed
once per worker). Prints the median CPU of each (``time.process_time``), the ratio and
whether the results are identical; exits 1 when they are not.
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
from bench_closed_loop import F, G  # noqa: E402
from bench_driveline import driver_demands  # noqa: E402

from npqft.specs import QFTSpecs  # noqa: E402
from npqft.verify import _montecarlo as mcmod  # noqa: E402
from npqft.verify import driveline_parameter_sets, monte_carlo  # noqa: E402


def run(ref, sets, specs, lean: bool):
    kept = mcmod._ENVELOPES_KEPT
    mcmod._ENVELOPES.clear()
    if not lean:
        mcmod._ENVELOPES_KEPT = 0
    try:
        kw = {} if lean else {"output_only": False}
        c = time.process_time()
        mc = monte_carlo(G, F, ref, sets, 0.01, specs=specs, chunk_size=ref.shape[0],
                         progress=False, **kw)  # fmt: skip
        return time.process_time() - c, mc
    finally:
        mcmod._ENVELOPES_KEPT = kept


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--records", type=int, default=525)
    ap.add_argument("--samples", type=int, default=4096)
    ap.add_argument("--sets", type=int, default=4)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args(argv)
    ref = 0.12 * driver_demands(args.records, args.samples, 0.01, np.random.default_rng(0))
    sets = driveline_parameter_sets(n=args.sets, rng=0)
    specs = QFTSpecs(1.2, control.tf([1], [0.25, 1]), control.tf([1], [2.0, 1]))
    monte_carlo(G, F, ref[:2, :64], sets[:1], 0.01, specs=specs, progress=False)  # compile
    print(f"Monte-Carlo chunks on this process: {args.records} inputs x {args.sets} sets x "
          f"{args.samples} samples, median CPU of {args.repeats}")  # fmt: skip
    times: dict = {"full": [], "lean": []}
    out = {}
    for _ in range(args.repeats):  # interleaved
        for name in times:
            t, out[name] = run(ref, sets, specs, name == "lean")
            times[name].append(t)
    c_full, c_lean = (statistics.median(times[k]) for k in ("full", "lean"))
    a, b = out["full"], out["lean"]
    same = all(np.array_equal(getattr(a, k), getattr(b, k))
               for k in ("excursion", "margin", "time", "side"))  # fmt: skip
    print(f"  full (states, torques, an envelope per chunk): {c_full:7.2f} s CPU")
    print(f"  lean (output only, envelopes remembered)     : {c_lean:7.2f} s CPU")
    print(f"  ratio full/lean {c_full / c_lean:.2f}x; results identical: {same}; worst "
          f"excursion {b.summary()['worst_excursion']:.6g} rad/s")  # fmt: skip
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
