"""Chapter 4: the comparisons whose verdict is "differs", and why (issue 17)."""

KNOWN = {
    "J_v (Table 7.1) vs Eq. (4.10) as printed": (
        "other reading: Eq. (4.10) as printed, J_w + (m_v + m_w) r_w^2, gives 118.4 kg m^2; "
        "read per wheel for four wheels it gives 140.8, Table 7.1's 140 (the model uses 140)"
    ),
    "K_cl (Table 7.1) vs Eq. (4.15) with k_cl1, k_cl2": (
        "other reading: Table 7.1's 527.12 N m/rad is Eq. (4.15) applied to the second clutch "
        "stage and the stop (k_cl2, k_cl3), not to the two stages (9.81 N m/rad)"
    ),
}

KNOWN_FAST = {}
