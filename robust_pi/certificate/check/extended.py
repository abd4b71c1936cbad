r"""Exact proof of the discrete extended LMI (parameter-dependent Lyapunov function; no solver).

de Oliveira, Bernussou & Geromel, "A new discrete-time robust stability condition", *Systems & Control
Letters* 37 (1999) 261–265: for symmetric P and any square G,

    M(A, P, G) = [[P, AᵀGᵀ], [G A, G + Gᵀ − P]] ≻ 0   ⟹   P ≻ 0 and AᵀPA − P ≺ 0.

(Proof: P ≻ 0 is M's leading block; G + Gᵀ − P ≻ 0 makes G invertible, and (G − P)ᵀP⁻¹(G − P) ⪰ 0 gives
G + Gᵀ − P ⪯ GᵀP⁻¹G, so [[P, AᵀGᵀ], [GA, GᵀP⁻¹G]] ≻ 0; the congruence diag(I, G⁻¹) and a Schur complement
give P − AᵀPA ≻ 0.) M is affine in (A, P) for a fixed G. With per-plant-vertex matrices P_v, one G, and
M(A_vj, P_v, G) ≻ 0 at every plant vertex v and gain vertex j, a plant λ = Σ w_v (v) of the cover and
P(λ) = Σ w_v P_v give M(A(λ, g_j), P(λ), G) = Σ_v w_v M(A_vj, P_v, G) ≻ 0 (A multi-affine in the lifted
parameters, robust_pi.schedule_design.parameter_box), and then M(A(λ, g), P(λ), G) ≻ 0 for every g in the gain
hull (A affine in g): ξᵀP(λ)ξ decreases at every step whatever the gains do, for each constant plant.
Every M is proven positive definite by an exact LDLᵀ of rationals (floats are exact dyadic rationals).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from flint import fmpq_mat

from robust_pi.certificate.check.definite import prove_positive_definite
from robust_pi.certificate.check.exact import real_to_exact
from robust_pi.certificate.check.quadratic import QuadraticStabilityReport


def extended_matrix(A: fmpq_mat, P: fmpq_mat, G: fmpq_mat) -> fmpq_mat:
    """[[P, AᵀGᵀ], [GA, G + Gᵀ − P]] exactly."""
    n = A.nrows()
    GA = G * A
    lower = G + G.transpose() - P
    out = fmpq_mat(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            out[i, j] = P[i, j]
            out[n + i, j] = GA[i, j]
            out[i, n + j] = GA[j, i]
            out[n + i, n + j] = lower[i, j]
    return out


def prove_extended_stability(vertices: Sequence[Sequence[np.ndarray]], lyapunov: Sequence[np.ndarray],
                             G: np.ndarray) -> QuadraticStabilityReport:
    """Exact check of M(A_vj, P_v, G) ≻ 0 for vertices[v][j] with P_v = lyapunov[v] (each symmetric)."""
    if len(vertices) != len(lyapunov):
        return QuadraticStabilityReport(valid=False, lines=("NOT PROVEN: one Lyapunov matrix per plant vertex needed",))
    exact_G = real_to_exact(np.asarray(G, dtype=float))
    results = []
    for v, (row, P) in enumerate(zip(vertices, lyapunov)):
        P = np.asarray(P, dtype=float)
        results.append((bool(np.array_equal(P, P.T)), f"P_{v} = P_{v}^T"))
        exact_P = real_to_exact(P)
        for j, A in enumerate(row):
            M = extended_matrix(real_to_exact(np.asarray(A, dtype=float)), exact_P, exact_G)
            results.append((prove_positive_definite(M).proven, f"plant vertex {v}, gain vertex {j}: M(A, P_{v}, G) > 0"))
    lines = tuple(("proven: " if ok else "NOT PROVEN: ") + text for ok, text in results)
    return QuadraticStabilityReport(valid=all(ok for ok, _ in results), lines=lines)
