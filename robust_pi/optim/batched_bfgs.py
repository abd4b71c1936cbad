"""BFGS on many independent problems at once (one per design frequency), vectorised in numpy.

Each row x_k of X (N, p) is its own problem min f_k(x_k); ``fun(X, rows)`` returns f and its
gradient for the given rows. Per row: the quasi-Newton direction d = −H g (H the BFGS inverse
Hessian, reset to a scaled identity if d is not a descent direction), a backtracking line search
with the Armijo condition f(x + αd) ≤ f(x) + c₁ α gᵀd (Nocedal & Wright, Numerical Optimization,
2nd ed., Alg. 3.1 and eq. 6.17), and the BFGS update where the curvature sᵀy is positive. For
nonsmooth or smoothed-nonsmooth objectives BFGS with this line search works well in practice
(Lewis & Overton, Math. Program. 141, 2013). A row stops when its gradient norm is below
``gtol`` or its line search fails (no decrease found): its last accepted iterate is kept, so
f never increases along a row.

The one driver of the smoothed D and D-G bounds (the grid D/G step of D-K, the single-matrix
bounds of ``mu_bounds`` and ``mu_sweep``, ``mixed_bounds_batch``); why the nonsmooth K step keeps
its own (nonsmooth_bfgs.py beside it): docs/architecture.md §optimisers.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

ARMIJO = 1e-4
BACKTRACKS = 16


def batched_bfgs(fun: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]], X0: np.ndarray, *,
                 max_iter: int = 100, gtol: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
    """Minimise every row of ``X0`` independently; returns (X, f)."""
    X = np.array(X0, dtype=float)
    N, p = X.shape
    everything = np.arange(N)
    f, g = fun(X, everything)
    H = np.broadcast_to(np.eye(p), (N, p, p)).copy()
    active = np.isfinite(f) & (np.linalg.norm(g, axis=1) > gtol)
    fresh = np.ones(N, dtype=bool)                # H not yet scaled by the first curvature pair
    for _ in range(max_iter):
        rows = everything[active]
        if rows.size == 0:
            break
        d = -np.einsum("kij,kj->ki", H[rows], g[rows])
        slope = np.einsum("ki,ki->k", g[rows], d)
        bad = ~(slope < 0)
        if np.any(bad):                            # not a descent direction: steepest descent, reset H
            d[bad] = -g[rows][bad]
            slope[bad] = -np.einsum("ki,ki->k", g[rows][bad], g[rows][bad])
            H[rows[bad]] = np.eye(p)
            fresh[rows[bad]] = True
        step, fn, gn = _line_search(fun, X, f, rows, d, slope)
        moved = step > 0
        active[rows[~moved]] = False               # no decrease found: converged or stalled
        rows, d, step, fn, gn = rows[moved], d[moved], step[moved], fn[moved], gn[moved]
        if rows.size == 0:
            continue
        Xn = X[rows] + step[:, None] * d
        s, y = Xn - X[rows], gn - g[rows]
        X[rows], f[rows], g[rows] = Xn, fn, gn
        _update(H, rows, s, y, fresh)
        active[rows[np.linalg.norm(gn, axis=1) <= gtol]] = False
    return X, f


def _line_search(fun, X, f, rows, d, slope) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Largest α in {1, 1/2, 1/4, ...} meeting the Armijo condition per row (0 if none does
    within ``BACKTRACKS`` halvings), with f and its gradient at the accepted points."""
    step = np.ones(rows.size)
    accepted = np.zeros(rows.size, dtype=bool)
    fn, gn = np.zeros(rows.size), np.zeros(d.shape)
    for _ in range(BACKTRACKS):
        todo = ~accepted
        if not np.any(todo):
            break
        trial, grad = fun(X[rows[todo]] + step[todo, None] * d[todo], rows[todo])
        ok = np.isfinite(trial) & (trial <= f[rows[todo]] + ARMIJO * step[todo] * slope[todo])
        idx = np.flatnonzero(todo)
        accepted[idx[ok]] = True
        fn[idx[ok]], gn[idx[ok]] = trial[ok], grad[ok]
        step[idx[~ok]] *= 0.5
    return np.where(accepted, step, 0.0), fn, gn


def _update(H, rows, s, y, fresh) -> None:
    """BFGS inverse-Hessian update H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ, ρ = 1/sᵀy, where sᵀy > 0;
    before the first update H is scaled to (sᵀy / yᵀy) I (Nocedal & Wright eq. 6.20)."""
    sy = np.einsum("ki,ki->k", s, y)
    good = sy > 1e-14 * np.linalg.norm(s, axis=1) * np.linalg.norm(y, axis=1)
    if not np.any(good):
        return
    r, s, y, sy = rows[good], s[good], y[good], sy[good]
    p = s.shape[1]
    first = fresh[r]
    if np.any(first):
        H[r[first]] = (sy[first] / np.einsum("ki,ki->k", y[first], y[first]))[:, None, None] * np.eye(p)
        fresh[r[first]] = False
    rho = 1.0 / sy
    V = np.eye(p) - rho[:, None, None] * np.einsum("ki,kj->kij", s, y)
    H[r] = V @ H[r] @ np.swapaxes(V, 1, 2) + rho[:, None, None] * np.einsum("ki,kj->kij", s, s)
