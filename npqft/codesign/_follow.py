"""Model-following two-degree-of-freedom design: a nonlinear reference generator and the QFT G.

The generator is the nominal nonlinear driveline (Table 7.1, Eq. 4.1-4.12) run inside the
controller with its own internal controller on the model's *undelayed* states (a Smith
predictor inside the model); it yields a feed-forward torque ``u_ff`` and a model output
``y_m``, both causal in the reference. The plant loop is ``u = u_ff + G (y_m - y)``: on the
nominal plant ``y = y_m``, off nominal G corrects (issue 13).
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from .._validate import as_2d_float, check_in_range, check_positive, describe

__all__ = ["ReferenceGenerator", "Generated", "reference_generator", "ModelFollowing",
           "model_following"]  # fmt: skip


@dataclass(frozen=True)
class Generated:
    """What a :class:`ReferenceGenerator` produced for a batch of references.

    Attributes
    ----------
    feedforward : ndarray (records, samples)
        ``u_ff``, the torque demand of the internal controller [N m], within
        ``[brake_torque, peak_torque]``.
    output : ndarray (records, samples)
        ``y_m``, the wheel speed of the delayed nominal model driven by ``u_ff`` [rad/s].
    target : ndarray (records, samples)
        ``z``, the target of the undelayed model (the blended tracking model predicted one
        delay ahead) [rad/s].
    engine_torque : ndarray (records, samples)
        The model's engine torque after the restriction (Eq. 4.12), undelayed [N m].
    seconds : float
        CPU seconds of the run.
    """

    feedforward: np.ndarray
    output: np.ndarray
    target: np.ndarray
    engine_torque: np.ndarray
    seconds: float = field(default=0.0, compare=False)


def _reduced_two_mass(p: Any, wheel_speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Two-mass linear model: states (shaft torque, engine speed, wheel speed).

    The clutch is rigid (on its stop above 4.7 N m), the backlash contact stiffness in
    series with the drive shaft (Eq. 4.15), the drag linearised at ``wheel_speed``.
    """
    from ..plants.driveline import series_stiffness

    j1, b1 = p.J_e + p.J_t, p.b_e + p.b_t
    k = series_stiffness(p.k_bl, p.k_s)
    drag = 2 * p.drag_coefficient * abs(wheel_speed)
    a = np.array([
        [0.0, k / p.t_r, -k],
        [-1.0 / (p.t_r * j1), -b1 / j1, 0.0],
        [1.0 / p.J_v, 0.0, -(p.b_eq + drag) / p.J_v],
    ])  # fmt: skip
    return a, np.array([[0.0], [1.0 / j1], [0.0]])


@dataclass(frozen=True)
class ReferenceGenerator:
    r"""The nominal nonlinear driveline with its own controller, inside the controller.

    Build it with :func:`reference_generator`; :meth:`run` maps references to
    :class:`Generated` (``u_ff``, ``y_m``).

    Attributes
    ----------
    params : DrivelineParams
        The nominal model (its delay ``tau_d`` is the plant's nominal delay).
    dt : float
    tracking_upper, tracking_lower : control.TransferFunction
    blend : float
        :math:`\theta` of the target model :math:`s_\theta = (1-\theta) s_L + \theta s_U`.
    peak_torque, brake_torque : float
        Limits of ``u_ff`` [N m] (the brake demand is cut to :math:`-T_f` by Eq. 4.12).
    gain : ndarray (3,)
        State-feedback gain on (shaft torque, engine speed, wheel speed) deviations.
    """

    params: Any
    dt: float
    tracking_upper: control.TransferFunction
    tracking_lower: control.TransferFunction
    blend: float
    peak_torque: float
    brake_torque: float
    gain: np.ndarray = field(repr=False)

    @property
    def delay_samples(self) -> int:
        return int(round(self.params.tau_d / self.dt))

    def target(self, reference: Any) -> np.ndarray:
        r"""The internal target :math:`z_k`, causal in the reference.

        :math:`z_k = r_0 + \sum_{j \le k} \Delta r_j\, s_\theta((k - j + n_d)\,dt) +
        \Delta r_k \sum_{m=0}^{n_d - 1} s_\theta(m\,dt)`: the blended tracking model's
        response one delay :math:`n_d = \tau_d/dt` ahead, the last increment extrapolated
        over the delay. Every :math:`\Delta r_j s_\theta` lies between
        :math:`\Delta r_j s_U` and :math:`\Delta r_j s_L`, so :math:`T_\theta\{r\}` is
        inside the envelope of Eq. 7.2 (:func:`npqft.specs.tracking_envelope`).
        """
        from scipy.signal import fftconvolve

        from ..specs import step_response_samples

        ref = as_2d_float(reference, "reference")
        n, nd = ref.shape[1], self.delay_samples
        s_u = step_response_samples(self.tracking_upper, n + nd, self.dt, name="tracking_upper")
        s_l = step_response_samples(self.tracking_lower, n + nd, self.dt, name="tracking_lower")
        s = (1.0 - self.blend) * s_l + self.blend * s_u
        inc = np.zeros_like(ref)
        inc[:, 1:] = np.diff(ref, axis=1)
        z = ref[:, :1] + fftconvolve(inc, s[None, nd : nd + n], axes=1)[:, :n]
        return z + inc * float(np.sum(s[:nd]))

    def run(self, reference: Any) -> Generated:
        r"""Run the generator on references (records x samples, absolute, from rest).

        At each sample the internal controller acts on the undelayed model state
        :math:`x_k` (Eq. 4.1-4.12 with :math:`\tau_d = 0`):

        .. math::

            u_k = \mathrm{sat}_{[u_{min}, u_{max}]}\Big(T_h(z_k) + J_r \frac{z_k - z_{k-1}}{dt}
                  - K\,(\xi_k - \xi_h(z_k))\Big),

        with :math:`T_h(w)` the engine torque that holds wheel speed :math:`w` (inverse of
        :func:`npqft.plants.driveline.steady_state`), :math:`\xi = (k_s \Delta\theta_s,
        \omega_e, \omega_w)` and :math:`\xi_h` its steady value, :math:`J_r = J_1 t_r +
        (J_v + J_{co})/t_r` and :math:`K` the discrete LQR gain of the two-mass model.
        The delay is pure at the model's input, so the delayed model driven by
        :math:`u_{ff} = u` has output :math:`y_m[k] = \omega_w[k - n_d]` exactly.
        """
        from ..plants import driveline

        # the sample-by-sample integrator of the driveline (the open-loop simulate uses it;
        # no public stepping API exists: see the report, "needs in plants/driveline")
        from ..plants.driveline._simulate import _run

        ref = as_2d_float(reference, "reference")
        records, n = ref.shape
        if n < 2:
            raise ValueError(f"reference must have at least 2 samples per record, got {n}")
        t0 = time.process_time()
        p, nd = self.params, self.delay_samples
        z = self.target(ref)
        torques = np.linspace(0.0, self.peak_torque, 401)
        hold = driveline.steady_state(p, torques)
        w_h = hold[:, 6]
        j_r = (p.J_e + p.J_t) * p.t_r + (p.J_v + p.J_co) / p.t_r
        k = np.asarray(self.gain, float)
        lo, hi = float(self.brake_torque), float(self.peak_torque)
        dt = self.dt

        def law(i: int, x: np.ndarray) -> np.ndarray:
            zi = z[:, i]
            rate = (zi - z[:, i - 1]) / dt if i > 0 else np.zeros(records)
            xi_h = np.stack([p.k_s * np.interp(zi, w_h, hold[:, 2]),
                             np.interp(zi, w_h, hold[:, 3]), zi], axis=1)  # fmt: skip
            xi = np.stack([p.k_s * x[:, 2], x[:, 3], x[:, 6]], axis=1)
            u = np.interp(zi, w_h, torques) + j_r * rate - (xi - xi_h) @ k
            return np.clip(u, lo, hi)

        states, applied, _ = _run(p.replace(tau_d=0.0), np.zeros((records, 7)), n, dt, 1, True,
                                  law, False, "reference generator")  # fmt: skip
        w = states[:, :, 6]
        y_m = np.concatenate([np.zeros((records, nd)), w[:, : n - nd]], axis=1)
        t_cl = p.c_cl * (states[..., 3] - states[..., 4]) + driveline.clutch_torque(
            states[..., 0], p
        )
        t_e = driveline.torque_restriction(applied, t_cl, states[..., 3], p)
        return Generated(applied, y_m, z, t_e, time.process_time() - t0)


def reference_generator(
    params: Any = None,
    dt: float = 0.01,
    tracking_upper: control.TransferFunction | None = None,
    tracking_lower: control.TransferFunction | None = None,
    *,
    blend: float = 0.9,
    peak_torque: float = 250.0,
    brake_torque: float = -1e4,
    weight: float = 1e7,
    torque_weight: float = 1.0,
    wheel_speed: float = 10.0,
) -> ReferenceGenerator:
    r"""A reference generator: the nominal driveline and its internal LQR controller.

    The internal gain is the discrete LQR (``control.dlqr``, zero-order hold at ``dt``) of
    the two-mass model (rigid clutch, backlash contact in series with the drive shaft,
    Eq. 4.13-4.15 reduced) with states (shaft torque, engine speed, wheel speed), weight
    ``weight`` on the wheel speed and 1 on the torque: with the default the internal
    loop's poles are near :math:`-22 \pm 28j` and :math:`-21` rad/s, well above the
    shuffle mode (:math:`-0.96 \pm 10.8j`). It acts on the undelayed model, so the
    0.15 s delay is outside its loop (the Smith-predictor structure).

    Parameters
    ----------
    params : DrivelineParams, optional
        The nominal model (Table 7.1).
    dt : float
        Sample time of the controller, s.
    tracking_upper, tracking_lower : control.TransferFunction
        :math:`T_U`, :math:`T_L` (Eq. 7.11, 7.12).
    blend : float in [0, 1]
        Target model :math:`s_\theta = (1-\theta)s_L + \theta s_U`: 1 follows
        :math:`T_U`, 0 follows :math:`T_L`.
    peak_torque : float
        Largest feed-forward torque, N m (the engine's maximum torque; 250 N m is that of
        a mid-range 2-litre engine, Table 7.1's "typical European midrange car").
    brake_torque : float
        Smallest feed-forward demand, N m (full braking: Eq. 4.12 cuts it to
        :math:`-T_f`).
    weight, torque_weight : float
        LQR weights on the wheel-speed and shaft-torque deviations (the torque demand's
        weight is 1).
    wheel_speed : float
        Wheel speed of the drag linearisation, rad/s.

    Returns
    -------
    ReferenceGenerator

    Examples
    --------
    >>> import control
    >>> tu, tl = control.tf([1.0], [0.3, 1.0]), control.tf([1.0], [1.0, 1.0])
    >>> gen = reference_generator(None, 0.01, tu, tl)
    >>> out = gen.run(np.r_[np.zeros(50), np.full(750, 5.0)][None, :])
    >>> bool(np.all(out.feedforward <= 250.0)), round(float(out.output[0, -1]), 1)
    (True, 5.0)
    """
    from ..plants.driveline import DrivelineParams

    p = params if params is not None else DrivelineParams()
    if not isinstance(p, DrivelineParams):
        raise TypeError(f"params must be a DrivelineParams or None, got {describe(p)}")
    dt = check_positive(dt, "dt")
    for name, sys in (("tracking_upper", tracking_upper), ("tracking_lower", tracking_lower)):
        if not isinstance(sys, control.TransferFunction):
            raise TypeError(f"{name} must be a control.TransferFunction, got {describe(sys)}")
    blend = check_in_range(blend, "blend", 0.0, 1.0)
    peak = check_positive(peak_torque, "peak_torque")
    if not (np.isfinite(brake_torque) and brake_torque < 0):
        raise ValueError(f"brake_torque must be a negative torque in N m, got {brake_torque!r}")
    weight = check_positive(weight, "weight")
    torque_weight = check_positive(torque_weight, "torque_weight")
    a, b = _reduced_two_mass(p, check_positive(wheel_speed, "wheel_speed"))
    sysd = control.c2d(control.ss(a, b, np.eye(3), np.zeros((3, 1))), dt)
    k, _, _ = control.dlqr(sysd.A, sysd.B, np.diag([torque_weight, 0.0, weight]), np.eye(1))
    return ReferenceGenerator(p, dt, tracking_upper, tracking_lower, blend, peak,
                              float(brake_torque), np.asarray(k, float).ravel())  # fmt: skip


@dataclass(frozen=True)
class ModelFollowing:
    """The model-following design: the QFT feedback G and a reference generator.

    Use :meth:`simulate` wherever a closed-loop simulator is taken
    (:func:`npqft.verify.verify_tracking`, :func:`npqft.verify.monte_carlo`): it runs the
    generator on the reference (cached per reference batch: the generator's model is the
    nominal plant whatever plant is simulated) and the loop
    ``u = u_ff + G (y_m - y)`` on the plant.

    Attributes
    ----------
    controller : control.TransferFunction
        G, unchanged (the QFT loop ``L = G P`` and its bounds are those of G).
    generator : ReferenceGenerator
    """

    controller: control.TransferFunction
    generator: ReferenceGenerator
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def prefilter(self) -> None:
        """No linear prefilter: the generator replaces F."""
        return None

    def generate(self, reference: Any) -> Generated:
        """The generator's output for ``reference`` (computed once per batch)."""
        ref = np.ascontiguousarray(as_2d_float(reference, "reference"))
        key = (ref.shape, hashlib.sha1(ref.tobytes()).hexdigest())
        if key not in self._cache:
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[key] = self.generator.run(ref)
        return self._cache[key]

    def simulate(self, params: Any, controller: Any, reference: Any, dt: float, *,
                 prefilter: Any = None, **kwargs: Any) -> Any:  # fmt: skip
        """Closed-loop run: ``simulate_closed_loop(params, G, y_m, dt, input_disturbance=u_ff)``.

        ``controller`` (the G of the caller) is used; ``prefilter`` must be None (the
        generator is the prefilter). Other keywords go to
        :func:`npqft.plants.driveline.simulate_closed_loop`; the result's ``reference``
        is the original reference (for the envelope), its ``output`` the wheel speed.
        """
        from dataclasses import replace

        from ..plants.driveline import simulate_closed_loop

        if prefilter is not None:
            raise ValueError("a model-following design has no linear prefilter: pass None")
        if not np.isclose(dt, self.generator.dt):
            raise ValueError(f"dt must be the generator's {self.generator.dt}, got {dt!r}")
        ref = as_2d_float(reference, "reference")
        gen = self.generate(ref)
        d_i = gen.feedforward
        if kwargs.get("input_disturbance") is not None:
            d_i = d_i + np.asarray(kwargs.pop("input_disturbance"), float)
        kwargs.pop("input_disturbance", None)
        res = simulate_closed_loop(params, controller if controller is not None else
                                   self.controller, gen.output, dt, input_disturbance=d_i,
                                   **kwargs)  # fmt: skip
        return replace(res, reference=ref)


def model_following(controller: control.TransferFunction, generator: ReferenceGenerator
                    ) -> ModelFollowing:  # fmt: skip
    """The model-following two-degree-of-freedom design ``u = u_ff + G (y_m - y)``.

    Parameters
    ----------
    controller : control.TransferFunction
        The feedback G that meets the QFT bounds (kept as it is).
    generator : ReferenceGenerator
        From :func:`reference_generator`.

    Returns
    -------
    ModelFollowing
    """
    if not isinstance(controller, control.TransferFunction):
        raise TypeError(
            f"controller must be a control.TransferFunction, got {describe(controller)}"
        )
    if not isinstance(generator, ReferenceGenerator):
        raise TypeError(f"generator must be a ReferenceGenerator, got {describe(generator)}")
    return ModelFollowing(controller, generator)
