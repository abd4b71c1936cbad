"""Compiled (numba) quasi-Newton driver of the diagonal-D bounds (layout: jit/kernels.py).

``diagonal_bound`` runs, for one matrix M, the same steps as the Python path (fast_dg.py,
complex_bound.py): Osborne balancing F (d0 = F^2), normalisation by s = sigma_max(F_L M F_R^{-1}),
then BFGS (Nocedal & Wright, Numerical Optimization, 2nd ed., Alg. 6.1 with the inverse-Hessian
update (6.17) and the initial scaling (6.20); Armijo backtracking, the update skipped when
s^T y <= 0) on the smoothed objective for a decreasing sequence of temperatures, each stage
warm-started from the previous one's point and inverse Hessian. Scalings map back as
d = d0 d~, g = s d0 g~ (G = s F_R^* G~ F_L, mixed_bound.py).

The result is only a candidate: callers build the scalings and certify them on the original M
(scalings.certified_upper), so nothing here affects soundness. Beside the numpy driver
(batched_bfgs.py, the grid D/G step of D-K) it gives the same certified bounds in a fraction of the
time (docs/architecture.md §optimisers).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robust_pi.mu.jit.general import general_objective
from robust_pi.mu.jit.kernels import LOG_CLIP, pencil_eig, smoothed_objective

ARMIJO = 1e-4
MAX_BACKTRACKS = 30
FTOL = 1e-14
DIAGONAL, GENERAL = 0, 1  # which objective: jit.kernels.smoothed_objective or jit.general.general_objective


@njit(cache=True)
def objective(kind, x, m, lay_d, lay_g, t):
    """(f_t, gradient) of the diagonal objective (layout tuple ``lay_d`` = (row_block, col_block,
    g_rows, g_cols, nb)) or of the general one (``lay_g``, jit/general.py). One dispatching
    function rather than a function argument: numba cannot cache code that takes compiled
    functions as values."""
    if kind == DIAGONAL:
        return smoothed_objective(x, m, lay_d[0], lay_d[1], lay_d[2], lay_d[3], lay_d[4], t)
    return general_objective(x, m, lay_g, t)


@njit(cache=True)
def empty_general():
    """A general layout of no blocks (the unused argument when kind == DIAGONAL)."""
    e = np.zeros(0, dtype=np.int64)
    return (np.zeros(0, dtype=np.bool_), e, e, e, e, e, e, e, 0)


@njit(cache=True)
def bfgs(kind, x0, h0, m, lay_d, lay_g, t, max_iter, gtol, rescale):
    """Minimise f_t = objective(kind, x, m, lay_d, lay_g, t) (value, gradient) from x0; stops at
    max|grad| <= gtol, after max_iter steps, when the line search finds no decrease or when a step
    decreases f by less than FTOL |f| (at t -> 0 the objective is not smooth at the optimum and the
    gradient test alone may never be met).
    ``h0``: initial inverse Hessian, scaled by (6.20) after the first step if ``rescale``.
    Returns the last accepted point and the inverse-Hessian approximation there."""
    n = x0.shape[0]
    x = x0.copy()
    f, g = objective(kind, x, m, lay_d, lay_g, t)
    h = h0.copy()
    for it in range(max_iter):
        if np.max(np.abs(g)) <= gtol:
            break
        p = -(h @ g)
        slope = g @ p
        if slope >= 0.0:  # lost descent (rounding): restart from steepest descent
            h = np.eye(n)
            p = -g
            slope = g @ p
        alpha, accepted = 1.0, False
        for _ in range(MAX_BACKTRACKS):
            x_new = x + alpha * p
            f_new, g_new = objective(kind, x_new, m, lay_d, lay_g, t)
            if np.isfinite(f_new) and f_new <= f + ARMIJO * alpha * slope:
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            break
        s = x_new - x
        y = g_new - g
        sy = s @ y
        if sy > 1e-14 * np.sqrt((s @ s) * (y @ y)):
            if it == 0 and rescale:
                h = (sy / (y @ y)) * np.eye(n)
            rho = 1.0 / sy
            hy = h @ y
            h = h - rho * (np.outer(s, hy) + np.outer(hy, s)) + (rho * rho * (y @ hy) + rho) * np.outer(s, s)
        small = f - f_new <= FTOL * abs(f)
        x, f, g = x_new, f_new, g_new
        if small:
            break
    return x, h


@njit(cache=True)
def balance(m, row_block, col_block, d0):
    """(F_L M F_R^{-1} / s, s) for F = sqrt(d0) per block and s = sigma_max(F_L M F_R^{-1})."""
    nr, nc = m.shape
    f = np.sqrt(d0)
    balanced = np.empty((nr, nc), dtype=np.complex128)
    for r in range(nr):
        for c in range(nc):
            balanced[r, c] = m[r, c] * f[row_block[r]] / f[col_block[c]]
    no_g = np.zeros(0, dtype=np.int64)
    lam, _, _ = pencil_eig(np.zeros(d0.shape[0]), balanced, row_block, col_block, no_g, no_g, d0.shape[0])
    scale = np.sqrt(max(lam[-1], 0.0))
    if scale > 0.0 and np.isfinite(scale):
        balanced /= scale
    return balanced, scale


@njit(cache=True)
def optimise(kind, balanced, lay_d, lay_g, x0, temperatures, max_iter):
    """Parameters for the balanced, normalised matrix: BFGS from x0 (D = I, G = 0; for the
    diagonal objective x = (log sqrt(d~), g~) and x0 = 0) at each temperature in turn (t = 0:
    lambda_max itself, gradient test 1e-10). Each stage starts from the previous stage's point and
    inverse Hessian (half to a third of the evaluations of restarting from the identity on random
    8x8 and 16x16 cases, same bound)."""
    x, h = x0.copy(), np.eye(x0.shape[0])
    for i, t in enumerate(temperatures):
        x, h = bfgs(kind, x, h, balanced, lay_d, lay_g, t, max_iter, 1e-3 * t if t > 0.0 else 1e-10, i == 0)
    return x



@njit(cache=True)
def map_back(x, d0, scale, row_block, g_rows, nb):
    """d = d0 d~, g = s d0 g~ (module docstring)."""
    d = d0 * np.exp(2.0 * np.minimum(np.maximum(x[:nb], -LOG_CLIP), LOG_CLIP))
    g = np.empty(g_rows.shape[0])
    for k in range(g_rows.shape[0]):
        g[k] = scale * d0[row_block[g_rows[k]]] * x[nb + k]
    return d, g


@njit(cache=True)
def diagonal_bound(m, d0, row_block, col_block, g_rows, g_cols, nb, temperatures, max_iter):
    """(d per block, g per real block, s = the complex bound at the start d0) for one matrix; d0 per
    block is Osborne's (robust_pi.mu.osborne, computed by the caller)."""
    balanced, scale = balance(m, row_block, col_block, d0)
    if not (scale > 0.0 and np.isfinite(scale)):
        return d0, np.zeros(g_rows.shape[0]), scale
    x = optimise(DIAGONAL, balanced, (row_block, col_block, g_rows, g_cols, nb), empty_general(),
                 np.zeros(nb + g_rows.shape[0]), temperatures, max_iter)
    d, g = map_back(x, d0, scale, row_block, g_rows, nb)
    return d, g, scale


@njit(cache=True)
def diagonal_bounds_batch(ms, d0s, row_block, col_block, g_rows, g_cols, nb, temperatures, max_iter):
    """``diagonal_bound`` for each ms[k] from the start d0s[k] (one compiled loop)."""
    count = ms.shape[0]
    ds = np.empty((count, nb))
    gs = np.empty((count, g_rows.shape[0]))
    scales = np.empty(count)
    for k in range(count):
        ds[k], gs[k], scales[k] = diagonal_bound(ms[k], d0s[k], row_block, col_block, g_rows, g_cols, nb,
                                                 temperatures, max_iter)
    return ds, gs, scales
