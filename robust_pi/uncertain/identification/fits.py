"""Fits of the heading plant k e^{-sT}/(s (tau s + 1)) to one run's measured response.

``fit_run``: time domain, the sampled unit-step response y(t) = k f(t - T),
f(s) = s - tau (1 - e^{-s/tau}) for s > 0 (0 otherwise), fitted on the yaw-rate (first
difference / Tc) over a window, k eliminated by projection (variable projection: Golub & Pereyra
1973), (tau, T) by scipy's bounded least squares from ``STARTS``. ``fit_frequency``: the relative
complex error over the measured frequency response (identify.py explains why the ranges use it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from robust_pi.errors import NumericalFailure
from robust_pi.uncertain.proofs.sampled import sampled_response

#: a run whose step fit leaves more than 10 % RMS of its yaw-rate response unexplained is not
#: described by the first-order class (seen at the mu N traction limit and at the fastest corners)
RESIDUAL_LIMIT = 0.1
#: a run whose frequency fit misses its measured response by more than 25 % RMS (relative, complex)
#: is not described either: on the shipped scenarios the random draws reach 0.17 at most, while a
#: light robot with its front-left wheel on the low-mu patch at the fast corner, sliding at the
#: wheel's mu N limit, misses by 0.41 (the yaw-rate response then depends on the excitation)
FREQUENCY_RESIDUAL_LIMIT = 0.25

#: (tau, T) starts of the bounded least squares, s: a fast (10 ms), a medium (30 ms, no delay) and
#: a slow (60 ms, 10 ms delay) wheel loop, spanning the yaw-rate step t63 of 12-43 ms measured on a
#: prototype of this plant over mass 3-6 kg and mu 0.15-0.6
STARTS = ((0.01, 0.005), (0.03, 0.0), (0.06, 0.01))
#: search box of (tau, T), s: tau up to 0.5 s (over 10x the slowest of those t63), T up to 50 ms
#: (10 samples at 5 ms, over 3x the 15 ms upper end of a gyro-to-MCU delay of 1 sample + DLPF + FIFO)
LOWER, UPPER = (1e-4, 0.0), (0.5, 0.05)


class NoYawResponse(NumericalFailure):
    """The step response has no finite, non-zero yaw rate: the robot did not turn (traction.py)."""


@dataclass(frozen=True, kw_only=True)
class RunFit:
    k: float
    tau: float
    delay: float
    residual: float


def step_shape(t: np.ndarray, tau: float, delay: float) -> np.ndarray:
    """f(t - T) of the module docstring (unit gain)."""
    s = np.maximum(t - delay, 0.0)
    return s + tau * np.expm1(-s / tau)


def fit_run(y: np.ndarray, Tc: float, window: float) -> RunFit:
    """Least-squares (k, tau, T) of one unit-step response (module docstring)."""
    m = int(round(window / Tc))
    t = np.arange(m + 1) * Tc
    rate = np.diff(y[: m + 1]) / Tc
    if not np.all(np.isfinite(rate)):
        raise NumericalFailure("heading identification", "the step response's yaw rate is not finite "
                               "(the simulation diverged)", "check the scenario's wheel-loop settings")
    if not np.any(rate != 0.0):
        raise NoYawResponse("heading identification", "the step response has no non-zero yaw rate "
                            "(the robot did not turn)", "check the scenario's traction and speed-loop settings")

    def shape(x):
        return np.diff(step_shape(t, *x)) / Tc

    def residual(x):
        g = shape(x)
        return (g @ rate) / (g @ g) * g - rate

    solutions = [least_squares(residual, x0, bounds=(LOWER, UPPER)) for x0 in STARTS]
    best = min(solutions, key=lambda s: s.cost)
    if not best.success:
        raise NumericalFailure("heading identification", best.message, "check the step experiment")
    g = shape(best.x)
    return RunFit(k=float((g @ rate) / (g @ g)), tau=float(best.x[0]), delay=float(best.x[1]),
                  residual=float(np.sqrt(np.mean(best.fun**2) / np.mean(rate**2))))


def fit_frequency(G: np.ndarray, omega: np.ndarray, Tc: float, start: RunFit) -> RunFit:
    """(k, tau, T) minimising the relative complex error of the module docstring; k by projection.

    With g = G_model/|G| and h = G/|G| (complex vectors), the best real k is Re(g^H h)/(g^H g).
    ``residual`` = RMS over f of |k G_model - G|/|G|.
    """
    if not np.all(np.isfinite(G)) or not np.all(np.abs(G) > 0.0):
        # no measurable response at some frequency (the run did not move, e.g. traction lost): the
        # relative misfit is unbounded there, so the run is an outlier (residual = inf) and is left out
        return RunFit(k=start.k, tau=start.tau, delay=start.delay, residual=float("inf"))
    scale = 1.0 / np.abs(G)
    h = G * scale

    def model(x):
        return sampled_response(x[0], 0.0, x[1], Tc, omega) * scale

    def gain(g):
        return float(np.real(np.vdot(g, h)) / np.real(np.vdot(g, g)))

    def residual(x):
        g = model(x)
        e = gain(g) * g - h
        return np.concatenate([e.real, e.imag])

    inside = (min(max(start.tau, 2 * LOWER[0]), 0.98 * UPPER[0]), min(max(start.delay, LOWER[1]), 0.98 * UPPER[1]))
    starts = [inside] + list(STARTS)
    solutions = [least_squares(residual, x0, bounds=(LOWER, UPPER)) for x0 in starts]
    best = min(solutions, key=lambda s: s.cost)
    if not best.success:
        raise NumericalFailure("heading identification (frequency fit)", best.message, "check the sine experiments")
    g = model(best.x)
    k = gain(g)
    return RunFit(k=k, tau=float(best.x[0]), delay=float(best.x[1]),
                  residual=float(np.sqrt(np.mean(np.abs(k * g - h) ** 2))))
