"""Design-from-data comparisons whose verdict is "differs", and why (issue 17).

The bundled test drives are simulated stand-ins from our Chapter 4 driveline, not the
thesis' data, and the page designs its own loop from time-domain numbers.
"""

_DATA = (
    "not reproducible (stand-in data): the test drives are simulated from our Chapter 4 "
    "model (npqft.plants.driveline), not the thesis' driveline"
)

KNOWN = {
    "nominal |P0| at 0.5 rad/s (Eq. 7.19)": _DATA + " (0.7 dB apart, centroid nominal)",
    "nominal |P0| at 6.6 rad/s (Eq. 7.19)": (
        _DATA + "; the test-drive inputs barely excite 6.6 rad/s (-42 dB)"
    ),
    "plant delay (Table 7.1 τ_d)": (
        "other reading: a low-order fit's delay also absorbs the lag of the modes it leaves out"
    ),
    "prefilter pole (Eq. 7.28)": (
        "other reading: F is fitted to our loop and to T_U, T_L made from the time-domain "
        "parameters, not to Eq. 7.11-7.12"
    ),
}

KNOWN_FAST: dict[str, str] = {}
