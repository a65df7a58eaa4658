"""The physical floor of the tracking-envelope excursion (issue 13, extension of §7.9)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import pandas as pd

from .._validate import as_2d_float, check_positive

__all__ = ["EnvelopeFloor", "envelope_floor"]


@dataclass(frozen=True)
class EnvelopeFloor:
    """The envelope excursion no causal controller avoids, per record and step.

    Attributes
    ----------
    records : tuple of str
    excursion : ndarray, shape (n_records, 2)
        Floor after the step up (below ``T_L``) and after the step down (above ``T_U``),
        output units.
    time_after : ndarray, shape (n_records, 2)
        Time of the floor's worst excursion after its step, s (NaN where the floor is 0).
    unit : str
    first_excursion : ndarray, shape (n_records, 2) or None
        The same runs measured only until they first come back inside (the floor of
        earlier versions: the bump right after each step, without the later excursions
        of the same runs).
    brake_undershoot : ndarray, shape (n_records,) or None
        How far the full-braking run goes *below* the lower envelope after the step down
        (0 if never): what braking at once costs on the other border.
    """

    records: tuple[str, ...]
    excursion: np.ndarray
    time_after: np.ndarray
    unit: str = "rad/s"
    first_excursion: np.ndarray | None = None
    brake_undershoot: np.ndarray | None = None

    @property
    def worst(self) -> float:
        """The floor of the worst excursion over the set: the largest per-record floor."""
        return float(np.max(self.excursion)) if self.excursion.size else 0.0

    @property
    def worst_record(self) -> int:
        return int(np.argmax(np.max(self.excursion, axis=1)))

    @property
    def ok(self) -> bool:
        """True: a floor was computed for every record (it is finite)."""
        return bool(np.all(np.isfinite(self.excursion)))

    @property
    def message(self) -> str:
        k = self.worst_record
        step = ("step up", "step down")[int(np.argmax(self.excursion[k]))]
        return (
            f"physical floor {self.worst:.4g} {self.unit} (record {self.records[k]}, after the "
            f"{step}): no controller keeps every record closer to its envelope"
        )

    def table(self) -> pd.DataFrame:
        """One row per record: the floor after each step and when it occurs."""
        return pd.DataFrame(
            {
                "record": self.records,
                f"floor after the step up [{self.unit}]": self.excursion[:, 0],
                f"floor after the step down [{self.unit}]": self.excursion[:, 1],
                "step up: after [s]": self.time_after[:, 0],
                "step down: after [s]": self.time_after[:, 1],
            }
        )

    def summary(self) -> dict:
        k = self.worst_record
        return {
            "physical_floor": self.worst,
            "worst_record": self.records[k],
            "step_up": float(np.max(self.excursion[:, 0])),
            "step_down": float(np.max(self.excursion[:, 1])),
            "step_down_time_after": float(self.time_after[k, 1]),
            "step_down_first": (
                None if self.first_excursion is None else float(np.max(self.first_excursion[:, 1]))
            ),
            "brake_undershoot": (
                None if self.brake_undershoot is None else float(np.max(self.brake_undershoot))
            ),
            "n_records": len(self.records),
        }


def _largest(d: np.ndarray) -> tuple[float, int]:
    """Largest ``d`` (> 0 means outside) anywhere, and where (0, -1 when never outside)."""
    k = int(np.argmax(d))
    return (float(d[k]), k) if d[k] > 0 else (0.0, -1)


def _first_excursion(d: np.ndarray) -> tuple[float, int]:
    """Largest ``d`` (> 0 means outside) before the response first comes back inside."""
    inside = np.flatnonzero(d <= 0)
    # the first sample may be inside by construction (both borders meet the response at the
    # step); the excursion that counts is the one before the response first returns inside
    # after having left
    out = np.flatnonzero(d > 0)
    if out.size == 0:
        return 0.0, -1
    back = inside[inside > out[0]]
    stop = back[0] if back.size else d.size
    k = int(out[0] + np.argmax(d[out[0] : stop]))
    return float(d[k]), k


def envelope_floor(
    params: Any,
    reference: Any,
    dt: float,
    tracking_upper: control.TransferFunction,
    tracking_lower: control.TransferFunction,
    *,
    step_up_time: float,
    step_down_time: float,
    hold_torque: Any,
    brake_torque: float = -1e4,
    peak_torque: float | None = None,
    names: Sequence[str] | None = None,
    unit: str = "rad/s",
) -> EnvelopeFloor:
    r"""The excursion outside the tracking envelope that no causal controller avoids.

    The driveline of Chapter 4 passes every torque demand through a transport delay
    :math:`\tau_d` and the negative-torque restriction (Eq. 4.12), and its backlash gap
    :math:`2\alpha_{bl}` must be crossed, transmitting no torque, whenever the drive torque
    changes sign. A controller (G and F together, of any structure) only learns of a step
    of the reference when it happens, so the best it can do is the following.

    *Step up* (from rest, at ``step_up_time``): nothing reaches the engine before
    :math:`t_{up} + \tau_d`, so the wheel speed stays at its pre-step value over that
    interval whatever the controller does; the floor is the largest distance below the
    lower envelope (:math:`T_L` applied to the reference) in that interval. With a finite
    ``peak_torque`` the bound is tightened by the fastest rise that torque allows: the
    open-loop run under ``peak_torque`` from the step on (delay and the backlash traverse
    included), measured below the lower envelope at any time before the step down.

    *Step down* (at ``step_down_time``, the plant in the steady state that holds
    ``hold_torque``, which an envelope that closes on the reference forces): the fastest
    descent is full braking, a demand ``brake_torque`` from the step on. The plant cuts it
    to its friction torque :math:`-T_f` (Eq. 4.12), applies it only after :math:`\tau_d`,
    and the wheels coast while the backlash gap is traversed; the largest excursion of that
    run above the upper envelope (:math:`T_U` applied to the reference) *at any time after
    the step* is the floor: any other demand leaves the wheel speed higher at every instant
    (exactly for a rigid driveline), so its excursion is at least as large at every
    instant. This includes the late part of the run, where the upper border falls to (or,
    with an undershooting reference, below) zero while the driveline coasts down at the
    rate braking through Eq. 4.12 allows. The excursion until the run first comes back
    inside is kept as :attr:`EnvelopeFloor.first_excursion` (the floor's earlier reading).

    Beyond the delay the floor is an estimate, not a bound, on this model: on an
    oscillatory driveline full braking minimises the speed only approximately, and the
    restriction of Eq. 4.12 (:math:`-T_f` with :math:`T_f = T_{cl} + b_e\omega_e`) admits
    more braking after a positive pulse has loaded the clutch, so a demand that alternates
    between braking and positive pulses slows (and can even reverse) the vehicle faster
    than full braking (tests/test_codesign.py shows it). The part inside the delay is
    exact for any controller.

    Over a set of records the floor of the *worst* excursion is the largest per-record
    floor (:attr:`EnvelopeFloor.worst`): the worst excursion of any design is at least that
    of its worst-placed record.

    Parameters
    ----------
    params : DrivelineParams or None
        The plant (Table 7.1 when None).
    reference : array_like, (records, samples)
        Absolute wheel-speed references, 0 before ``step_up_time``.
    dt : float
        Sample time, s.
    tracking_upper, tracking_lower : control.TransferFunction
        :math:`T_U`, :math:`T_L` (Eq. 7.11, 7.12).
    step_up_time, step_down_time : float
        Times of the two steps, s.
    hold_torque : float or array_like (records,)
        Engine torque that holds each record's reference level before the step down, N m.
    brake_torque : float
        Full-braking demand, N m (far below any friction torque).
    peak_torque : float, optional
        Largest torque demand of a controller after the step up; None: unbounded (the
        delay alone sets the step-up floor).
    names : sequence of str, optional
    unit : str

    Returns
    -------
    EnvelopeFloor

    Examples
    --------
    A pure delay of 0.15 s and a first-order lower model with time constant 0.5 s: during
    the delay the lower envelope rises to ``1 - exp(-0.15/0.5) = 0.259``.

    >>> import control
    >>> from npqft.plants.driveline import DrivelineParams
    >>> r = np.r_[np.zeros(100), np.ones(400)][None, :]
    >>> tl = control.tf([1.0], [0.5, 1.0])
    >>> fl = envelope_floor(None, r, 0.01, tl, tl, step_up_time=1.0, step_down_time=4.0,
    ...                     hold_torque=[0.0])
    >>> round(float(fl.excursion[0, 0]), 2)
    0.26
    """
    from ..plants import driveline
    from ..specs import tracking_envelope

    dt = check_positive(dt, "dt")
    ref = as_2d_float(reference, "reference")
    n_rec, n = ref.shape
    p = params if params is not None else driveline.DrivelineParams()
    k_up, k_down = int(round(step_up_time / dt)), int(round(step_down_time / dt))
    if not 0 < k_up < k_down < n - 1:
        raise ValueError(
            f"need 0 < step_up_time < step_down_time < record length, got {step_up_time!r}, "
            f"{step_down_time!r} (record {n * dt:g} s)"
        )
    hold = np.broadcast_to(np.asarray(hold_torque, dtype=float), (n_rec,))
    rec = tuple(names) if names is not None else tuple(str(i) for i in range(n_rec))
    if len(rec) != n_rec:
        raise ValueError(f"names must have {n_rec} entries, got {len(rec)}")
    env = tracking_envelope(ref, dt, tracking_upper, tracking_lower, initial=ref[:, 0])
    k_d = int(round(p.tau_d / dt))
    exc, after = np.zeros((n_rec, 2)), np.full((n_rec, 2), np.nan)
    # step up: the output held at its value before the step during the delay
    win = slice(k_up, min(k_up + k_d + 1, n))
    below = env.lower[:, win] - ref[:, k_up - 1 : k_up]
    exc[:, 0] = np.maximum(below.max(axis=1), 0.0)
    after[:, 0] = np.where(exc[:, 0] > 0, below.argmax(axis=1) * dt, np.nan)
    if peak_torque is not None:
        u = np.zeros((n_rec, n - k_up + 1))
        u[:, 1:] = float(peak_torque)
        y = driveline.simulate(p, u, dt).wheel_speed[:, 1:]
        for i in range(n_rec):
            e, k = _largest(env.lower[i, k_up:k_down] - y[i, : k_down - k_up])
            if e > exc[i, 0]:
                exc[i, 0], after[i, 0] = e, k * dt
    # step down: full braking from the step on, from the steady state under hold_torque
    m = n - k_down + 1
    u = np.full((n_rec, m), float(brake_torque))
    u[:, 0] = hold
    x0 = driveline.steady_state(p, hold).reshape(n_rec, -1)
    y = driveline.simulate(p, u, dt, initial_state=x0).wheel_speed[:, 1:]
    first, under = exc.copy(), np.zeros(n_rec)
    for i in range(n_rec):
        under[i] = max(float(np.max(env.lower[i, k_down:] - y[i])), 0.0)
        first[i, 1] = _first_excursion(y[i] - env.upper[i, k_down:])[0]
        e, k = _largest(y[i] - env.upper[i, k_down:])
        exc[i, 1], after[i, 1] = e, (k * dt if e > 0 else np.nan)
    return EnvelopeFloor(rec, exc, after, unit, first, under)
