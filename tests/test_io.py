"""npqft.io: records and loaders, checked against files written independently."""

import numpy as np
import pandas as pd
import pytest
from scipy import io as sio

from npqft.io import Record, RecordError, load_records, records_to_arrays, save_records_npz
from npqft.paths import data_file


def _tuy(n=64, dt=0.01, seed=0):
    g = np.random.default_rng(seed)
    t = np.arange(n) * dt
    return t, g.normal(size=n), g.normal(size=n)


def test_record_roundtrip_and_dt():
    t, u, y = _tuy()
    r = Record(t=t, u=u, y=y, name="a", units={"u": "N m"})
    assert r.dt == pytest.approx(0.01)
    assert r.n_samples == 64
    assert not r.u.flags.writeable
    np.testing.assert_array_equal(r.y, y)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (
            dict(u=np.r_[np.zeros(10), np.nan, np.zeros(53)]),
            r"record 'r': u has 1 non-finite .* sample 10",
        ),
        (dict(y=np.zeros(63)), r"t, u and y must have equal lengths"),
        (dict(t=np.r_[0, 0.01, 0.03, np.arange(3, 64) * 0.01]), r"t must be strictly increasing"),
        (
            dict(t=np.r_[np.arange(32) * 0.01, 0.3105 + np.arange(32) * 0.01]),
            r"not uniformly sampled",
        ),
        (dict(u=np.zeros((2, 32)), y=np.zeros((2, 32)), t=np.arange(32)), r"u must be 1-D"),
    ],
)
def test_record_rejects(kwargs, match):
    t, u, y = _tuy()
    base = dict(t=t, u=u, y=y, name="r")
    base.update(kwargs)
    with pytest.raises(RecordError, match=match):
        Record(**base)


def test_record_too_short():
    with pytest.raises(RecordError, match="needs at least 8 samples, got 4"):
        Record(t=np.arange(4.0), u=np.zeros(4), y=np.zeros(4), name="s")


def test_csv_many_records_with_units(tmp_path):
    rows = []
    for rec in ("a", "b"):
        t, u, y = _tuy(seed=hash(rec) % 100)
        rows.append(
            pd.DataFrame({"run": rec, "time [s]": t, "torque [N m]": u, "speed [rad/s]": y})
        )
    p = tmp_path / "runs.csv"
    pd.concat(rows).to_csv(p, index=False)
    recs = load_records(p, t="time", u="torque", y="speed", record="run")
    assert [r.name for r in recs] == ["runs/a", "runs/b"]
    assert recs[0].units == {"t": "s", "u": "N m", "y": "rad/s"}
    np.testing.assert_allclose(recs[1].u, rows[1]["torque [N m]"].to_numpy())


def test_csv_missing_column_message(tmp_path):
    p = tmp_path / "x.csv"
    pd.DataFrame({"t": np.arange(10.0), "u": 0.0, "out": 1.0}).to_csv(p, index=False)
    with pytest.raises(
        RecordError,
        match=r"column\(s\) \['y'\] not found; the file has columns \['t', 'u', 'out'\]",
    ):
        load_records(p)


def test_csv_nan_names_file_and_record(tmp_path):
    p = tmp_path / "bad.csv"
    df = pd.DataFrame({"t": np.arange(20) * 0.1, "u": 1.0, "y": 2.0})
    df.loc[5, "y"] = np.nan
    df.to_csv(p, index=False)
    with pytest.raises(
        RecordError,
        match=r"bad\.csv: record 'bad': y has 1 non-finite value\(s\), first at sample 5",
    ):
        load_records(p)


def test_parquet(tmp_path):
    t, u, y = _tuy()
    p = tmp_path / "x.parquet"
    pd.DataFrame({"t": t, "u": u, "y": y}).to_parquet(p)
    (r,) = load_records(p)
    np.testing.assert_allclose(r.y, y)


def test_npz_2d_records_and_no_pickle(tmp_path):
    t = np.arange(50) * 0.02
    u = np.vstack([np.sin(t), np.cos(t), t])
    y = 2 * u
    p = tmp_path / "b.npz"
    np.savez(p, t=t, u=u, y=y)
    recs = load_records(p)
    assert len(recs) == 3 and recs[2].name == "b/2"
    np.testing.assert_allclose(recs[1].y, 2 * np.cos(t))
    q = tmp_path / "obj.npz"
    np.savez(q, t=t, u=np.array([object()] * 50, dtype=object), y=y[0])
    with pytest.raises(
        RecordError, match="holds Python objects .object arrays., which are not read"
    ):
        load_records(q)


def test_save_records_npz_roundtrip(tmp_path):
    t, u, y = _tuy()
    recs = [Record(t=t, u=u, y=y, name="x"), Record(t=t, u=-u, y=y, name="z")]
    p = save_records_npz(tmp_path / "s.npz", recs)
    back = load_records(p)
    np.testing.assert_allclose(back[1].u, -u)


def test_mat_samples_by_records_and_variable_names(tmp_path):
    t = np.arange(40) * 0.5
    u = np.column_stack([t, t**2])  # samples x records
    p = tmp_path / "m.mat"
    sio.savemat(p, {"time": t, "inp": u, "outp": 3 * u})
    recs = load_records(p, t="time", u="inp", y="outp")
    assert len(recs) == 2
    np.testing.assert_allclose(recs[1].y, 3 * t**2)
    with pytest.raises(
        RecordError,
        match=r"variable\(s\) \['u', 'y'\] not found; the file holds \['inp', 'outp', 'time'\]",
    ):
        load_records(p)


def test_mat_dspace_controldesk_struct(tmp_path):
    t = np.arange(30) * 0.001
    rec = {
        "X": {"Name": "Time", "Data": t},
        "Y": np.array(
            [
                {"Name": '"Model Root/ABV duty"', "Data": np.sin(t)},
                {"Name": '"Model Root/wheel speed"', "Data": np.cos(t)},
            ],
            dtype=object,
        ),
    }
    p = tmp_path / "cd.mat"
    sio.savemat(p, {"exp1": rec})
    (r,) = load_records(p, u="ABV duty", y="wheel speed")
    np.testing.assert_allclose(r.u, np.sin(t))
    assert r.dt == pytest.approx(0.001)


def test_daisy_matrix_columns():
    (r,) = load_records(data_file("daisy/robot_arm_dat.mat"), t=None, dt=1.0, columns=(0, 1))
    raw = sio.loadmat(data_file("daisy/robot_arm_dat.mat"))["robot_arm_dat"]
    assert r.n_samples == 1024
    np.testing.assert_array_equal(r.y, raw[:, 1])


def test_bad_paths_and_formats(tmp_path):
    with pytest.raises(FileNotFoundError, match="data file not found"):
        load_records(tmp_path / "none.csv")
    q = tmp_path / "x.xlsx"
    q.write_text("x")
    with pytest.raises(ValueError, match=r"cannot tell the format from the extension '\.xlsx'"):
        load_records(q)
    with pytest.raises(ValueError, match="format must be one of"):
        load_records(q, format="excel")
    p = tmp_path / "n.csv"
    pd.DataFrame({"u": np.ones(10), "y": np.ones(10)}).to_csv(p, index=False)
    with pytest.raises(ValueError, match="t=None needs dt"):
        load_records(p, t=None)
    with pytest.raises(ValueError, match="dt must be a finite number > 0"):
        load_records(p, t=None, dt=-1)


def test_records_to_arrays_mismatch():
    t, u, y = _tuy()
    a = Record(t=t, u=u, y=y, name="a")
    b = Record(t=t[:40], u=u[:40], y=y[:40], name="b")
    with pytest.raises(RecordError, match="record 'b' has 40 samples but 'a' has 64"):
        records_to_arrays([a, b])
    c = Record(t=2 * t, u=u, y=y, name="c")
    with pytest.raises(RecordError, match="sampled every"):
        records_to_arrays([a, c])
    with pytest.raises(RecordError, match="at least one Record"):
        records_to_arrays([])


def test_record_column_given_but_missing(tmp_path):
    p = tmp_path / "r.csv"
    pd.DataFrame({"run": ["a"] * 10, "t": np.arange(10.0), "u": 0.0, "y": 1.0}).to_csv(
        p, index=False
    )
    with pytest.raises(
        RecordError,
        match=r"record column 'Run' not found; the file has columns \['run', 't', 'u', 'y'\]",
    ):
        load_records(p, record="Run")
    (r,) = load_records(p, record="run")
    assert r.name == "r/a"


def test_full_header_names_accepted(tmp_path):
    p = tmp_path / "h.csv"
    pd.DataFrame({"time [s]": np.arange(10) * 0.1, "u [V]": 1.0, "y [rpm]": 2.0}).to_csv(
        p, index=False
    )
    (r,) = load_records(p, t="time [s]", u="u [V]", y="y [rpm]")
    assert r.units == {"t": "s", "u": "V", "y": "rpm"}


def test_mat_orientation_without_time(tmp_path):
    n, k = 400, 4
    u = np.random.default_rng(1).normal(size=(n, k))  # samples x records, no t
    p = tmp_path / "sxr.mat"
    sio.savemat(p, {"u": u, "y": -u})
    recs = load_records(p, t=None, dt=0.01)
    assert len(recs) == k and recs[0].n_samples == n
    np.testing.assert_allclose(recs[2].y, -u[:, 2])
    short = load_records(p, t=None, dt=0.01, layout="records_x_samples", min_length=4)
    assert len(short) == n and short[0].n_samples == k
    with pytest.raises(ValueError, match="layout must be"):
        load_records(p, t=None, dt=0.01, layout="rows")


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(columns=(0, 1)), ValueError, r"no time variable 't' in the file; pass dt"),
        (dict(columns="ab", dt=1.0), TypeError, r"columns must be a pair of column indices"),
        (dict(columns=(0, 5), dt=1.0), RecordError, r"columns=\(0, 5\) out of range"),
        (dict(dt="a"), TypeError, r"dt must be a number of seconds, got 'a'"),
    ],
)
def test_matrix_file_bad_arguments(tmp_path, kwargs, exc, match):
    p = tmp_path / "one.mat"
    sio.savemat(p, {"m": np.ones((50, 2))})
    with pytest.raises(exc, match=match):
        load_records(p, **kwargs)


def test_bad_path_type_and_records_to_arrays_inputs():
    with pytest.raises(TypeError, match="path must be a str or pathlib.Path, got int"):
        load_records(3)
    t, u, y = _tuy()
    r = Record(t=t, u=u, y=y, name="a")
    uu, yy, dt = records_to_arrays(r)  # a single record is accepted
    assert uu.shape == (1, 64) and dt == pytest.approx(0.01)
    with pytest.raises(TypeError, match="records must be a sequence of npqft.io.Record, got str"):
        records_to_arrays("abc")
    with pytest.raises(TypeError, match="records must hold npqft.io.Record objects, found int"):
        records_to_arrays([r, 3])


# --------------------------------------------------------------------------- issue 9


def test_wrong_time_variable_lists_the_file_variables(tmp_path):
    p = tmp_path / "r.mat"
    sio.savemat(p, {"time": np.arange(50) * 0.1, "u": np.ones(50), "y": np.ones(50)})
    with pytest.raises(ValueError, match=r"no time variable 'tt'.*holds .*time \(50,\)"):
        load_records(p, t="tt")
    assert load_records(p, t="time")[0].dt == pytest.approx(0.1)


def test_scalar_variable_is_reported_as_scalar_not_missing(tmp_path):
    p = tmp_path / "r.npz"
    np.savez(p, t=np.arange(50) * 0.1, u=np.float64(3.0), y=np.ones(50))
    with pytest.raises(RecordError, match=r"input variable 'u' is a scalar \(.*3\.0.*\), not a"):
        load_records(p)
    q = tmp_path / "r.mat"
    sio.savemat(q, {"t": np.arange(50) * 0.1, "u": 3.0, "y": np.ones(50)})
    with pytest.raises(RecordError, match=r"input variable 'u' is a scalar"):
        load_records(q)


def test_non_numeric_variable_is_reported_as_non_numeric(tmp_path):
    p = tmp_path / "r.mat"
    sio.savemat(p, {"t": np.arange(50) * 0.1, "u": np.ones(50), "y": "volts"})
    with pytest.raises(RecordError, match=r"output variable 'y' is not numeric"):
        load_records(p)


def test_complex_data_is_an_error_not_truncated(tmp_path):
    p = tmp_path / "r.npz"
    np.savez(p, t=np.arange(50) * 0.1, u=np.ones(50) * (1 + 1j), y=np.ones(50))
    with pytest.raises(RecordError, match=r"input variable 'u' holds complex values"):
        load_records(p)
    t, u, y = _tuy()
    with pytest.raises(RecordError, match=r"y holds complex values"):
        Record(t, u, y + 1j)


def test_one_jitter_tolerance_for_load_and_estimate(tmp_path):
    from npqft.ident import UNIFORM_RTOL as ident_rtol
    from npqft.ident import estimate_frfset
    from npqft.io import UNIFORM_RTOL, sampling_jitter

    assert ident_rtol is UNIFORM_RTOL
    n, dt = 512, 0.01
    rng = np.random.default_rng(1)
    t = np.arange(n) * dt
    t[100:] += 0.5 * UNIFORM_RTOL * dt  # one interval 0.05 % long: accepted by both
    u = rng.standard_normal(n)
    rec = Record(t, u, 2 * u)
    assert sampling_jitter(t)[1] == pytest.approx(0.5 * UNIFORM_RTOL, rel=1e-6)
    s = estimate_frfset([rec], freqs=[2.0, 4.0], method="etfe")
    np.testing.assert_allclose(s.response, 2.0, rtol=1e-12)
    t2 = np.arange(n) * dt
    t2[100:] += 2 * UNIFORM_RTOL * dt  # 0.2 %: rejected by both, with the measured jitter
    with pytest.raises(RecordError, match=r"differs from the median interval .* by 0\.2 %"):
        Record(t2, u, 2 * u)
    bad = type("R", (), {"t": t2, "u": u, "y": 2 * u, "name": "r"})()
    with pytest.raises(ValueError, match=r"by 0\.2 % .*resample .* or pass dt="):
        estimate_frfset([bad], freqs=[2.0], method="etfe")
    s2 = estimate_frfset([bad], dt=dt, freqs=[2.0], method="etfe")  # the documented fix
    np.testing.assert_allclose(s2.response, 2.0, rtol=1e-12)


def test_jittered_csv_is_rejected_with_the_fix_and_dt_overrides(tmp_path):
    n, dt = 64, 0.01
    t = np.arange(n) * dt
    t[10:] += 0.003 * dt  # 0.3 % > UNIFORM_RTOL
    p = tmp_path / "j.csv"
    pd.DataFrame({"t": t, "u": np.sin(t), "y": np.cos(t)}).to_csv(p, index=False)
    with pytest.raises(RecordError, match=r"by 0\.3 % \(tolerance UNIFORM_RTOL = 0\.1 %\).*dt="):
        load_records(p)
    (rec,) = load_records(p, dt=dt)
    assert rec.dt == pytest.approx(dt)
