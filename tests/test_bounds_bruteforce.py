"""Fixed (non-random) brute-force cases for every kind of npqft.bounds.BOUND_KINDS.

For each kind, multi-point templates and fixed phases: the nominal loop magnitude is
scanned finely, each scan point is tested against the spec written here from its
equation (every template point ``L_i = L_0 P_i/P_0`` must meet it), and the bound must
allow exactly the scanned magnitudes that pass, both as stored (``intervals_db``, the
solved quadratics of Eq. 5.13-5.17) and as evaluated (``Bound.allows``). Every finite edge
of an allowed interval must be a transition of the scan. Scan points closer to a transition
than one scan step are not judged (the transition lies somewhere in that step).
These complement the hypothesis-based tests of tests/test_bounds.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from npqft.bounds import BOUND_KINDS, loop_magnitude_floor
from npqft.templates import Template

#: magnitude scan of |L_0| in dB, step 0.01 dB
STEP = 0.01
SCAN = np.arange(-50.0, 50.0 + STEP / 2, STEP)
PHASES = np.array([-355.0, -300.0, -250.0, -200.0, -185.0, -180.0, -175.0, -130.0, -90.0, -20.0])

#: multi-point templates, fixed: a spread in gain and phase around a nominal, and a
#: lopsided one whose nominal is not central (P_0 is not one of the points)
TEMPLATES = {
    "spread": Template(
        2.0,
        np.array([1.0, 1.8, 0.6 * np.exp(-0.5j), 1.3 * np.exp(0.35j), 0.9 * np.exp(-0.2j)])
        * np.exp(-1.2j),
        1.0 * np.exp(-1.2j),
    ),
    "lopsided": Template(
        5.0,
        0.05 * np.exp(-2.4j) * np.array([1.0, 3.0, 2.0 * np.exp(-0.8j), 0.7 * np.exp(0.4j)]),
        0.05 * 1.4 * np.exp(-2.6j),
    ),
}

#: spec levels, linear (tracking: dB)
LEVELS = {
    "stability": [1.2, 2.0],
    "sensor_noise": [0.3, 0.9],
    "output_disturbance": [0.5, 1.5],
    "input_disturbance": [0.02, 0.1],
    "control_effort": [5.0, 40.0],
    "tracking": [1.0, 6.0],
}


def _spec_holds(kind: str, level: float, tpl: Template, phase_deg: float) -> np.ndarray:
    """The spec at every scanned |L_0|, from its equation (True where all points pass)."""
    l0 = 10 ** (SCAN / 20) * np.exp(1j * np.radians(phase_deg))
    p0 = tpl.nominal
    p = np.asarray(tpl.points)
    L = l0[:, None] * (p / p0)[None, :]
    if kind in ("stability", "sensor_noise"):  # Eq. (5.13): |L/(1+L)| <= γ
        v = np.abs(L / (1 + L))
        return np.all(v <= level, axis=1)
    if kind == "output_disturbance":  # Eq. (5.14): |1/(1+L)| <= |T_D|
        return np.all(np.abs(1 / (1 + L)) <= level, axis=1)
    if kind == "input_disturbance":  # Eq. (5.16): |P/(1+L)| <= δ_U
        return np.all(np.abs(p[None, :] / (1 + L)) <= level, axis=1)
    if kind == "control_effort":  # Eq. (5.17): |G/(1+L)| <= δ_C, G = L_0/P_0
        g = l0[:, None] / p0
        return np.all(np.abs(g / (1 + L)) <= level, axis=1)
    if kind == "tracking":  # Eq. (5.15): max_i 20log|T_i| - min_j 20log|T_j| <= δ_R
        t = 20 * np.log10(np.abs(L / (1 + L)))
        return t.max(axis=1) - t.min(axis=1) <= level
    raise AssertionError(kind)


def _judged(ok: np.ndarray) -> np.ndarray:
    """Scan points at least one step away from a transition of ``ok``."""
    change = np.flatnonzero(ok[1:] != ok[:-1])
    far = np.ones(ok.shape, bool)
    for c in change:
        far[max(c - 1, 0) : c + 3] = False
    return far


@pytest.mark.parametrize("tname", list(TEMPLATES))
@pytest.mark.parametrize("kind", list(BOUND_KINDS))
def test_bound_equals_brute_force_scan(kind, tname):
    assert set(LEVELS) == set(BOUND_KINDS)  # a new kind needs a case here
    tpl = TEMPLATES[tname]
    for level in LEVELS[kind]:
        b = BOUND_KINDS[kind].construct(tpl, level, phase_deg=PHASES, points="all")
        grid = b.allows_on_grid(SCAN)  # from the stored intervals
        for i, ph in enumerate(PHASES):
            truth = _spec_holds(kind, level, tpl, ph)
            far = _judged(truth)
            where = f"{kind} level {level} template {tname} phase {ph}"
            np.testing.assert_array_equal(grid[i][far], truth[far], err_msg=where)
            np.testing.assert_array_equal(b.allows(ph, SCAN)[far], truth[far], err_msg=where)
            # every finite interval edge is a transition of the scan (within one step)
            edges = b.intervals_db[i][np.isfinite(b.intervals_db[i])]
            flips = SCAN[np.flatnonzero(truth[1:] != truth[:-1])] + STEP / 2
            edges = edges[(edges > SCAN[0]) & (edges < SCAN[-1])]
            for e in edges:
                assert flips.size and np.min(np.abs(flips - e)) <= STEP, (where, e)
            assert edges.size == flips.size, (where, edges, flips)


def test_cases_are_not_trivial():
    """Each case has allowed and forbidden magnitudes at some phase (else it tests nothing)."""
    for kind in BOUND_KINDS:
        for tpl in TEMPLATES.values():
            for level in LEVELS[kind]:
                truth = np.array([_spec_holds(kind, level, tpl, ph) for ph in PHASES])
                assert truth.any() and not truth.all(), (kind, level)


@pytest.mark.parametrize("tname", list(TEMPLATES))
def test_input_disturbance_and_control_effort_hand_values(tname):
    """At the phase where every |1 + L_i| grows with |L_0| the bound is one floor; its edge
    is the largest over the points of the root of |P_i|/|1 + L_i| = δ (resp. |G|/|1+L_i|),
    solved here by bisection on each point separately."""
    tpl = TEMPLATES[tname]
    ph = -20.0  # L_i near the positive real axis: |1 + L_i| increasing in |L_0|
    l0dir = np.exp(1j * np.radians(ph))
    q = np.asarray(tpl.points) / tpl.nominal
    assert np.all(np.cos(np.radians(ph) + np.angle(q)) > 0)

    def root(f):  # f decreasing in dB from > 0 to < 0
        lo, hi = -80.0, 80.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if f(mid) > 0 else (lo, mid)
        return 0.5 * (lo + hi)

    d_u = 0.3 * np.abs(tpl.points).min()
    edge_u = max(
        root(lambda m, i=i: abs(tpl.points[i]) / abs(1 + 10 ** (m / 20) * l0dir * q[i]) - d_u)
        for i in range(q.size)
    )
    b = BOUND_KINDS["input_disturbance"].construct(tpl, d_u, phase_deg=[ph], points="all")
    assert b.intervals_db[0, -1, 0] == pytest.approx(edge_u, abs=1e-7)
    assert b.intervals_db[0, -1, 1] == np.inf
    # control effort |L_0/P_0| / |1 + L_i| <= δ_C rises to 1/|q_i P_0| as |L_0| grows: with
    # δ_C above every limit it holds everywhere; below the smallest, only low gains pass
    limits = 1 / np.abs(q * tpl.nominal)
    b_all = BOUND_KINDS["control_effort"].construct(
        tpl, 1.01 * limits.max(), phase_deg=[ph], points="all"
    )
    assert b_all.intervals_db[0, 0, 0] == -np.inf and b_all.intervals_db[0, 0, 1] == np.inf
    d_c = 0.5 * limits.min()
    edge_c = min(
        root(
            lambda m, i=i: (
                d_c - 10 ** (m / 20) / abs(tpl.nominal) / abs(1 + 10 ** (m / 20) * l0dir * q[i])
            )
        )
        for i in range(q.size)
    )
    b_c = BOUND_KINDS["control_effort"].construct(tpl, d_c, phase_deg=[ph], points="all")
    assert b_c.intervals_db[0, 0, 0] == -np.inf
    assert b_c.intervals_db[0, 0, 1] == pytest.approx(edge_c, abs=1e-7)


def test_loop_magnitude_floor_brute_force():
    """Table 7.2's floor |L_i| >= L_D for every point: |L_0| >= L_D - min_i 20log|P_i/P_0|."""
    for tpl in TEMPLATES.values():
        b = loop_magnitude_floor(tpl, 6.0, phase_deg=PHASES)
        q = np.abs(np.asarray(tpl.points) / tpl.nominal)
        truth = np.all(SCAN[:, None] + 20 * np.log10(q)[None, :] >= 6.0, axis=1)
        far = _judged(truth)
        for ph in PHASES:
            np.testing.assert_array_equal(b.allows(ph, SCAN)[far], truth[far])
