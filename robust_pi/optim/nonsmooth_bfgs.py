"""BFGS with a weak Wolfe line search for nonsmooth functions (Lewis & Overton, "Nonsmooth
optimization via quasi-Newton methods", Math. Programming 141, 2013; the engine of HIFOO).

f may be +inf (outside the feasible set, e.g. an unstable closed loop): such a trial point
fails the Armijo test and the step is halved, so every accepted iterate is feasible.
Stopping: the line search cannot make progress (typical at a nonsmooth minimiser); the
minimum-norm element of the convex hull of recent nearby gradients is below ``gtol``
(a gradient-sampling stationarity test, Burke, Lewis & Overton 2005); the relative decrease
over ``window`` iterations is below ``rtol``; ``stop_below`` reached; or ``max_iter``.

Used by the tuner's K step and by ``hinfstruct``; the D-G driver is batched_bfgs.py beside it (why two
line searches: docs/architecture.md §optimisers).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import nnls


class BfgsStatus(enum.Enum):
    TARGET_REACHED = "target_reached"
    STATIONARY = "stationary"
    LINE_SEARCH_STALLED = "line_search_stalled"
    SLOW_PROGRESS = "slow_progress"
    MAX_ITER = "max_iter"


@dataclass(frozen=True, kw_only=True)
class BfgsOptions:
    max_iter: int = 400
    rtol: float = 1e-6
    window: int = 10
    gtol: float = 1e-8
    wolfe1: float = 1e-4
    wolfe2: float = 0.5
    max_bisections: int = 40
    stop_below: float = -np.inf


@dataclass(frozen=True, kw_only=True)
class BfgsResult:
    x: np.ndarray
    f: float
    g: np.ndarray
    iterations: int
    evaluations: int
    status: BfgsStatus


def minimise(fun: Callable[[np.ndarray], tuple[float, np.ndarray]], x0: np.ndarray, options: BfgsOptions) -> BfgsResult:
    """Minimise ``fun`` (returning value and gradient) from a feasible ``x0`` (f(x0) finite)."""
    x = np.asarray(x0, float).copy()
    f, g = fun(x)
    H = np.eye(x.size)
    history, recent, evals = [f], [(x, g)], 1
    for it in range(1, options.max_iter + 1):
        if f <= options.stop_below:
            return BfgsResult(x=x, f=f, g=g, iterations=it - 1, evaluations=evals, status=BfgsStatus.TARGET_REACHED)
        if not np.all(np.isfinite(g)) or not np.isfinite(f):
            return BfgsResult(x=x, f=f, g=g, iterations=it - 1, evaluations=evals, status=BfgsStatus.LINE_SEARCH_STALLED)
        with np.errstate(over="ignore", invalid="ignore"):
            d = -H @ g
            descent = float(g @ d)
        if not (np.all(np.isfinite(d)) and np.isfinite(descent)) or descent >= 0:
            H, d = np.eye(x.size), -g / max(1.0, float(np.linalg.norm(g)))
        step = _weak_wolfe(fun, x, f, g, d, options)
        evals += step[3]
        if step[0] is None:
            return BfgsResult(x=x, f=f, g=g, iterations=it, evaluations=evals, status=BfgsStatus.LINE_SEARCH_STALLED)
        x_new, f_new, g_new = step[0], step[1], step[2]
        H = _update(H, x_new - x, g_new - g, first=(it == 1))
        x, f, g = x_new, f_new, g_new
        history.append(f)
        recent = [(xr, gr) for xr, gr in recent[-(x.size + 1):] if np.linalg.norm(xr - x) <= 1e-4 * (1 + np.linalg.norm(x))] + [(x, g)]
        if _min_norm(np.array([gr for _, gr in recent])) <= options.gtol * max(1.0, abs(f)):
            return BfgsResult(x=x, f=f, g=g, iterations=it, evaluations=evals, status=BfgsStatus.STATIONARY)
        if len(history) > options.window and history[-options.window - 1] - f <= options.rtol * abs(f):
            return BfgsResult(x=x, f=f, g=g, iterations=it, evaluations=evals, status=BfgsStatus.SLOW_PROGRESS)
    return BfgsResult(x=x, f=f, g=g, iterations=options.max_iter, evaluations=evals, status=BfgsStatus.MAX_ITER)


def _weak_wolfe(fun, x, f, g, d, options: BfgsOptions):
    """Bracketing weak Wolfe search (Lewis & Overton 2013, sec. 4.2); returns (x, f, g, evals)
    or (None, None, None, evals) if no acceptable step is found."""
    lo, hi, t, slope = 0.0, np.inf, 1.0, float(g @ d)
    for k in range(1, options.max_bisections + 1):
        x_t = x + t * d
        f_t, g_t = fun(x_t)
        if not np.isfinite(f_t) or not np.all(np.isfinite(g_t)) or f_t > f + options.wolfe1 * t * slope:
            hi = t
        elif g_t @ d < options.wolfe2 * slope:
            lo = t
        else:
            return x_t, f_t, g_t, k
        t = (lo + hi) / 2 if np.isfinite(hi) else 2 * lo
        if np.isfinite(hi) and hi - lo < 1e-14 * max(1.0, hi):
            break
    if lo > 0:
        x_t = x + lo * d
        f_t, g_t = fun(x_t)
        if f_t < f:
            return x_t, f_t, g_t, options.max_bisections + 1
    return None, None, None, options.max_bisections


def _update(H: np.ndarray, s: np.ndarray, y: np.ndarray, first: bool) -> np.ndarray:
    """Inverse-Hessian BFGS update, skipped when the curvature s·y is not positive."""
    sy = float(s @ y)
    if not np.isfinite(sy) or sy <= 1e-16 * np.linalg.norm(s) * np.linalg.norm(y):
        return H
    if first:
        H = (sy / float(y @ y)) * np.eye(s.size)
    rho = 1.0 / sy
    V = np.eye(s.size) - rho * np.outer(s, y)
    return V @ H @ V.T + rho * np.outer(s, s)


def _min_norm(G: np.ndarray) -> float:
    """min ‖Σ λ_i g_i‖ over the simplex, via NNLS on [G^T; ρ 1^T] λ ≈ [0; ρ]."""
    if len(G) == 1:
        return float(np.linalg.norm(G[0]))
    rho = 1e3 * max(1.0, float(np.abs(G).max()))
    lam, _ = nnls(np.vstack([G.T, rho * np.ones(len(G))]), np.concatenate([np.zeros(G.shape[1]), [rho]]))
    lam = lam / lam.sum() if lam.sum() > 0 else np.full(len(G), 1.0 / len(G))
    return float(np.linalg.norm(G.T @ lam))
