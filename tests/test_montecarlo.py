"""Tests of npqft.verify.monte_carlo: executor- and chunking-independence, failures, and
the excursion bookkeeping against runs whose excursion is known in closed form."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import control
import numpy as np
import pytest

from npqft.plants.driveline import DrivelineParams
from npqft.specs import QFTSpecs
from npqft.verify import (
    MonteCarloError,
    MonteCarloResult,
    driveline_parameter_sets,
    monte_carlo,
)

DT = 0.01
N_SAMPLES = 250
SPECS = QFTSpecs(1.2, control.tf([1], [0.05, 1]), control.tf([1], [3.0, 1]))
G = control.tf([10.0, 10.0], [1.0, 0.0])  # PI, N m per rad/s
F = control.tf([1.0], [0.2, 1.0])


def _inputs(n: int = 5) -> np.ndarray:
    t = np.arange(N_SAMPLES) * DT
    return np.vstack([a * (t >= 0.05) for a in np.linspace(2.0, 6.0, n)])


SETS = [
    DrivelineParams().replace(J_v=jv, tau_d=td, alpha_bl=ab)
    for jv, td, ab in ((125.0, 0.15, 0.035), (158.0, 0.10, 0.030), (140.0, 0.20, 0.040))
]


def _gain_sim(params, controller, reference, dt, prefilter=None, output_disturbance=None,
              **kw):  # fmt: skip
    """A 'plant' with a known excursion: (1 + J_v / 1000) times a first-order lag of 0.5 s
    (between T_U's 0.05 s and T_L's 3 s), exactly discretised (+ the measurement noise)."""
    e = np.exp(-dt / 0.5)
    y = np.zeros_like(reference)
    for k in range(1, reference.shape[1]):
        y[:, k] = e * y[:, k - 1] + (1 - e) * reference[:, k - 1]
    y *= 1.0 + params.J_v / 1000.0
    return y if output_disturbance is None else y + output_disturbance


def _failing_sim(params, controller, reference, dt, **kw):
    if params.J_v > 150.0:
        raise FloatingPointError(f"solver blew up for J_v = {params.J_v}")
    return _gain_sim(params, controller, reference, dt, **kw)


def _run(executor=None, chunk_size=2, **kw):
    return monte_carlo(G, F, _inputs(), SETS, DT, specs=SPECS, executor=executor,
                       chunk_size=chunk_size, progress=False, **kw)  # fmt: skip


def _same(a: MonteCarloResult, b: MonteCarloResult):
    for name in ("excursion", "margin", "time", "side"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.fixture(scope="module")
def serial() -> MonteCarloResult:
    return _run()


def test_parameter_sets_grid_and_random():
    grid = driveline_parameter_sets({"k_s": (6e3, 8e3), "tau_d": (0.1, 0.2)}, 3, method="grid")
    assert len(grid) == 9
    assert sorted({p.k_s for p in grid}) == [6e3, 7e3, 8e3]
    assert all(p.J_v == DrivelineParams().J_v for p in grid)  # the others stay Table 7.1
    a = driveline_parameter_sets(n=4, rng=3)
    b = driveline_parameter_sets(n=4, rng=3)
    assert a == b and len(a) == 4
    assert all(0.10 <= p.tau_d <= 0.20 for p in a)
    with pytest.raises(ValueError, match=r"ranges: 'stiffness' is not a DrivelineParams field"):
        driveline_parameter_sets({"stiffness": (1, 2)}, 2)
    with pytest.raises(ValueError, match=r"method must be 'random' or 'grid', got 'lhs'"):
        driveline_parameter_sets(n=2, method="lhs")


def test_result_shapes_worst_and_summary(serial):
    mc = serial
    assert mc.excursion.shape == (3, 5) and mc.runs == 15 and mc.chunks == 9
    w = mc.worst
    assert set(w) >= {"input", "parameter_set", "parameters", "side", "excursion"}
    s = mc.summary()
    assert s["runs"] == 15 and s["parameter_sets"] == 3 and s["workers"] == 1
    assert s["worst_excursion"] == pytest.approx(w["excursion"])
    assert "seconds" not in s
    df = mc.table()
    assert len(df) == 15 and {"J_v", "tau_d", "alpha_bl", "excursion", "side"} <= set(df)
    assert isinstance(mc.message, str) and mc.message


def test_known_excursion_and_worst_case():
    """y = (1 + J_v/1000) lag(r): at the end (t - t_step = 2.44 s, lag at 1 - e^-4.88,
    T_U at 1) the excursion above the upper border is (J_v/1000) a - (1 + J_v/1000) a
    e^-4.88 and, the lag being slower than T_U, that is the largest; the worst is the
    largest J_v and the largest step."""
    r = _inputs(4)
    mc = monte_carlo(G, None, r, SETS, DT, specs=SPECS, simulate=_gain_sim, progress=False)
    assert not mc.ok
    a = r[:, -1]
    jv = np.array([p.J_v for p in SETS])
    # the largest excursion is at least the settled one and at most it plus a * e^(-1)
    lag_end = 1.0 - np.exp(-(N_SAMPLES - 1 - 5) * DT / 0.5)
    expected = np.outer(1.0 + jv / 1000.0, a) * lag_end - a[None, :]
    np.testing.assert_allclose(mc.excursion, expected, rtol=0, atol=2e-3 * a.max())
    assert np.all(mc.side == 1)
    w = mc.worst
    assert w["parameter_set"] == int(np.argmax(jv)) and w["input"] == 3 and w["side"] == "above"
    assert w["parameters"]["J_v"] == pytest.approx(jv.max())
    assert (
        "leave the envelope" in mc.message and f"parameter set {w['parameter_set']}" in mc.message
    )


@pytest.mark.parametrize("chunk_size", [1, 3, 128])
def test_chunking_independent(serial, chunk_size):
    _same(serial, _run(chunk_size=chunk_size))


def test_noise_seeded_per_run_not_per_chunk():
    kw = dict(simulate=_gain_sim, noise=0.05, rng=11)
    a = _run(chunk_size=1, **kw)
    b = _run(chunk_size=4, executor=ThreadPoolExecutor(2), **kw)
    _same(a, b)
    c = _run(chunk_size=1, simulate=_gain_sim, noise=0.05, rng=12)
    assert not np.array_equal(a.margin, c.margin)


def test_thread_and_process_pools_give_the_serial_answer(serial):
    with ThreadPoolExecutor(2) as ex:
        threads = _run(ex, chunk_size=3)
    assert threads.workers == 2
    _same(serial, threads)
    with ProcessPoolExecutor(2) as ex:
        procs = _run(ex, chunk_size=4)
    _same(serial, procs)


@pytest.mark.slow  # a LocalCluster of 2 processes: ~10 s to start on this machine
def test_dask_local_cluster_gives_the_serial_answer(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster:  # fmt: skip
        with distributed.Client(cluster) as client:
            mc = _run(client, chunk_size=4)
            with pytest.raises(MonteCarloError, match=r"parameter set \d, inputs"):
                _run(client, simulate=_failing_sim)
    assert mc.workers == 2
    _same(serial, mc)


@pytest.mark.parametrize("pool", [None, ThreadPoolExecutor, ProcessPoolExecutor])
def test_failing_worker_is_a_clear_error(pool):
    bad = [i for i, p in enumerate(SETS) if p.J_v > 150.0]
    assert bad, "the test needs a parameter set with J_v > 150"
    ex = pool(2) if pool is not None else None
    try:
        with pytest.raises(MonteCarloError) as info:
            _run(ex, simulate=_failing_sim)
    finally:
        if ex is not None:
            ex.shutdown()
    msg = str(info.value)
    assert "Monte-Carlo chunk" in msg and "no result is returned" in msg
    assert "FloatingPointError: solver blew up for J_v" in msg
    assert any(f"parameter set {j}, inputs" in msg for j in bad)


def test_validation():
    with pytest.raises(ValueError, match=r"param_sets must hold at least one"):
        monte_carlo(G, F, _inputs(), [], DT, specs=SPECS, progress=False)
    with pytest.raises(TypeError, match=r"param_sets\[0\] must be a DrivelineParams"):
        monte_carlo(G, F, _inputs(), [1.0], DT, specs=SPECS, progress=False)
    with pytest.raises(TypeError, match=r"executor must have a submit method"):
        monte_carlo(G, F, _inputs(), SETS, DT, specs=SPECS, executor=3, progress=False)
    with pytest.raises(ValueError, match=r"chunk_size"):
        monte_carlo(G, F, _inputs(), SETS, DT, specs=SPECS, chunk_size=0, progress=False)


def test_lean_runs_and_envelope_cache_give_the_full_answer(serial, monkeypatch):
    """The default runs store the output only and remember the envelopes: the same numbers,
    bit for bit, as full results (every state and torque) with every envelope recomputed."""
    from npqft.verify import _montecarlo as mcmod

    monkeypatch.setattr(mcmod, "_ENVELOPES_KEPT", 0)  # every chunk computes its envelope
    mcmod._ENVELOPES.clear()
    full = _run(output_only=False)
    assert len(mcmod._ENVELOPES) == 0
    _same(serial, full)


def test_cached_envelope_is_the_computed_one_and_keyed_by_everything():
    from npqft.specs import tracking_envelope
    from npqft.verify import _montecarlo as mcmod

    mcmod._ENVELOPES.clear()
    r = _inputs(3)
    models = (SPECS.tracking_upper, SPECS.tracking_lower)
    y0 = np.zeros(3)
    a = mcmod.cached_tracking_envelope(r, DT, models, y0)
    assert mcmod.cached_tracking_envelope(r, DT, models, y0) is a  # remembered
    direct = tracking_envelope(r, DT, *models, initial=y0)
    np.testing.assert_array_equal(a.upper, direct.upper)
    np.testing.assert_array_equal(a.lower, direct.lower)
    # another initial output, reference, dt or model is another envelope
    others = [
        mcmod.cached_tracking_envelope(r, DT, models, y0 + 1.0),
        mcmod.cached_tracking_envelope(r * 2.0, DT, models, y0),
        mcmod.cached_tracking_envelope(r, 2 * DT, models, y0),
        mcmod.cached_tracking_envelope(r, DT, (control.tf([1], [0.1, 1]), models[1]), y0),
    ]
    for env in others:
        assert env is not a and not np.array_equal(env.upper, a.upper)
    assert len(mcmod._ENVELOPES) == mcmod._ENVELOPES_KEPT  # bounded


def test_closed_loop_output_only_is_the_full_output():
    from npqft.plants.driveline import simulate_closed_loop

    r = _inputs(3) + 1.0
    d = np.zeros_like(r)
    d[:, 100:] = 0.3
    for engine in ("numba", "numpy"):
        if engine == "numba":
            pytest.importorskip("numba")
        kw = dict(prefilter=F, output_disturbance=d, progress=False, engine=engine)
        full = simulate_closed_loop(SETS[0], G, r, DT, **kw)
        y = simulate_closed_loop(SETS[0], G, r, DT, output_only=True, **kw)
        assert isinstance(y, np.ndarray)
        np.testing.assert_array_equal(y, full.output)
