"""Benchmark: FRFSet by local smoothing (Eq. 7.4–7.8) for the §7.4 problem size.

525 records × 4096 samples, T_s = 0.01 s, Ω = {0.5, 1, 2, 3, 4, 5, 6, 6.6} rad/s.
Compares :func:`npqft.ident.estimate_frfset` (one batched rfft, one matrix product) with a
plain per-record, per-frequency Python loop implementing the same equations, checks that
both agree, and prints median times and their ratio. Run by hand:

    .venv/bin/python tests/benchmarks/bench_frfset.py

Requirement (brief A): the vectorised FRFSet must take <= 1 s here.
"""

from __future__ import annotations

import time

import numpy as np
from scipy import signal

from npqft.ident import estimate_frfset

N_RECORDS = 525
N_SAMPLES = 4096
DT = 0.01
OMEGA = np.array([0.5, 1, 2, 3, 4, 5, 6, 6.6])


def loop_baseline(u2: np.ndarray, y2: np.ndarray, dt: float, omega: np.ndarray) -> np.ndarray:
    """Eq. (7.4)–(7.7) record by record, frequency by frequency, bin by bin."""
    n = u2.shape[1]
    grid = 2 * np.pi * np.arange(n) / (n * dt)
    d = np.diff(omega)
    dw = np.concatenate([d[:1], d])
    out = np.empty((u2.shape[0], omega.size), complex)
    for r in range(u2.shape[0]):
        uf = np.fft.fft(u2[r])
        yf = np.fft.fft(y2[r])
        for k in range(omega.size):
            num = 0j
            den = 0.0
            for i in range(n):
                x = (omega[k] - grid[i]) / dw[k]
                if abs(x) <= 1.0:
                    wgt = np.cos(0.5 * np.pi * x)
                    num += yf[i] * np.conj(uf[i]) * wgt
                    den += (uf[i] * np.conj(uf[i])).real * wgt
            out[r, k] = num / den
    return out


def loop_numpy_bins(u2: np.ndarray, y2: np.ndarray, dt: float, omega: np.ndarray) -> np.ndarray:
    """Same equations, Python loop over records × frequencies, numpy over the bins."""
    n = u2.shape[1]
    grid = 2 * np.pi * np.arange(n) / (n * dt)
    d = np.diff(omega)
    dw = np.concatenate([d[:1], d])
    out = np.empty((u2.shape[0], omega.size), complex)
    for r in range(u2.shape[0]):
        uf = np.fft.fft(u2[r])
        yf = np.fft.fft(y2[r])
        for k in range(omega.size):
            x = (omega[k] - grid) / dw[k]
            wgt = np.where(np.abs(x) <= 1.0, np.cos(0.5 * np.pi * x), 0.0)
            out[r, k] = np.sum(wgt * yf * np.conj(uf)) / np.sum(wgt * np.abs(uf) ** 2)
    return out


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> int:
    rng = np.random.default_rng(0)
    u2 = rng.standard_normal((N_RECORDS, N_SAMPLES))
    y2 = signal.lfilter([0.02], [1, -1.6, 0.64], u2, axis=-1) + 0.01 * rng.standard_normal(u2.shape)

    t_vec = median_time(lambda: estimate_frfset(u2, y2, DT, OMEGA), repeats=7)
    fast = estimate_frfset(u2, y2, DT, OMEGA)

    n_loop = 25  # the loop is slow: time a subset of records and scale to 525
    t_loop_sub = median_time(lambda: loop_baseline(u2[:n_loop], y2[:n_loop], DT, OMEGA), 3)
    t_loop = t_loop_sub * N_RECORDS / n_loop
    slow = loop_baseline(u2[:n_loop], y2[:n_loop], DT, OMEGA)
    err = float(np.max(np.abs(slow - fast.response[:n_loop]) / np.abs(slow)))

    t_np = median_time(lambda: loop_numpy_bins(u2, y2, DT, OMEGA), 3)
    err_np = float(np.max(np.abs(loop_numpy_bins(u2, y2, DT, OMEGA) - fast.response)))

    print(f"records x samples x freqs : {N_RECORDS} x {N_SAMPLES} x {OMEGA.size}")
    print(f"vectorised estimate_frfset: median {t_vec * 1e3:8.1f} ms  (limit 1000 ms)")
    print(
        f"per-record/per-frequency loop: median {t_loop:8.2f} s for {N_RECORDS} records "
        f"(measured on {n_loop}, scaled)"
    )
    print(f"speed-up (pure loop / vectorised): {t_loop / t_vec:8.0f}x")
    print(
        f"records x frequencies loop (numpy over bins): median {t_np:8.2f} s, "
        f"ratio {t_np / t_vec:6.1f}x"
    )
    print(f"max relative difference loop vs vectorised: {err:.2e} (numpy-bins loop: {err_np:.1e})")
    ok = t_vec <= 1.0 and max(err, err_np) < 1e-10
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
