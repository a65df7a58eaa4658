"""Chapter 10 comparisons whose verdict is "differs", and why (issue 17).

Read by the known-differences test: a verdict that changes fails it.
"""

_STAND_IN = (
    "not reproducible (stand-in data): our throttle model (npqft.plants.throttle, "
    "unverified DV-E5 parameters) is not the thesis' bench, and our loop is shaped on it"
)

KNOWN = {
    "T_RL settling 4/(ζ ω_n) (§10.3.3: 0.2 s)": (
        "other reading: 4/(ζ ω_n) = 4/20.25 = 0.1975 s is the thesis' 0.2 s rounded "
        "(1.2 % apart, beyond the 1 % of 'agrees')"
    ),
    "T_RU overshoot (§10.3.3: no OS)": (
        "other reading: Eq. 10.4 has ζ = 0.91 and overshoots by 0.1 %, 'no OS' to the eye"
    ),
    "T_RL 2 % settling time": (
        "other reading: the printed 0.2 s is the 4/(ζ ω_n) estimate; the exact 2 % settling "
        "time of Eq. 10.5 is 0.21 s"
    ),
    "prefilter time constant τ (Tustin reading of Eq. 10.8)": _STAND_IN,
    "rise time, opening (§10.4)": _STAND_IN,
    "settling time, opening (§10.4, read as settling)": _STAND_IN,
    "rise time, closing (§10.4)": _STAND_IN,
    "settling time, closing (§10.4, read as settling)": (
        _STAND_IN + "; on closing the plate stops at limp-home until the integrator "
        "overcomes the spring"
    ),
    "overshoot (§10.4: 0.09 %)": _STAND_IN + "; our opening step does not overshoot",
}

KNOWN_FAST = {
    "records (§10.3.1)": "fewer records: a fast run simulates 4 of the 14 PRBS records",
}
