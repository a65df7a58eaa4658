"""Chapter 7: the comparisons whose verdict is "differs", and why (issue 17)."""

_STAND_IN = (
    "not reproducible (stand-in data): our simulated LTIE set of our Chapter 4 model, not "
    "the thesis' own simulations"
)

KNOWN = {  # differ in the FULL run (default parameters)
    "printed Eq. 7.11: peak overshoot": "misprint/rounding: the printed Eq. 7.11 "
    "coefficients peak at 17.18 %, the text says 17 % (1.1 % apart)",
    "printed Eq. 7.11: peak time": "misprint/rounding: the printed Eq. 7.11 peaks at 1.40 s, "
    "the text says 1.36 s",
    "printed Eq. 7.11: ω_b (-3 dB)": "other reading: 3.073 rad/s is not the -3 dB bandwidth "
    "of the printed Eq. 7.11 (3.39 rad/s); 3 dB below its 1.18 dB peak gives 3.025 rad/s",
    "our T_U: settling time (2 %)": "missing parameter: the Eq. 7.11 shape with the "
    "imposed overshoot and peak time settles in 5.14 s; the thesis' 5 s is a requirement, "
    "not imposed",
    "T_U ω_n of the second-order part": "other reading: our T_U is re-solved for the "
    "stated 1.36 s peak time (Eq. 7.11 as printed peaks at 1.40 s), which raises ω_n by 4 %",
    "T_U DC coefficient 8.399/2.128": "other reading: follows from the re-solved ω_n "
    "(1.36 s peak time instead of the printed 1.40 s)",
    "T_L rise time": "other reading: the 3.21 s is neither the 10-90 % rise (2.23 s) nor "
    "the 0-95 % rise (3.12 s) of Eq. 7.12",
    "T_L overshoot": "misprint: ζ = 0.9 < 1 overshoots by exp(-ζπ/√(1-ζ²)) = 0.15 %, the "
    "thesis says none",
    "our T_U: ω_b (-3 dB)": "other reading: our T_U (re-solved for the 1.36 s peak time) "
    "has a wider band than the printed one",
    "our T_U: ω_h (-12 dB)": "other reading: our T_U (re-solved for the 1.36 s peak time) "
    "has a wider band than the printed one",
    "unstable poles of the nominal fit": _STAND_IN + "; our 7/7 fit is stable, Eq. 7.19 "
    "has one unstable pole",
    "G(s) order (denominator)": "other reading: our controller structure (a parameter) "
    "has three poles, the thesis' hand-shaped G four",
    "G unstable pole (a4 = -0.01156)": "other reading: our G has an integrator at 0, the "
    "thesis' G a pole at +0.000575 rad/s",
    "F(s) pole (frequency-domain F)": _STAND_IN + "; F is fitted in our F_L..F_U band",
    "worst tracking excursion, driver demands": _STAND_IN + "; the thesis' 'always within "
    "the desired boundaries' is not reproduced on our model (every run leaves the envelope)",
    "worst tracking excursion, thesis G, F on our model": _STAND_IN + "; the thesis' own "
    "G, F leave our envelopes too",
}

KNOWN_FAST = {  # differ only with fast=True
    "driver inputs (records)": "fewer records: the fast run uses the 2 x 2 x 2 corners of "
    "the 21 x 5 x 5 grid",
}
