"""Chapter 5 (quantitative feedback design): the notebook's schema and two of its figures.

=============================  ===========================================================
:data:`SCHEMA`                 the parameters
:func:`qft_structure_diagram`  Fig. 5.11, the two-degree-of-freedom QFT structure
:func:`disturbance_figure`     Fig. 5.8-5.9, disturbance responses in their envelope
=============================  ===========================================================
"""

from __future__ import annotations

import numpy as np

from ._params import Param, Schema, run_params

__all__ = ["SCHEMA", "qft_structure_diagram", "disturbance_figure"]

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
    fig, axes = new_figure(1, 2, figsize=(9.0, 3.6))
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
