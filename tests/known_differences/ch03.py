"""Chapter 3: the comparisons whose verdict is "differs", and why (issue 17)."""

KNOWN = {
    "N=45: grid frequency of bin 4": (
        "misprint (rounding): the thesis prints 4/45·5 = 0.444 Hz as 0.44, 1 % off"
    ),
    "N=45: largest amplitude near 0.5 Hz": (
        "the leakage the example shows: with N = 45 the 0.5 Hz tone (amplitude 2) falls "
        "between bins 4 and 5, which hold 1.34 and 1.22; the thesis prints no leaked value"
    ),
}

KNOWN_FAST = {}
