"""Chapter 6 comparisons whose verdict is "differs", and why (issue 17).

Chapter 6 publishes no model of its engine: the stand-in (npqft.plants.engine, a
mean-value engine with an ABV bypass) has another DC gain and its manifold-speed
resonance near 3 rad/s, which set the phase crossover and so the gain margin.
"""

_PLANT = (
    "not reproducible (stand-in data): our stand-in engine is not the thesis' engine "
    "(its gain and its resonance near 3 rad/s set the phase crossover and the GM)"
)

KNOWN = {
    "thesis PI: GM (§6.4)": _PLANT,
    "thesis PI: PM (§6.4)": _PLANT,
    "Kp of the max-Ki PI (Eq. 6.3)": _PLANT + "; the FRF is also extended below 0.1 rad/s",
    "Ki of the max-Ki PI (Eq. 6.3)": _PLANT + "; the FRF is also extended below 0.1 rad/s",
    "Ki of the max-Ki PI, exact linearisation": _PLANT,
}

KNOWN_FAST: dict[str, str] = {}
