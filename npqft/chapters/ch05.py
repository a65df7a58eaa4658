"""Chapter 5 (quantitative feedback design): the notebook's schema and two of its figures.

=============================  ===========================================================
:data:`SCHEMA`                 the parameters
:func:`qft_structure_diagram`  Fig. 5.11, the two-degree-of-freedom QFT structure
:func:`compensated_diagram`    Fig. 5.1 (open loop) and Fig. 5.2 (closed loop)
:data:`FIGURES`                the thesis' figures and what the page does with each
:func:`disturbance_figure`     Fig. 5.8-5.9, disturbance responses in their envelope
=============================  ===========================================================
"""

from __future__ import annotations

import numpy as np

from ._params import Param, Schema, run_params

__all__ = [
    "SCHEMA",
    "FIGURES",
    "qft_structure_diagram",
    "compensated_diagram",
    "disturbance_figure",
]

_SKETCH = "a sketch of definitions, not a computation: the text of the section states them"
#: The thesis' figures of Chapter 5 and what the page does with each, for
#: :func:`npqft.report.figure_table`.
FIGURES = [
    ("5.1", "Open loop compensated system", "redrawn", "§5.2, Eq. 5.1-5.2"),
    ("5.2", "Closed loop compensated system", "redrawn", "§5.2, Eq. 5.3-5.4"),
    ("5.3", "Unstructured uncertainty", "not reproducible", _SKETCH),
    ("5.4", "Parametric QFT templates in magnitude-phase plane", "reproduced", "§5.3, Eq. 5.5"),
    ("5.5", "Frequency domain characteristics", "not reproducible", _SKETCH),
    ("5.6", "Plant input and output time specifications", "reproduced", "§5.5.1 (a: output)"),
    ("5.7", "Plant output for a given initial condition", "not reproducible", _SKETCH),
    ("5.8", "Constructing disturbance rejection boundary", "reproduced", "§5.5.2, Eq. 5.9"),
    ("5.9", "Adjusting disturbance rejection boundary", "reproduced", "§5.5.2, Eq. 5.11-5.12"),
    ("5.10", "Bode plot of frequency domain tracking boundaries", "reproduced", "§5.6"),
    ("5.11", "QFT structure", "redrawn", "§5.7, Eq. 5.13-5.15"),
    ("5.12", "Constant M contours", "reproduced", "§5.8, as a table of circles"),
    ("5.13", "Nichols chart", "reproduced", "§5.8"),
    ("5.14", "Constructing tracking boundaries", "reproduced", "§5.8.1, Eq. 5.25 models"),
    ("5.15", "Constructing disturbance boundaries", "reproduced", "§5.8.2, Eq. 5.29"),
    ("5.16", "Desired peak magnitude for the closed loop system", "reproduced", "§5.8.3"),
    ("5.17", "U-contour construction (stability contour)", "reproduced", "§5.8.3"),
    ("5.18", "All-pass function phase characteristics", "reproduced", "§5.9, Hilbert route"),
    ("5.19", "Bode plot of nominal plant of a template", "reproduced", "textbook plant set"),
    ("5.20", "System requirements on Bode plot", "reproduced", "§5.11, this page's design"),
    ("5.22", "Prefilter design boundaries in frequency domain", "reproduced", "§5.11"),
]

_D = "Eq. 5.25 default"


def _pos(name: str, default: float, help: str) -> Param:
    return Param(name, "float", default, help, low=0, strict=True)


SCHEMA = Schema(
    "ch05",
    [
        *run_params(),
        Param(
            "overshoot",
            "float",
            0.2053,
            f"overshoot of the 2nd-order part of T_RU (Eq. 5.7); {_D}",
            low=0,
            high=1,
            strict=True,
        ),
        _pos("settling_time", 2.0, f"settling time 4/(ζ ω_n) of T_RU, s (Eq. 5.8); {_D}"),
        _pos("upper_zero", 30.0, f"zero of T_RU, factor s/ω_z + 1, rad/s (§5.6); {_D}"),
        Param(
            "lower_zeta",
            "float",
            0.998,
            f"damping ratio of T_RL, at least 0.707 (§5.5.1); {_D}",
            check=lambda v: None if v >= 2**-0.5 else "a float >= 0.707 (non-oscillatory T_RL)",
        ),
        _pos("lower_ess", 0.5068, f"e_ss of T_RL, ω_n from 2ζ/e_ss (§5.5.1); {_D}"),
        _pos("lower_pole", 4.538, f"first extra real pole of T_RL, rad/s (§5.6); {_D}"),
        _pos("lower_far_pole", 50.0, f"second extra real pole of T_RL, rad/s; {_D}"),
        Param(
            "gamma",
            "float",
            1.2,
            "robust stability bound M_L on |L/(1+L)| (linear), Eq. (5.13)",
            low=1,
            strict=True,
        ),
        Param(
            "n_grid",
            "int",
            10,
            "values of k and of a in the textbook plant set (n_grid**2 plants)",
            low=2,
        ),
        _pos("allpass_tau", 1.0, "time constant in s of the RHP zero of the NMP example"),
        Param("seed", "int", 0, "seed of the loop-shaping and prefilter optimisers"),
    ],
)


def qft_structure_diagram():
    """Fig. 5.11, the QFT structure: prefilter F, controller G, plant P, disturbance D.

    The two-degree-of-freedom loop of Eq. (5.13)-(5.15): the reference :math:`R` passes the
    prefilter :math:`F`; the error drives the controller :math:`G` and the uncertain plant
    :math:`P \\in \\mathcal{P}`; the disturbance :math:`D` adds at the plant output
    (:math:`Y/D = 1/(1+L)`, Eq. 5.14), with :math:`L = GP`.

    Returns
    -------
    fig, ax
        From :func:`npqft.plot.block_diagram`.

    Examples
    --------
    >>> fig, ax = qft_structure_diagram()
    >>> sorted(t.get_text() for t in ax.texts if t.get_text() in ("$F(s)$", "$G(s)$", "$P(s)$"))
    ['$F(s)$', '$G(s)$', '$P(s)$']
    """
    from ..plot import Arrow, Block, Point, Sum, block_diagram

    nodes = {
        "r": Point((0, 0)),
        "F": Block("$F(s)$", (1.2, 0)),
        "e": Sum((2.4, 0)),
        "G": Block("$G(s)$", (3.6, 0)),
        "P": Block("$P(s)$", (5.0, 0)),
        "s": Sum((6.2, 0)),
        "d": Point((6.2, 1.0)),
        "b": Point((7.0, 0), dot=True),
        "y": Point((8.0, 0)),
    }
    links = [
        ("r", "F", "$R$"),
        Arrow("F", "e", sign="+"),
        ("e", "G", "$E$"),
        ("G", "P", "$U$"),
        Arrow("P", "s", sign="+"),
        Arrow("d", "s", "$D$", sign="+", label_side="right"),
        Arrow("s", "b", head=False),
        ("b", "y", "$Y$"),
        Arrow("b", "e", via=[(7.0, -1.0), (2.4, -1.0)], sign="-"),
    ]
    return block_diagram(nodes, links)


def compensated_diagram(closed: bool = True):
    """Fig. 5.1 (open-loop compensation, ``closed=False``) or Fig. 5.2 (closed loop).

    Fig. 5.1: :math:`R \\to G \\to P \\in \\mathcal{P}`, the disturbance :math:`D` added
    at the output (every change of :math:`P` reaches :math:`Y`, Eq. 5.2). Fig. 5.2: the same
    with unity feedback of :math:`Y` (the sensitivity falls by :math:`1/(1+GP_o)`, Eq. 5.4).

    Returns
    -------
    fig, ax
        From :func:`npqft.plot.block_diagram`.

    Examples
    --------
    >>> fig, ax = compensated_diagram(closed=False)
    >>> any(t.get_text() == "$-$" for t in ax.texts)
    False
    """
    from ..plot import Arrow, Block, Point, Sum, block_diagram

    x0 = 1.2 if closed else 0.0
    nodes = {
        "r": Point((0, 0)),
        "G": Block("$G$", (x0 + 1.2, 0)),
        "P": Block("$P \\in \\mathcal{P}$", (x0 + 2.7, 0), width=1.2),
        "s": Sum((x0 + 4.0, 0)),
        "d": Point((x0 + 4.0, 1.0)),
        "y": Point((x0 + 5.4, 0)),
    }
    links = [
        ("G", "P"),
        Arrow("P", "s", sign="+"),
        Arrow("d", "s", "$D$", sign="+", label_side="right"),
        ("s", "y", "$Y$"),
    ]
    if closed:
        nodes["e"] = Sum((1.0, 0))
        nodes["b"] = Point((x0 + 4.7, 0), dot=True)
        links = [
            Arrow("r", "e", "$R$", sign="+"),
            ("e", "G"),
            *links[:3],
            Arrow("s", "b", head=False),
            ("b", "y", "$Y$"),
            Arrow("b", "e", via=[(x0 + 4.7, -1.0), (1.0, -1.0)], sign="-"),
        ]
    else:
        links.insert(0, ("r", "G", "$R$"))
    return block_diagram(nodes, links)


def _tex_exp(a: float, b: float | None = None) -> str:
    ca = "" if a == 1 else f"{a:g}"
    text = f"e^{{-{ca}t}}"
    if b is not None:
        text += f"\\cos({'' if b == 1 else f'{b:g}'}t)"
    return text


def disturbance_figure(t, params, model_step):
    """Figs. 5.8-5.9: :math:`e^{-at}\\cos(bt)` in its envelope, and the effect of a and b.

    Left (Fig. 5.8): the first response with its exponential envelope :math:`\\pm e^{-at}`
    (Eq. 5.9). Right (Fig. 5.9): every response, each in its own colour and labelled with
    its :math:`(a, b)`, and the step response of the disturbance model :math:`T_D` of the
    first pair (Eq. 5.11-5.12), which coincides with the first response.

    Parameters
    ----------
    t : array_like
        Time, s.
    params : sequence of (float, float)
        The :math:`(a, b)` pairs; the first is the one of the envelope and of ``model_step``.
    model_step : array_like
        Step response of :math:`T_D` for ``params[0]``, same length as ``t``.

    Returns
    -------
    fig, axes

    Examples
    --------
    >>> t = np.linspace(0, 5, 51)
    >>> fig, axes = disturbance_figure(t, [(1, 2), (2, 2)], np.exp(-t) * np.cos(2 * t))
    >>> [ln.get_label() for ln in axes[1].lines][:2]
    ['$(a, b) = (1, 2)$', '$(a, b) = (2, 2)$']
    """
    from ..plot import COLORS, new_figure

    t = np.asarray(t, float)
    pars = [(float(a), float(b)) for a, b in params]
    if not pars:
        raise ValueError("params must hold at least one (a, b) pair, got none")
    step = np.asarray(model_step, float)
    if step.shape != t.shape:
        raise ValueError(f"model_step must have {t.size} samples like t, got {step.shape}")
    fig, axes = new_figure(2, 1, figsize=(6.4, 6.4))  # stacked: readable at book width
    a0, b0 = pars[0]
    env = np.exp(-a0 * t)
    axes[0].plot(t, env * np.cos(b0 * t), color="C0", label=f"${_tex_exp(a0, b0)}$")
    axes[0].plot(t, env, "--", color=COLORS["envelope"], label=f"$\\pm {_tex_exp(a0)}$")
    axes[0].plot(t, -env, "--", color=COLORS["envelope"])
    axes[0].set(xlabel="time [s]", ylabel="$y_D(t)$", title="Fig. 5.8: envelope × cosine")
    for i, (a, b) in enumerate(pars):
        axes[1].plot(
            t, np.exp(-a * t) * np.cos(b * t), color=f"C{i}", label=f"$(a, b) = ({a:g}, {b:g})$"
        )
    axes[1].plot(
        t,
        step,
        ":",
        color="black",
        lw=2.0,
        label=f"step response of $T_D$, $(a, b) = ({a0:g}, {b0:g})$",
    )
    axes[1].set(xlabel="time [s]", ylabel="$y_D(t)$", title="Fig. 5.9: adjusting a and b")
    for ax in axes:
        ax.axhline(0, color="0.6", lw=0.6)
        ax.legend(loc="upper right")
    return fig, axes
