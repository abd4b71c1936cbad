"""Logs of the linear heading model k e^{-sT}/(s (tau s + 1)), simulated independently of the fit.

The fit (robust_pi.uncertain.identification.log_fit) superposes closed-form step responses; here the model is
integrated on a grid ``FINE`` times finer than the control period with the exact matrix
exponential of the state (yaw rate, yaw), the correction held over each control period and
delayed by T rounded to the fine grid (so T is exact to Tc/FINE).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

FINE = 50


def simulate_yaw(u: np.ndarray, Tc: float, k: float, tau: float, delay: float) -> np.ndarray:
    """Yaw y_k (rad) at t_k = k Tc, before u_k acts, from rest; ``u`` held over each period."""
    h = Tc / FINE
    A = np.array([[-1.0 / tau, 0.0], [1.0, 0.0]])
    B = np.array([k / tau, 0.0])
    M = expm(np.block([[A, B[:, None]], [np.zeros((1, 3))]]) * h)
    Ad, Bd = M[:2, :2], M[:2, 2]
    fine = np.repeat(u, FINE)
    shift = int(round(delay / h))
    fine = np.concatenate([np.zeros(shift), fine])[: fine.size]
    x = np.zeros(2)
    y = np.empty(u.size)
    for i, v in enumerate(fine):
        if i % FINE == 0:
            y[i // FINE] = x[1]
        x = Ad @ x + Bd * v
    return y


def prbs(rng: np.random.Generator, n: int, Tc: float, amplitude: float, hold: float = 0.1,
         rest: float = 0.5) -> np.ndarray:
    """u = 0 for ``rest`` s, then +-amplitude levels held ``hold`` s each, then 0 for ``rest`` s."""
    u = np.zeros(n)
    r, m = int(round(rest / Tc)), int(round(hold / Tc))
    levels = rng.choice([-amplitude, amplitude], size=(n - 2 * r) // m + 1)
    u[r:n - r] = np.repeat(levels, m)[: n - 2 * r]
    return u


def write_minimal(path, runs, Tc: float) -> None:
    """Minimal-layout CSV (t_s, correction_rad_s, yaw_deg, run) of [(u, yaw_rad), ...]."""
    lines = ["t_s,correction_rad_s,yaw_deg,run"]
    for j, (u, yaw) in enumerate(runs):
        lines += [f"{i * Tc:.6f},{a:.9g},{np.degrees(b):.9g},{j}" for i, (a, b) in enumerate(zip(u, yaw))]
    path.write_text("\n".join(lines) + "\n")
