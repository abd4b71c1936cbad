"""Exact sampled-data frequency response of the heading plant with fractional delay and extra lag.

The MCU holds u_k over [k Tc, (k+1) Tc) (ZOH) and samples yaw at k Tc. For the continuous plant
G(s) e^{-sT}, T = m Tc + f with 0 <= f < Tc, and a realisation (A, B, C) of G, integrating over
one period (Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, sec. 4.3.4):

    x_{k+1} = Phi x_k + Gamma_a u_{k-m} + Gamma_b u_{k-m-1},
    Phi = e^{A Tc}, Gamma_a = int_0^{Tc-f} e^{A r} dr B, Gamma_b = e^{A (Tc-f)} int_0^f e^{A r} dr B,

so G_d(z) = C (zI - Phi)^{-1} (Gamma_a + Gamma_b z^-1) z^-m exactly (no approximation). Used to
check that the discrete weight covers the true sampled-data error (cover.py, design.py).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def lagged_heading_realisation(tau: float, tau_x: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of 1/(s (tau s + 1)(tau_x s + 1)) (tau_x = 0: no extra lag)."""
    if tau_x == 0.0:
        return np.array([[-1.0 / tau, 0.0], [1.0, 0.0]]), np.array([[1.0 / tau], [0.0]]), np.array([[0.0, 1.0]])
    A = np.array([[-1.0 / tau_x, 0.0, 0.0], [1.0 / tau, -1.0 / tau, 0.0], [0.0, 1.0, 0.0]])
    return A, np.array([[1.0 / tau_x], [0.0], [0.0]]), np.array([[0.0, 0.0, 1.0]])


def _augmented(A: np.ndarray, B: np.ndarray, t: float) -> np.ndarray:
    """[[A, B], [0, 0]] t, whose exponential holds e^{A t} and int_0^t e^{A r} dr B."""
    n = A.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n:] = A, B
    return aug * t


def first_order_terms(tau: float, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(e^{A t}, int_0^t e^{A r} dr B) of ``lagged_heading_realisation(tau, 0)`` in closed form.

    With e = e^{-t/tau}: x1 (the lag's output) relaxes as x1 e + u (1 - e) and x2 = int x1, so
    e^{A t} = [[e, 0], [tau (1 - e), 1]] and int_0^t e^{A r} dr B = [1 - e, t - tau (1 - e)].
    (-expm1 keeps 1 - e accurate for t << tau.)
    """
    one_minus = -np.expm1(-t / tau)
    return (np.array([[1.0 - one_minus, 0.0], [tau * one_minus, 1.0]]),
            np.array([one_minus, t - tau * one_minus]))


def _first_order_response(tau: float, delay: float, Tc: float, z: np.ndarray) -> np.ndarray:
    """G_d(z) of the module docstring for 1/(s (tau s + 1)), from ``first_order_terms`` (2 x 2 solve by hand)."""
    m = int(np.floor(delay / Tc + 1e-12))
    f = max(delay - m * Tc, 0.0)
    Phi, _ = first_order_terms(tau, Tc)
    E_a, Gamma_a = first_order_terms(tau, Tc - f)
    _, int_f = first_order_terms(tau, f)
    r = Gamma_a[:, None] + (E_a @ int_f)[:, None] / z[None, :]      # (2, nf)
    a, c = Phi[0, 0], Phi[1, 0]
    x1 = r[0] / (z - a)                                             # (z I - Phi) x = r, Phi lower triangular
    x2 = (r[1] + c * x1) / (z - 1.0)
    return x2 * z ** (-m)


def sampled_responses(cases, Tc: float, omega: np.ndarray) -> np.ndarray:
    """G_d(e^{j w Tc}) (len(cases), len(omega)) for cases (tau, tau_x, delay); batched expm for tau_x > 0."""
    z = np.exp(1j * np.asarray(omega, dtype=float) * Tc)
    out = np.empty((len(cases), z.size), dtype=complex)
    groups: dict[int, list[int]] = {}
    for i, (tau, tau_x, delay) in enumerate(cases):
        if tau_x == 0.0:
            out[i] = _first_order_response(tau, delay, Tc, z)
        else:
            groups.setdefault(3, []).append(i)
    for n, members in groups.items():
        stack, parts = [], []
        for i in members:
            tau, tau_x, delay = cases[i]
            A, B, C = lagged_heading_realisation(tau, tau_x)
            m = int(np.floor(delay / Tc + 1e-12))
            f = max(delay - m * Tc, 0.0)
            stack += [_augmented(A, B, Tc), _augmented(A, B, Tc - f), _augmented(A, B, f)]
            parts.append((C, m))
        E = expm(np.array(stack))
        for j, (i, (C, m)) in enumerate(zip(members, parts)):
            Phi, (E_a, Gamma_a), int_f = E[3 * j][:n, :n], (E[3 * j + 1][:n, :n], E[3 * j + 1][:n, n]), E[3 * j + 2][:n, n]
            Gamma_b = E_a @ int_f
            lhs = z[:, None, None] * np.eye(n) - Phi
            rhs = Gamma_a + Gamma_b / z[:, None]
            x = np.linalg.solve(lhs, rhs[:, :, None])[:, :, 0]
            out[i] = (x @ C[0]) * z ** (-m)
    return out


def sampled_response(tau: float, tau_x: float, delay: float, Tc: float, omega: np.ndarray) -> np.ndarray:
    """G_d(e^{j w Tc}) of ZOH[e^{-s delay}/(s (tau s + 1)(tau_x s + 1))] at the frequencies omega."""
    return sampled_responses([(tau, tau_x, delay)], Tc, omega)[0]
