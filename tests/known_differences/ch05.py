"""Chapter 5: the comparisons whose verdict is "differs", and why (issue 17)."""

KNOWN = {
    "2 % settling time of T_U": (
        "other reading: Eq. (5.8)'s t_s = 4/(ζ ω_n) = 3 s is the exponential-envelope "
        "estimate; the step response of T_U itself stays within 2 % after 2.63 s"
    ),
}

KNOWN_FAST = {}
