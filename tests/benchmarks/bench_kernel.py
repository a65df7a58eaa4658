"""Compiled driveline kernel: this tree's against an older commit's, side by side (by hand).

    PYTHONPATH=. .venv/bin/python tests/benchmarks/bench_kernel.py [--against b5d5609]

The Chapter 7 closed-loop batch of bench_closed_loop.py (525 driver demands x 4096 samples,
the thesis' G and F, tip-outs so that the torque restriction acts). The kernel source of
``npqft/plants/driveline/_kernel.py`` at ``--against`` (read with ``git show``, default the
commit before the flat first Newton iteration) is compiled as a second module; both
kernels integrate the same arguments on one thread. Prints the median CPU seconds of each,
the ratio, ns per record-step, and whether every state, the applied and demanded torque,
the output and the Newton counters agree bit for bit. Exits 1 when they do not.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from bench_closed_loop import F, G  # noqa: E402
from bench_driveline import driver_demands  # noqa: E402

from npqft.plants import driveline as dl  # noqa: E402
from npqft.plants.driveline import _kernel as new  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
OLD = "b5d5609"  # the kernel before the flat first iteration (2.9x less CPU, 2026-12-16)


def load_old(commit: str):
    """The kernel module at ``commit``, compiled without numba's on-disk cache."""
    src = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{commit}:npqft/plants/driveline/_kernel.py"],
        check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    src = src.replace("from .._batch import", "from npqft.plants._batch import")
    src = src.replace("from ._params import", "from npqft.plants.driveline._params import")
    src = src.replace("cache=True, ", "")
    path = Path(tempfile.mkdtemp()) / "old_kernel.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("old_kernel", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def kernel_args(ref: np.ndarray) -> tuple:
    """The arguments ``_kernel.run`` passes to the kernel for this batch (captured)."""
    captured = {}
    orig = new._kernel

    def capture(*a):
        captured["args"] = a
        return orig(*a)

    new._kernel = capture
    try:
        dl.simulate_closed_loop(None, G, ref, 0.01, prefilter=F, engine="numba",
                                progress=False, threads=1)  # fmt: skip
    finally:
        new._kernel = orig
    return captured["args"]


def timed(kernel, args: tuple, repeats: int) -> tuple[float, list]:
    """Median CPU seconds of ``repeats`` runs into fresh copies of the output arrays."""
    cpus, out = [], None
    for _ in range(repeats):
        out = [np.empty_like(a) for a in args[-5:-1]] + [np.zeros(2, np.int64)]
        for a in out:  # touch the pages first: the kernel, not the page faults, is timed
            a.fill(0)
        c = time.process_time()
        status = kernel(*args[:-5], *out)
        cpus.append(time.process_time() - c)
        out.append(np.array(status))
    return statistics.median(cpus), out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--against", default=OLD)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--records", type=int, default=525)
    ap.add_argument("--samples", type=int, default=4096)
    args = ap.parse_args(argv)
    ref = 0.12 * driver_demands(args.records, args.samples, 0.01, np.random.default_rng(0))
    kargs = kernel_args(ref)
    old = load_old(args.against)
    small = (0, 2, *kargs[2:])
    old._kernel(*small)  # compile both before timing
    new._kernel(*small)
    steps = args.records * args.samples
    print(f"driveline kernel, {args.records} records x {args.samples} samples, one thread, "
          f"median CPU of {args.repeats}")  # fmt: skip
    c_old, a = timed(old._kernel, kargs, args.repeats)
    print(f"  kernel at {args.against}: {c_old:7.3f} s CPU ({1e9 * c_old / steps:5.0f} ns per "
          "record-step)")  # fmt: skip
    c_new, b = timed(new._kernel, kargs, args.repeats)
    print(f"  this kernel       : {c_new:7.3f} s CPU ({1e9 * c_new / steps:5.0f} ns per "
          "record-step)")  # fmt: skip
    names = ("states", "applied", "demand", "output", "Newton counters", "status")
    same = {n: bool(np.array_equal(x, y)) for n, x, y in zip(names, a, b, strict=True)}
    print(f"  ratio old/new {c_old / c_new:.2f}x CPU; bit for bit: "
          + ", ".join(f"{n} {'yes' if s else 'NO'}" for n, s in same.items())
          + f" (iterations {int(b[4][0])}, corner resolves {int(b[4][1])})")  # fmt: skip
    return 0 if all(same.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
