"""The K step of D-K iteration: PI gains minimising the peak scaled bound for frozen scalings.

f(θ) = max_k β_k(θ; D_k, G_k), θ = (log Kp, log Ki), with β_k from ``mu.grid.scaled_bound`` evaluated for
the closed loop M(e^{jω_k T}; Kp, Ki) of ``freqdata`` (batched over the grid). Stability is a
hard constraint: f = +∞ outside the gain box and wherever the nominal or a corner closed loop has
a pole on or outside the unit circle (a frequency-domain bound alone says nothing about an
unstable loop).

Default (``KStepMethod.CASADI_BFGS``): the gradient of the active term from CasADi's Jacobian of
the loop and the eigenvector formula (``k_gradient``), minimised by the nonsmooth BFGS with weak
Wolfe line search of robust_pi.optim.nonsmooth_bfgs (Lewis & Overton, Math. Program. 141, 2013; +∞
trial points are rejected by the line search, so every iterate is stabilising and in the box).
Fallback (reported as ``NELDER_MEAD_FALLBACK``): if BFGS does not lower f below its start (or
the start is not stabilising, f = +∞, where BFGS cannot begin),
Nelder–Mead (Lagarias et al., SIAM J. Optim. 9(1), 1998) from the same start, the better of the
two kept. ``KStepMethod.NELDER_MEAD`` runs Nelder–Mead only (the earlier implementation).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Callable

import numpy as np
import scipy.optimize

from robust_pi.optim.nonsmooth_bfgs import BfgsOptions, minimise
from robust_pi.mu.grid import GridScalings, scaled_bound
from robust_pi.tuning.freqdata import FrequencyData, closed_loop_response
from robust_pi.tuning.k_gradient import LoopGradient


class KStepMethod(str, Enum):
    CASADI_BFGS = "casadi-bfgs"
    NELDER_MEAD_FALLBACK = "nelder-mead-fallback"   # BFGS made no progress; Nelder–Mead was run
    NELDER_MEAD = "nelder-mead"


@dataclass(frozen=True, kw_only=True)
class KStep:
    theta: tuple[float, float]   # (Kp, Ki)
    value: float                 # max_k β_k at theta with the frozen scalings
    method: KStepMethod = KStepMethod.CASADI_BFGS


BFGS = BfgsOptions(max_iter=100, rtol=1e-6, window=5, gtol=1e-9, max_bisections=30)


def peak_scaled_bound(fd: FrequencyData, scal: GridScalings, kp: float, ki: float) -> float:
    """max_k β_k(Kp, Ki) for frozen scalings, all grid points at once."""
    return float(np.max(scaled_bound(closed_loop_response(fd, kp, ki), scal.d_left, scal.d_right, scal.g)))


def k_step(fd: FrequencyData, scal: GridScalings, start: tuple[float, float],
           kp_range, ki_range, stable: Callable[[float, float], bool], *,
           method: KStepMethod = KStepMethod.CASADI_BFGS, gradient: LoopGradient | None = None) -> KStep:
    """Minimise ``peak_scaled_bound`` over log gains from ``start``; see the module docstring."""
    lo, hi = np.log([kp_range[0], ki_range[0]]), np.log([kp_range[1], ki_range[1]])

    def feasible(x) -> bool:
        return bool(np.all(x >= lo) and np.all(x <= hi) and stable(*np.exp(x)))

    def f(x):
        return peak_scaled_bound(fd, scal, *np.exp(x)) if feasible(x) else np.inf

    x0 = np.log(start)
    f0 = f(x0)
    if method == KStepMethod.CASADI_BFGS:
        if np.isfinite(f0):
            grad = gradient or LoopGradient(fd)

            def fg(x):
                if not feasible(x):
                    return np.inf, np.full(2, np.nan)
                value, g, _ = grad.peak(scal, x)
                return value, g

            result = minimise(fg, x0, BFGS)
            if result.f < f0 * (1.0 - 1e-9):
                x = result.x
                return KStep(theta=(float(np.exp(x[0])), float(np.exp(x[1]))), value=float(f(x)), method=method)
        method = KStepMethod.NELDER_MEAD_FALLBACK
    if not np.isfinite(f0):          # not stabilising or outside the box: nothing to descend from
        return KStep(theta=(float(start[0]), float(start[1])), value=float(f0), method=method)
    res = scipy.optimize.minimize(f, x0, method="Nelder-Mead",
                                  options={"xatol": 1e-6, "fatol": 1e-9, "maxfev": 600,
                                           "initial_simplex": [x0, x0 + [0.3, 0.0], x0 + [0.0, 0.3]]})
    x = res.x if res.fun <= f0 else x0
    return KStep(theta=(float(np.exp(x[0])), float(np.exp(x[1]))), value=float(f(x)), method=method)
