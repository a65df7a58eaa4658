"""Chapter 4 (the driveline model): the notebook's parameter schema and Fig. 4.3.

=============================  ===========================================================
:data:`SCHEMA`                 the parameters
:func:`driveline_diagram`      Fig. 4.3, the four-inertia driveline model (Eq. 4.1-4.9)
:data:`FIGURES`                the thesis' figures and what the page does with each
:func:`damping_share`          the share of the engine torque a damping absorbs at steady
                               state (why the wheel speed is low, Table 7.1)
:func:`torque_shares`          every damping's and the drag's share at a steady tip-in
=============================  ===========================================================
"""

from __future__ import annotations

from ._params import Param, Schema, run_params

__all__ = ["SCHEMA", "FIGURES", "driveline_diagram", "damping_share", "torque_shares"]

#: The thesis' figures of Chapter 4 and what the page does with each, for
#: :func:`npqft.report.figure_table`.
FIGURES = [
    ("4.1", "Nonlinear clutch elastic torque characteristics", "reproduced", "Eq. 4.3 rebuilt"),
    ("4.2", "Backlash torque characteristics", "reproduced", "Eq. 4.7"),
    ("4.3", "Driveline mathematical model", "redrawn", "from §4.2, Eq. 4.1-4.9"),
    (
        "4.4",
        "Backlash simulation",
        "not reproducible",
        "a simulation diagram of Eq. 4.7; shown instead: a simulated backlash traverse",
    ),
    (
        "4.6-4.7",
        "Negative torque restriction flow chart and block diagram",
        "not reproducible",
        "missing from the thesis text; shown instead: the restriction of Eq. 4.12 at work",
    ),
    ("4.8", "Slow vehicle launch (light tip-in, 50 N m)", "reproduced", "our model, §4.4"),
    ("4.9", "Slow vehicle launch (heavy tip-in, 150 N m)", "reproduced", "our model, §4.4"),
]


def _tipin(values: dict) -> tuple[str, str] | None:
    if values["tipin_time"] > values["duration"] / 3:
        return "tipin_time", "in [0, duration/3] s"
    return None


SCHEMA = Schema(
    "ch04",
    [
        *run_params(),
        Param(
            "light_torque",
            "float",
            50.0,
            "light tip-in engine torque demand of Fig. 4.8 (N m)",
            low=5,
            high=400,
        ),
        Param(
            "heavy_torque",
            "float",
            150.0,
            "heavy tip-in engine torque demand of Fig. 4.9 (N m)",
            low=5,
            high=400,
        ),
        Param("duration", "float", 10.0, "simulated time of each launch (s)", low=3, high=60),
        Param(
            "dt",
            "float",
            0.01,
            "sample interval (s), as in Chapter 7",
            check=lambda v: None if 0 < v <= 0.02 else "a float in (0, 0.02]",
        ),
        Param("tipin_time", "float", 0.5, "time of the tip-in step (s)", low=0),
    ],
    checks=[_tipin],
)


def driveline_diagram():
    """Fig. 4.3, the driveline model: four inertias joined by compliances (Eq. 4.1-4.9).

    Engine :math:`J_e` (driven by :math:`T_e`), clutch (two-stage spring :math:`k_{cl}`,
    friction :math:`c_{cl}`, Eq. 4.2-4.3), transmission :math:`J_t` and the gear ratio
    :math:`t_r` (Eq. 4.4-4.5), the backlash of gap :math:`2\\alpha_{bl}` with contact
    stiffness and damping :math:`k_{bl}, c_{bl}` (Eq. 4.7), the coupling :math:`J_{co}`
    (Eq. 4.6), the drive shaft :math:`k_s, c_s` (Eq. 4.8) and the wheels with the vehicle
    :math:`J_{eq}`, loaded by :math:`T_l` (Eq. 4.9). Each inertia carries its viscous damping.

    Returns
    -------
    fig, ax
        From :func:`npqft.plot.block_diagram`.

    Examples
    --------
    >>> fig, ax = driveline_diagram()
    >>> len(ax.lines) >= 3  # three compliances drawn as springs
    True
    """
    from ..plot import Arrow, Block, Point, block_diagram

    box = {"width": 1.0, "height": 0.9}
    nodes = {
        "Te": Point((-0.6, 0)),
        "Je": Block("$J_e$\n$b_e$", (0.8, 0), **box),
        "Jt": Block("$J_t$\n$b_t$", (3.2, 0), **box),
        "tr": Block("$t_r$", (4.6, 0), width=0.6, height=0.6, fill="#f4efe6"),
        "Jco": Block("$J_{co}$\n$b_{co}$", (7.0, 0), **box),
        "Jeq": Block("$J_{eq}$\n$b_{eq}$", (9.4, 0), **box),
        "Tl": Point((10.8, 0)),
    }
    links = [
        ("Te", "Je", "$T_e$"),
        Arrow("Je", "Jt", "clutch\n$k_{cl},\\ c_{cl}$", style="spring"),
        Arrow("Jt", "tr", style="line"),
        Arrow("tr", "Jco", "backlash $2\\alpha_{bl}$\n$k_{bl},\\ c_{bl}$", style="spring"),
        Arrow("Jco", "Jeq", "shaft\n$k_s,\\ c_s$", style="spring"),
        ("Tl", "Jeq", "$T_l$"),
    ]
    return block_diagram(nodes, links)


def damping_share(damping: float, speed: float, torque: float) -> float:
    """Fraction of a driving torque that a viscous damping absorbs at a steady speed.

    At steady state every damping :math:`b_i` takes :math:`b_i\\,\\omega_i` of the torque;
    the share is :math:`b\\,\\omega / T` (for a damping on the engine side of the gear,
    ``speed`` is that side's speed).

    Parameters
    ----------
    damping : float
        Viscous damping, N m s/rad.
    speed : float
        Steady angular speed of the damped inertia, rad/s.
    torque : float
        Driving torque, N m (nonzero).

    Returns
    -------
    float
        The share, 0..1 for a damping that absorbs part of the torque.

    Examples
    --------
    >>> damping_share(2.0, 10.0, 40.0)
    0.5
    """
    if torque == 0:
        raise ValueError("torque must be nonzero, got 0")
    return float(damping) * float(speed) / float(torque)


def torque_shares(params, torque: float) -> dict[str, float]:
    """Where a constant engine torque goes at steady state: each damping's and the drag's share.

    At the equilibrium of Eq. (4.1)-(4.11) (:func:`npqft.plants.driveline.steady_state`)
    every inertia turns at one reflected speed: the engine-side dampings :math:`b_e, b_t`
    take :math:`b\\,t_r\\omega_w`, the wheel-side ones :math:`b_{co}, b_{eq}` and the drag
    :math:`k_d\\omega_w^2` take their torque divided by :math:`t_r` (referred to the engine).
    The shares add up to 1.

    Parameters
    ----------
    params : npqft.plants.driveline.DrivelineParams
        The model (Table 7.1 by default).
    torque : float
        Engine torque, N m (nonzero).

    Returns
    -------
    dict
        ``{"b_e": .., "b_t": .., "b_co": .., "b_eq": .., "drag": .., "wheel_speed": ..}``
        (shares 0..1, and the steady wheel speed in rad/s).

    Examples
    --------
    >>> from npqft.plants.driveline import DrivelineParams
    >>> s = torque_shares(DrivelineParams(), 50.0)
    >>> round(s["b_t"], 3), round(s["wheel_speed"], 2)
    (0.909, 4.1)
    >>> round(sum(v for k, v in s.items() if k != "wheel_speed"), 9)
    1.0
    """
    from ..plants.driveline import steady_state

    w = float(steady_state(params, torque)[6])
    we, tr = params.t_r * w, params.t_r
    shares = {
        "b_e": damping_share(params.b_e, we, torque),
        "b_t": damping_share(params.b_t, we, torque),
        "b_co": damping_share(params.b_co, w / tr, torque),
        "b_eq": damping_share(params.b_eq, w / tr, torque),
        "drag": params.drag_coefficient * w * abs(w) / (tr * torque),
    }
    return {**shares, "wheel_speed": w}
