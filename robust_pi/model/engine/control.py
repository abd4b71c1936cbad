r"""One control period of the MCU, at t_k = k T_c: sample sensors, run the loops, set the ZOH hold.

Order of operations (as in a timer-interrupt firmware):

1. encoder counts from the plant state at t_k, the gyro sample from its low-pass-filtered yaw rate
   (fw[FGYRO], advanced with the plant by the integrator loop: sensors.dlpf_step); yaw integrated
   and read ``lat`` samples late (sensors.delayed_yaw);
2. heading PI — fixed, or gain-scheduled over (|e|, |Δe|) when a schedule is given — (or the
   state-space heading controller, if given) on the (latency-delayed) yaw, if enabled; plus any
   external correction u_ext; then the heading filter u' = F(z) u, if given (firmware.py, lti.py);
3. wheel targets w_ref = J [v_x, v_y, w_z + u]; per-wheel speed PI -> integer PWM compare values;
4. hold for [t_k, t_k+1): V_i = V_bat * weak_i * pwm_i / levels, event load factors, and the body
   acceleration for load transfer.

Load transfer needs the body acceleration a = (sum F)/m, which depends on the normal loads it
changes (an algebraic loop). We break it with one fixed-point pass per period: a_k is evaluated
at y_k with the loads of a_{k-1}, then held over the period (a lag of at most T_c on a quasi-static
load-transfer model that already ignores suspension dynamics). Holding it keeps f smooth within a
period, so the integrator keeps its order.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robust_pi.model.engine import layout as L
from robust_pi.model.engine.physics import floor_mu, normal_loads, rhs
from robust_pi.model.firmware import heading_pi, heading_scheduled, heading_ss, lti_step, speed_pi, wheel_targets
from robust_pi.model.sensors import delayed_yaw, encoder_count, encoder_speed, gyro_sample


@njit(cache=True)
def init_firmware(y, par, fw):
    """Firmware state at power-up: zero loops, encoder counts of the initial angles."""
    fw[:] = 0.0
    fw[L.FGYRO] = y[L.WZ]
    for i in range(4):
        fw[L.FCNT0 + i] = encoder_count(y[L.TH0 + i], par[L.CPR])


@njit(cache=True)
def control_update(k, y, par, lat, fw, yaw_hist, noise_k, cmd_k, u_ext, weak, unload,
                   heading_on, hold, normal, geo, mask, mup, vec, mat, tmp, out_row, flag_row,
                   stages, stages_on, lx, axes, tables, sched_on):
    """Run the firmware at step k, write the hold vector and the recorded outputs.

    ``stages`` = (filter S_F, controller S_K) as lti.packed_stage, ``stages_on`` their two flags,
    ``lx`` (NLTI, m) their state and scratch rows (layout.LFX ...); ``axes`` = (e breakpoints,
    Δe breakpoints), ``tables`` = (Kp table, Ki table) of a gain schedule, run instead of the fixed
    PI when ``sched_on`` (firmware.heading_scheduled)."""
    meas, tgt, cnt = tmp[0], tmp[1], tmp[2]
    tc, cpr = par[L.TC], par[L.CPR]
    for i in range(4):
        c = encoder_count(y[L.TH0 + i], cpr)
        meas[i] = encoder_speed(c, fw[L.FCNT0 + i], cpr, tc)
        fw[L.FCNT0 + i] = c
    sigma = par[L.GND] / np.sqrt(tc)
    bias = par[L.GBIAS] + fw[L.FBIAS]
    fw[L.FYAW] += gyro_sample(fw[L.FGYRO], par[L.GSCALE], bias, sigma, noise_k[L.NWHITE]) * tc
    fw[L.FBIAS] += par[L.GWALK] * np.sqrt(tc) * noise_k[L.NWALK]
    yaw_hist[k] = fw[L.FYAW]
    yaw_meas = delayed_yaw(yaw_hist, k, lat)
    u, hsat = u_ext, False
    if heading_on:
        if stages_on[1]:
            uc, hsat = heading_ss(fw, yaw_meas, cmd_k[3], par, stages[1], lx[L.LKX], lx[L.LKT])
        elif sched_on:
            uc, hsat = heading_scheduled(fw, yaw_meas, cmd_k[3], par, axes[0], axes[1], tables[0], tables[1])
        else:
            uc, hsat = heading_pi(fw, yaw_meas, cmd_k[3], par)
        u += uc
    if stages_on[0]:
        u = lti_step(stages[0], lx[L.LFX], lx[L.LFT], u)
    wheel_targets(par, cmd_k[0], cmd_k[1], cmd_k[2] + u, tgt)
    psat = speed_pi(fw, tgt, meas, par, cnt)
    for i in range(4):
        hold[L.HV0 + i] = par[L.VBAT] * weak[i] * cnt[i] / par[L.LEVELS]
        hold[L.HN0 + i] = unload[i]
    normal_loads(par, hold, normal)
    floor_mu(y, par, geo, mask, mup, vec[5])
    ax, ay = rhs(y, par, hold, normal, vec[5], vec[0], mat[0], np.bool_(False))   # physics.rhs
    hold[L.HAX], hold[L.HAY] = ax, ay
    normal_loads(par, hold, normal)
    _record(y, yaw_meas, u, cnt, par, out_row)
    flag_row[L.FPWMSAT] = psat
    flag_row[L.FHSAT] = hsat


@njit(cache=True)
def _record(y, yaw_meas, u, cnt, par, row):
    row[L.OX], row[L.OY], row[L.OPSI] = y[L.X], y[L.Y], y[L.PSI]
    row[L.OPSIM], row[L.OWZ], row[L.OU] = yaw_meas, y[L.WZ], u
    row[L.OVX], row[L.OVY] = y[L.VX], y[L.VY]
    for i in range(4):
        row[L.OW0 + i] = y[L.W0 + i]
        row[L.OD0 + i] = cnt[i] / par[L.LEVELS]
