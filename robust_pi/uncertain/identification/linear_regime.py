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
3. **Torque / traction**: the model demands the yaw acceleration a(t) = d r/dt (r its yaw rate,
   from the fit on the log; after a step Delta u it starts at k Delta u / tau). Each wheel delivers
   at most F = min(eta K_e V_bat / R, mu m g r / 4) / r (the motor's stall torque, or the wheel's
   friction limit mu N at a quarter of the weight), giving the yaw moment 4 (a + b) F (virtual work
   of the Mecanum kinematics) on J_eff = J + 4 J_w ((a + b)/r)^2: alpha_max = 4 (a + b) F / J_eff.
   A run whose demanded peak |a| exceeds alpha_max of the scenario's *nominal* robot is beyond
   it; alpha_max at the heavy / slow-wheel corner (robust_pi.validation.corner: the most mass and
   inertia, the weakest motor, the least friction) is reported too. As a step size:
   Delta u_torque = tau alpha_max / k. Back-EMF lowers the available torque further at speed, so
   this is an upper end of the linear regime, not a guarantee below it.

The limits are the clamp on |u| and, on the step size |Delta u|, min(PWM kick, torque).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.validation.corner import HEAVY_SLOW_WHEEL

G = 9.81


@dataclass(frozen=True, kw_only=True)
class Thresholds:
    clamp: float          # rad/s, on |u|
    pwm_step: float       # rad/s, on |Delta u|
    alpha_max: float      # rad/s^2, nominal robot's yaw acceleration limit
    alpha_heavy: float    # rad/s^2, at the heavy / slow-wheel corner
    torque_step: float    # rad/s, on |Delta u|: tau alpha_max / k at the fitted k, tau

    @property
    def step(self) -> float:
        """The |Delta u| threshold: min(PWM kick, torque)."""
        return min(self.pwm_step, self.torque_step)


def _alpha(c: dict) -> float:
    r, lever = c["robot.wheel_radius"], c["robot.half_track"] + c["robot.half_wheelbase"]
    stall = c["motor.efficiency"] * c["motor.back_emf"] * c["motor.battery_voltage"] / c["motor.resistance"]
    traction = c["floor.mu"] * c["robot.mass"] * G / 4.0 * r
    inertia = c["robot.inertia"] + 4.0 * c["robot.wheel_inertia"] * (lever / r) ** 2
    return 4.0 * lever * min(stall, traction) / r / inertia


def thresholds(scenario, k: float, tau: float) -> Thresholds:
    """The three limits of the module docstring for the fitted gain ``k`` and lag ``tau`` (s)."""
    p = scenario.parameters()
    fw = scenario.firmware
    r_lo = p["robot.wheel_radius"].lo
    lever_hi = p["robot.half_track"].hi + p["robot.half_wheelbase"].hi
    pwm_step = fw.pwm_limit.value * r_lo / (fw.speed_kp.value * lever_hi)
    alpha = _alpha({path: float(q.nominal) for path, q in p.items()})
    return Thresholds(clamp=float(fw.heading_limit.value), pwm_step=float(pwm_step), alpha_max=float(alpha),
                      alpha_heavy=float(_alpha(HEAVY_SLOW_WHEEL.values(scenario))), torque_step=float(tau * alpha / k))


@dataclass(frozen=True, kw_only=True)
class Amplitude:
    """The correction of one run: peak |u|, 95th percentile |u|, peak |Delta u|, and flags."""

    label: str
    peak: float
    p95: float
    step: float
    acceleration: float   # rad/s^2, the fitted model's peak |yaw acceleration| on this run
    clamp_hits: int       # samples at the clamp (|u| >= 0.999 limit or heading_saturated)
    pwm_saturated: int    # samples flagged by simulate's pwm_saturated (None-layout: 0)
    beyond: tuple[str, ...]   # which limits the run exceeds ("heading clamp", "PWM kick", "torque")


def amplitude(run, limits: Thresholds, acceleration: float) -> Amplitude:
    """The run's amplitude figures and the limits it leaves (module docstring); ``acceleration`` is
    the fitted model's peak |yaw acceleration| on the run (rad/s^2)."""
    a = np.abs(run.u)
    du = np.abs(np.diff(np.concatenate([[0.0], run.u])))
    hits = a >= 0.999 * limits.clamp
    if run.heading_saturated is not None:
        hits = hits | run.heading_saturated
    pwm = int(np.sum(run.pwm_saturated)) if run.pwm_saturated is not None else 0
    beyond = tuple(name for name, out in (("heading clamp", hits.any()), ("PWM kick", du.max() > limits.pwm_step),
                                          ("torque / traction", acceleration > limits.alpha_max), ("PWM saturation", pwm > 0))
                   if out)
    return Amplitude(label=run.label, peak=float(a.max()), p95=float(np.percentile(a, 95)), step=float(du.max()),
                     acceleration=float(acceleration), clamp_hits=int(hits.sum()), pwm_saturated=pwm, beyond=beyond)
