"""The K step's objective with its gradient: CasADi for the loop, numpy for the eigenvalues.

On the grid, M_k(θ) = G11,k + P_k q_k(θ) (``freqdata``), q = K/(1 − G22 K), K = −(Kp + Ki c),
θ = (log Kp, log Ki). A CasADi function (built once per ``FrequencyData``) gives Re q, Im q at
every grid point and their Jacobian in θ by algorithmic differentiation. For frozen scalings
(D_L, D_R, G) the scaled bound is β_k² = λ_max(H_k, D_R,k), H = M* D_L M + j(G M − M* G*)
(``mu.grid.scaled_bound``); with v the top eigenvector normalised by v* D_R v = 1, a simple
eigenvalue has the derivative (docs/math.md §hinfstruct: dλ = v*(dH)v)

    dλ = 2 Re((D_L M v)* dM v) − 2 Im(v* G dM v),   dM = P dq,   dβ = dλ / (2β).

f(θ) = max_k β_k(θ) is nonsmooth (max over k, coalescing eigenvalues); the gradient returned is
that of the active term, a subgradient for the nonsmooth BFGS of robust_pi.optim.nonsmooth_bfgs.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from robust_pi.mu.grid import GridScalings
from robust_pi.tuning.freqdata import FrequencyData


class LoopGradient:
    """Re q, Im q and dq/dθ on the grid (CasADi), and the peak scaled bound with its gradient."""

    def __init__(self, fd: FrequencyData):
        self.fd = fd
        theta = ca.SX.sym("theta", 2)
        kp, ki = ca.exp(theta[0]), ca.exp(theta[1])
        cr, ci = ca.DM(fd.c.real), ca.DM(fd.c.imag)
        gr, gi = ca.DM(fd.g22.real), ca.DM(fd.g22.imag)
        k_re, k_im = -(kp + ki * cr), -ki * ci
        den_re, den_im = 1.0 - (gr * k_re - gi * k_im), -(gr * k_im + gi * k_re)
        mag = den_re**2 + den_im**2
        q_re = (k_re * den_re + k_im * den_im) / mag
        q_im = (k_im * den_re - k_re * den_im) / mag
        q = ca.vertcat(q_re, q_im)
        self._fun = ca.Function("pi_loop_q", [theta], [q, ca.jacobian(q, theta)])
        self._frozen: tuple | None = None         # (scalings, L⁻¹ of D_R = L L*) of the last call

    def _inverse_factor(self, scal: GridScalings) -> np.ndarray:
        """L⁻¹ with D_R = L L* per grid point, computed once per (frozen) scalings object."""
        if self._frozen is None or self._frozen[0] is not scal:
            self._frozen = (scal, np.linalg.inv(np.linalg.cholesky(scal.d_right)))
        return self._frozen[1]

    def q_and_jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """q (N,) complex and dq/dθ (N, 2) complex."""
        q, jac = self._fun(theta)
        q, jac = np.asarray(q).ravel(), np.asarray(jac)
        N = self.fd.omega.size
        return q[:N] + 1j * q[N:], jac[:N] + 1j * jac[N:]

    def peak(self, scal: GridScalings, theta: np.ndarray) -> tuple[float, np.ndarray, int]:
        """(max_k β_k, its gradient in θ, the active k) for frozen scalings."""
        q, dq = self.q_and_jacobian(np.asarray(theta, dtype=float))
        M = self.fd.g11 + self.fd.p * q[:, None, None]
        MH = np.conj(np.swapaxes(M, 1, 2))
        gm = scal.g @ M
        H = MH @ scal.d_left @ M + 1j * (gm - np.conj(np.swapaxes(gm, 1, 2)))
        Li = self._inverse_factor(scal)
        lam, U = np.linalg.eigh(Li @ H @ np.conj(np.swapaxes(Li, 1, 2)))
        k = int(np.argmax(lam[:, -1]))
        beta = float(np.sqrt(max(lam[k, -1], 0.0)))
        v = np.conj(Li[k]).T @ U[k, :, -1]                      # v* D_R v = 1
        w = scal.d_left[k] @ (M[k] @ v)
        grad = np.empty(2)
        for j in range(2):
            dMv = self.fd.p[k] @ v * dq[k, j]
            grad[j] = 2.0 * np.real(np.vdot(w, dMv)) - 2.0 * np.imag(np.vdot(v, scal.g[k] @ dMv))
        return beta, grad / (2.0 * beta) if beta > 0 else np.zeros(2), k
