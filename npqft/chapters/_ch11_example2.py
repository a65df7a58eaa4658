"""Chapter 11 extension: automatic loop shaping on QFT Toolbox Example 2.

Borghesani, Chait & Yaniv, *QFT Frequency Domain Control Design Toolbox* (MathWorks),
Example 2: ``P = k a/(s(s + a))``, ``k, a ∈ [1, 10]``, ω = 0.1 … 100 rad/s,
``|T| ≤ 1.2``, tracking between ``T_U`` and ``T_L``; the manual design there is
``G = 3462219(s + 3.85)/((s + 931.27)(s + 946.83))``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import control
import numpy as np

from ..bounds import compute_bounds
from ..loopshape import check_loop, high_frequency_gain, shape_loop
from ..specs import QFTSpecs
from ..templates import plant_models, templates_from_family
from ..verify import check_design

__all__ = ["EX2_FREQS", "EX2_STRUCTURE", "example2_problem", "example2_design", "published_G"]

EX2_FREQS = np.array([0.1, 0.5, 1.0, 2.0, 10.0, 15.0, 100.0])
#: the published controller's form: gain, one real zero, two real poles
EX2_STRUCTURE = ["real_zero", "real_pole", "real_pole"]
PUBLISHED_K_HF = 3462219.0


def family(s, k, a):
    """``P(s) = k a/(s(s + a))``."""
    return k * a / (s * (s + a))


def _family_tf(k: float, a: float) -> control.TransferFunction:
    return control.tf([k * a], [1.0, a, 0.0])


def published_G() -> control.TransferFunction:
    """The Toolbox manual design ``3462219(s + 3.85)/((s + 931.27)(s + 946.83))``."""
    return control.tf([PUBLISHED_K_HF, PUBLISHED_K_HF * 3.85], np.polymul([1, 931.27], [1, 946.83]))


def example2_problem() -> tuple[QFTSpecs, control.TransferFunction]:
    """The specs (γ = 1.2, T_U, T_L at the seven design frequencies) and the nominal
    ``P0 = 1/(s(s + 1))`` (k = a = 1, the Toolbox's nominal)."""
    tu = control.tf([0.6584, 0.6584 * 30.0], [1.0, 4.0, 19.752])
    tl = control.tf([120.0], np.polymul(np.polymul([1.0, 3.0], [1.0, 4.0]), [1.0, 10.0]))
    specs = QFTSpecs(1.2, tracking_upper=tu, tracking_lower=tl, freqs=EX2_FREQS)
    return specs, control.tf([1.0], [1.0, 1.0, 0.0])


class Example2(NamedTuple):
    """What :func:`example2_design` returns."""

    specs: QFTSpecs
    nominal: control.TransferFunction
    design_freqs: np.ndarray
    templates: Any
    shape: Any  # LoopShape on the design grid
    check: Any  # check_design of our G over the dense plant grid, dense frequencies
    published_check: Any  # the same for the published G
    published_loop: Any  # check_loop of the published G on our bounds
    sparse_shape: Any  # LoopShape on the 7 frequencies only (None when skipped)
    sparse_check: Any
    check_grid: int = 15
    dense: int = 8


def design_grid(n_between: int) -> np.ndarray:
    """The 7 Toolbox frequencies and ``n_between`` log-spaced ones from 0.1 to 2000 rad/s."""
    extra = np.geomspace(0.1, 2000.0, n_between) if n_between else np.zeros(0)
    return np.unique(np.round(np.concatenate([EX2_FREQS, extra]), 6))


def _design(freqs, specs, p0, n_grid, maxiter, popsize, rng):
    g = np.linspace(1.0, 10.0, n_grid)
    tpls = templates_from_family(freqs, family, {"k": g, "a": g}, nominal={"k": 1.0, "a": 1.0})
    bset = compute_bounds(tpls, specs)
    res = shape_loop(EX2_STRUCTURE, tpls, bset, nominal_tf=p0, rng=rng, maxiter=maxiter,
                     popsize=popsize, corner_range=(0.01, 1e4), gain_range=(1.0, 1e9))  # fmt: skip
    return tpls, bset, res


def example2_design(
    *,
    n_grid: int = 10,
    n_between: int = 30,
    check_grid: int = 15,
    dense: int = 8,
    maxiter: int = 60,
    popsize: int = 10,
    sparse: bool = True,
    rng: Any = 0,
) -> Example2:
    """``shape_loop`` on Example 2, checked on the plant family between the frequencies.

    The seven Toolbox frequencies leave the loop free between them (the high-``k`` plants
    cross over near 30–300 rad/s), so the design grid adds ``n_between`` log-spaced
    frequencies on which the family's templates carry every bound; the result is checked
    by :func:`npqft.verify.check_design` on a ``check_grid``² plant grid with ``dense``
    frequencies between each pair (a grid the design never saw). With ``sparse`` the
    7-frequency design is also run, to show what it misses.
    """
    specs, p0 = example2_problem()
    models = plant_models(_family_tf, {"k": np.linspace(1, 10, check_grid),
                                       "a": np.linspace(1, 10, check_grid)})  # fmt: skip
    freqs = design_grid(n_between)
    tpls, bset, res = _design(freqs, specs, p0, n_grid, maxiter, popsize, rng)
    chk = check_design(res.controller, models, specs, dense=dense)
    pub = published_G()
    pub_chk = check_design(pub, models, specs, dense=dense)
    pub_loop = check_loop(pub, tpls, bset, nominal_tf=p0)
    s_res = s_chk = None
    if sparse:
        _, _, s_res = _design(EX2_FREQS, specs, p0, n_grid, maxiter, popsize, rng)
        s_chk = check_design(s_res.controller, models, specs, dense=dense)
    return Example2(specs, p0, freqs, tpls, res, chk, pub_chk, pub_loop, s_res, s_chk,
                    check_grid, dense)  # fmt: skip


def example2_summary(ex: Example2) -> dict:
    """``example2`` of ``ch11_summary.json``: G {num, den}, k_hf, published_k_hf, checks."""
    num, den = control.tfdata(ex.shape.controller)
    out = {
        "G": {"num": [float(v) for v in num[0][0]], "den": [float(v) for v in den[0][0]]},
        "k_hf": float(ex.shape.high_frequency_gain),
        "published_k_hf": float(high_frequency_gain(published_G())),
        "shape_ok": bool(ex.shape.ok),
        "dense_check_ok": bool(ex.check.ok),
        "dense_check_message": ex.check.message,
        "published_dense_check_ok": bool(ex.published_check.ok),
        "published_dense_check_message": ex.published_check.message,
        "n_design_freqs": int(ex.design_freqs.size),
    }
    if ex.sparse_check is not None:
        out["seven_freq_dense_check_ok"] = bool(ex.sparse_check.ok)
        out["seven_freq_dense_check_message"] = ex.sparse_check.message
    return out
