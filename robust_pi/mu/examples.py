"""A small heading-like closed loop as an LFT, for tests, benchmarks and demos (not the study's
identified plant; the project's uncertain plant lives elsewhere).

Yaw rate omega follows the command through a first-order lag, yaw psi integrates it:
omega' = -c omega + g u_p, psi' = omega, with c = c0 (1 + b delta_c), g = g0 (1 + a delta_g)
(g = k/tau, c = 1/tau, both real uncertain). The actuator sees u_p = u + w3 with the
unmodelled-dynamics channel z3 = W(s) u, W(s) = w_inf + (w_0 - w_inf) p/(s + p) (complex block).
Heading PI on e = psi (set heading 0), u = -(Kp e + Ki integral e) (conventions of docs/firmware.md §conventions).
Delta channels: w1 = delta_g z1 (z1 = u_p), w2 = delta_c z2 (z2 = omega), w3 = Delta z3.
Blocks [[-1, 0], [-1, 0], [1, 0]]. In discrete time (``dt``) the loop is the zero-order-hold
discretisation of the same continuous closed loop.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.system import StateSpace

BLOCKS = [[-1, 0], [-1, 0], [1, 0]]


def heading_loop(*, kp: float = 3.0, ki: float = 1.0, c0: float = 10.0, g0: float = 10.0, a: float = 0.3,
                 b: float = 0.3, w_0: float = 0.1, w_inf: float = 1.0, p: float = 50.0,
                 dt: float | None = None) -> tuple[StateSpace, BlockStructure]:
    """M(s) from (w1, w2, w3) to (z1, z2, z3); states (psi, omega, xi = integral psi, eta)."""
    # u = -kp psi - ki xi
    k = np.array([[-kp, 0.0, -ki, 0.0]])
    a_cl = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, -c0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, -p]])
    a_cl = a_cl + np.outer([0.0, g0, 0.0, 1.0], k[0])
    b_cl = np.array([[0.0, 0.0, 0.0], [g0 * a, -c0 * b, g0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    # z1 = u (+ w3 via D), z2 = omega, z3 = W(s) u = w_inf u + (w_0 - w_inf) p eta, eta' = -p eta + u
    c_cl = np.vstack([k, [[0.0, 1.0, 0.0, 0.0]], w_inf * k + np.array([[0.0, 0.0, 0.0, (w_0 - w_inf) * p]])])
    d_cl = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    structure = BlockStructure.from_blk(BLOCKS)
    if dt is None:
        return StateSpace(a=a_cl, b=b_cl, c=c_cl, d=d_cl), structure
    n = a_cl.shape[0]
    big = scipy.linalg.expm(np.block([[a_cl, b_cl], [np.zeros((3, n + 3))]]) * dt)
    return StateSpace(a=big[:n, :n], b=big[:n, n:], c=c_cl, d=d_cl, dt=dt), structure
