"""A change of state coordinates that conditions the KYP LMI, with its inverse.

The LMI's feasibility does not depend on the realisation, but its conditioning does: a companion
form from c2d can have a Lyapunov matrix with eigenvalues spread over 1e1..1e9, and the solver
then returns "inaccurate". With x = T z, (A, B, C) becomes (T^-1 A T, T^-1 B, C T) and a
multiplier P_z found in z maps back exactly by congruence, P_x = T^-H P_z T^-1 (likewise Q), because
E_z = diag(T^-1, T^-1) E_x diag(T, I) and F_z = F_x diag(T, I), so L_z = diag(T, I)^H L_x diag(T, I).

T is the square-root balancing transformation (Laub et al., IEEE TAC 32(2), 1987) computed from
the controllability and observability Gramians, each regularised by a relative 1e-12 so that a
non-minimal closed loop (uncontrollable or unobservable modes) still gives an invertible T.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg


@dataclass(frozen=True, kw_only=True)
class Coordinates:
    """x = T z; ``inverse`` is T^-1."""

    T: np.ndarray
    inverse: np.ndarray

    def system(self, A: np.ndarray, B: np.ndarray, C: np.ndarray):
        """(T^-1 A T, T^-1 B, C T)."""
        return self.inverse @ A @ self.T, self.inverse @ B, C @ self.T

    def pull_back(self, Pz: np.ndarray) -> np.ndarray:
        """P_x = T^-H P_z T^-1 (congruence: definiteness preserved)."""
        out = self.inverse.conj().T @ Pz @ self.inverse
        return 0.5 * (out + out.conj().T)


def balancing_coordinates(A: np.ndarray, B: np.ndarray, C: np.ndarray, *, discrete: bool) -> Coordinates:
    """Square-root balancing of a stable (A, B, C)."""
    if discrete:
        Wc = scipy.linalg.solve_discrete_lyapunov(A, B @ B.T)
        Wo = scipy.linalg.solve_discrete_lyapunov(A.T, C.T @ C)
    else:
        Wc = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
        Wo = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    Lc, Lo = _chol(Wc), _chol(Wo)
    U, s, Vt = np.linalg.svd(Lo.T @ Lc)
    root = np.sqrt(s)
    T = Lc @ Vt.T / root
    inverse = (U / root).T @ Lo.T
    return Coordinates(T=T, inverse=inverse)


def _chol(W: np.ndarray) -> np.ndarray:
    """Lower Cholesky factor of a Gramian, regularised relative to its size."""
    W = 0.5 * (W + W.T)
    shift = 1e-12 * max(float(np.max(np.abs(W))), 1e-300)
    return np.linalg.cholesky(W + shift * np.eye(W.shape[0]))
