"""A state-space system M(s) = C (sI - A)^{-1} B + D (dt None) or M(z) with z = exp(j w dt).

Frequency responses are evaluated by one batched linear solve per frequency grid (their rounding
error is bounded in sweep_response.py). ``balanced`` applies the diagonal similarity
T = diag(2^k_i) that equalises the row and column norms of each state in [[A, B], [C, D]]
(Osborne / LAPACK gebal's scaling loop, radix 2, as in SLICOT TB01ID): A -> T^{-1} A T,
B -> T^{-1} B, C -> C T, exact in floating point, M unchanged, the solve far better conditioned
on badly scaled realisations. For the
interval tests of coverage.py a discrete system is mapped to continuous time by the Cayley
transform z = (1 + s)/(1 - s): Ac = (A + I)^{-1}(A - I), Bc = sqrt(2)(A + I)^{-1} B,
Cc = sqrt(2) C (A + I)^{-1}, Dc = D - C (A + I)^{-1} B, with s = j tan(w dt / 2) on the axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.errors import BadInputError


@dataclass(frozen=True, kw_only=True)
class StateSpace:
    """Real or complex (A, B, C, D); ``dt`` None for continuous time, else the sample time (s)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    dt: float | None = None

    def __post_init__(self) -> None:
        n = self.a.shape[0]
        if self.a.shape != (n, n) or self.b.shape[0] != n or self.c.shape[1] != n or \
                self.d.shape != (self.c.shape[0], self.b.shape[1]):
            raise BadInputError(f"inconsistent shapes A{self.a.shape} B{self.b.shape} C{self.c.shape} D{self.d.shape}",
                                key="system")
        if self.dt is not None and not self.dt > 0:
            raise BadInputError(f"dt must be positive or null, got {self.dt}", key="system.dt")

    @property
    def shape(self) -> tuple[int, int]:
        return self.d.shape

    @property
    def nyquist(self) -> float:
        """Largest meaningful frequency: pi/dt in discrete time, inf in continuous time."""
        return np.inf if self.dt is None else float(np.pi / self.dt)

    def stable(self) -> bool:
        eig = np.linalg.eigvals(self.a) if self.a.size else np.zeros(0)
        return bool(np.all(eig.real < 0)) if self.dt is None else bool(np.all(np.abs(eig) < 1))

    def has_axis_poles(self, rtol: float = 1e-9) -> bool:
        """A has an eigenvalue on the imaginary axis (continuous) or the unit circle (discrete),
        to ``rtol``: then M is unbounded at some frequency and no interval test applies there."""
        eig = np.linalg.eigvals(self.a) if self.a.size else np.zeros(0)
        if self.dt is None:
            return bool(np.any(np.abs(eig.real) <= rtol * np.maximum(1.0, np.abs(eig))))
        return bool(np.any(np.abs(np.abs(eig) - 1.0) <= rtol))

    def response(self, omegas: np.ndarray) -> np.ndarray:
        """M at the frequencies (rad/s): array of shape (len(omegas), p, m)."""
        omegas = np.asarray(omegas, dtype=float)
        points = 1j * omegas if self.dt is None else np.exp(1j * omegas * self.dt)
        n = self.a.shape[0]
        if n == 0:
            return np.broadcast_to(self.d.astype(complex), (len(omegas),) + self.d.shape).copy()
        pencil = points[:, None, None] * np.eye(n) - self.a[None, :, :]
        x = np.linalg.solve(pencil, np.broadcast_to(self.b.astype(complex), (len(omegas),) + self.b.shape))
        return self.c @ x + self.d

    def default_grid(self, count: int) -> np.ndarray:
        """Log-spaced grid two decades around the system's natural frequencies (and up to pi/dt)."""
        poles = np.linalg.eigvals(self.a).astype(complex) if self.a.size else np.ones(1, dtype=complex)
        eig = np.abs(poles)
        if self.dt is not None:  # complex logarithm: a real negative pole maps to frequency pi/dt
            eig = np.abs(np.log(np.where(eig > 0, poles, 1e-12))) / self.dt
        eig = eig[eig > 1e-12] if np.any(eig > 1e-12) else np.array([1.0])
        low, high = eig.min() / 100.0, eig.max() * 100.0
        if self.dt is not None:
            high = min(high, 0.999 * self.nyquist)
            low = min(low, high / 1e3)
        return np.logspace(np.log10(low), np.log10(high), count)

    def balanced(self, sweeps: int = 100) -> "StateSpace":
        """Same M, states rescaled by powers of two (module docstring); a no-op on balanced data."""
        n = self.a.shape[0]
        if n == 0 or not np.all(np.isfinite(self.a)):
            return self
        a, b, c = self.a.copy(), self.b.copy(), self.c.copy()
        exponents = np.zeros(n, dtype=int)
        for _ in range(sweeps):
            changed = False
            for i in range(n):
                col = np.hypot(np.linalg.norm(np.delete(a[:, i], i)), np.linalg.norm(c[:, i]))
                row = np.hypot(np.linalg.norm(np.delete(a[i, :], i)), np.linalg.norm(b[i, :]))
                if col == 0.0 or row == 0.0:
                    continue
                k = int(np.clip(np.round(0.5 * np.log2(row / col)), -60, 60))
                if k == 0 or abs(exponents[i] + k) > 600:
                    continue
                f = 2.0**k  # new row/col norms row/f, col*f: accept only a clear reduction (gebal's 0.95)
                if (col * f) ** 2 + (row / f) ** 2 >= 0.95 * (col**2 + row**2):
                    continue
                a[:, i] *= f
                c[:, i] *= f
                a[i, :] /= f
                b[i, :] /= f
                exponents[i] += k
                changed = True
            if not changed:
                break
        return StateSpace(a=a, b=b, c=c, d=self.d, dt=self.dt)

    def to_continuous(self) -> "StateSpace":
        """Cayley transform of a discrete system (see module docstring); identity if continuous."""
        if self.dt is None:
            return self
        n = self.a.shape[0]
        inv = np.linalg.inv(self.a + np.eye(n))
        return StateSpace(a=inv @ (self.a - np.eye(n)), b=np.sqrt(2) * inv @ self.b, c=np.sqrt(2) * self.c @ inv,
                          d=self.d - self.c @ inv @ self.b, dt=None)

    def axis_frequency(self, omega: np.ndarray | float) -> np.ndarray:
        """Frequency on the imaginary axis of ``to_continuous()`` for a physical frequency."""
        omega = np.asarray(omega, dtype=float)
        return omega if self.dt is None else np.tan(omega * self.dt / 2.0)

    def physical_frequency(self, nu: np.ndarray | float) -> np.ndarray:
        """Inverse of ``axis_frequency``."""
        nu = np.asarray(nu, dtype=float)
        return nu if self.dt is None else 2.0 * np.arctan(nu) / self.dt
