"""Chapter 3 (nonparametric identification): the notebook's schema and its data section.

=============================  ===========================================================
:data:`SCHEMA`                 the parameters (the data parameters of
                               :func:`npqft.chapters.data_params` included; default: the
                               DaISy robot arm in rad/sample)
:func:`run_sizes`              Monte-Carlo sizes after the ``fast`` reduction
:func:`data_estimates`         the four estimators on the chapter's data
                               (:class:`DataEstimates`: FRFs, reference, table, summary)
:func:`system_diagram`         Fig. 3.1 (the system) and Fig. 3.2 (with output noise)
:data:`FIGURES`                the thesis' figures and what the page does with each
=============================  ===========================================================
"""

from __future__ import annotations

from ._ch03_data import DataEstimates, data_estimates
from ._params import Param, Schema, data_params, run_params

__all__ = [
    "SCHEMA",
    "FIGURES",
    "DataEstimates",
    "data_estimates",
    "run_sizes",
    "system_diagram",
]


#: The thesis' figures of Chapter 3 and what the page does with each, for
#: :func:`npqft.report.figure_table`.
FIGURES = [
    ("3.1", "The system", "redrawn", "§3.2, with npqft.plot.block_diagram"),
    ("3.2", "The system with disturbance", "redrawn", "§3.2, output noise v added"),
    ("3.3", "Aliasing free", "reproduced", "§3.4.1: 0.8 Hz sampled at 5 Hz"),
    ("3.4", "Aliasing", "reproduced", "§3.4.1: 4.2 Hz appears at 0.8 Hz"),
    ("3.5", "No leakage when N = 50", "reproduced", "§3.4.2, the thesis' example"),
    ("3.6", "Leakage takes place when N = 45", "reproduced", "§3.4.2, the thesis' example"),
    ("3.7", "Reducing data discontinuity by windowing", "reproduced", "§3.4.3, plus spectra"),
    ("3.8", "Data frames for direct spectral estimation", "reproduced", "§3.5, our record"),
    (
        "3.9-3.11",
        "Computational steps of the direct, Blackman-Tukey and local smoothing estimates",
        "not reproducible",
        "flow charts: their steps are npqft.ident's code; the page shows their results",
    ),
    ("3.12", "Weighting function", "reproduced", "§3.5: the actual weights of Eq. 7.4"),
]


def _frames(v: list) -> str | None:
    ok = len(v) >= 2 and all(m >= 2 for m in v) and v == sorted(set(v))
    return None if ok else ">= 2 increasing integers >= 2"


SCHEMA = Schema(
    "ch03",
    [
        *run_params(),
        Param("seed", "int", 0, "seed of every random draw", low=0),
        Param(
            "noise_std",
            "float",
            0.3,
            "output-noise standard deviation of the simulated system (input has unit variance)",
            low=0,
            high=10,
            strict=True,
        ),
        Param(
            "n_frames_list",
            "list",
            [4, 8, 16, 32, 64],
            "numbers of frames m for the variance study (Eq. 3.19)",
            items="int",
            check=_frames,
        ),
        Param("mc_runs", "int", 200, "Monte-Carlo runs for bias and variance", low=10),
        Param(
            "mc_samples_log2",
            "int",
            15,
            "record length 2**k of the variance-vs-frames study",
            low=12,
            high=17,
        ),
        Param(
            "smoothing_widths",
            "list",
            [0.25, 1.0],
            "extra constant half widths (rad/s) for local smoothing, besides the thesis' ΔΩ",
            items="float",
            low=0,
            strict=True,
        ),
        Param(
            "data_smoothing_bins",
            "int",
            6,
            "data section: spacing of Ω in DFT bins for local smoothing (ΔΩ is this spacing)",
            low=2,
            high=64,
        ),
        Param(
            "data_max_lag",
            "int",
            128,
            "data section: Blackman-Tukey lag window width M (samples)",
            low=4,
            high=100000,
        ),
        Param(
            "data_lag_window",
            "str",
            "hann",
            "data section: Blackman-Tukey lag window (hamming, hann, bartlett)",
            choices=("hamming", "hann", "bartlett"),
        ),
        Param(
            "data_n_frames",
            "int",
            4,
            "data section: frames for the direct estimate",
            low=1,
            high=64,
        ),
        *data_params(data_file="daisy/robot_arm_dat.mat", input=0, output=1),
    ],
)


def run_sizes(params) -> tuple[int, int, list[int]]:
    """(Monte-Carlo runs, long record length, frame counts) after the ``fast`` reduction.

    Examples
    --------
    >>> p = SCHEMA.check({"fast": True})
    >>> run_sizes(p)
    (20, 8192, [4, 8, 16])
    """
    runs = min(params.mc_runs, 20) if params.fast else params.mc_runs
    n_long = 2 ** (min(params.mc_samples_log2, 13) if params.fast else params.mc_samples_log2)
    frames = [m for m in params.n_frames_list if m <= (16 if params.fast else 10**9)]
    return runs, n_long, frames or list(params.n_frames_list[:2])


def system_diagram(noise: bool = False):
    """Fig. 3.1 (the system, ``noise=False``) or Fig. 3.2 (the system with output noise).

    Fig. 3.1: input :math:`u(t)` through the LTI system of impulse response :math:`g(\\tau)`
    to the output :math:`y(t)` (Eq. 3.1). Fig. 3.2: the sampled system :math:`G(q)` with the
    noise :math:`v(t_k)` added at the output (Eq. 3.2-3.3).

    Returns
    -------
    fig, ax
        From :func:`npqft.plot.block_diagram`.

    Examples
    --------
    >>> fig, ax = system_diagram(noise=True)
    >>> sorted(t.get_text() for t in ax.texts if t.get_text().startswith("$v"))
    ['$v(t_k)$']
    """
    from ..plot import Arrow, Block, Point, Sum, block_diagram

    if not noise:
        nodes = {
            "u": Point((0, 0)),
            "G": Block("system\n$g(\\tau)$", (1.6, 0), width=1.3, height=0.8),
            "y": Point((3.2, 0)),
        }
        return block_diagram(nodes, [("u", "G", "$u(t)$"), ("G", "y", "$y(t)$")])
    nodes = {
        "u": Point((0, 0)),
        "G": Block("$G(q)$", (1.6, 0), width=1.2, height=0.7),
        "s": Sum((3.0, 0)),
        "v": Point((3.0, 1.0)),
        "y": Point((4.3, 0)),
    }
    links = [
        ("u", "G", "$u(t_k)$"),
        Arrow("G", "s", sign="+"),
        Arrow("v", "s", "$v(t_k)$", sign="+", label_side="right"),
        ("s", "y", "$y(t_k)$"),
    ]
    return block_diagram(nodes, links)
