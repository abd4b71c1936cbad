"""Flat, numbers-only inputs of the nonlinear Mecanum plant engine (SI units throughout).

Every numeric field of ``PlantParams``, ``SensorParams`` and ``FirmwareParams`` (and the ``mu`` of a
``FloorPatch``) may be a float or a numpy array of shape ``(batch,)``: a batch of runs with
different parameters is one engine call (fields broadcast against each other). Integer-valued
fields (``pwm_levels``, ``cpr``) may be arrays of integers.
Manoeuvres (command profiles and events) are shared by every run of a batch.

Nominal values (``.nominal()``) are those of the table in docs/scenarios.md §parameters
(engineering assumptions for an STM32F103 / MG513 / MPU6050 kit, not measured data).
Conventions (docs/firmware.md §conventions): wheels FL, FR, RL, RR; body x forward, y left; yaw rate correction u in
rad/s added to the body yaw-rate command; heading PI gains Kp in 1/s, Ki in 1/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robust_pi.model.lti import LtiStage

Num = float | np.ndarray  #: a scalar or a (batch,) array


@dataclass(frozen=True, kw_only=True)
class PlantParams:
    """Robot body, wheels, motors and contact (docs/math.md §slip-model).

    ``ke`` is the wheel-side back-EMF constant (V s/rad) = G * Ke_motor; in SI units it is also
    the wheel-side torque constant (N m/A), so tau = eta*ke*i. ``jw`` is the wheel-side inertia
    J_wheel + G^2 J_rotor. ``tau_c``/``b_v`` are wheel-side friction. ``gear`` is recorded for
    provenance only (the engine uses the wheel-side ``ke`` and ``jw``). ``warp`` W (N) is the
    diagonal cross-weight, applied with pattern (+, -, -, +)/4 to FL, FR, RL, RR. ``cpr`` is
    encoder counts per wheel revolution.
    """

    mass: Num
    inertia: Num
    r: Num
    a: Num
    b: Num
    h: Num
    cx: Num = 0.0
    cy: Num = 0.0
    warp: Num = 0.0
    jw: Num
    gear: Num
    ke: Num
    resistance: Num
    eta: Num
    tau_c: Num
    b_v: Num
    v_bat: Num
    pwm_levels: Num = 7200
    cpr: Num = 1560
    mu_nominal: Num
    mu_rr: Num
    v_s: Num
    omega_eps: Num = 0.5  #: rad/s, regularisation speed of the motor's Coulomb friction tanh
    g: Num = 9.81

    @classmethod
    def nominal(cls) -> PlantParams:
        """Nominal values of the table in docs/scenarios.md §parameters."""
        return cls(mass=4.0, inertia=0.055, r=0.0485, a=0.095, b=0.085, h=0.06, jw=1.5e-4,
                   gear=30.0, ke=0.313, resistance=6.0, eta=0.75, tau_c=0.01, b_v=1e-3,
                   v_bat=12.0, mu_nominal=0.6, mu_rr=0.01, v_s=0.02)


@dataclass(frozen=True, kw_only=True)
class FloorPatch:
    """A rectangle x0 <= X <= x1, y0 <= Y <= y1 (world frame, m) of friction ``mu``.

    It applies to each listed wheel whose contact point is inside it; where patches overlap, the
    last one listed wins. ``mu`` may be a (batch,) array.
    """

    x0: float
    x1: float
    y0: float
    y1: float
    mu: Num
    wheels: tuple[int, ...] = (0, 1, 2, 3)


@dataclass(frozen=True, kw_only=True)
class FloorMap:
    """Floor friction: ``PlantParams.mu_nominal`` everywhere except on the patches."""

    patches: tuple[FloorPatch, ...] = ()


@dataclass(frozen=True, kw_only=True)
class SensorParams:
    """MPU6050-class gyro (docs/math.md §sensors) and yaw output.

    ``gyro_noise_density`` in rad/s/sqrt(Hz) (per-sample std = density / sqrt(T_c));
    ``gyro_bias`` rad/s (the initial bias); ``gyro_scale_error`` a fraction (0.03 = +3 %); the
    yaw the firmware sees is ``yaw_latency_samples`` control periods old (>= 0, may be fractional:
    linear interpolation between the stored yaw samples, sensors.delayed_yaw); ``gyro_bias_walk``
    (rad/s/sqrt(s), default 0: constant bias) drives a bias random walk, per-sample increment std
    walk * sqrt(T_c). ``gyro_bandwidth`` (Hz, default inf: no filter) is the gyro's digital
    low-pass filter, modelled as a first-order low-pass of time constant 1/(2 pi bandwidth) on
    the yaw rate (sensors.dlpf_step).
    """

    gyro_noise_density: Num = 0.0
    gyro_bias: Num = 0.0
    gyro_scale_error: Num = 0.0
    yaw_latency_samples: Num = 1
    gyro_bias_walk: Num = 0.0
    gyro_bandwidth: Num = math.inf

    @classmethod
    def nominal(cls) -> SensorParams:
        """Datasheet noise density 0.005 deg/s/sqrt(Hz), residual bias 0.05 deg/s, 1 sample."""
        return cls(gyro_noise_density=math.radians(0.005), gyro_bias=math.radians(0.05),
                   gyro_scale_error=0.0, yaw_latency_samples=1)


@dataclass(frozen=True, kw_only=True)
class FirmwareParams:
    """The MCU loops at period ``t_c`` (s).

    Speed PI (incremental, per wheel): pwm_k = clamp(pwm_{k-1} + kp_w*(e_k - e_{k-1})
    + ki_w*t_c*e_k, +-pwm_clamp), e = target - measured wheel speed (rad/s); kp_w in PWM counts
    per rad/s, ki_w in counts per rad. Heading PI: docs/math.md §incremental-pi (study eq. 8) with Kp ``heading_kp``
    (1/s), Ki ``heading_ki`` (1/s^2), output clamp ``heading_clamp`` (rad/s). ``t_c`` must be
    the same for every run of a batch (one time grid); the other numbers may vary per run.
    ``heading_filter`` (optional F(z), lti.py): the yaw-rate correction becomes F(z) u;
    ``heading_controller`` (optional K(z), lti.py): value = K(z) e in the incremental form instead
    of the PI (heading_kp/heading_ki are then unused). Both are shared by every run of a batch;
    None (the default) leaves the firmware exactly as without them.
    ``heading_schedule`` (optional gain table over (|e|, |Δe|), engine/schedule_pack.py): the heading
    PI's gains are interpolated from it at every step (heading_law.scheduled_step) instead of
    heading_kp/heading_ki; shared by every run of a batch; ignored when ``heading_controller`` is given.
    """

    t_c: Num = 0.005
    kp_w: Num = 1140.0
    ki_w: Num = 5640.0
    pwm_clamp: Num = 7200
    heading_kp: Num = 5.0
    heading_ki: Num = 5.0
    heading_clamp: Num = 2.0
    heading_enabled: bool = True
    heading_filter: LtiStage | None = None
    heading_controller: LtiStage | None = None
    heading_schedule: object | None = None

    @classmethod
    def nominal(cls) -> FirmwareParams:
        """Prototype speed PI 1.9 V/(rad/s), 9.4 V/rad at 12 V (docs/math.md §reference-prototype), heading Kp = Ki = 5."""
        return cls()


@dataclass(frozen=True, kw_only=True)
class Profile:
    """Piecewise-linear command of time, held constant before the first and after the last point.

    A repeated time makes a step (right-continuous: the later value holds from that time on).
    """

    times: tuple[float, ...] = (0.0,)
    values: tuple[float, ...] = (0.0,)

    @classmethod
    def constant(cls, value: float) -> Profile:
        return cls(times=(0.0,), values=(float(value),))

    @classmethod
    def ramp(cls, t0: float, t1: float, v0: float, v1: float) -> Profile:
        """v0 until t0, linear to v1 at t1 (t1 == t0 gives a step), then v1."""
        return cls(times=(float(t0), float(t1)), values=(float(v0), float(v1)))


@dataclass(frozen=True, kw_only=True)
class WheelUnload:
    """Normal load of ``wheel`` multiplied by ``factor`` for t0 <= t < t1 (bump, lift: 0)."""

    wheel: int
    factor: float
    t0: float
    t1: float


@dataclass(frozen=True, kw_only=True)
class MotorWeakness:
    """Motor ``wheel`` delivers ``factor`` times the commanded voltage for t0 <= t < t1."""

    wheel: int
    factor: float
    t0: float = 0.0
    t1: float = math.inf


@dataclass(frozen=True, kw_only=True)
class ManoeuvreSpec:
    """A validation manoeuvre: body-frame velocity commands, heading setpoint and events.

    ``wz`` is a feed-forward body yaw-rate command (rad/s) to which the heading PI correction is
    added; ``heading`` is the setpoint PreYaw (rad). ``gyro_bias``, when given, replaces the
    sensor's bias (rad/s). ``patches`` are added after the floor map's own (so they win).
    """

    name: str
    duration: float
    vx: Profile = field(default_factory=Profile)
    vy: Profile = field(default_factory=Profile)
    wz: Profile = field(default_factory=Profile)
    heading: Profile = field(default_factory=Profile)
    unloads: tuple[WheelUnload, ...] = ()
    weak_motors: tuple[MotorWeakness, ...] = ()
    gyro_bias: float | None = None
    patches: tuple[FloorPatch, ...] = ()


@dataclass(frozen=True, kw_only=True)
class IntegratorOptions:
    """Integrator substeps per control period (ROS2 step h = t_c / substeps).

    The default 4 (h = 1.25 ms at T_c = 5 ms) keeps the closed-loop wheel-speed error against a
    tight Radau solve below 1/40 of the encoder speed quantum (tests/model, integrator tests);
    3 is not enough at the stiffest corner of the ranges (v_s = 0.005 m/s, mu = 0.9).
    """

    substeps: int = 4
