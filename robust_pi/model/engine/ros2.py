r"""The integrator: a second-order linearly implicit (Rosenbrock-W) step, ROS2.

Within one control period the plant is autonomous, y' = f(y) (ZOH inputs), with a stiff velocity
block M v' = Q(y) whose stiffness comes from the regularised contact (time constant
J_w v_s / (r^2 mu N) ~ 0.2-0.5 ms at nominal values) and the motor damping. With A ~ df/dy the
ROS2 scheme of Verwer, Spee, Blom & Hundsdorfer (SIAM J. Sci. Comput. 20(4), 1999, eq. 2.2) is

    (I - gamma h A) k1 = f(y_n)
    (I - gamma h A) k2 = f(y_n + h k1) - 2 k1
    y_{n+1} = y_n + (3/2) h k1 + (1/2) h k2,          gamma = 1 - 1/sqrt(2).

It is second-order consistent for *any* matrix A (a W-method). On y' = lambda y (A exact) its
stability function is R(z) = 1 + z (2 + (1 - 4 gamma) z) / (2 (1 - gamma z)^2), z = h lambda.
Both roots gamma = 1 +- 1/sqrt(2) of 2 gamma^2 - 4 gamma + 1 = 0 make the z^2 coefficient of the
numerator vanish, so R(inf) = 0 (L-stable) and |R(iy)|^2 = 1 - gamma^4 y^4 / (1 + gamma^2 y^2)^2
< 1 (A-stable, the pole 1/gamma lies in the right half-plane). The error constant is
R(z) - e^z = (gamma - gamma^2 - 1/6) z^3 + O(z^4): 0.040 for 1 - 1/sqrt(2) against -1.37 for
1 + 1/sqrt(2) (Verwer et al.'s choice, made for positivity). We take the small root: on a
freely spinning wheel (h lambda ~ -0.15 at h = 1.25 ms) the large one loses 1.4 % of the wheel's
speed change per control period. We take A block-diagonal: zero on the kinematic states (X, Y, psi, theta: the step is
Heun's explicit trapezoidal rule there) and A_vv = -M^{-1} D on the velocity block, with D the
symmetric positive semi-definite contact + motor damping of physics.py evaluated at y_n. The
non-stiff couplings (Coriolis w_z v, position-dependent friction) stay explicit. Multiplying by
M, each stage solves the SPD system (M + gamma h D) k = M * rhs, factorised once per step.

W = M + gamma h D has an arrow structure: a dense 3 x 3 body block W_bb, body-wheel couplings
W_bw (3 x 4) and a *diagonal* wheel block (each wheel's contact involves only its own speed). So
we eliminate the wheels first: with S = W_bb - W_bw diag(d_w)^{-1} W_bw^T (SPD, the Schur
complement), W k = c is k_b = S^{-1}(c_b - W_bw diag(d_w)^{-1} c_w), k_w = diag(d_w)^{-1}
(c_w - W_bw^T k_b); S is Cholesky-factorised (3 x 3).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robust_pi.model.engine import layout as L
from robust_pi.model.engine.physics import floor_mu, mass_diag, rhs

GAMMA = 1.0 - 1.0 / np.sqrt(2.0)


def make_scratch():
    """Work arrays of one run: (vectors (6, 14), matrices (2, 7, 7), small (3, 7))."""
    return np.zeros((6, L.NSTATE)), np.zeros((2, L.NVEL, L.NVEL)), np.zeros((3, L.NVEL))


@njit(cache=True)
def cholesky_inplace(a):
    """Lower Cholesky factor of the SPD matrix a, overwriting its lower triangle."""
    n = a.shape[0]
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        a[j, j] = np.sqrt(d)
        for i in range(j + 1, n):
            v = a[i, j]
            for k in range(j):
                v -= a[i, k] * a[j, k]
            a[i, j] = v / a[j, j]


@njit(cache=True)
def cholesky_solve(lo, b):
    """Solve (lo lo^T) x = b in place (b overwritten by x)."""
    n = lo.shape[0]
    for i in range(n):
        v = b[i]
        for k in range(i):
            v -= lo[i, k] * b[k]
        b[i] = v / lo[i, i]
    for i in range(n - 1, -1, -1):
        v = b[i]
        for k in range(i + 1, n):
            v -= lo[k, i] * b[k]
        b[i] = v / lo[i, i]


@njit(cache=True)
def arrow_factor(w):
    """Overwrite w's body block by the Cholesky factor of S and its wheel diagonal by 1/d_w."""
    for i in range(3, L.NVEL):
        w[i, i] = 1.0 / w[i, i]
    for p in range(3):
        for q in range(p + 1):
            v = w[p, q]
            for i in range(3, L.NVEL):
                v -= w[p, i] * w[q, i] * w[i, i]
            w[p, q] = v
    cholesky_inplace(w[:3, :3])


@njit(cache=True)
def arrow_solve(w, c):
    """Solve W k = c in place, with w as left by arrow_factor."""
    for p in range(3):
        for i in range(3, L.NVEL):
            c[p] -= w[p, i] * c[i] * w[i, i]
    cholesky_solve(w[:3, :3], c[:3])
    for i in range(3, L.NVEL):
        v = c[i]
        for p in range(3):
            v -= w[p, i] * c[p]
        c[i] = v * w[i, i]


@njit(cache=True)
def ros2_step(y, h, par, hold, normal, geo, mask, mup, vec, mat, small):
    """Advance y by one ROS2 step of size h in place."""
    f0, f1, k1, k2, yt, mu = vec[0], vec[1], vec[2], vec[3], vec[4], vec[5]
    damp, wmat = mat[0], mat[1]
    md, b = small[0], small[1]
    floor_mu(y, par, geo, mask, mup, mu)
    rhs(y, par, hold, normal, mu, f0, damp, np.bool_(True))   # not a literal: physics.rhs
    mass_diag(par, md)
    gh = GAMMA * h
    for p in range(3):
        for q in range(p + 1):
            wmat[p, q] = gh * damp[p, q]
        for i in range(3, L.NVEL):
            wmat[p, i] = gh * damp[p, i]
    for i in range(L.NVEL):
        wmat[i, i] = md[i] + gh * damp[i, i]
    arrow_factor(wmat)
    for i in range(L.VX):
        k1[i] = f0[i]
    for i in range(L.NVEL):
        b[i] = md[i] * f0[L.VX + i]
    arrow_solve(wmat, b)
    for i in range(L.NVEL):
        k1[L.VX + i] = b[i]
    for i in range(L.NSTATE):
        yt[i] = y[i] + h * k1[i]
    floor_mu(yt, par, geo, mask, mup, mu)
    rhs(yt, par, hold, normal, mu, f1, damp, np.bool_(False))
    for i in range(L.VX):
        k2[i] = f1[i] - 2.0 * k1[i]
    for i in range(L.NVEL):
        b[i] = md[i] * (f1[L.VX + i] - 2.0 * k1[L.VX + i])
    arrow_solve(wmat, b)
    for i in range(L.NVEL):
        k2[L.VX + i] = b[i]
    for i in range(L.NSTATE):
        y[i] += 1.5 * h * k1[i] + 0.5 * h * k2[i]
