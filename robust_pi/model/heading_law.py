r"""The run-time heading control law, fixed or gain-scheduled: one definition for the simulation and the C.

Heading error, wrapped (study eq. 8 with e_y = Yaw − PreYaw taken the short way round):

    e_k = wrap(yaw_k − setpoint_k) ∈ (−π, π],   wrap(x) = x − 2π ceil((x − π) / 2π),

computed as x − 2π trunc(x / 2π) followed by one conditional ±2π step (no library call; the
generated C does the same). Without the wrap, e jumps by 2π when the measured yaw crosses ±180°
while the set heading stays, and the loop would turn the robot a full revolution the long way.

Incremental PI (velocity form), with the gains evaluated at the current step:

    Δe_k = e_k − e_{k−1},   value_k = clamp(value_{k−1} + Kp_k Δe_k + Ki_k T_c e_k, ±value_max),

correction u_k = −value_k (rad/s). First call: e_{k−1} is taken as e_0 (the first measurement), so
the first update is Ki T_c e_0 only — no proportional kick Kp e_0 from a zero-initialised memory.

Gain schedule: Kp_k = Kp(|e_k|, |Δe_k|), Ki_k = Ki(|e_k|, |Δe_k|), bilinear interpolation of a table
given at the grid nodes (breakpoints b_i of |e_y| in rad, c_j of |Δe_y| in rad per control period),
clamped outside the grid (constant extension of the border). Bumpless on gain changes: the state is
the output value itself and a gain change at step k multiplies only that step's increment
(Δe_k, e_k), so value_k is continuous in the gains; a positional form u = Kp e + Ki Σ T e would jump
by ΔKp e_k when Kp switches (the velocity-form argument for bumpless parameter changes, Åström &
Hägglund, *Advanced PID Control*, ISA 2006). A fixed PI is the 1 × 1 table.

All functions are numba-compiled and allocation-free so the engine's control step can call them.
"""

from __future__ import annotations

import math

from numba import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True)
def wrap_angle(x):
    """x reduced to (−π, π] (module docstring), for |x| < 2^53 rad."""
    if x > math.pi or x <= -math.pi:
        x = x - float(int(x / TWO_PI)) * TWO_PI
        if x > math.pi:
            x -= TWO_PI
        elif x <= -math.pi:
            x += TWO_PI
    return x


@njit(cache=True)
def clamp(v, lim):
    """v clipped to [-lim, lim] and whether it was clipped."""
    if v > lim:
        return lim, True
    if v < -lim:
        return -lim, True
    return v, False


@njit(cache=True)
def axis_weight(x, bp):
    """(i, t) with the interpolant at x = (1 − t) f(bp[i]) + t f(bp[i+1]); t = 0 at or below bp[0],
    t = 1 at or above bp[-1] (clamped); a single breakpoint gives (0, 0.0)."""
    n = bp.shape[0]
    if n == 1 or x <= bp[0]:
        return 0, 0.0
    if x >= bp[n - 1]:
        return n - 2, 1.0
    i = 0
    while x >= bp[i + 1]:
        i += 1
    return i, (x - bp[i]) / (bp[i + 1] - bp[i])


@njit(cache=True)
def bilinear(table, i, t, j, s):
    """k0 + t (k1 − k0), k_r = K[r, j] + s (K[r, j+1] − K[r, j]); exact at the nodes (t or s = 0)."""
    ni, nj = table.shape[0], table.shape[1]
    j1 = j + 1 if nj > 1 else j
    k0 = table[i, j] + s * (table[i, j1] - table[i, j])
    if ni == 1:
        return k0
    k1 = table[i + 1, j] + s * (table[i + 1, j1] - table[i + 1, j])
    return k0 + t * (k1 - k0)


@njit(cache=True)
def scheduled_gains(e_abs, de_abs, e_bp, de_bp, kp_table, ki_table):
    """(Kp, Ki) at (|e|, |Δe|): bilinear in the table, clamped outside the grid."""
    i, t = axis_weight(e_abs, e_bp)
    j, s = axis_weight(de_abs, de_bp)
    return bilinear(kp_table, i, t, j, s), bilinear(ki_table, i, t, j, s)


@njit(cache=True)
def pi_increment(value, e, de, kp, ki, tc, limit):
    """clamp(value + Kp Δe + Ki T_c e, ±limit) and whether it clipped (the study's eq. 8)."""
    return clamp(value + kp * de + ki * tc * e, limit)


@njit(cache=True)
def error_and_increment(yaw_meas, setpoint, e_prev, started):
    """(e_k, Δe_k): the wrapped error and its increment; Δe_0 = 0 on the first call (started false)."""
    e = wrap_angle(yaw_meas - setpoint)
    return e, (e - e_prev if started else 0.0)


@njit(cache=True)
def scheduled_step(value, e_prev, started, yaw_meas, setpoint, e_bp, de_bp, kp_table, ki_table, tc, limit):
    """One scheduled-PI update from state (value, e_prev, started): (value_k, e_k, clipped)."""
    e, de = error_and_increment(yaw_meas, setpoint, e_prev, started)
    kp, ki = scheduled_gains(abs(e), abs(de), e_bp, de_bp, kp_table, ki_table)
    v, clipped = pi_increment(value, e, de, kp, ki, tc, limit)
    return v, e, clipped
