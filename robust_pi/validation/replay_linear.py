"""The linear side of robust_pi.validation.replay: normalised Δ → (k, τ), closed-loop spectral radii of
the exact ZOH model, the real-parameter worst plant of the identified box and a real destabiliser on
its ray (steps 2, 3 and 5 of replay's module docstring).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robust_pi.errors import BadInputError


def physical_values(plant, period: float, delta_k: float, delta_pole: float) -> tuple[float, float]:
    """(k, τ) of normalised (δ_k, δ_a): k = k_c + s_k δ_k; a = a_c + s_a δ_a over [e^{−T/τ_lo}, e^{−T/τ_hi}],
    τ = −T/ln a (the discrete plant's pole normalisation, robust_pi.uncertain.plant.discrete)."""
    a_lo, a_hi = math.exp(-period / plant.tau.lo), math.exp(-period / plant.tau.hi)
    if not -1.0 - 1e-12 <= delta_pole <= 1.0 + 1e-12:
        raise BadInputError(f"delta_pole must lie in [-1, 1], got {delta_pole}", key="delta_pole")
    a = 0.5 * (a_lo + a_hi) + 0.5 * (a_hi - a_lo) * delta_pole
    return plant.k.value(delta_k), -period / math.log(a)


def linear_radius(k: float, tau: float, delay_samples: int, period: float, kp: float, ki: float,
                  heading_filter=None) -> float:
    """Closed-loop spectral radius of the exact ZOH model k Tc((1−c)z + c−a)/((z−1)(z−a)) z^−n with the PI,
    the plant input through F(z) = ``heading_filter`` when given."""
    import control

    from robust_pi.validation.replay_complex import perturbed_loop_poles
    from robust_pi.tuning.stability import StabilityTest
    from robust_pi.uncertain.plant.discrete import discrete_heading_model, zoh_coefficients

    a, c = zoh_coefficients(tau, period)
    system = control.ss(discrete_heading_model(k, a, c, period, delay_samples))
    if heading_filter is not None:
        return float(np.max(np.abs(perturbed_loop_poles(system, heading_filter, kp, ki, period))))
    return StabilityTest.of((system,), period).spectral_radius(kp, ki)


def real_box_worst(plant, period: float, kp: float, ki: float, *, points: int = 21) -> tuple[float, float, float]:
    """(δ_k, δ_a, ρ) maximising the linear spectral radius ρ over a points × points grid of the
    identified box with Δ_c = 0: the worst plant the real parameters alone give (no μ involved)."""
    n = round(0.5 * (plant.delay_lo + plant.delay_hi) / period)
    grid = np.linspace(-1.0, 1.0, points)
    rho, dk, da = max((linear_radius(*physical_values(plant, period, dk, da), n, period, kp, ki), dk, da)
                      for dk in grid for da in grid)
    return float(dk), float(da), rho


@dataclass(frozen=True, kw_only=True)
class RealWitness:
    """A real Δ = t·diag(δ_k, δ_a, δ_a, 0), t ≤ 1, putting a loop pole on the unit circle at e^{jωT}:
    |det(I − M(e^{jωT}) Δ)| = ``det_residual`` (≈ 0) on the uncertain LFT itself."""

    scale: float
    delta_k: float
    delta_pole: float
    frequency: float
    det_residual: float


def real_destabiliser(plant, period: float, kp: float, ki: float, delta_k: float,
                      delta_pole: float) -> RealWitness | None:
    """Bisection of t in [0, 1] on ρ(F_u(lft, t Δ) with the PI) = 1 (None if ρ(1) < 1 or ρ(0) ≥ 1)."""
    from robust_pi.tuning.genplant import lower_lft, pi_controller
    from robust_pi.tuning.loop import adapt_uncertain_plant, close_upper
    from robust_pi.tuning.stability import StabilityTest

    loop = adapt_uncertain_plant(plant, period)
    m, _ = loop.n_delta

    def delta(t):
        return np.diag(np.r_[t * delta_k, t * delta_pole, t * delta_pole, np.zeros(m - 3)])

    def rho(t):
        return StabilityTest.of((close_upper(loop.lft, delta(t)),), period).spectral_radius(kp, ki)

    lo, hi = 0.0, 1.0
    if rho(lo) >= 1.0 or rho(hi) < 1.0:
        return None
    for _ in range(60):
        lo, hi = (lo, 0.5 * (lo + hi)) if rho(0.5 * (lo + hi)) >= 1.0 else (0.5 * (lo + hi), hi)
    cl = lower_lft(close_upper(loop.lft, delta(hi)), pi_controller(kp, ki, period), n_meas=1, n_ctrl=1)
    poles = np.linalg.eigvals(np.asarray(cl.A, float))
    z = poles[np.argmax(np.abs(poles))]
    omega = abs(float(np.angle(z))) / period
    M = lower_lft(loop.lft, pi_controller(kp, ki, period), n_meas=1, n_ctrl=1)
    zu = np.exp(1j * omega * period)
    Mz = np.asarray(M.C) @ np.linalg.solve(zu * np.eye(M.nstates) - np.asarray(M.A), np.asarray(M.B)) + M.D
    residual = abs(np.linalg.det(np.eye(m) - Mz @ delta(hi)))
    return RealWitness(scale=hi, delta_k=delta_k, delta_pole=delta_pole, frequency=omega, det_residual=float(residual))
