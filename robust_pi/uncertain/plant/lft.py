"""Upper linear fractional transformation F_u(M, Delta) of a partitioned state-space system.

M has inputs [w; u] (w: n_w perturbation channels) and outputs [z; y] (z: n_w channels) and
realisation x' = A x + B1 w + B2 u, z = C1 x + D11 w + D12 u, y = C2 x + D21 w + D22 u. Closing
w = Delta z with a constant Delta (well posed when I - Delta D11 is invertible) gives
(Zhou, Doyle & Glover 1996, sec. 10.1):

    L  = (I - Delta D11)^{-1},
    A' = A + B1 L Delta C1,   B' = B2 + B1 L Delta D12,
    C' = C2 + D21 L Delta C1, D' = D22 + D21 L Delta D12.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from robust_pi.errors import NumericalFailure


@dataclass(frozen=True, kw_only=True)
class Realisation:
    """Plain (possibly complex) state-space matrices with sample time dt (None: continuous)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float | None

    def response(self, omega) -> np.ndarray:
        """Frequency response, shape (outputs, inputs, len(omega)), at s = j w or z = e^{j w dt}."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        points = 1j * omega if self.dt is None else np.exp(1j * omega * self.dt)
        n = self.A.shape[0]
        out = np.empty((self.C.shape[0], self.B.shape[1], omega.size), dtype=complex)
        for i, p in enumerate(points):
            out[:, :, i] = self.C @ np.linalg.solve(p * np.eye(n) - self.A, self.B) + self.D
        return out

    def to_statespace(self) -> control.StateSpace:
        """A python-control StateSpace (only for real data)."""
        if any(np.iscomplexobj(m) and np.any(np.imag(m) != 0) for m in (self.A, self.B, self.C, self.D)):
            raise ValueError("complex realisation has no python-control StateSpace; use response()")
        real = [np.real(m) for m in (self.A, self.B, self.C, self.D)]
        return control.ss(*real) if self.dt is None else control.ss(*real, self.dt)


def realisation_of(system: control.StateSpace) -> Realisation:
    """The matrices of a python-control StateSpace."""
    dt = None if control.isctime(system, strict=True) else float(system.dt)
    return Realisation(A=system.A, B=system.B, C=system.C, D=system.D, dt=dt)


def upper_lft(M: control.StateSpace, delta: np.ndarray) -> Realisation:
    """F_u(M, Delta) for a constant (n_w x n_w) Delta; the first n_w inputs/outputs are w/z."""
    delta = np.atleast_2d(np.asarray(delta))
    nw = delta.shape[0]
    A, B, C, D = M.A, M.B, M.C, M.D
    B1, B2, C1, C2 = B[:, :nw], B[:, nw:], C[:nw, :], C[nw:, :]
    D11, D12, D21, D22 = D[:nw, :nw], D[:nw, nw:], D[nw:, :nw], D[nw:, nw:]
    gap = np.eye(nw) - delta @ D11
    if np.linalg.cond(gap) > 1e12:
        raise NumericalFailure("upper LFT", "I - Delta*D11 is singular (ill-posed interconnection)",
                               "use |delta| < 1 or check the realisation")
    L = np.linalg.solve(gap, delta)
    dt = None if control.isctime(M, strict=True) else float(M.dt)
    return Realisation(A=A + B1 @ L @ C1, B=B2 + B1 @ L @ D12, C=C2 + D21 @ L @ C1, D=D22 + D21 @ L @ D12, dt=dt)
