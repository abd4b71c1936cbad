"""Where the heading plant stops being linear: correction amplitudes derived from the scenario.

The class k e^{-sT}/(s (tau s + 1)) is a small-signal model. Three limits of the scenario bound
the correction amplitude it holds for (docs/identify.md explains them):

1. **Heading clamp** (``firmware.heading_limit``, rad/s): the heading PI's output is clipped there;
   a log that reaches it (or whose ``heading_saturated`` flag is set) was not produced by the
   linear controller, and its correction stops following the error.
2. **PWM kick**: a step Delta u of the correction moves every wheel's speed reference by
   (a + b) Delta u / r (Mecanum kinematics, wheel radius r, half track a, half wheelbase b), so the
   wheel-speed PI's proportional term jumps by Kp_w (a + b) Delta u / r counts. Above
   ``pwm_limit`` counts the duty clips at once and the response depends on the step size:
   Delta u_pwm = pwm_limit r / (Kp_w (a + b)), taken at the smallest r and largest a + b.
3. **Torque / traction**: the model's response to a step u starts with yaw acceleration u / tau.
   Each wheel delivers at most F = min(eta K_e V_bat / R, mu m g / 4 r) / r (the motor's stall
   torque, or the wheel's friction limit mu N at a quarter of the weight), giving the yaw moment
   4 (a + b) F (virtual work of the Mecanum kinematics) on J_eff = J + 4 J_w ((a + b)/r)^2; so
   u_torque = tau alpha_max, alpha_max = 4 (a + b) F / J_eff, at the scenario's heavy /
   slow-wheel corner (robust_pi.validation.corner: the most mass and inertia, the weakest motor,
   the least friction). Back-EMF lowers the available torque further at speed, so this is an
   upper end of the linear regime, not a guarantee below it.

The linear threshold is min(clamp, torque) on |u| and the PWM kick on |Delta u|.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.validation.corner import HEAVY_SLOW_WHEEL

G = 9.81


@dataclass(frozen=True, kw_only=True)
class Thresholds:
    clamp: float          # rad/s, |u|
    pwm_step: float       # rad/s, |Delta u|
    torque: float         # rad/s, |u| (at the fitted tau)
    alpha_max: float      # rad/s^2, heavy-corner yaw acceleration limit

    @property
    def amplitude(self) -> float:
        """The |u| threshold: min(clamp, torque)."""
        return min(self.clamp, self.torque)


def thresholds(scenario, tau: float) -> Thresholds:
    """The three limits of the module docstring for the fitted lag ``tau`` (s)."""
    p = scenario.parameters()
    fw = scenario.firmware
    r_lo = p["robot.wheel_radius"].lo
    lever_hi = p["robot.half_track"].hi + p["robot.half_wheelbase"].hi
    pwm_step = fw.pwm_limit.value * r_lo / (fw.speed_kp.value * lever_hi)
    c = HEAVY_SLOW_WHEEL.values(scenario)
    r, lever = c["robot.wheel_radius"], c["robot.half_track"] + c["robot.half_wheelbase"]
    stall = c["motor.efficiency"] * c["motor.back_emf"] * c["motor.battery_voltage"] / c["motor.resistance"]
    traction = c["floor.mu"] * c["robot.mass"] * G / 4.0 * r
    force = min(stall, traction) / r
    inertia = c["robot.inertia"] + 4.0 * c["robot.wheel_inertia"] * (lever / r) ** 2
    alpha = 4.0 * lever * force / inertia
    return Thresholds(clamp=float(fw.heading_limit.value), pwm_step=float(pwm_step), torque=float(tau * alpha),
                      alpha_max=float(alpha))


@dataclass(frozen=True, kw_only=True)
class Amplitude:
    """The correction of one run: peak |u|, 95th percentile |u|, peak |Delta u|, and flags."""

    label: str
    peak: float
    p95: float
    step: float
    clamp_hits: int       # samples at the clamp (|u| >= 0.999 limit or heading_saturated)
    pwm_saturated: int    # samples flagged by simulate's pwm_saturated (None-layout: 0)
    beyond: tuple[str, ...]   # which limits the run exceeds ("heading clamp", "PWM kick", "torque")


def amplitude(run, limits: Thresholds) -> Amplitude:
    """The run's amplitude figures and the limits it leaves (module docstring)."""
    a = np.abs(run.u)
    du = np.abs(np.diff(np.concatenate([[0.0], run.u])))
    hits = a >= 0.999 * limits.clamp
    if run.heading_saturated is not None:
        hits = hits | run.heading_saturated
    pwm = int(np.sum(run.pwm_saturated)) if run.pwm_saturated is not None else 0
    beyond = tuple(name for name, out in (("heading clamp", hits.any()), ("PWM kick", du.max() > limits.pwm_step),
                                          ("torque / traction", a.max() > limits.torque), ("PWM saturation", pwm > 0))
                   if out)
    return Amplitude(label=run.label, peak=float(a.max()), p95=float(np.percentile(a, 95)), step=float(du.max()),
                     clamp_hits=int(hits.sum()), pwm_saturated=pwm, beyond=beyond)
