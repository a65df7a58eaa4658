"""Chapter 8 (experimental set-up): schema, the printed rig tables, a ControlDesk-like file.

=====================================  ==================================================
Name                                   What
=====================================  ==================================================
:data:`SCHEMA`                         the notebook's parameters
:data:`TABLE_8_1` ... :data:`TABLE_8_4` Tables 8.1-8.4 as printed (with their source)
:func:`tables`                         the tables as DataFrames, with derived checks
:func:`write_controldesk_mat`          records as a dSPACE ControlDesk-like MAT export
:func:`load_cell_force`                Eq. (8.2): the load-cell force of a roller torque
:data:`FIGURES`                        the thesis' figures and what the page does with them
=====================================  ==================================================
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._params import Param, Schema
from ._rig_diagrams import driveline_rig_diagram, load_cell_diagram, throttle_rig_diagram
from .thesis import Printed

__all__ = [
    "SCHEMA",
    "TABLE_8_1",
    "TABLE_8_2",
    "TABLE_8_3",
    "TABLE_8_4",
    "TORQUE_ARM",
    "tables",
    "write_controldesk_mat",
    "load_cell_force",
    "FIGURES",
    "driveline_rig_diagram",
    "load_cell_diagram",
    "throttle_rig_diagram",
]

_PHOTO = "a photograph of the rig"
#: The thesis' figures of Chapter 8 and what the page does with each
#: (rows of :func:`npqft.report.figure_table`).
FIGURES = [
    (
        "8.1",
        "Driveline hardware setup",
        "not reproducible",
        "a drawing of the encoder fittings (the signal path is in Fig. 8.3)",
    ),
    ("8.2", "Wheel angular encoder installation", "not reproducible", _PHOTO),
    (
        "8.3",
        "Driveline experimental setup",
        "redrawn",
        "§8.8, as a block diagram of the signal path (§8.5-8.8)",
    ),
    ("8.4", "Rear wheel restraint", "not reproducible", _PHOTO),
    ("8.5", "Driveline testing area", "not reproducible", _PHOTO),
    ("8.6", "Exhaust extraction system end point", "not reproducible", _PHOTO),
    ("8.7", "Chassis dynamometer", "not reproducible", _PHOTO),
    (
        "8.8",
        "Schematic of the chassis dynamometer",
        "not reproducible",
        "a mechanical drawing; its numbers are in Table 8.4",
    ),
    ("8.9", "Load cell linkage", "not reproducible", _PHOTO),
    (
        "8.10",
        "Side view schematic of the rollers and test vehicle wheel",
        "not reproducible",
        "a mechanical drawing; Eq. 8.1-8.2 are used in §8.6",
    ),
    (
        "8.11",
        "Load cell measurement system model",
        "not reproducible",
        "its result, Eq. 8.1-8.2, is used in §8.6",
    ),
    (
        "8.12",
        "Load cell calibration curve",
        "not reproducible",
        "the calibration data and the 3rd-order fit are not printed",
    ),
    ("8.13", "Load cell to dSPACE connection", "redrawn", "§8.6, in the measurement-chain diagram"),
    (
        "8.14",
        "Electronic throttle valve experimental setup",
        "redrawn",
        "§8.10, as a block diagram (§8.10 text)",
    ),
]

TABLE_8_1 = Printed(
    [
        ("DS1005", "processor board", "PowerPC 750GX, 1 GHz (IC engine), 480 MHz (chassis dyno)"),
        ("DS4001", "digital I/O", "timing and digital I/O"),
        ("DS2003", "A/D", "32 channel, up to 16 bit"),
    ],
    "Table 8.1",
)
TABLE_8_2 = Printed(
    {
        "bore [mm]": 76.0,
        "conrod [mm]": 136.2,
        "compression ratio": 10.3,
        "displacement [cm^3]": 1597.0,
        "stroke [mm]": 88.0,
        "max torque [N m] at 3500 RPM": 138.0,
        "max power [kW]": 76.113,
        "idle [RPM]": "830:880",
    },
    "Table 8.2",
)
TABLE_8_3 = Printed(
    {
        "1st": 3.417,
        "2nd": 2.136,
        "3rd": 1.448,
        "4th": 1.028,
        "5th": 0.767,
        "reverse": 3.46,
        "final drive": 4.06,
    },
    "Table 8.3",
)
TABLE_8_4 = Printed(
    {
        "output power [kW]": 120.0,
        "armature voltage [V]": 380.0,
        "field voltage [V]": 300.0,
        "max armature current [A]": 280.0,
        "max speed [RPM]": 900.0,
        "max torque [N m] at 450 RPM": 2547.0,
        "inertia [kg m^2]": 7.0,
        "weight [kg]": 7700.0,
    },
    "Table 8.4",
)
TORQUE_ARM = Printed(0.53495, "Eq. (8.2), Sect. 8.6", "m")

SCHEMA = Schema(
    "ch08",
    [
        Param("example_seconds", "float", 20.0, "length of the worked-example records, s", low=2),
        Param("fast", "bool", False, "small, quick run (used by the tests)"),
        Param(
            "output_dir",
            "str",
            ".",
            "where figures/ and the summary JSON go",
            check=lambda v: None if v else "a non-empty path string",
        ),
    ],
)


def tables() -> dict:
    """Tables 8.1-8.4 as DataFrames, with the derived checks beside the printed values.

    Examples
    --------
    >>> t = tables()
    >>> round(float(t["8.3"].loc["1st x final drive", "value"]), 3)
    13.873
    """
    import pandas as pd

    t1 = pd.DataFrame(TABLE_8_1.value, columns=["board", "function", "specification"])
    v2 = dict(TABLE_8_2.value)
    bore, stroke = v2["bore [mm]"] / 1000, v2["stroke [mm]"] / 1000
    v2["displacement, derived 4 (pi/4) b^2 s [cm^3]"] = round(
        4 * np.pi / 4 * bore**2 * stroke * 1e6, 1
    )
    t2 = pd.DataFrame({"value": v2})
    v3 = dict(TABLE_8_3.value)
    v3["1st x final drive"] = round(v3["1st"] * v3["final drive"], 4)
    t3 = pd.DataFrame({"value": v3})
    v4 = dict(TABLE_8_4.value)
    v4["power at max torque, derived [kW]"] = round(2547.0 * 450 * 2 * np.pi / 60 / 1000, 1)
    t4 = pd.DataFrame({"value": v4})
    return {"8.1": t1, "8.2": t2, "8.3": t3, "8.4": t4}


def load_cell_force(roller_torque: Any, torque_arm: float = TORQUE_ARM.value) -> np.ndarray:
    """Eq. (8.2), T_p = F_L l_t: the load-cell force [N] of a roller torque [N m].

    Examples
    --------
    >>> round(float(load_cell_force(450.0)), 1)
    841.2
    """
    return np.asarray(roller_torque, dtype=float) / float(torque_arm)


def write_controldesk_mat(
    path: str | Path,
    t: Any,
    signals: dict,
    *,
    units: dict | None = None,
    variable: str = "capture",
    prefix: str = "Model Root",
) -> Path:
    """Write records as a dSPACE ControlDesk-like MAT export (what ``load_records`` reads).

    One struct ``variable`` with ``X`` (``Name "Time"``, ``Data`` 1 x n) and ``Y``, a
    struct array with ``Name`` (``"<prefix>/<signal>"``), ``Unit`` and ``Data`` (records
    x n). Signals are stored as float32, time as float64, with MAT compression.

    Parameters
    ----------
    path : str or Path
        The ``.mat`` file.
    t : array_like (n,)
        Time [s], uniformly sampled.
    signals : dict
        Name -> array (n,) or (records, n).
    units : dict, optional
        Name -> unit text.
    variable, prefix : str
        Struct name, and the model path before each signal name.

    Examples
    --------
    >>> import tempfile, os
    >>> from npqft.io import load_records
    >>> t = np.arange(100) * 0.01
    >>> d = tempfile.mkdtemp()
    >>> p = write_controldesk_mat(os.path.join(d, "x.mat"), t, {"duty": np.ones(100),
    ...                           "rpm": np.arange(100.0)})
    >>> float(load_records(p, u="duty", y="rpm")[0].y[5])
    5.0
    """
    from scipy import io as sio

    units = units or {}
    entry = [("Name", "O"), ("Unit", "O"), ("Data", "O")]
    ys = np.empty((1, len(signals)), dtype=entry)
    for i, (name, data) in enumerate(signals.items()):
        a = np.atleast_2d(np.asarray(data, dtype=np.float32))
        ys[0, i] = (f"{prefix}/{name}", units.get(name, ""), a)
    x = {"Name": "Time", "Unit": "s", "Data": np.asarray(t, dtype=float)[None, :]}
    path = Path(path)
    sio.savemat(path, {variable: {"X": x, "Y": ys}}, do_compression=True, oned_as="row")
    return path
