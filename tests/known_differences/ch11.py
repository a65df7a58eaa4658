"""Chapter 11: the comparisons whose verdict is "differs", and why (issue 17).

Chapter 11 prints no numbers of its own; the rows compare with the QFT Toolbox's published
Example 2 controller and with the thesis' §7.9 claim that the Chapter 7 responses stay
"always within the desired boundaries" (read as a worst excursion of 0).
"""

KNOWN = {  # differ in the FULL run (default parameters)
    "Example 2: high-frequency gain k_hf of G": (
        "other reading: the Toolbox's manual G misses the bounds between the seven design "
        "frequencies (dense check: tracking by 0.39 dB near 23 rad/s, |T| <= 1.2 by 0.02 dB "
        "near 2.9 rad/s); ours meets every bound on a dense (k, a, w) grid, which costs about "
        "16 % more k_hf (designed on the seven frequencies only it has 8x less k_hf and "
        "misses |T| <= 1.2 by 10.8 dB at 266 rad/s)"
    ),
    "time-domain design: worst excursion, thesis G, F (Eq. 7.21, 7.28)": (
        "not reproducible (stand-in model): the thesis' G and F were tuned on its own model; "
        "on our Chapter 4 driveline they leave the envelopes (the thesis prints no excursion)"
    ),
    "time-domain design: worst excursion, frequency-domain design (§7.7, §7.8)": (
        "other reading: QFT tracking bounds constrain |T|, not its phase, and the delay and "
        "backlash of our model add a floor; the thesis' 'always within' is not met here"
    ),
    "time-domain design: worst excursion, G and F together (nonlinear runs)": (
        "extension: the joint design shrinks the excursion but does not reach 0 (nor the "
        "physical floor) with a linear G of bounded gain on our model"
    ),
    "time-domain design: worst excursion, model-following: G and a reference generator": (
        "not reproducible (stand-in model): no controller reaches 0 on our model, whose "
        "joint floor (delay, Eq. 4.12 braking, peak torque; codesign.joint_floor) is above "
        "0; the model-following design comes closest but stays above the floor"
    ),
}

KNOWN_FAST = {  # differ only with fast=True (why: coarser grid, fewer records, ...)
}
