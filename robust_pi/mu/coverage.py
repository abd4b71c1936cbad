"""Frozen-scaling interval test: where do fixed D, G prove mu(M(jw)) <= gamma?

With D_L, D_R, G frozen, mu(M(jw)) <= gamma wherever the frequency-domain inequality
Phi(w) = [M; I]^* Pi [M; I] < 0 holds, Pi = [[D_L, -j G^*], [j G, -gamma^2 D_R]] (scalings.py).
Writing [M; I] = [[C, D], [0, I]] [(jwI - A)^{-1} B; I] and [[C, D], [0, I]]^* Pi [[C, D], [0, I]]
= [[Q, S], [S^*, R]], det Phi(jw) = 0 exactly when jw (not an eigenvalue of A) is an eigenvalue of

    H = [[A - B R^{-1} S^*,        -B R^{-1} B^*        ],
         [-Q + S R^{-1} S^*,       -A^* + S R^{-1} B^*  ]]

(the zeros of the para-Hermitian Phi(s); Ferreres, "A practical approach to robustness analysis",
a-posteriori check of D, G on an interval; Zhou, Doyle & Glover ch. 4 for the Hamiltonian). Phi is
continuous between such crossings, so Phi(w0) < 0 and no crossing in [w0, w1] proves Phi < 0 on
[w0, w1]. Discrete systems use the Cayley transform (system.py); axis frequency nu = tan(w dt/2).

This is a floating-point eigenvalue test: eigenvalues with |Re| <= ``axis_tol`` * max(1, |H|) are
counted as crossings (a generous tolerance: a crossing pushed off the axis by rounding, e.g. a
tangential pair splitting like sqrt(eps), is still counted, and a spurious candidate only
shrinks what is claimed), and each proven interval
is spot-checked at its midpoint. It is not interval arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.mu.scalings import Scalings, lmi_matrix
from robust_pi.mu.system import StateSpace


@dataclass(frozen=True, kw_only=True)
class Interval:
    """[low, high] (rad/s): ``proven`` if mu <= ``level`` on all of it, by ``method``."""

    low: float
    high: float
    proven: bool
    method: str
    level: float | None = None

    def to_json(self) -> dict:
        return {"low": self.low, "high": None if np.isinf(self.high) else self.high, "proven": self.proven,
                "method": self.method, "level": self.level}


def crossings(system: StateSpace, scalings: Scalings, level: float, axis_tol: float = 1e-5) -> np.ndarray | None:
    """Physical frequencies >= 0 where the frozen-scaling inequality at ``level`` can change sign;
    None if the test does not apply (R singular: Phi not invertible at infinity)."""
    cont = system.to_continuous()
    q, s, r = _weights(cont, scalings, level)
    if np.linalg.cond(r) > 1e12:
        return None
    r_inv_sh, r_inv_bh = np.linalg.solve(r, s.conj().T), np.linalg.solve(r, cont.b.conj().T)
    h = np.block([[cont.a - cont.b @ r_inv_sh, -cont.b @ r_inv_bh],
                  [-q + s @ r_inv_sh, -cont.a.conj().T + s @ r_inv_bh]])
    eig = np.linalg.eigvals(h)
    tol = axis_tol * max(1.0, float(np.linalg.norm(h, 2)))
    near = eig[(np.abs(eig.real) <= tol) & (eig.imag >= -tol)]
    return system.physical_frequency(np.sort(candidate_frequencies(near)))


def candidate_frequencies(near: np.ndarray) -> np.ndarray:
    """Axis frequencies nu >= 0 of the near-axis eigenvalues of H: Im(lambda), clipped at 0,
    and exactly 0 for a numerically real eigenvalue (|Im lambda| <= sqrt(u) |lambda|, u = 2^-53).
    A real eigenvalue -a of H lies on the real axis, so the only frequency it can stand for
    under the generous axis tolerance is nu = 0 (checked directly where 0 is a grid point);
    the rounding noise of its imaginary part (1e-21..1e-17 seen, of either sign) must not
    become a crossing at some nu > 0, which would stop every reach at that tiny frequency
    and leave [0, w1] unprovable (the interval would be bisected towards 0 without end)."""
    real = np.abs(near.imag) <= np.sqrt(2.0**-53) * np.abs(near)
    return np.where(real, 0.0, near.imag).clip(min=0.0)


def reach(system: StateSpace, scalings: Scalings, level: float, omega: float, upper: float) -> tuple[float, float]:
    """(down, up): the frozen scalings of the grid point omega (certified ``upper`` < level there)
    prove the level on (down, up) around omega, bounded by the nearest crossings; (omega, omega)
    when they prove nothing beyond the point."""
    if not upper < level:
        return omega, omega
    cross = crossings(system, scalings, level)
    if cross is None:
        return omega, omega
    above, below = cross[cross > omega], cross[cross < omega]
    return (float(below[-1]) if below.size else 0.0), (float(above[0]) if above.size else np.inf)


def prove_interval(low: float, high: float, left_up: float | None, right_down: float | None) -> bool:
    """[low, high] is covered by the left point's reach [low, left_up) and the right point's
    (right_down, high] (None: no point at that end)."""
    up = low if left_up is None else left_up
    down = high if right_down is None else right_down
    return bool(up >= high or down <= low or up > down)


def midpoint_check(system: StateSpace, intervals: list[tuple[float, float, Scalings]], level: float) -> list[bool]:
    """Spot check: Phi(midpoint) < 0 with the scalings that claim the midpoint (batched)."""
    if not intervals:
        return []
    mids = np.array([0.5 * (lo + hi) for lo, hi, _ in intervals])
    return [float(np.linalg.eigvalsh(lmi_matrix(m, s, level))[-1]) < 0
            for m, (_, _, s) in zip(system.response(mids), intervals)]


def _weights(cont: StateSpace, s: Scalings, level: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n_out, n_in = cont.d.shape
    pi = np.block([[s.d_left, -1j * s.g.conj().T], [1j * s.g, -level**2 * s.d_right]])
    outer = np.block([[cont.c, cont.d], [np.zeros((n_in, cont.a.shape[0])), np.eye(n_in)]])
    w = outer.conj().T @ pi @ outer
    w = 0.5 * (w + w.conj().T)
    nx = cont.a.shape[0]
    return w[:nx, :nx], w[:nx, nx:], w[nx:, nx:]
