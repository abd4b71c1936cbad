"""Evaluation of every model and goal at a coordinate point p, and the three phase objectives.

  stabilise:  f = max_i α_i(p)                                   (α of peaks.py)
  hard:       f = max_{hard g} ‖g‖∞   if max_i α_i ≤ -ε, else +inf
  soft:       f = max_{soft g} ‖g‖∞   if max_i α_i ≤ -ε and every hard goal ≤ 1 - slack, else +inf
(the slack, 1e-6 by default, exceeds the verification bracket so that a verified hard goal is ≤ 1)
The gradient returned is that of the active (maximal) term — a subgradient of the max
(Clarke), which is what nonsmooth BFGS needs (Lewis & Overton 2013).

Guard against a wrong peak: slycot ab13dd is fast but was seen to return a peak ~1 % low when
the peak is close to σ̄(D) (ill-conditioned Hamiltonian; COMPleib AC4), and an optimiser
drifts into exactly such points. Each goal remembers its last ``memory`` peak frequencies;
if σ̄ at any of them exceeds slycot's value, this point is recomputed with our own
Bruinsma–Steinbuch iteration (hamiltonian.py), which starts from a pole-based grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import slycot

from robust_pi.errors import NumericalFailure
from robust_pi.synthesis.blocks import AbstractBlock
from robust_pi.synthesis.closedloop import ClosedLoopFunction
from robust_pi.synthesis.coordinates import BoundsMap
from robust_pi.synthesis.goals import Goal
from robust_pi.synthesis.hamiltonian import hinf_norm_bs, sigma_max_grid
from robust_pi.synthesis.peaks import abscissa, hinf_gradient, hinf_peak
from robust_pi.synthesis.plant import PartitionedPlant


@dataclass(frozen=True)
class PointValues:
    """α (worst model) and the worst soft and hard goal values with their gradients."""

    alpha: float
    alpha_grad: np.ndarray
    soft: float
    soft_grad: np.ndarray
    hard: float
    hard_grad: np.ndarray


class Evaluator:
    """Built once (CasADi functions per model), evaluated at many p; counts evaluations."""

    def __init__(self, plants: list[PartitionedPlant], block: AbstractBlock, coords: BoundsMap,
                 goals: tuple[Goal, ...], stability_margin: float, norm_tol: float = 1e-9, hard_slack: float = 1e-6):
        self.plants, self.goals, self.margin, self.norm_tol = plants, goals, stability_margin, norm_tol
        self.hard_level = 1.0 - hard_slack
        self.dt = plants[0].dt
        self._cl = [ClosedLoopFunction(plant, block, coords) for plant in plants]
        self.count = 0
        self.norm_failures = 0
        self.norm_evaluations = 0
        self.fallbacks = 0
        self.memory = 4
        self._peaks: dict[int, list[float]] = {}

    def values(self, p: np.ndarray, alpha_gradient: bool = False) -> PointValues:
        """All models' α (its gradient only if asked) and, when every model is stable with
        margin, every goal's norm and gradient."""
        self.count += 1
        cls = [function(p) for function in self._cl]
        alphas = [abscissa(cl, self.dt) if alpha_gradient else (_abscissa_value(cl.A, self.dt), np.zeros_like(p)) for cl in cls]
        k = int(np.argmax([a for a, _ in alphas]))
        alpha, alpha_grad = alphas[k]
        soft = hard = (-np.inf, np.zeros_like(p))
        if alpha > -self.margin:
            inf = (np.inf, np.zeros_like(p))
            return PointValues(alpha, alpha_grad, *inf, *inf)
        for index, goal in enumerate(self.goals):
            value = self._goal(cls[goal.model], goal, index)
            if goal.hard:
                hard = max(hard, value, key=lambda item: item[0])
            else:
                soft = max(soft, value, key=lambda item: item[0])
        return PointValues(alpha, alpha_grad, *soft, *hard)

    def _goal(self, cl, goal: Goal, index: int) -> tuple[float, np.ndarray]:
        L = np.eye(cl.C.shape[0]) if goal.left is None else np.asarray(goal.left, float)
        R = np.eye(cl.B.shape[1]) if goal.right is None else np.asarray(goal.right, float)
        system = (cl.A, cl.B @ R, L @ cl.C, L @ cl.D @ R)
        try:
            gamma, omega = hinf_peak(*system, self.dt, self.norm_tol)
            if self._peak_missed(system, gamma, index):
                self.fallbacks += 1
                omega = hinf_norm_bs(*system, self.dt, self.norm_tol).frequency
        except (slycot.exceptions.SlycotError, ValueError, np.linalg.LinAlgError, NumericalFailure):
            self.norm_failures += 1
            return np.inf, np.zeros(cl.jA.shape[1])
        self.norm_evaluations += 1
        remembered = self._peaks.setdefault(index, [])
        if np.isfinite(omega) and omega not in remembered:
            remembered[:] = (remembered + [omega])[-self.memory:]
        return hinf_gradient(cl, L, R, omega, self.dt)

    def _peak_missed(self, system, gamma: float, index: int) -> bool:
        """σ̄ at a remembered frequency above slycot's γ (beyond its tolerance)?"""
        omegas = np.array(self._peaks.get(index, []))
        if omegas.size == 0:
            return False
        A, B, C, D = system
        if self.dt is None:
            values = sigma_max_grid(A, B, C, D, omegas)
        else:
            values = _sigma_discrete(A, B, C, D, omegas * self.dt)
        return bool(values.max() > gamma * (1 + 1e-7))

    def stabilise(self, p):
        values = self.values(p, alpha_gradient=True)
        return values.alpha, values.alpha_grad

    def hard(self, p):
        values = self.values(p)
        return values.hard, values.hard_grad

    def soft(self, p):
        values = self.values(p)
        if values.hard > self.hard_level:
            return np.inf, values.soft_grad
        return values.soft, values.soft_grad


def _sigma_discrete(A, B, C, D, angles: np.ndarray) -> np.ndarray:
    """σ̄(G(e^{jθ})) at the given angles (rad/sample)."""
    z = np.exp(1j * angles)
    shifted = z[:, None, None] * np.eye(A.shape[0])[None] - A[None]
    G = C[None] @ np.linalg.solve(shifted, np.broadcast_to(B, (len(z), *B.shape))) + D[None]
    return np.linalg.norm(G, 2, axis=(1, 2))


def _abscissa_value(A: np.ndarray, dt: float | None) -> float:
    eigs = np.linalg.eigvals(A)
    return float(eigs.real.max()) if dt is None else float(np.abs(eigs).max() - 1.0)
