r"""The firmware loops as the STM32 runs them at the control period T_c (ZOH outputs).

Heading loop (study eq. 8, docs/math.md §incremental-pi), incremental PI on the wrapped error
e_k = wrap(Yaw_k - PreYaw_k) in (-pi, pi], with e_{-1} = e_0 (no proportional kick on the first
call); the law itself, fixed or gain-scheduled, is ``robust_pi.model.heading_law``:

    value_k = clamp(value_{k-1} + Kp (e_k - e_{k-1}) + Ki T_c e_k, +-value_max),

anti-windup by clamping the accumulated value; the yaw-rate correction is u_k = -value_k (rad/s),
i.e. C(z) = Kp + Ki T_c / (1 - z^-1) from e to value. It is added to the body yaw-rate command and
mapped to the wheel targets through J: w_ref = J [v_x, v_y, w_z,cmd + u]  (kinematics.py).

Wheel speed loops, the same incremental PI per wheel on e_k = w_ref - w_meas (rad/s), in PWM
counts, clamped to +-pwm_clamp; the timer compare register gets round(value) and the motor sees
V = V_bat * round(value) / levels (times a weakness factor from the manoeuvre).

Optional stages (lti.py), each skipped entirely when absent:

* heading filter F(z): u' = F(z) u on the yaw-rate correction (``lti_step``);
* state-space heading controller K(z) (``heading_ss``), run in the same incremental form as the PI:
  with y_k = K(z) e_k (the linear output, its state never clamped),

      value_k = clamp(value_{k-1} + (y_k - y_{k-1}), +-value_max),

  so without clamping value = K(z) e exactly, and for K(z) = Kp + Ki T_c/(1 - z^-1) the increment
  y_k - y_{k-1} = Kp (e_k - e_{k-1}) + Ki T_c e_k is the study's eq. 8 (same clamp, same sign).
  As for any velocity-form algorithm, the clamp acts as anti-windup only through integral action:
  for a K without an integrator the offset a clamped step leaves in value_k stays, and for a K
  whose step response overshoots (lead, e.g. a full-order D-K controller) the increments lost in
  the clamp while it rises are missing when it falls back, so after a large clamped step the
  correction can reverse (a 90 deg heading step then first turns the wrong way). The PI's step
  response Kp + Ki T_c (k + 1) is monotone: no such loss.
"""

from __future__ import annotations

from numba import njit

from robust_pi.model.engine import layout as L
from robust_pi.model.engine.physics import RS, XS, YS
from robust_pi.model.heading_law import clamp, error_and_increment, pi_increment, scheduled_step, wrap_angle


@njit(cache=True)
def wheel_targets(par, vx, vy, wz, out):
    """w_ref = J [vx, vy, wz]: w_i = (vx + s_i vy + (s_i x_i - y_i) wz) / r."""
    for i in range(4):
        lever = RS[i] * XS[i] * par[L.B] - YS[i] * par[L.A]
        out[i] = (vx + RS[i] * vy + lever * wz) / par[L.R]


@njit(cache=True)
def heading_pi(fw, yaw_meas, setpoint, par):
    """One heading-PI update on the firmware state; returns (u = -value, clipped)."""
    e, de = error_and_increment(yaw_meas, setpoint, fw[L.FEPREV], fw[L.FHSTART] != 0.0)
    v, clipped = pi_increment(fw[L.FVAL], e, de, par[L.HKP], par[L.HKI], par[L.TC], par[L.HCLAMP])
    fw[L.FVAL] = v
    fw[L.FEPREV] = e
    fw[L.FHSTART] = 1.0
    return -v, clipped


@njit(cache=True)
def heading_scheduled(fw, yaw_meas, setpoint, par, e_bp, de_bp, kp_table, ki_table):
    """One gain-scheduled heading-PI update (heading_law.scheduled_step); returns (u = -value, clipped)."""
    v, e, clipped = scheduled_step(fw[L.FVAL], fw[L.FEPREV], fw[L.FHSTART] != 0.0, yaw_meas, setpoint,
                                   e_bp, de_bp, kp_table, ki_table, par[L.TC], par[L.HCLAMP])
    fw[L.FVAL] = v
    fw[L.FEPREV] = e
    fw[L.FHSTART] = 1.0
    return -v, clipped


@njit(cache=True)
def lti_step(s, x, tmp, u):
    """One step of the stage S = [[A, B], [C, D]] (lti.py) on state x: returns y = C x + D u, x <- A x + B u."""
    n = s.shape[0] - 1
    y = s[n, n] * u
    for j in range(n):
        y += s[n, j] * x[j]
    for i in range(n):
        v = s[i, n] * u
        for j in range(n):
            v += s[i, j] * x[j]
        tmp[i] = v
    for i in range(n):
        x[i] = tmp[i]
    return y


@njit(cache=True)
def heading_ss(fw, yaw_meas, setpoint, par, s, x, tmp):
    """One update of a state-space heading controller K(z) in the incremental form (module docstring)."""
    e = wrap_angle(yaw_meas - setpoint)
    y = lti_step(s, x, tmp, e)
    v = fw[L.FVAL] + (y - fw[L.FKPREV])
    fw[L.FKPREV] = y
    v, clipped = clamp(v, par[L.HCLAMP])
    fw[L.FVAL] = v
    return -v, clipped


@njit(cache=True)
def speed_pi(fw, targets, meas, par, counts_out):
    """Per-wheel speed PI; writes the integer compare values to counts_out; returns any clipped."""
    any_clipped = False
    for i in range(4):
        e = targets[i] - meas[i]
        v = fw[L.FPWM0 + i] + par[L.KPW] * (e - fw[L.FWEPREV0 + i]) + par[L.KIW] * par[L.TC] * e
        v, clipped = clamp(v, par[L.PWMCLAMP])
        fw[L.FPWM0 + i] = v
        fw[L.FWEPREV0 + i] = e
        counts_out[i] = round(v)
        any_clipped = any_clipped or clipped
    return any_clipped
