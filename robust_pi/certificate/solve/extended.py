r"""A parameter-dependent Lyapunov function by the discrete extended LMI (cvxpy + Clarabel), proven exactly.

Variables P_v (one per plant vertex) and one G (robust_pi.certificate.check.extended states the LMI
M(A, P, G) ≻ 0 and what it proves). Solved in conditioned coordinates z = T⁻¹ξ (T from the caller's
P, or from the vertices' Lyapunov sum, quadratic_discrete) and in delta form: with D = A − I and the
congruence E = [[I, 0], [−I, I]], EᵀM E = [[−(GD + DᵀGᵀ), P − G + DᵀGᵀ], [P − Gᵀ + GD, G + Gᵀ − P]], the
same inequality with coefficients formed without cancellation; ⪰ c I with c = 1 − ρ_max², P_v ⪰ I,
minimising γ with P_v ⪯ γ I; an inaccurate answer is re-solved once in the coordinates whitened by the
mean of its P_v. The answer is mapped back (P = T⁻ᵀP_zT⁻¹, G = T⁻ᵀG_zT⁻¹: M is congruent
under diag(T⁻ᵀ, T⁻ᵀ)), rounded, and re-proven exactly on the original vertex matrices.
"""

from __future__ import annotations

from typing import Sequence

import cvxpy as cp
import numpy as np

from robust_pi.certificate.check.exact import round_significant
from robust_pi.certificate.check.extended import prove_extended_stability
from robust_pi.certificate.solve.quadratic_discrete import decay_margin, lyapunov_sum, solve_quietly, whitening
from robust_pi.errors import NegativeVerdict, NumericalFailure

STEP = "extended (parameter-dependent) Lyapunov LMI"


def _solve(rows, margin: float):
    n = rows[0][0].shape[0]
    Ps = [cp.Variable((n, n), symmetric=True) for _ in rows]
    G, gamma = cp.Variable((n, n)), cp.Variable()
    cons = [c for P in Ps for c in (P >> np.eye(n), P << gamma * np.eye(n))]
    for P, row in zip(Ps, rows):
        for A in row:
            D = A - np.eye(n)
            N = cp.bmat([[-(G @ D + D.T @ G.T), P - G + D.T @ G.T], [P - G.T + G @ D, G + G.T - P]])
            cons.append(cp.symmetric_wrap((N + N.T) / 2) >> margin * np.eye(2 * n))
    status = solve_quietly(cp.Problem(cp.Minimize(gamma), cons))
    if G.value is None:
        return status, None, None
    return status, [0.5 * (P.value + P.value.T) for P in Ps], G.value


def extended_lyapunov(vertices: Sequence[Sequence[np.ndarray]], *, start: np.ndarray | None = None,
                      bits: int = 48) -> tuple[list[np.ndarray], np.ndarray]:
    """(P_v per plant vertex, G), rounded to ``bits`` significant bits and proven exactly; vertices[v][j].

    NegativeVerdict when Clarabel reports the LMI infeasible, NumericalFailure for any other status
    than optimal or when the rounded matrices fail the exact check."""
    rows = [[np.asarray(A, dtype=float) for A in row] for row in vertices]
    flat = [A for row in rows for A in row]
    margin = decay_margin(flat)
    T = whitening(np.asarray(start, dtype=float) if start is not None else lyapunov_sum(flat))
    for stage in ("first", "whitened by the first answer"):
        Tinv = np.linalg.inv(T)
        status, Pz, Gz = _solve([[Tinv @ A @ T for A in row] for row in rows], margin)
        if status == cp.INFEASIBLE:
            raise NegativeVerdict(f"no parameter-dependent Lyapunov function of the extended LMI: Clarabel reports "
                                  f"it infeasible ({stage} coordinates, margin c = {margin:.3g})")
        if status == cp.OPTIMAL or Pz is None:
            break
        try:
            T = T @ whitening(sum(Pz) / len(Pz))
        except np.linalg.LinAlgError:
            break
    if status != cp.OPTIMAL or Pz is None:
        raise NumericalFailure(STEP, f"solver status {status!r}", "the vertex set may be too large")
    Ps = [round_significant(0.5 * (Tinv.T @ P @ Tinv + (Tinv.T @ P @ Tinv).T), bits) for P in Pz]
    G = round_significant(Tinv.T @ Gz @ Tinv, bits)
    report = prove_extended_stability(rows, Ps, G)
    if not report.valid:
        raise NumericalFailure("exact re-check of the rounded extended-LMI matrices",
                               next(line for line in report.lines if line.startswith("NOT")), "increase bits")
    return Ps, G
