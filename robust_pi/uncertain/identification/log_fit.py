"""Fit of the heading plant k e^{-sT}/(s (tau s + 1)) to a recorded log with any excitation.

fits.fit_run fits the response to one held unit step. A log's correction u_k is any
piecewise-constant signal (held over each control period, u_{-1} = 0: the run starts at rest), so
by linearity and time invariance the model's sampled yaw is the superposition of shifted step
responses (fits.step_shape, f(s) = s - tau (1 - e^{-s/tau}) for s > 0):

    y_k = y_0 + k sum_{j <= k} (u_j - u_{j-1}) f((k - j) Tc - T).

As in fit_run the fit is on the yaw rate r_k = (y_{k+1} - y_k)/Tc, plus one constant per run (a
gyro bias b integrates to a yaw drift b t, i.e. a constant yaw rate). The linear parameters
(k, the biases) are eliminated by projection (variable projection: Golub & Pereyra 1973), (tau,
T) by scipy's bounded least squares from fits.STARTS inside fits.LOWER/UPPER. The residual of a
run is RMS(fit error)/RMS(r - mean r), fit_run's definition. ``sigma`` is the 1-sigma standard
error of (k, tau, T) from the Gauss-Newton covariance s^2 (J^T J)^{-1} (white-error
assumption; Seber & Wild, *Nonlinear Regression*, 1989, sec. 2.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import fftconvolve

from robust_pi.errors import NumericalFailure
from robust_pi.uncertain.identification.fits import LOWER, STARTS, UPPER, RunFit, step_shape


@dataclass(frozen=True, kw_only=True)
class LogFit:
    """(k, tau, T) fitted to one or several runs, each run's residual and the standard errors."""

    fit: RunFit
    sigma: tuple[float, float, float]
    run_residuals: tuple[float, ...]


def _rate(y: np.ndarray, Tc: float) -> np.ndarray:
    return np.diff(y) / Tc


def model_rate(u: np.ndarray, Tc: float, tau: float, delay: float) -> np.ndarray:
    """Yaw rate r_k of the unit-gain model (module docstring) for the correction sequence ``u``."""
    n = u.size
    du = np.diff(np.concatenate([[0.0], u]))
    step = np.diff(step_shape(np.arange(n) * Tc, tau, delay)) / Tc   # rate of a unit step, n - 1 samples
    return fftconvolve(du, step)[: n - 1]


def _centre(x: np.ndarray) -> np.ndarray:
    return x - x.mean()


def _shapes(runs, Tc, x):
    return [_centre(model_rate(u, Tc, x[0], x[1])) for u, _ in runs]


def _gain(shapes, rates) -> float:
    den = sum(float(g @ g) for g in shapes)
    return sum(float(g @ r) for g, r in zip(shapes, rates)) / den if den > 0 else 0.0


def fit_log_runs(runs: list[tuple[np.ndarray, np.ndarray]], Tc: float) -> LogFit:
    """One (k, tau, T) for every (u, yaw) run together (module docstring)."""
    rates = [_centre(_rate(y, Tc)) for _, y in runs]

    def residual(x):
        g = _shapes(runs, Tc, x)
        k = _gain(g, rates)
        return np.concatenate([k * gi - r for gi, r in zip(g, rates)])

    solutions = [least_squares(residual, x0, bounds=(LOWER, UPPER)) for x0 in STARTS]
    best = min(solutions, key=lambda s: s.cost)
    if not best.success:
        raise NumericalFailure("log identification", best.message, "check the log's excitation (docs/identify.md)")
    shapes = _shapes(runs, Tc, best.x)
    k = _gain(shapes, rates)
    if not k > 0:
        raise NumericalFailure("log identification", f"fitted gain k = {k:.3g} is not positive",
                               "check the sign convention of the correction and the yaw (docs/identify.md)")
    errors = [k * g - r for g, r in zip(shapes, rates)]
    per_run = tuple(float(np.sqrt(np.mean(e**2) / np.mean(r**2))) for e, r in zip(errors, rates))
    total = float(np.sqrt(sum(float(e @ e) for e in errors) / sum(float(r @ r) for r in rates)))
    fit = RunFit(k=float(k), tau=float(best.x[0]), delay=float(best.x[1]), residual=total)
    return LogFit(fit=fit, sigma=_standard_errors(runs, Tc, fit, np.concatenate(errors)), run_residuals=per_run)


def _standard_errors(runs, Tc, fit: RunFit, error: np.ndarray) -> tuple[float, float, float]:
    """sqrt(diag(s^2 (J^T J)^{-1})) of (k, tau, T), J by central differences (module docstring)."""
    def model(p):
        return np.concatenate([p[0] * g for g in _shapes(runs, Tc, p[1:])])

    p = np.array([fit.k, fit.tau, fit.delay])
    h = np.array([1e-6 * max(abs(fit.k), 1.0), 1e-6, 1e-6])
    J = np.empty((error.size, 3))
    for i in range(3):
        dp = np.zeros(3)
        dp[i] = h[i]
        J[:, i] = (model(p + dp) - model(p - dp)) / (2 * h[i])
    dof = max(error.size - 3 - len(runs), 1)
    s2 = float(error @ error) / dof
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        return (float("inf"),) * 3
    return tuple(float(np.sqrt(max(c, 0.0))) for c in np.diag(cov))
