"""Tabulated signed distances to the bounds, for the optimiser of ``shape_loop``.

Each bound's allowed region is sampled on a (phase, magnitude) grid and turned into a
signed Euclidean distance (scipy.ndimage.distance_transform_edt), so that all margins of a
loop are one vectorised bilinear interpolation.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import ndimage

from ._check import _allows

__all__ = ["MarginTable"]


class MarginTable:
    """Signed dB distance to every bound, tabulated on a (phase, magnitude) grid so that the
    optimiser can evaluate all margins with one vectorised bilinear interpolation."""

    def __init__(self, per: Any, phase_step: float, mag_lim: tuple, mag_step: float):
        self.phases = np.arange(-360.0, 0.0 + phase_step / 2, phase_step)
        self.mags = np.arange(mag_lim[0], mag_lim[1] + mag_step / 2, mag_step)
        self.phase_step = phase_step
        self.mag_step = mag_step
        self.freq_index: list[int] = []
        tables = []
        pg, mg = np.meshgrid(self.phases, self.mags, indexing="ij")
        for i, bs in enumerate(per):
            for b in bs.values():
                ok = self._allowed_grid(b)
                if ok is None:
                    ok = _allows(b, pg.ravel(), mg.ravel()).reshape(pg.shape)
                tables.append(self._signed_distance(ok))
                self.freq_index.append(i)
        self.freq_index_arr = np.asarray(self.freq_index, int)
        self.table = np.asarray(tables) if tables else np.zeros((0,) + pg.shape)
        # flat indices for margins(): entry b, cell (i, j) at b·n_p·n_m + i·n_m + j
        n_p, n_m = self.phases.size, self.mags.size
        self._flat = np.ascontiguousarray(self.table).ravel()
        self._base = np.arange(self.table.shape[0]) * (n_p * n_m)
        self._n_m = n_m

    def _allowed_grid(self, bound: Any) -> np.ndarray | None:
        """Fast path for :class:`npqft.bounds.Bound`: its stored interval solution on its own
        phase grid (``allows_on_grid``), mapped to the nearest grid phase. ``None`` when the
        bound has no such grid or it is coarser than ``phase_step``."""
        native = getattr(bound, "phase_deg", None)
        on_grid = getattr(bound, "allows_on_grid", None)
        if native is None or not callable(on_grid):
            return None
        native = np.asarray(native, float)
        if native.ndim != 1 or native.size < 2:
            return None
        wrapped = np.mod(native, 360.0) - 360.0
        order = np.argsort(wrapped)
        wrapped = wrapped[order]
        idx = np.clip(np.searchsorted(wrapped, self.phases), 1, wrapped.size - 1)
        left = wrapped[idx - 1]
        right = wrapped[idx]
        nearest = np.where(self.phases - left <= right - self.phases, idx - 1, idx)
        gap = np.abs(wrapped[nearest] - self.phases)
        gap = np.minimum(gap, 360.0 - gap)
        if np.max(gap) > 0.5 * self.phase_step + 1e-9:
            return None
        ok = np.asarray(on_grid(self.mags), dtype=bool)
        if ok.shape != (native.size, self.mags.size):
            return None
        return ok[order][nearest]

    def _signed_distance(self, ok: np.ndarray) -> np.ndarray:
        # Euclidean signed distance on the chart with 1 degree counted as 1 dB: continuous
        # in both coordinates (the vertical distance jumps at the sides of a U-contour) and
        # never larger than the vertical distance, so requiring it >= margin is conservative.
        sampling = (self.phase_step, self.mag_step)
        big = float(self.mags[-1] - self.mags[0])
        if ok.all():
            return np.full(ok.shape, big)
        if not ok.any():
            return np.full(ok.shape, -big)
        half = 0.5 * self.mag_step
        inside = ndimage.distance_transform_edt(ok, sampling=sampling)
        outside = ndimage.distance_transform_edt(~ok, sampling=sampling)
        return np.where(ok, inside - half, -(outside - half))

    def margins(self, phase_deg: np.ndarray, mag_db: np.ndarray) -> np.ndarray:
        """Margins of every tabulated bound for loop points per frequency."""
        ph = np.mod(phase_deg[self.freq_index_arr], 360.0) - 360.0
        mg = mag_db[self.freq_index_arr]
        fi = (ph - self.phases[0]) / self.phase_step
        # np.minimum(np.maximum(...)) is np.clip (NaN included) without its wrapper
        i0 = np.minimum(np.maximum(np.floor(fi).astype(int), 0), self.phases.size - 2)
        tp = np.minimum(np.maximum(fi - i0, 0.0), 1.0)
        mclip = np.minimum(np.maximum(mg, self.mags[0]), self.mags[-1])
        fj = (mclip - self.mags[0]) / self.mag_step
        j0 = np.minimum(np.maximum(np.floor(fj).astype(int), 0), self.mags.size - 2)
        tm = np.minimum(np.maximum(fj - j0, 0.0), 1.0)
        k = self._base + i0 * self._n_m + j0  # table[b, i0, j0] in the flat table
        t, n_m = self._flat, self._n_m
        v = (
            t[k] * (1 - tp) * (1 - tm)
            + t[k + n_m] * tp * (1 - tm)
            + t[k + 1] * (1 - tp) * tm
            + t[k + n_m + 1] * tp * tm
        )
        # outside the tabulated magnitudes the distance keeps growing with the excess
        excess = np.abs(mg - mclip)
        return v + np.sign(v) * excess
