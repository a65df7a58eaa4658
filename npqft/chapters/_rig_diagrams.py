"""Block diagrams of Chapters 6, 8, 9 and 10, drawn with :func:`npqft.plot.block_diagram`.

=====================================  ==================================================
Function                               Thesis figure
=====================================  ==================================================
:func:`idle_speed_diagram`             Fig. 6.1, the idle-speed loop (§6.2)
:func:`driveline_rig_diagram`          Fig. 8.3, the dynamometer rig's signal path (§8.5-8.8)
:func:`load_cell_diagram`              Fig. 8.13 with Eq. 8.2, the torque measurement (§8.9.2)
:func:`throttle_rig_diagram`           Fig. 8.14, the electronic-throttle bench (§8.10)
:func:`driveline_loop_diagram`         the 2-DOF loop of Chapter 9 on the rig (Fig. 5.11
                                       and 7.1 with the rig's signals; no figure of its own)
:func:`throttle_loop_diagram`          Fig. 10.2, the QFT structure of the throttle loop,
                                       discrete F(z), G(z) at 1 ms
=====================================  ==================================================

Private: the public names are re-exported by :mod:`npqft.chapters.ch06`, ``ch08``,
``ch09`` and ``ch10``. Each returns ``(fig, ax)``.
"""

from __future__ import annotations

__all__ = [
    "idle_speed_diagram",
    "driveline_rig_diagram",
    "load_cell_diagram",
    "throttle_rig_diagram",
    "driveline_loop_diagram",
    "throttle_loop_diagram",
]


def _loop(plant: str, controller: str, prefilter: str | None, labels: dict):
    """A one-loop diagram: [F] -> sum -> G -> plant -> y, feedback below, a disturbance
    entering the plant from above."""
    from ..plot import Arrow, Block, Point, Sum, block_diagram

    x0 = 1.1 if prefilter else 0.3
    xe, xg, xp, xb = x0 + 1.0, x0 + 2.2, x0 + 4.55, x0 + 6.0
    nodes = {
        "r": Point((0, 0)),
        "e": Sum((xe, 0)),
        "G": Block(controller, (xg, 0), width=1.3, height=0.75),
        "P": Block(plant, (xp, 0), width=1.9, height=0.75),
        "b": Point((xb, 0), dot=True),
        "y": Point((xb + 1.1, 0)),
        "d": Point((xp, 1.25)),
    }
    links = []
    if prefilter:
        nodes["F"] = Block(prefilter, (0.9, 0), width=0.9, height=0.75)
        links += [Arrow("r", "F"), Arrow("F", "e", sign="+")]
        nodes["r"] = Point((0, 0), label=labels["r"], label_side="above")
    else:
        links.append(Arrow("r", "e", labels["r"], sign="+"))
    links += [
        ("e", "G", labels["e"]),
        ("G", "P", labels["u"]),
        Arrow("P", "b", head=False),
        ("b", "y", labels["y"]),
        Arrow("b", "e", via=[(xb, -1.0), (xe, -1.0)], sign="-"),
        Arrow("d", "P", labels["d"], label_side="right"),
    ]
    return block_diagram(nodes, links)


def idle_speed_diagram():
    """Fig. 6.1: the idle-speed loop, PI on the ABV duty, load torque on the engine.

    Examples
    --------
    >>> fig, ax = idle_speed_diagram()
    >>> "engine" in " ".join(t.get_text() for t in ax.texts)
    True
    """
    return _loop(
        "IC engine\nspark 28° BTDC",
        "PI\n$K_p + K_i/s$",
        None,
        {"r": "$r$", "e": "$e$", "u": "ABV duty", "y": "speed [RPM]", "d": "load torque"},
    )


def driveline_loop_diagram():
    """The 2-DOF loop of Chapter 9 on the rig: F, G, the driveline, the roller torque.

    Examples
    --------
    >>> fig, ax = driveline_loop_diagram()
    >>> sorted(t.get_text() for t in ax.texts if t.get_text().startswith("$F"))
    ['$F(s)$']
    """
    return _loop(
        "driveline\n(1st gear, dyno)",
        "$G(s)$",
        "$F(s)$",
        {"r": "$r$ [RPM]", "e": "$e$", "u": "duty", "y": "wheel [RPM]", "d": "roller torque"},
    )


def throttle_loop_diagram():
    """Fig. 10.2 as run in Chapter 10: F(z), G(z) at 1 ms, the H-bridge and the throttle.

    Examples
    --------
    >>> fig, ax = throttle_loop_diagram()
    >>> sorted(t.get_text() for t in ax.texts if t.get_text().startswith("$G"))
    ['$G(z)$']
    """
    return _loop(
        "H-bridge\n+ throttle",
        "$G(z)$",
        "$F(z)$",
        {
            "r": "$r$ [V]",
            "e": "$e$",
            "u": "duty",
            "y": "sensor [V]",
            "d": "torque on the plate",
        },
    )


def driveline_rig_diagram():
    """Fig. 8.3: the signal path of the dynamometer rig (§8.5-8.8).

    The host PC runs ControlDesk and talks to the DS1005 processor board over the LAN; the
    DS4001 board sends the ABV PWM (and the spark word) through the buffer interface to
    the ECU's power stages, and reads the engine (360 PPR) and wheel (2500 PPR) encoders.

    Examples
    --------
    >>> fig, ax = driveline_rig_diagram()
    >>> any("DS4001" in t.get_text() for t in ax.texts)
    True
    """
    from ..plot import Arrow, Block, Point, block_diagram

    h = 0.8
    nodes = {
        "pc": Block("host PC\nControlDesk", (0.8, 1.5), width=1.5, height=h),
        "p": Block("DS1005\nprocessor", (3.0, 1.5), width=1.5, height=h),
        "io": Block("DS4001\ntiming, digital I/O", (5.5, 1.5), width=1.9, height=h),
        "io_in": Point((4.9, 1.1)),
        "buf": Block("buffer interface\nECU power stage", (5.5, -0.3), width=1.9, height=h),
        "car": Block("ABV, engine,\n1st gear, wheels", (3.0, -0.3), width=1.7, height=h),
        "dyno": Block("chassis dyno\nrollers", (0.8, -0.3), width=1.5, height=h),
    }
    links = [
        Arrow("pc", "p", "LAN"),
        Arrow("p", "io"),
        Arrow("io", "buf", "ABV PWM,\nspark word", label_side="right"),
        Arrow("buf", "car", "drive"),
        Arrow("car", "dyno", style="line"),
        Arrow(
            "car",
            "io_in",
            "encoders 360, 2500 PPR",
            via=[(3.0, 0.6), (4.9, 0.6)],
            label_at=1,
            label_side="below",
        ),
    ]
    return block_diagram(nodes, links, fontsize=8)


def load_cell_diagram():
    """Fig. 8.13 with Eq. 8.2: the roller torque measured by the load cell (§8.9.2).

    Examples
    --------
    >>> fig, ax = load_cell_diagram()
    >>> any("DS2003" in t.get_text() for t in ax.texts)
    True
    """
    from ..plot import Arrow, Block, Point, block_diagram

    h = 0.8
    nodes = {
        "t": Point((0, 0), label="$T_p$", label_side="above"),
        "arm": Block("torque arm\n$l_t$ = 534.95 mm", (1.3, 0), width=1.5, height=h),
        "lc": Block("load cell\nZEMIC H3", (3.3, 0), width=1.3, height=h),
        "amp": Block("amplifier\n±10 V", (5.1, 0), width=1.2, height=h),
        "ad": Block("DS2003\nA/D", (6.7, 0), width=1.0, height=h),
    }
    links = [
        Arrow("t", "arm"),
        Arrow("arm", "lc", "$F_L$"),
        Arrow("lc", "amp", "volts"),
        Arrow("amp", "ad"),
    ]
    return block_diagram(nodes, links, fontsize=8)


def throttle_rig_diagram():
    """Fig. 8.14: the electronic-throttle bench (§8.10).

    The DS4001 board makes a 20 kHz PWM signal and a direction bit; an H-bridge drives the
    throttle's DC motor; the potentiometer's 0-5 V reaches the DS2003 A/D board; the
    controller runs on the DS1005 every 1 ms.

    Examples
    --------
    >>> fig, ax = throttle_rig_diagram()
    >>> any("H-bridge" in t.get_text() for t in ax.texts)
    True
    """
    from ..plot import Arrow, Block, block_diagram

    h = 0.8
    nodes = {
        "p": Block("DS1005\ncontrol, 1 ms", (0.8, 0.0), width=1.45, height=h),
        "io": Block("DS4001\ndigital I/O", (3.0, 0.0), width=1.45, height=h),
        "hb": Block("H-bridge\nmotor driver", (5.6, 0.0), width=1.45, height=h),
        "tv": Block("Bosch throttle\nDC motor, plate", (5.6, -1.6), width=1.7, height=h),
        "ad": Block("DS2003 A/D", (0.8, -1.6), width=1.45, height=0.6),
    }
    links = [
        Arrow("p", "io"),
        Arrow("io", "hb", "PWM 20 kHz,\ndirection bit"),
        Arrow("hb", "tv", "motor voltage", label_side="right"),
        Arrow("tv", "ad", "potentiometer 0-5 V"),
        Arrow("ad", "p"),
    ]
    return block_diagram(nodes, links, fontsize=8)
