"""Closed-loop stability of the heading loop for given PI gains, at the nominal and every corner.

For a discrete plant x+ = A x + B u, y = C x + D u and the PI x_c+ = x_c + e, e = y,
u = −(Ki T x_c + (Kp + Ki T) e) (``genplant.pi_controller``), the closed-loop matrix is
obtained by ``genplant.lower_lft``-style elimination; the loop is stable iff its spectral radius
is < 1. A frequency-domain μ or H∞ bound says nothing about an unstable loop, so every design
step checks this first.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:   # python-control only in the test oracle below (its import costs seconds)
    import control


@dataclass(frozen=True, kw_only=True)
class StabilityTest:
    plants: tuple[tuple[np.ndarray, np.ndarray, np.ndarray, float], ...]   # (A, B, C, D) SISO
    period: float
    margin: float = 1e-9

    @classmethod
    def of(cls, systems, period: float) -> "StabilityTest":
        mats = tuple((np.asarray(s.A, float), np.asarray(s.B, float)[:, :1], np.asarray(s.C, float)[:1, :],
                      float(np.asarray(s.D)[0, 0])) for s in systems)
        return cls(plants=mats, period=period)

    def spectral_radius(self, kp: float, ki: float) -> float:
        """max over the plants of the closed-loop spectral radius (one stacked eigenvalue call when
        the plants have the same order)."""
        if len({A.shape[0] for A, _, _, _ in self.plants}) == 1:
            return float(np.max(np.abs(np.linalg.eigvals(np.stack([_closed(A, B, C, D, kp, ki, self.period)
                                                                   for A, B, C, D in self.plants])))))
        return max(_radius(A, B, C, D, kp, ki, self.period) for A, B, C, D in self.plants)

    def __call__(self, kp: float, ki: float) -> bool:
        return self.spectral_radius(kp, ki) < 1.0 - self.margin


def _radius(A, B, C, D, kp, ki, T) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(_closed(A, B, C, D, kp, ki, T)))))


def _closed(A, B, C, D, kp, ki, T) -> np.ndarray:
    """The closed-loop state matrix (plant states, then the PI state)."""
    dk, ck = -(kp + ki * T), -ki * T            # u = ck x_c + dk y
    r = 1.0 / (1.0 - D * dk)                    # y = r (C x + D ck x_c)
    top = np.hstack([A + B @ (dk * r * C), B * (ck + dk * r * D * ck)])
    bottom = np.hstack([r * C, [[1.0 + r * D * ck]]])
    return np.vstack([top, bottom])


def closed_loop_matrix_reference(system: control.StateSpace, kp: float, ki: float, T: float) -> float:
    """The same spectral radius through python-control's ``feedback`` (test oracle)."""
    import control

    from robust_pi.tuning.genplant import pi_controller

    cl = control.feedback(system, pi_controller(kp, ki, T), sign=+1)
    return float(np.max(np.abs(np.linalg.eigvals(cl.A))))
