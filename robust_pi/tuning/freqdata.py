"""Frequency data of a generalised plant closed by the scalar heading PI.

With the controller K(z) = −(Kp + Ki·c(z)), c(z) = T z/(z − 1) (the incremental PI, docs/math.md §incremental-pi),
and G partitioned as [[G11, G12], [G21, G22]] (last input u, last output e), the closed loop is

    M(z) = G11 + G12 G21 · q,   q = K / (1 − G22 K)      (lower LFT of a SISO loop)

so at each frequency M is affine in the scalar q, and q is a rational function of (Kp, Ki).
``FrequencyData`` stores G11, P = G12 G21, G22 and c on a grid; ``closed_loop_response``
evaluates M for given gains (numpy, batched over the grid).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:   # python-control only for the annotation (its import costs seconds)
    import control


@dataclass(frozen=True, kw_only=True)
class FrequencyData:
    omega: np.ndarray          # (N,) rad/s
    g11: np.ndarray            # (N, nz, nw) complex
    p: np.ndarray              # (N, nz, nw) complex, G12 G21
    g22: np.ndarray            # (N,) complex
    c: np.ndarray              # (N,) complex, T z/(z − 1)
    period: float


def frequency_data(system: control.StateSpace, omega: np.ndarray, period: float) -> FrequencyData:
    """Evaluate G (inputs [..., u], outputs [..., e]) at z = e^{jωT} on the grid ``omega``."""
    omega = np.asarray(omega, dtype=float)
    z = np.exp(1j * omega * period)
    A, B, C, D = (np.asarray(x, dtype=float) for x in (system.A, system.B, system.C, system.D))
    n = A.shape[0]
    G = np.stack([C @ np.linalg.solve(zk * np.eye(n) - A, B) + D for zk in z]) if n else np.broadcast_to(D, (z.size,) + D.shape).astype(complex)
    g11, g12, g21, g22 = G[:, :-1, :-1], G[:, :-1, -1:], G[:, -1:, :-1], G[:, -1, -1]
    return FrequencyData(omega=omega, g11=g11, p=g12 @ g21, g22=g22, c=period * z / (z - 1.0), period=period)


def controller_response(fd: FrequencyData, kp: float, ki: float) -> np.ndarray:
    """K(e^{jωT}) = −(Kp + Ki c) on the grid."""
    return -(kp + ki * fd.c)


def closed_loop_response(fd: FrequencyData, kp: float, ki: float) -> np.ndarray:
    """M(e^{jωT}) on the grid, shape (N, nz, nw)."""
    k = controller_response(fd, kp, ki)
    q = k / (1.0 - fd.g22 * k)
    return fd.g11 + fd.p * q[:, None, None]


def design_grid(lo: float, hi: float, points: int, period: float) -> np.ndarray:
    """``points`` log-spaced frequencies in [lo, min(hi, 0.999 π/T)] rad/s."""
    top = min(hi, 0.999 * np.pi / period)
    return np.logspace(np.log10(lo), np.log10(top), points)
