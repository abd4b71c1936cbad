r"""The worked integration example written into the generated header (sign, units, J, wheel loops).

The numbers come from the scenario the gains were exported for (nominal geometry, the firmware's
wheel speed-loop PI and PWM clamp): the certificate and the simulation assume exactly that inner
loop, so a robot with other wheel gains needs a new ``tune``. The kinematics are those of
``robust_pi.model.kinematics`` (w = J [v_x, v_y, w_z] / r, wheels FL, FR, RL, RR).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, kw_only=True)
class Integration:
    """What the example states, in the scenario's units."""

    half_track: float        #: a, m
    half_wheelbase: float    #: b, m
    wheel_radius: float      #: r, m
    speed_kp: float          #: counts/(rad/s)
    speed_ki: float          #: counts/rad
    pwm_limit: float         #: counts
    pwm_levels: float        #: counts (full scale)
    encoder_cpr: float       #: counts per wheel revolution


def integration_of(scenario) -> Integration:
    return Integration(half_track=float(scenario.robot.half_track.nominal),
                       half_wheelbase=float(scenario.robot.half_wheelbase.nominal),
                       wheel_radius=float(scenario.robot.wheel_radius.nominal),
                       speed_kp=float(scenario.firmware.speed_kp.value), speed_ki=float(scenario.firmware.speed_ki.value),
                       pwm_limit=float(scenario.firmware.pwm_limit.value),
                       pwm_levels=float(scenario.firmware.pwm_levels.value),
                       encoder_cpr=float(scenario.sensors.encoder_cpr.value))


def example_comment(it: Integration, *, period: float, fixed_point: bool) -> str:
    """The block comment (C) with the worked example (no comment markers inside)."""
    lever = it.half_track + it.half_wheelbase
    if fixed_point:
        call = ("    int32_t u_q = robust_pi_heading_update(&heading, yaw_q16, setpoint_q16);   (rad/s, Q16.16)\n"
                " *     float u = (float)u_q / 65536.0f;   (or stay in Q16.16 through J)")
        inputs = ("yaw_q16 = yaw_rad * 65536 rounded to int32 (|yaw| < 32768 rad; any number of turns is fine,\n"
                  " *    the error is wrapped), setpoint_q16 likewise")
    else:
        call = "    float u = robust_pi_heading_update(&heading, yaw_rad, setpoint_rad);   (rad/s)"
        inputs = "yaw_rad: integrated gyro yaw or an IMU yaw in (-pi, pi], either works (the error is wrapped)"
    return f"""/* Integration (worked example; numbers of the scenario the gains were exported for).
 *
 * 1. Once at start-up:   robust_pi_heading_state heading;  robust_pi_heading_init(&heading);
 *    The first update takes the previous error from the first measurement (no proportional kick).
 * 2. Every control period Tc = {period!r} s, in the timer / IMU interrupt, after the yaw sample:
 *    {inputs}
 * {call}
 *    Sign: e = yaw - setpoint (rad, wrapped to (-pi, pi]); the returned correction u = -value has the
 *    opposite sign of e, so adding it to the body yaw-rate command turns the robot back towards the
 *    set heading (u > 0 turns counter-clockwise seen from above, z up). |u| <= heading_limit.
 * 3. Add u to the commanded body yaw rate and map through the Mecanum inverse kinematics J
 *    (wheels FL, FR, RL, RR; x forward, y left; a = {it.half_track!r} m, b = {it.half_wheelbase!r} m,
 *    r = {it.wheel_radius!r} m, a + b = {lever!r} m):
 *        w_z = w_z_cmd + u;
 *        w_FL = (v_x - v_y - {lever!r} * w_z) / {it.wheel_radius!r};
 *        w_FR = (v_x + v_y + {lever!r} * w_z) / {it.wheel_radius!r};
 *        w_RL = (v_x + v_y - {lever!r} * w_z) / {it.wheel_radius!r};
 *        w_RR = (v_x - v_y + {lever!r} * w_z) / {it.wheel_radius!r};     (rad/s wheel targets)
 * 4. The wheel speed loops the certificate and the simulation assume, per wheel at the same Tc:
 *        w_measured = 2 pi (counts - counts_prev) / ({it.encoder_cpr!r} Tc)   (rad/s, {it.encoder_cpr!r} counts/rev);
 *        e_w = w_target - w_measured;
 *        pwm = clamp(pwm + {it.speed_kp!r} * (e_w - e_w_prev) + {it.speed_ki!r} * Tc * e_w, +-{it.pwm_limit!r});
 *        compare register = round(pwm) of {it.pwm_levels!r} full-scale counts.
 *    Kp_w = {it.speed_kp!r} counts/(rad/s), Ki_w = {it.speed_ki!r} counts/rad: other wheel gains or another
 *    PWM scale change the heading plant; tune and certify again for them.
 */
"""
