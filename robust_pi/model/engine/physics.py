r"""Right-hand side of the nonlinear Mecanum wheel-slip plant (docs/math.md §slip-model), one run.

Equations (body frame; wheel i at (x_i, y_i), roller axis u_i, free axis n_i, kinematics.py):

* contact: v_rel,i = (v_x - w_z y_i - r w_i, v_y + w_z x_i); slip s_i = u_i.v_rel,i, free-direction
  velocity q_i = n_i.v_rel,i;
* friction (regularised Coulomb): F_u,i = -mu_i N_i tanh(s_i/v_s) along u_i, rolling resistance
  F_n,i = -mu_rr N_i tanh(q_i/v_s) along n_i; mu_i from the floor map at the wheel's world
  contact point (X, Y) + R(psi) p_i;
* normal loads: N_i = (m g/4)(1 + sx_i c_x'/b + sy_i c_y'/a) + sw_i W/4, c' = c - h a/g, with the
  body acceleration a held over the control period (see control.py), times the event load factor,
  clipped at 0;
* body: m (v_x' - w_z v_y) = sum F_x, m (v_y' + w_z v_x) = sum F_y,
  I_z w_z' = sum (x_i F_y,i - y_i F_x,i); X' = v_x cos psi - v_y sin psi, Y' = v_x sin psi + v_y cos psi;
* wheels: J_w w_i' = tau_i - r F_x,i; motor tau_i = eta ke (V_i - ke w_i)/R
  - tau_c tanh(w_i/w_eps) - b_v w_i (quasi-static electrics).

The generalised contact force on the velocity block v = [v_x, v_y, w_z, w_1..4] is
Q_c = -sum_i [phi_u(g_i.v) g_i + phi_n(h_i.v) h_i] with g_i = [u_ix, u_iy, x_i u_iy - y_i u_ix,
-r u_ix e_i] (h_i likewise with n_i), so its velocity Jacobian is -D with the symmetric positive
semi-definite D = sum_i [phi_u'(s_i) g_i g_i^T + phi_n'(q_i) h_i h_i^T] + motor damping on the
wheel diagonal: the stiff part that ros2.py treats implicitly. D has an arrow pattern (the wheel
block is diagonal); only the entries the arrow factorisation reads are stored: the lower
triangle of the body block, the body-wheel couplings D[0:3, 3:7] and the wheel diagonal.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robust_pi.model.engine import layout as L

SQ = 1.0 / np.sqrt(2.0)
RS = np.array([-1.0, 1.0, 1.0, -1.0])  # roller-axis sign: u_i = (1, RS_i)/sqrt(2)
XS = np.array([1.0, 1.0, -1.0, -1.0])
YS = np.array([1.0, -1.0, 1.0, -1.0])
WS = np.array([1.0, -1.0, -1.0, 1.0])  # warp pattern


@njit(cache=True)
def normal_loads(par, hold, out):
    """Normal loads N_i (N) into ``out`` (4,)."""
    m, g = par[L.MASS], par[L.G]
    cxp = par[L.CX] - par[L.H] * hold[L.HAX] / g
    cyp = par[L.CY] - par[L.H] * hold[L.HAY] / g
    for i in range(4):
        n = 0.25 * m * g * (1.0 + XS[i] * cxp / par[L.B] + YS[i] * cyp / par[L.A])
        n = (n + 0.25 * WS[i] * par[L.WARP]) * hold[L.HN0 + i]
        out[i] = n if n > 0.0 else 0.0


@njit(cache=True)
def floor_mu(y, par, geo, mask, mu_patch, out):
    """Friction coefficient at each wheel's contact point into ``out`` (4,); last patch wins."""
    c, s = np.cos(y[L.PSI]), np.sin(y[L.PSI])
    for i in range(4):
        xi, yi = XS[i] * par[L.B], YS[i] * par[L.A]
        wx = y[L.X] + c * xi - s * yi
        wy = y[L.Y] + s * xi + c * yi
        mu = par[L.MU0]
        for p in range(geo.shape[0]):
            if mask[p, i] and geo[p, 0] <= wx <= geo[p, 1] and geo[p, 2] <= wy <= geo[p, 3]:
                mu = mu_patch[p]
        out[i] = mu


@njit(cache=True)
def rhs(y, par, hold, normal, mu, dy, damp, want_damp):
    """dy = f(y); with ``want_damp`` also the contact + motor damping matrix D (7, 7).

    Compiled callers pass ``want_damp`` as ``np.bool_(...)``, a run-time boolean: a bare True or
    False is typed as a literal and numba would compile one specialisation per value."""
    vx, vy, wz = y[L.VX], y[L.VY], y[L.WZ]
    c, s = np.cos(y[L.PSI]), np.sin(y[L.PSI])
    r, vs, jw = par[L.R], par[L.VS], par[L.JW]
    ke, res, eta = par[L.KE], par[L.RES], par[L.ETA]
    dy[L.X] = vx * c - vy * s
    dy[L.Y] = vx * s + vy * c
    dy[L.PSI] = wz
    if want_damp:
        clear_pattern(damp)
    fx_sum, fy_sum, mz = 0.0, 0.0, 0.0
    for i in range(4):
        xi, yi = XS[i] * par[L.B], YS[i] * par[L.A]
        w = y[L.W0 + i]
        ux, uy = SQ, RS[i] * SQ
        nx, ny = -uy, ux
        rx, ry = vx - wz * yi - r * w, vy + wz * xi
        tu = np.tanh((ux * rx + uy * ry) / vs)
        tn = np.tanh((nx * rx + ny * ry) / vs)
        fu = -mu[i] * normal[i] * tu
        fn = -par[L.MURR] * normal[i] * tn
        fx, fy = fu * ux + fn * nx, fu * uy + fn * ny
        fx_sum += fx
        fy_sum += fy
        mz += xi * fy - yi * fx
        th = np.tanh(w / par[L.OMEPS])
        tw = par[L.TAUC] * th
        tau = eta * ke * (hold[L.HV0 + i] - ke * w) / res - tw - par[L.BV] * w
        dy[L.TH0 + i] = w
        dy[L.W0 + i] = (tau - r * fx) / jw
        if want_damp:
            cu = mu[i] * normal[i] * (1.0 - tu * tu) / vs
            cn = par[L.MURR] * normal[i] * (1.0 - tn * tn) / vs
            _add_rank1(damp, i, cu, ux, uy, xi * uy - yi * ux, -r * ux)
            _add_rank1(damp, i, cn, nx, ny, xi * ny - yi * nx, -r * nx)
            dtw = par[L.TAUC] * (1.0 - th * th) / par[L.OMEPS]
            damp[3 + i, 3 + i] += eta * ke * ke / res + dtw + par[L.BV]
    m = par[L.MASS]
    dy[L.VX] = fx_sum / m + wz * vy
    dy[L.VY] = fy_sum / m - wz * vx
    dy[L.WZ] = mz / par[L.INERTIA]
    return fx_sum / m, fy_sum / m


@njit(cache=True)
def _add_rank1(damp, i, c, g0, g1, g2, gw):
    """damp += c g g^T, g = [g0, g1, g2, 0.., gw at wheel i, 0..], on the stored pattern only."""
    w = 3 + i
    cg0, cg1, cg2 = c * g0, c * g1, c * g2
    damp[0, 0] += cg0 * g0
    damp[1, 0] += cg1 * g0
    damp[1, 1] += cg1 * g1
    damp[2, 0] += cg2 * g0
    damp[2, 1] += cg2 * g1
    damp[2, 2] += cg2 * g2
    damp[0, w] += cg0 * gw
    damp[1, w] += cg1 * gw
    damp[2, w] += cg2 * gw
    damp[w, w] += c * gw * gw


@njit(cache=True)
def clear_pattern(damp):
    """Zero the stored pattern of D (see rhs)."""
    for p in range(3):
        for q in range(p + 1):
            damp[p, q] = 0.0
        for w in range(3, L.NVEL):
            damp[p, w] = 0.0
    for w in range(3, L.NVEL):
        damp[w, w] = 0.0


@njit(cache=True)
def mass_diag(par, out):
    """Diagonal of the velocity-block mass matrix M = diag(m, m, I_z, J_w x 4)."""
    out[0] = par[L.MASS]
    out[1] = par[L.MASS]
    out[2] = par[L.INERTIA]
    for i in range(4):
        out[3 + i] = par[L.JW]
