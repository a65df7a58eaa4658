"""Chapter 9 comparisons whose verdict is "differs", and why (issue 17).

The thesis' rig measurements are not available: the records are simulated stand-ins
(data/rig/rig_prbs.mat from npqft.plants.rig) and the tests run on that model.
"""

_RIG = (
    "not reproducible (stand-in data): the disturbance test runs on our stand-in rig "
    "(npqft.plants.rig), not the thesis' car"
)

KNOWN = {
    "overshoot of T_U step (Eq. 9.1)": (
        "misprint (rounding): Eq. 9.1 gives 15.6 %; the printed 16 % is the rounded design value"
    ),
    "settling time of T_L, 2 % (Eq. 9.2)": (
        "other reading: the printed 20 s fits T_L on the 5 % criterion or T_U on 2 %, "
        "not T_L on 2 % (24.6 s)"
    ),
    "disturbance decay to 2 % (Eq. 9.3)": (
        "misprint or missing parameter: Eq. 9.3 decays as e^(-0.55 t), below 2 % after 7.1 s; "
        "the printed 14 s does not follow from it"
    ),
    "back within ±5 RPM after the 450 N m load, ours (Sect. 9.9)": _RIG,
    "back within ±5 RPM after the 450 N m load, thesis G, F": _RIG,
}

KNOWN_FAST: dict[str, str] = {}
