"""Bad inputs across the library and the command line: each a clear error (issue 15).

One table, :data:`CASES`: the area, what is wrong, the call, and what its message must
say: the argument, the value and what was expected (a regular expression). Every row is
a test; none may pass silently, raise a bare numpy error, or need more than one line.

``python tests/test_bad_inputs.py --table`` prints the table with the actual messages as
Markdown (for the issue's closing note).
"""

from __future__ import annotations

import contextlib
import io as _io
import re
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any, NamedTuple

import control
import numpy as np
import pytest

from npqft import cli, fit, ident, loopshape, nmp, prefilter, preprocess, signals, verify
from npqft import io as nio
from npqft import specs as sp
from npqft import templates as tp
from npqft.bounds import compute_bounds, default_phase_grid, stability
from npqft.io import RecordError
from npqft.plants import driveline, engine, rig, throttle

W = np.array([1.0, 2.0, 4.0])
W16 = np.geomspace(0.01, 100.0, 16)
TU, TL = control.tf([1], [0.5, 1]), control.tf([1], [2, 1])
G = control.tf([10, 10], [1, 0])
_rng = np.random.default_rng(1)
U = _rng.standard_normal(512)
Y = np.convolve(U, [0.5, 0.3], "same")


def _templates():
    return tp.templates_from_responses(
        W, np.array([k / (1j * W * (1j * W + 1)) for k in (1.0, 2.0, 4.0)])
    )


T = _templates()
S = sp.QFTSpecs(1.2, output_disturbance=sp.disturbance_model(1.5, 0.5))
S_TRACK = sp.QFTSpecs(1.2, tracking_upper=TU, tracking_lower=TL, freqs=W)
B = compute_bounds(T, S)


def make_files(d: Path) -> Path:
    """The bad (and good) files the io rows read."""
    rng = np.random.default_rng(0)
    np.savez(d / "good.npz", u=rng.standard_normal(64), y=rng.standard_normal(64))
    data = (d / "good.npz").read_bytes()
    (d / "truncated.npz").write_bytes(data[: len(data) // 2])
    (d / "text.npz").write_text("t,u,y\n0,1,2\n")
    np.savez(d / "strings.npz", u=np.array(["a", "b"]), y=rng.standard_normal(64))
    np.savez(d / "complex.npz", u=rng.standard_normal(64) + 1j, y=rng.standard_normal(64))
    rows = "".join(f"{0.01 * i},{np.sin(i)},{np.cos(i)}\n" for i in range(64))
    (d / "log.csv").write_text("t,u,y\n" + rows)
    (d / "short.csv").write_text("t,u,y\n0,1,2\n0.01,2,3\n")
    (d / "comma.csv").write_text("t,u,y\n0,1,2\n" + '0.01,"1,6",3\n' + rows)
    (d / "data.xlsx").write_text("x")
    return d


class CLIExit(Exception):
    """What ``npqft ...`` printed on stderr, with its exit code."""


def npqft(*argv: str):
    err = _io.StringIO()
    with contextlib.redirect_stderr(err):
        code = cli.main(list(argv))
    raise CLIExit(f"exit {code}: {err.getvalue().strip()}")


class Case(NamedTuple):
    area: str
    what: str
    call: Any  # d (the folder of make_files) -> never returns
    error: type
    says: str  # regular expression the message must match


def _t(n=10):
    return np.arange(n) * 0.1


CASES = [
    # io -------------------------------------------------------------------------------
    Case("io", "load_records: a file that does not exist",
         lambda d: nio.load_records(d / "nope.csv"), FileNotFoundError,
         r"data file not found: .*nope\.csv"),
    Case("io", "load_records: a truncated NPZ",
         lambda d: nio.load_records(d / "truncated.npz", t=None, dt=1.0), RecordError,
         r"truncated\.npz: damaged or truncated NPZ file .*write it again with numpy\.savez"),
    Case("io", "load_records: a text file named .npz",
         lambda d: nio.load_records(d / "text.npz", t=None, dt=1.0), RecordError,
         r"text\.npz: not an NPZ file .*zip archive.*name it \.csv or pass format='csv'"),
    Case("io", "load_records: a non-numeric variable u",
         lambda d: nio.load_records(d / "strings.npz", t=None, dt=1.0), RecordError,
         r"input variable 'u' is not numeric \(it holds <U1 data"),
    Case("io", "load_records: complex u",
         lambda d: nio.load_records(d / "complex.npz", t=None, dt=1.0), RecordError,
         r"input variable 'u' holds complex values; records are real.*nothing is truncated"),
    Case("io", "load_records: unknown extension .xlsx",
         lambda d: nio.load_records(d / "data.xlsx"), ValueError,
         r"cannot tell the format from the extension '\.xlsx'; pass format="),
    Case("io", "load_records: format='xls'",
         lambda d: nio.load_records(d / "log.csv", format="xls"), ValueError,
         r"format must be one of 'csv', 'parquet', 'mat', 'npz', got 'xls'"),
    Case("io", "load_records: u='torque', a column the file lacks",
         lambda d: nio.load_records(d / "log.csv", u="torque"), RecordError,
         r"column\(s\) \['torque'\] not found; the file has columns \['t', 'u', 'y'\]"),
    Case("io", "load_records: text '1,6' in the numeric column u",
         lambda d: nio.load_records(d / "comma.csv"), RecordError,
         r"u \(column 'u'\) holds text that is not a number, '1,6' at sample 1"),
    Case("io", "load_records: dt=-0.01",
         lambda d: nio.load_records(d / "log.csv", dt=-0.01), ValueError,
         r"dt must be a finite number > 0 s, got -0\.01"),
    Case("io", "load_records: dt='fast'",
         lambda d: nio.load_records(d / "log.csv", dt="fast"), TypeError,
         r"dt must be a number of seconds, got 'fast'"),
    Case("io", "load_records: columns=(0,)",
         lambda d: nio.load_records(d / "good.npz", t=None, dt=1.0, columns=(0,)), TypeError,
         r"columns must be a pair of column indices \(i, j\), got \(0,\)"),
    Case("io", "load_records: layout='rows'",
         lambda d: nio.load_records(d / "good.npz", t=None, dt=1.0, layout="rows"), ValueError,
         r"layout must be 'auto', 'records_x_samples' or 'samples_x_records', got 'rows'"),
    Case("io", "load_records: a record of 2 samples",
         lambda d: nio.load_records(d / "short.csv"), RecordError,
         r"record 'short': needs at least 8 samples, got 2"),
    Case("io", "load_records: path=42",
         lambda d: nio.load_records(42), TypeError, r"path must be a str or pathlib\.Path, got int"),
    Case("io", "load_records: t=None without dt",
         lambda d: nio.load_records(d / "good.npz", t=None), ValueError,
         r"t=None needs dt \(the sampling interval in seconds\)"),
    Case("io", "Record: u and y of different lengths",
         lambda d: nio.Record(t=_t(), u=np.ones(10), y=np.ones(9)), RecordError,
         r"t, u and y must have equal lengths, got \{'t': 10, 'u': 10, 'y': 9\}"),
    Case("io", "Record: NaN in y",
         lambda d: nio.Record(t=_t(), u=np.arange(10.0), y=np.r_[np.ones(9), np.nan]),
         RecordError, r"y has 1 non-finite value\(s\), first at sample 9 \(value nan\)"),
    Case("io", "Record: a repeated time stamp",
         lambda d: nio.Record(t=np.r_[0, 0.1, 0.1, _t()[3:]], u=np.arange(10.0), y=np.ones(10)),
         RecordError, r"t must be strictly increasing, but t\[1\] = 0\.1 >= t\[2\] = 0\.1"),
    # signals ---------------------------------------------------------------------------
    Case("signals", "prbs: n_samples=2.5", lambda d: signals.prbs(2.5, 0.01), TypeError,
         r"n_samples must be an integer, got 2\.5"),
    Case("signals", "prbs: dt=0", lambda d: signals.prbs(100, 0.0), ValueError,
         r"dt must be a finite number > 0, got 0\.0"),
    Case("signals", "prbs: low=1 >= high=-1",
         lambda d: signals.prbs(100, 0.01, low=1.0, high=-1.0), ValueError,
         r"low must be < high, got low=1\.0, high=-1\.0"),
    Case("signals", "prbs: rng='seed'", lambda d: signals.prbs(100, 0.01, rng="seed"), TypeError,
         r"rng must be None, an int seed or a numpy Generator, got 'seed'"),
    Case("signals", "random_walk: step_std=-1",
         lambda d: signals.random_walk(100, 0.01, 0, 1, -1.0), ValueError,
         r"step_std must be a finite number > 0, got -1\.0"),
    Case("signals", "driver_demands: zeta0=-0.5",
         lambda d: signals.driver_demands([1.0], -0.5, 2.0), ValueError,
         r"zeta0 must be > 0, got -0\.5"),
    Case("signals", "second_order_filter: omega0=0",
         lambda d: signals.second_order_filter(0.7, 0.0), ValueError,
         r"omega0 must be a finite number > 0, got 0\.0"),
    # preprocess ------------------------------------------------------------------------
    Case("preprocess", "detrend: order=-1",
         lambda d: preprocess.detrend(np.arange(10.0), order=-1), ValueError,
         r"order must be an integer >= 0, got -1"),
    Case("preprocess", "replace_outliers: window=4 (even)",
         lambda d: preprocess.replace_outliers(np.arange(50.0), window=4), ValueError,
         r"window must be odd, got 4"),
    Case("preprocess", "zero_phase_filter: cutoff=500 rad/s above Nyquist",
         lambda d: preprocess.zero_phase_filter(U, 0.01, 500.0), ValueError,
         r"cutoff must lie strictly between 0 and the Nyquist frequency 314\.159 rad/s, got 500"),
    Case("preprocess", "zero_phase_filter: kind='notch'",
         lambda d: preprocess.zero_phase_filter(U, 0.01, 5.0, kind="notch"), ValueError,
         r"kind must be 'lowpass', 'highpass', 'bandpass' or 'bandstop', got 'notch'"),
    Case("preprocess", "decimate: factor=0", lambda d: preprocess.decimate(U, 0), ValueError,
         r"factor must be an integer >= 1, got 0"),
    Case("preprocess", "remove_offset: x='abc'", lambda d: preprocess.remove_offset("abc"),
         TypeError, r"x must hold numbers, got .*<U3"),
    # ident -----------------------------------------------------------------------------
    Case("ident", "etfe: |u| ~ 1e200 (was: 'u is constant')",
         lambda d: ident.etfe(U * 1e200, Y * 1e200, 1.0, freqs=[0.1, 1.0]), ValueError,
         r"u has samples of magnitude up to 3\.\de\+200: its power spectrum .* would overflow"
         r".*expected magnitudes between 1e-150 and 1e\+150: rescale u"),
    Case("ident", "etfe: u * 1e-200 (was: 'all samples zero')",
         lambda d: ident.etfe(U * 1e-200, Y, 1.0, freqs=[0.1, 1.0]), ValueError,
         r"u has samples of magnitude up to 3\.\de-200: .* would underflow"),
    Case("ident", "etfe: a constant u (was: an estimate from leakage)",
         lambda d: ident.etfe(np.ones(512), Y, 1.0, freqs=[0.1, 1.0]), ValueError,
         r"u is constant in record 0: .*every sample is 1: it excites only DC"),
    Case("ident", "etfe: an all-zero u", lambda d: ident.etfe(np.zeros(512), Y, 1.0), ValueError,
         r"u has zero power \(all samples zero\) in record 0"),
    Case("ident", "etfe: u and y of different lengths", lambda d: ident.etfe(U, Y[:-1], 1.0),
         ValueError, r"u and y must have the same shape .* got u \(1, 512\) and y \(1, 511\)"),
    Case("ident", "etfe: freqs above Nyquist",
         lambda d: ident.etfe(U, Y, 0.1, freqs=[1.0, 100.0]), ValueError,
         r"freqs must not exceed the Nyquist frequency pi/dt = 31\.4159 rad/s, got .*100\.0"),
    Case("ident", "direct: n_frames=0", lambda d: ident.direct(U, Y, 1.0, n_frames=0), ValueError,
         r"n_frames must be an integer >= 1, got 0"),
    Case("ident", "blackman_tukey: lag_window='square'",
         lambda d: ident.blackman_tukey(U, Y, 1.0, lag_window="square"), ValueError,
         r"lag_window must be one of 'hamming', .*got 'square'"),
    Case("ident", "estimate_frfset: method='magic'",
         lambda d: ident.estimate_frfset(U, Y, 1.0, method="magic"), ValueError,
         r"method must be one of \('local_smoothing', .*got 'magic'"),
    Case("ident", "etfe: NaN in y", lambda d: ident.etfe(U, np.r_[Y[:-1], np.nan], 1.0),
         ValueError, r"y must be finite, found 1 non-finite value\(s\) at flat index 511"),
    # templates -------------------------------------------------------------------------
    Case("templates", "templates_from_responses: freqs [2, 1] not increasing",
         lambda d: tp.templates_from_responses([2.0, 1.0], np.ones((2, 2), complex)), ValueError,
         r"freqs must be strictly increasing, but freqs\[0\] = 2\.0 >= freqs\[1\] = 1\.0"),
    Case("templates", "templates_from_responses: 3 responses for 2 freqs",
         lambda d: tp.templates_from_responses([1.0, 2.0], np.ones(3, complex)), ValueError,
         r"response has 3 frequencies but freqs has 2: shape must be \(n_records, 2\)"),
    Case("templates", "templates_from_responses: nominal='median'",
         lambda d: tp.templates_from_responses(
             [1.0, 2.0], np.ones((2, 2), complex) * [1, 2], nominal="median"), ValueError,
         r"nominal must be 'centroid', 'centroid_nichols', 'circle' or a record index, "
         r"got 'median'"),
    Case("templates", "templates_from_frfset: a list of arrays",
         lambda d: tp.templates_from_frfset([np.ones(3)]), TypeError,
         r"frfset must have \.freqs and \.response, got \[array"),
    Case("templates", "parametric_templates: k=(-1, 10)",
         lambda d: tp.parametric_templates([1.0], k=(-1.0, 10.0)), ValueError,
         r"k\[0\] must be a finite number > 0, got -1\.0"),
    Case("templates", "parametric_templates: n=1",
         lambda d: tp.parametric_templates([1.0], n=1), ValueError, r"n must be >= 2, got 1"),
    # specs -----------------------------------------------------------------------------
    Case("specs", "QFTSpecs: gamma=-1", lambda d: sp.QFTSpecs(-1.0), ValueError,
         r"gamma must be a finite number > 0, got -1\.0"),
    Case("specs", "QFTSpecs: an unstable tracking_upper (was: accepted)",
         lambda d: sp.QFTSpecs(1.2, tracking_upper=control.tf([1], [1, -1]), tracking_lower=TL),
         ValueError, r"tracking_upper must be a stable model .*got poles \[1\.\+0\.j\]"),
    Case("specs", "QFTSpecs: tracking_upper without tracking_lower",
         lambda d: sp.QFTSpecs(1.2, tracking_upper=TU), ValueError,
         r"tracking_upper and tracking_lower must be given together"),
    Case("specs", "QFTSpecs: T_L above T_U (swapped)",
         lambda d: sp.QFTSpecs(1.2, tracking_upper=TL, tracking_lower=TU), ValueError,
         r"tracking_lower lies above tracking_upper at w = 0\.01 rad/s"),
    Case("specs", "QFTSpecs: bands for a kind that is not set",
         lambda d: sp.QFTSpecs(1.2, bands={"tracking": (0.1, 1.0)}), ValueError,
         r"bands: kind 'tracking' is not set in these specs \(\('stability',\)\)"),
    Case("specs", "QFTSpecs: output_disturbance='big'",
         lambda d: sp.QFTSpecs(1.2, output_disturbance="big"), TypeError,
         r"output_disturbance must be a control\.TransferFunction, a positive constant, .*"
         r"got 'big'"),
    Case("specs", "tracking_envelope(ref, 0.01, 'T_U', T_L) (was: 'sys must be')",
         lambda d: sp.tracking_envelope(np.ones(10), 0.01, "T_U", TL), TypeError,
         r"tracking_upper must be a control\.TransferFunction \(or StateSpace\), got 'T_U'"),
    Case("specs", "step_response_samples: dt=-0.01 (was: negative times)",
         lambda d: sp.step_response_samples(TL, 5, -0.01), ValueError,
         r"dt must be a finite number > 0, got -0\.01"),
    Case("specs", "step_response_samples: n=2.5",
         lambda d: sp.step_response_samples(TL, 2.5, 0.01), TypeError,
         r"n must be an integer, got 2\.5"),
    Case("specs", "zeta_from_overshoot: overshoot=1.5",
         lambda d: sp.zeta_from_overshoot(1.5), ValueError,
         r"overshoot must lie in \(0\.0, 1\.0\), got 1\.5"),
    Case("specs", "disturbance_model: a=-1", lambda d: sp.disturbance_model(-1.0, 0.5),
         ValueError, r"a must be a finite number > 0, got -1\.0"),
    Case("specs", "upper_tracking_model: settling_time=0",
         lambda d: sp.upper_tracking_model(0.1, 0.0), ValueError,
         r"settling_time must be a finite number > 0, got 0\.0"),
    # bounds ----------------------------------------------------------------------------
    Case("bounds", "compute_bounds([], specs) (was: [])", lambda d: compute_bounds([], S),
         ValueError, r"templates is empty: expected at least one npqft\.templates\.Template"),
    Case("bounds", "compute_bounds: specs as a dict",
         lambda d: compute_bounds(T, {"gamma": 1.2}), TypeError,
         r"specs must be an npqft\.specs\.QFTSpecs, got \{'gamma': 1\.2\}"),
    Case("bounds", "compute_bounds: kinds=['tracking'], not in the specs",
         lambda d: compute_bounds(T, S, kinds=["tracking"]), ValueError,
         r"kind 'tracking' is not set in specs \(set: \('stability', 'output_disturbance'\)\)"),
    Case("bounds", "compute_bounds: a list of numbers",
         lambda d: compute_bounds([1.0, 2.0], S), TypeError,
         r"templates must hold npqft\.templates\.Template objects, got 1\.0 at index 0"),
    Case("bounds", "stability: gamma=0", lambda d: stability(T[0], 0.0), ValueError,
         r"gamma must be a finite number > 0, got 0\.0"),
    Case("bounds", "compute_bounds: step_deg=-5",
         lambda d: compute_bounds(T, S, step_deg=-5), ValueError,
         r"step_deg must be a finite number > 0, got -5\.0"),
    Case("bounds", "default_phase_grid: step=0", lambda d: default_phase_grid(step=0.0),
         ValueError, r"step must be a finite number > 0, got 0\.0"),
    # fit -------------------------------------------------------------------------------
    Case("fit", "invfreqs: nb=-1", lambda d: fit.invfreqs(np.ones(3, complex), W, -1, 2),
         ValueError, r"nb must be an integer >= 0, got -1"),
    Case("fit", "invfreqs: h of 4, w of 3", lambda d: fit.invfreqs(np.ones(4, complex), W, 1, 2),
         ValueError, r"h and w must have the same length, got 4 and 3"),
    Case("fit", "fit_frequency_response: weights='heavy'",
         lambda d: fit.fit_frequency_response(W, np.ones(3, complex), 0, 1, weights="heavy"),
         ValueError, r"weights must be 'relative', 'uniform' or an array, got 'heavy'"),
    Case("fit", "fit_frequency_response: nb=3, na=4 from 3 frequencies",
         lambda d: fit.fit_frequency_response(W, np.ones(3, complex), 3, 4), ValueError,
         r"too many unknowns: nb \+ na \+ 1 = 8 coefficients but only 6 real equations"),
    Case("fit", "fit_frequency_response: NaN in the response",
         lambda d: fit.fit_frequency_response(W, np.array([1, np.nan, 1], complex), 0, 1),
         ValueError, r"response must be finite, found 1 non-finite value\(s\) at flat index 1"),
    Case("fit", "reflect_unstable: plane='w' (was: ignored)",
         lambda d: fit.reflect_unstable([1.0, 1.0], plane="w"), ValueError,
         r"plane must be 's' \(continuous\) or 'z' \(discrete\), got 'w'"),
    # nmp -------------------------------------------------------------------------------
    Case("nmp", "nmp_decomposition: 3 frequencies",
         lambda d: nmp.nmp_decomposition(W, np.ones(3, complex)), ValueError,
         r"freqs must have at least 8 frequencies for a minimum-phase split, got 3"),
    Case("nmp", "nmp_decomposition: method='guess'",
         lambda d: nmp.nmp_decomposition(W16, 1 / (1j * W16 + 1), method="guess"), ValueError,
         r"method must be 'fit' or 'bode', got 'guess'"),
    Case("nmp", "bode_minimum_phase: a negative magnitude",
         lambda d: nmp.bode_minimum_phase(W16, np.r_[1.0, -1.0, np.ones(14)]), ValueError,
         r"magnitude must be > 0, got -1\.0"),
    Case("nmp", "bode_minimum_phase: interpolation='cubic'",
         lambda d: nmp.bode_minimum_phase(W16, np.ones(16), interpolation="cubic"), ValueError,
         r"interpolation must be 'spline' or 'linear', got 'cubic'"),
    Case("nmp", "discrete_hilbert: x='abc' (was: numpy's 'could not convert')",
         lambda d: nmp.discrete_hilbert("abc"), TypeError,
         r"x must hold real numbers, got an array of dtype <U3"),
    Case("nmp", "is_minimum_phase: tol_deg=-1",
         lambda d: nmp.is_minimum_phase(W16, 1 / (1j * W16 + 1), tol_deg=-1.0), ValueError,
         r"tol_deg must be a finite number > 0, got -1\.0"),
    # loopshape -------------------------------------------------------------------------
    Case("loopshape", "real_pole: w=-1", lambda d: loopshape.real_pole(-1.0), ValueError,
         r"w must be a finite number > 0, got -1\.0"),
    Case("loopshape", "complex_poles: zeta=-0.5", lambda d: loopshape.complex_poles(1.0, -0.5),
         ValueError, r"zeta must lie in \[0\.0, 10\.0\], got -0\.5"),
    Case("loopshape", "shape_loop: an element 'warp_drive'",
         lambda d: loopshape.shape_loop(["integrator", "warp_drive"], T, B), ValueError,
         r"kind must be one of integrator, .*got 'warp_drive'"),
    Case("loopshape", "shape_loop: corner_range=(10, 1)",
         lambda d: loopshape.shape_loop(["integrator", "real_zero"], T, B, corner_range=(10, 1)),
         ValueError, r"corner_range must be \(low, high\) with 0 < low < high, got \(10(\.0)?, 1(\.0)?\)"),
    Case("loopshape", "check_loop: G='PI'", lambda d: loopshape.check_loop("PI", T, B), TypeError,
         r"must be a control\.TransferFunction \(or StateSpace\) or a callable .*got 'PI'"),
    # prefilter -------------------------------------------------------------------------
    Case("prefilter", "prefilter_tf: structure='wobble'",
         lambda d: prefilter.prefilter_tf("wobble", [1.0]), ValueError,
         r"structure must be one of pole, .*got 'wobble'"),
    Case("prefilter", "prefilter_tf: 'pole' with 2 parameters",
         lambda d: prefilter.prefilter_tf("pole", [1.0, 2.0]), ValueError,
         r"structure 'pole' takes 1 parameter\(s\), got 2"),
    Case("prefilter", "design_prefilter: specs without tracking models",
         lambda d: prefilter.design_prefilter(G, T, S), ValueError,
         r"specs must hold tracking models \(tracking_upper, tracking_lower\)"),
    Case("prefilter", "design_prefilter: G=None",
         lambda d: prefilter.design_prefilter(None, T, S_TRACK), TypeError,
         r"G must be a control\.TransferFunction \(or StateSpace\), got None"),
    Case("prefilter", "design_prefilter: zeta_range=(3, 0.1)",
         lambda d: prefilter.design_prefilter(G, T, S_TRACK, zeta_range=(3.0, 0.1)), ValueError,
         r"zeta_range must be \(low, high\) with 0 < low < high, got \(3\.0, 0\.1\)"),
    # plants ----------------------------------------------------------------------------
    Case("plants", "engine.steady_state: duty=1.5",
         lambda d: engine.steady_state(None, duty=1.5), ValueError,
         r"duty must lie in \[0, 1\] \(0 closed, 1 open\), got 1\.5"),
    Case("plants", "engine.simulate: dt=0",
         lambda d: engine.simulate(None, np.full(10, 0.2), dt=0.0), ValueError,
         r"dt must be a finite number > 0, got 0\.0"),
    Case("plants", "engine.simulate: NaN in the duty",
         lambda d: engine.simulate(None, np.r_[0.2, np.nan, 0.2]), ValueError,
         r"duty must be finite, found 1 non-finite value\(s\) at flat index 1"),
    Case("plants", "throttle.simulate: voltage='12 V'",
         lambda d: throttle.simulate(None, "12 V", 0.001), TypeError,
         r"voltage must hold numbers, got '12 V'"),
    Case("plants", "throttle.linearise: output='speed'",
         lambda d: throttle.linearise(None, 0.3, output="speed"), ValueError,
         r"output must be 'angle' or 'sensor', got 'speed'"),
    Case("plants", "driveline.simulate: dt=-0.01",
         lambda d: driveline.simulate(None, np.zeros(10), dt=-0.01), ValueError,
         r"dt must be a finite number > 0, got -0\.01"),
    Case("plants", "rig.steady_state: duty=-0.2", lambda d: rig.steady_state(None, duty=-0.2),
         ValueError, r"duty must be in \[0, 1\], got -0\.2"),
    # verify ----------------------------------------------------------------------------
    Case("verify", "check_design: G='PI'", lambda d: verify.check_design("PI", T, S), TypeError,
         r"G must be a control\.TransferFunction or a callable of freqs, got 'PI'"),
    Case("verify", "check_design: dense=-1", lambda d: verify.check_design(G, T, S, dense=-1),
         ValueError, r"dense must be an integer >= 0, got -1"),
    Case("verify", "check_design: specs=1.2", lambda d: verify.check_design(G, T, 1.2), TypeError,
         r"specs must be an npqft\.specs\.QFTSpecs .*got 1\.2"),
    Case("verify", "check_design: F=np.ones(3)",
         lambda d: verify.check_design(G, T, S, F=np.ones(3)), TypeError,
         r"F must be a control\.TransferFunction or a callable of freqs, got"),
    Case("verify", "check_design: confidence=1.5",
         lambda d: verify.check_design(G, T, S, confidence=1.5), ValueError,
         r"confidence must lie in \(0, 1\) \(or be None\), got 1\.5"),
    Case("verify", "check_design: confidence='high'",
         lambda d: verify.check_design(G, T, S, confidence="high"), TypeError,
         r"confidence must be a number in \(0, 1\) or None, got 'high'"),
    Case("verify", "step_envelope_check: 10 samples, envelopes of 9",
         lambda d: verify.step_envelope_check(np.ones((2, 10)), np.ones(9), np.zeros(9)),
         ValueError, r"upper must have one value per time \(10\), got 9"),
    Case("verify", "step_envelope_check: tol=-1",
         lambda d: verify.step_envelope_check(
             np.ones((2, 10)), np.ones(10), np.zeros(10), tol=-1.0), ValueError,
         r"tol must be a finite number >= 0, got -1\.0"),
    Case("verify", "closed_loop_step_responses: t = [1, 0.5, 0]",
         lambda d: verify.closed_loop_step_responses(
             G, [control.tf([1], [1, 1])], np.array([1.0, 0.5, 0.0])), ValueError,
         r"t must be increasing from 0, got t\[0\] = 1"),
    Case("verify", "robust_stability: models=[]", lambda d: verify.robust_stability(G, []),
         ValueError, r"models must hold at least one control\.TransferFunction, got none"),
    # cli -------------------------------------------------------------------------------
    Case("cli", "npqft run ch42", lambda d: npqft("run", "ch42"), CLIExit,
         r"exit 2: npqft: error: unknown chapter 'ch42'; known chapters: ch01 "),
    Case("cli", "npqft run ch05 -p n_grid 2.5 (an int)",
         lambda d: npqft("run", "ch05", "-p", "n_grid", "2.5"), CLIExit,
         r"exit 2: npqft: error: ch05: parameter n_grid must be an integer >= 2, got 2\.5"),
    Case("cli", "npqft run ch05 -p gamma 1e400 (was: read as inf)",
         lambda d: npqft("run", "ch05", "-p", "gamma", "1e400"), CLIExit,
         r"exit 2: .*parameter gamma must be a float > 1, got '1e400' \(the number is beyond "
         r"the float range"),
    Case("cli", "npqft run ch05 -p gama 1.3 (misspelt)",
         lambda d: npqft("run", "ch05", "-p", "gama", "1.3"), CLIExit,
         r"exit 2: .*unknown parameter 'gama'; known parameters: .*gamma"),
    Case("cli", "npqft run ch05 -p fast maybe", lambda d: npqft("run", "ch05", "-p", "fast", "maybe"),
         CLIExit, r"exit 2: .*parameter fast must be True or False, got 'maybe'"),
    Case("cli", "npqft run ch05 --output <a folder> (was: a traceback)",
         lambda d: npqft("run", "ch05", "--output", str(d)), CLIExit,
         r"exit 2: npqft: error: --output .* is a folder; give the executed notebook's file name"),
    Case("cli", "npqft run ch05 --output <a file>/x.ipynb (was: a traceback)",
         lambda d: npqft("run", "ch05", "--output", str(d / "log.csv" / "x.ipynb")), CLIExit,
         r"exit 2: npqft: error: --output .*log\.csv/x\.ipynb: .*log\.csv is a file, not a folder"),
    Case("cli", "npqft run ch05 --output in a read-only place (was: a traceback)",
         lambda d: npqft("run", "ch05", "--output", "/sys/npqft-ro/x.ipynb"), CLIExit,
         r"exit 2: npqft: error: --output /sys/npqft-ro/x\.ipynb: cannot create the folder"),
    Case("cli", "npqft run ch05 --output x.html", lambda d: npqft("run", "ch05", "--output",
         str(d / "x.html")), CLIExit, r"exit 2: .*expected a notebook file name ending in \.ipynb"),
    Case("cli", "npqft run design -p data_file missing.csv (was: a run saying 'no data')",
         lambda d: npqft("run", "design", "-p", "data_file", "missing.csv"), CLIExit,
         r"exit 2: npqft: error: design: parameter data_file must be an existing file "
         r"\(looked in .*\), got 'missing\.csv'"),
]  # fmt: skip


def run_case(case: Case, folder: Path) -> tuple[type | None, str]:
    """``(exception type, message)`` of a row (``(None, repr(result))`` when it passed)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = case.call(folder)
        except Exception as exc:  # the row says which type it expects
            return type(exc), str(exc)
    return None, repr(result)[:200]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return make_files(tmp_path_factory.mktemp("bad_inputs"))


def test_the_table_covers_every_area():
    areas = {c.area for c in CASES}
    assert len(CASES) >= 60
    assert areas >= {"io", "signals", "preprocess", "ident", "templates", "specs", "bounds",
                     "fit", "nmp", "loopshape", "prefilter", "plants", "verify", "cli"}  # fmt: skip
    assert len({c.what for c in CASES}) == len(CASES), "two rows with the same description"


@pytest.mark.parametrize("case", CASES, ids=[f"{c.area}: {c.what}" for c in CASES])
def test_bad_input_gives_a_clear_message(case, folder, monkeypatch):
    monkeypatch.chdir(folder)
    error, message = run_case(case, folder)
    assert error is not None, f"silently accepted: {message}"
    assert issubclass(error, case.error), f"{error.__name__}: {message}"
    assert re.search(case.says, message), f"{error.__name__}: {message}"
    assert "\n" not in message.strip(), f"more than one line: {message!r}"
    assert "Traceback" not in message


def table(folder: Path) -> str:
    """The rows with their actual messages, as a Markdown table."""
    lines = [
        f"{len(CASES)} bad inputs, each with the message it gives "
        "(`python tests/test_bad_inputs.py --table`).",
        "",
        "| # | area | bad input | error | message |",
        "|---|---|---|---|---|",
    ]
    for i, case in enumerate(CASES, 1):
        error, message = run_case(case, folder)
        message = message.replace(str(folder), "<tmp>").replace(str(Path.cwd()), ".")
        name = "**none: accepted**" if error is None else error.__name__
        if error is CLIExit:
            name, message = message.split(":", 1)[0], message.split(":", 1)[1].strip()
        cell = message.replace("|", "\\|").replace("\n", " ")
        lines.append(f"| {i} | {case.area} | {case.what.replace('|', '/')} | {name} | {cell} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover
    if "--table" not in sys.argv[1:]:
        sys.exit("usage: python tests/test_bad_inputs.py --table > table.md")
    with tempfile.TemporaryDirectory() as d:
        sys.stdout.write(table(make_files(Path(d))))
