"""Benchmark: shape_loop on the ch05 textbook design, the old module against the package.

Run by hand from the repository root::

    PYTHONPATH=$PWD .venv/bin/python tests/benchmarks/bench_shape_loop.py [--old-ref 72c9bfe]

The plant set of the ch05 notebook, ``P = k a/(s (s + a))`` with ``k, a`` on a 10 × 10
grid in [1, 10], 20 design frequencies 0.1–500 rad/s, nominal ``k = a = 1``; the notebook's
default specs (γ = 1.2, ``T_RU``/``T_RL`` of Eq. 5.25, 85 % of δ_R kept for the prefilter)
and call (``["real_zero", "real_pole"]``, ``margin_db=0.1``, ``nominal_tf``, ``rng=0``,
``maxiter=300``). The old ``npqft/loopshape.py`` is taken from ``--old-ref`` with
``git show`` into a temporary copy. Reported: median of ``--repeat`` CPU times (runs interleaved), the ratio
new/old, and whether the two designs agree; the new default (|T0| <= γ on the dense grid
above the band) is timed too.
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

import control
import numpy as np

import npqft
from npqft import bounds, specs, templates
from npqft import loopshape as new
from npqft.ident import FRFSet

FREQS = np.array(
    [0.1, 0.2, 0.3, 0.5, 0.7, 1, 2, 3, 5, 10, 20, 50, 100, 130, 160, 200, 250, 300, 400, 500.0]
)


def old_module(ref: str):
    """``npqft/loopshape.py`` at ``ref`` imported as ``npqft._bench_old_loopshape``."""
    root = Path(npqft.__file__).resolve().parent.parent
    src = subprocess.run(
        ["git", "show", f"{ref}:npqft/loopshape.py"], cwd=root, check=True,
        capture_output=True, text=True,
    ).stdout  # fmt: skip
    path = Path(tempfile.mkdtemp()) / "_bench_old_loopshape.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("npqft._bench_old_loopshape", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def design_problem(n_grid: int = 10):
    kk = np.linspace(1.0, 10.0, n_grid)
    K, A = (g.ravel() for g in np.meshgrid(kk, kk, indexing="ij"))
    s = 1j * FREQS[None, :]
    plants = FRFSet(FREQS, (K * A)[:, None] / (s * (s + A[:, None])))
    tpl = templates.templates_from_frfset(plants, nominal=0)
    tu = specs.upper_tracking_model(0.2053, 2.0, zeros=[30.0])
    tl = specs.lower_tracking_model(0.998, 0.5068, poles=[4.538, 50.0])
    td = control.tf([1, 70, 0], [1, 140, 5224])
    qs = specs.QFTSpecs(gamma=1.2, tracking_upper=tu, tracking_lower=tl,
                        output_disturbance=td, freqs=FREQS)  # fmt: skip
    allb = bounds.compute_bounds(tpl, qs)
    d_r = specs.tracking_spread_db(tu, tl, FREQS)
    reserve = [bounds.tracking(t, 0.85 * d) for t, d in zip(tpl, d_r, strict=True)]
    design = [[d["stability"], tb] for d, tb in zip(allb, reserve, strict=True)]
    return tpl, design, control.tf([1.0], [1.0, 1.0, 0.0])


def timed(fns: dict, repeat: int) -> dict:
    """Median CPU time (``time.process_time``, less sensitive than wall time to the other
    jobs of a shared machine) of each callable, the runs interleaved; and its last result."""
    times: dict = {k: [] for k in fns}
    out: dict = {}
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.process_time()
            out[k] = fn()
            times[k].append(time.process_time() - t0)
    return {k: (statistics.median(v), out[k]) for k, v in times.items()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old-ref", default="72c9bfe", help="commit with the old loopshape.py")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--maxiter", type=int, default=300)
    # target: the package finds the old module's design and is not markedly slower
    ap.add_argument("--max-ratio", type=float, default=1.5, help="new/old CPU time allowed")
    args = ap.parse_args()
    old = old_module(args.old_ref)
    tpl, design, P = design_problem()
    p0 = np.array([t.nominal for t in tpl])
    kw = {"nominal_tf": P, "margin_db": 0.1, "rng": 0, "maxiter": args.maxiter}
    structure = ["real_zero", "real_pole"]
    res = timed(
        {
            "old": lambda: old.shape_loop(structure, FREQS, p0, design, **kw),
            "new": lambda: new.shape_loop(structure, tpl, design, stability_above_band=False, **kw),
            "default": lambda: new.shape_loop(structure, tpl, design, **kw),
        },
        args.repeat,
    )
    (t_old, r_old), (t_new, r_new), (t_def, r_def) = res["old"], res["new"], res["default"]
    print(f"old  (ref {args.old_ref}): median {t_old:.2f} s, success {r_old.success}, "
          f"k = {r_old.gain:.6g}, {r_old.elements}")  # fmt: skip
    print(f"new  (stability_above_band=False): median {t_new:.2f} s, ok {r_new.ok}, "
          f"k = {r_new.gain:.6g}, {r_new.elements}")  # fmt: skip
    print(f"new  (default, |T0| <= gamma above the band): median {t_def:.2f} s, ok {r_def.ok}, "
          f"k = {r_def.gain:.6g}, peak {r_def.nominal_peak_db:.3f} dB")  # fmt: skip
    same = np.isclose(r_old.gain, r_new.gain, rtol=1e-6) and all(
        np.allclose(a[1], b[1], rtol=1e-6)
        for a, b in zip(r_old.elements, r_new.elements, strict=True)
    )
    print(f"ratio new/old {t_new / t_old:.3f} (same problem), default/old {t_def / t_old:.3f}; "
          f"same design as old: {same}")  # fmt: skip
    ok = bool(same) and bool(r_new.ok) and t_new / t_old <= args.max_ratio
    print(f"{'PASS' if ok else 'FAIL'}: same design, ok, ratio <= {args.max_ratio:g}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
