"""Benchmark: ``shape_loop`` of today's package against the package at an older commit.

Run by hand from the repository root::

    PYTHONPATH=$PWD .venv/bin/python tests/benchmarks/bench_shape_loop.py \\
        [--old-ref d76b8e3] [--repeat 3] [--problems ch05,ch07] [--min-speedup 2.0]

Two problems, the calls of the chapters:

- ``ch05``: the plant set of the ch05 notebook, ``P = k a/(s (s + a))`` with ``k, a`` on a
  10 × 10 grid in [1, 10], 20 design frequencies 0.1–500 rad/s, nominal ``k = a = 1``; the
  notebook's default specs (γ = 1.2, ``T_RU``/``T_RL`` of Eq. 5.25, 85 % of δ_R kept for
  the prefilter) and call (``["real_zero", "real_pole"]``, ``margin_db=0.1``,
  ``nominal_tf``, ``rng=0``, ``maxiter=300``).
- ``ch07``: the Chapter 7 notebook's loop shaping with its default (full) parameters: 525
  driver demands through the driveline model, templates at 8 design frequencies, the
  bounds shifted by the all-pass phase (the MP route, Eq. 5.35), a 4/6 nominal with a
  4th-order Padé delay for the stability terms, ``maxiter=150``, ``margin_db=1``.

The old ``npqft/loopshape/`` is taken from ``--old-ref`` with ``git show`` into a
temporary package ``npqft._bench_old_loopshape`` (so that its relative imports resolve to
today's npqft). Reported per problem: the median of ``--repeat`` CPU times of each (runs
interleaved), the ratio old/new, and whether the two designs agree (gain and every element
parameter to 1e-9 relative: the same seed must give the same differential-evolution path).
Exits non-zero when a design differs or a speed-up is below ``--min-speedup``.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from functools import partial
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
RTOL = 1e-9


def old_package(ref: str):
    """``npqft/loopshape/`` at ``ref`` imported as the package ``npqft._bench_old_loopshape``."""
    root = Path(npqft.__file__).resolve().parent.parent
    names = subprocess.run(
        ["git", "ls-tree", "--name-only", f"{ref}:npqft/loopshape"], cwd=root, check=True,
        capture_output=True, text=True,
    ).stdout.split()  # fmt: skip
    pkg = Path(tempfile.mkdtemp()) / "_bench_old_loopshape"
    pkg.mkdir()
    for name in (n for n in names if n.endswith(".py")):
        src = subprocess.run(
            ["git", "show", f"{ref}:npqft/loopshape/{name}"], cwd=root, check=True,
            capture_output=True, text=True,
        ).stdout  # fmt: skip
        (pkg / name).write_text(src)
    spec = importlib.util.spec_from_file_location(
        "npqft._bench_old_loopshape", pkg / "__init__.py", submodule_search_locations=[str(pkg)]
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def ch05_problem(n_grid: int = 10):
    """``(args, kwargs)`` of the ch05 call of ``shape_loop``."""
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
    P = control.tf([1.0], [1.0, 1.0, 0.0])
    kw = {"nominal_tf": P, "margin_db": 0.1, "rng": 0, "maxiter": 300}
    return (["real_zero", "real_pole"], tpl, design), kw


def ch07_problem():
    """``(args, kwargs)`` of the ch07 notebook's ``shape_loop`` (MP route), full parameters:
    the notebook's cells 7.3-7.7 with the defaults of :data:`npqft.chapters.ch07.SCHEMA`."""
    structure, mp, _, kw = ch07_frames()
    return (structure, *mp), kw


def ch07_frames():
    """``(structure, (tpls_mo, bounds_mo), (tpls, bounds), kwargs)``: both frames of the
    ch07 notebook's loop shaping (the MP route and the direct design on ``P_o``), the
    keywords with ``margin_db`` (full parameters)."""
    from npqft import fit, nmp
    from npqft.chapters import ch07, thesis
    from npqft.ident import estimate_frfset, smoothing_resolution
    from npqft.plants import driveline
    from npqft.signals import driver_demands

    p = ch07.SCHEMA.check({"fast": False, "output_dir": tempfile.mkdtemp()})
    st = ch07.settings(p)
    W, N, dt = st.W, st.N, p.dt
    dem = driver_demands(st.LEVELS, st.ZETA0, st.OMEGA0, dt=dt, n_samples=N,
                         t_step_up=p.t_step_up, t_step_down=p.t_step_down)  # fmt: skip
    ol = driveline.simulate(None, dem.torque, dt, progress=False)
    with warnings.catch_warnings():  # the notebook shows its excitation warning as text
        warnings.simplefilter("ignore")
        frfset = estimate_frfset(dem.torque, ol.wheel_speed, dt, W, n_fft=N)
        frf_d = estimate_frfset(dem.torque, ol.wheel_speed, dt, st.DENSE, n_fft=4 * N,
                                width=np.maximum(smoothing_resolution(st.DENSE),
                                                 2 * 2 * np.pi / (4 * N * dt)))  # fmt: skip
    tpls = templates.templates_from_frfset(frfset, nominal=st.NOMINAL)
    num, den = thesis.EQ_7_11_TU.value
    r = np.roots(den)
    tu = specs.upper_tracking_from_peak(p.overshoot, p.peak_time, zeros=[num[1] / num[0]],
                                        poles=[float(-r[np.abs(r.imag) < 1e-9].real[0])]).model  # fmt: skip
    tl = specs.lower_tracking_model(p.zeta_lower, p.e_ss)
    td = specs.disturbance_model(p.dist_a, p.dist_b)
    qs = specs.QFTSpecs(gamma=st.GAMMA, tracking_upper=tu, tracking_lower=tl,
                        output_disturbance=td, freqs=W)  # fmt: skip
    ld = specs.disturbance_loop_db(td, W)
    floors = [bounds.loop_magnitude_floor(t, v) for t, v in zip(tpls, ld, strict=True)]
    bset = bounds.compute_bounds(tpls, qs)
    bset = bset.replace("output_disturbance", [None] * W.size, where=~st.EXACT_D)
    bset = bset.replace("output_disturbance_floor", floors, where=~st.EXACT_D)
    p0d = np.array([t.nominal for t in templates.templates_from_frfset(frf_d, st.NOMINAL)])
    nfit = fit.fit_frequency_response(st.DENSE, p0d, p.fit_order, p.fit_order)
    ap = nmp.nmp_decomposition(st.DENSE, p0d, method="fit", fit=nfit, at=W,
                               edge_factor=1.0).allpass_phase  # fmt: skip
    tau_d = driveline.DrivelineParams().tau_d
    sfit = fit.fit_frequency_response(st.DENSE, p0d, *p.stability_fit_orders, delay=tau_d)
    kw = dict(nominal_tf=sfit.tf * control.tf(*control.pade(tau_d, 4)), maxiter=st.MAXITER,
              rng=p.seed, corner_range=tuple(p.corner_range), gain_range=tuple(p.gain_range),
              margin_db=p.design_margin_db)  # fmt: skip
    structure = [tuple(e) if isinstance(e, list) else e for e in p.controller_structure]
    mp = (ch07.mp_templates(tpls, ap), bset.shifted(np.degrees(-ap)))
    return structure, mp, (tpls, bset), kw


PROBLEMS = {"ch05": ch05_problem, "ch07": ch07_problem}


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


def same_design(a, b, rtol: float = RTOL) -> tuple[bool, float]:
    """Gain, element parameters and controller coefficients equal to ``rtol``; and the
    largest relative difference."""
    pa = np.r_[a.gain, [v for _, p in a.elements for v in p]]
    pb = np.r_[b.gain, [v for _, p in b.elements for v in p]]
    ca = np.r_[a.controller.num[0][0], a.controller.den[0][0]]
    cb = np.r_[b.controller.num[0][0], b.controller.den[0][0]]
    if pa.shape != pb.shape or ca.shape != cb.shape:
        return False, np.inf
    both_a, both_b = np.r_[pa, ca], np.r_[pb, cb]
    rel = float(np.max(np.abs(both_a - both_b) / np.maximum(np.abs(both_b), 1e-300)))
    return bool(rel <= rtol and a.ok == b.ok and a.message == b.message), rel


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old-ref", default="d76b8e3", help="commit with the old npqft/loopshape/")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--problems", default="ch05,ch07")
    ap.add_argument("--min-speedup", type=float, default=2.0,
                    help="exit non-zero when old/new CPU time is below this")  # fmt: skip
    args = ap.parse_args()
    old = old_package(args.old_ref)
    failed = False
    for name in args.problems.split(","):
        t0 = time.perf_counter()
        pargs, kw = PROBLEMS[name]()
        print(f"{name}: problem built in {time.perf_counter() - t0:.1f} s")
        res = timed(
            {
                "old": partial(old.shape_loop, *pargs, **kw),
                "new": partial(new.shape_loop, *pargs, **kw),
            },
            args.repeat,
        )
        (t_old, r_old), (t_new, r_new) = res["old"], res["new"]
        same, rel = same_design(r_new, r_old)
        ratio = t_old / t_new
        print(f"  old (ref {args.old_ref}): median {t_old:.2f} s CPU, ok {r_old.ok}, "
              f"k = {r_old.gain:.10g}, {r_old.elements}")  # fmt: skip
        print(f"  new: median {t_new:.2f} s CPU, ok {r_new.ok}, k = {r_new.gain:.10g}, "
              f"{r_new.elements}")  # fmt: skip
        print(f"  speed-up old/new {ratio:.2f}x (median of {args.repeat}); same design "
              f"(rtol {RTOL:g}, same ok and message): {same} (largest relative difference "
              f"{rel:.2e})")  # fmt: skip
        if not same or ratio < args.min_speedup:
            failed = True
            print(f"  FAILED: {'designs differ' if not same else ''} "
                  f"{'speed-up below ' + str(args.min_speedup) if ratio < args.min_speedup else ''}")  # fmt: skip
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
