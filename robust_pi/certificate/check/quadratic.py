"""Exact proof of quadratic stability over a polytope of closed-loop matrices (no solver).

With u = Kp e + Ki (integral of e) and D22 = 0 the closed-loop A is affine in (Kp, Ki), so over the
convex hull of a gain table (and of polytopic plant vertices) A ranges over the hull of the vertex
matrices A_v. One P > 0 with A_v^T P + P A_v < 0 (continuous) or A_v^T P A_v - P < 0 (discrete) for
every vertex proves stability for every A in the hull, also under arbitrarily fast variation
(docs/math.md §schedules; Boyd et al., LMIs in System and Control
Theory, 1994, section 5.1). The vertices suffice: A^T P + P A is affine in A, and
A^T P A - P < 0 iff [[P, A^T P], [P A, P]] > 0 (Schur complement, P > 0), affine in A; a convex
combination of positive definite matrices is positive definite. Each matrix inequality is proven
by an exact LDL^T of rationals (floats are exact dyadic rationals).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from robust_pi.certificate.check.definite import prove_negative_definite, prove_positive_definite
from robust_pi.certificate.check.exact import hermitian_to_real
from robust_pi.certificate.check.kyp import lyapunov_matrix, real_cmat


@dataclass(frozen=True, kw_only=True)
class QuadraticStabilityReport:
    """``valid`` iff P > 0 and every vertex inequality was proven; ``lines`` say which."""

    valid: bool
    lines: tuple[str, ...]


def prove_quadratic_stability(vertices: Sequence[np.ndarray], P: np.ndarray, *, discrete: bool) -> QuadraticStabilityReport:
    """Exact check of P > 0 and the Lyapunov inequality at every vertex A_v (P symmetric, floats)."""
    P = np.asarray(P, dtype=float)
    exact_P = real_cmat(P)
    results = [(bool(np.array_equal(P, P.T)) and prove_positive_definite(hermitian_to_real(exact_P)).proven,
                "P = P^T > 0")]
    what = "A_v^T P A_v - P < 0" if discrete else "A_v^T P + P A_v < 0"
    for index, vertex in enumerate(vertices):
        L = lyapunov_matrix(real_cmat(np.asarray(vertex, dtype=float)), exact_P, discrete)
        results.append((prove_negative_definite(hermitian_to_real(L)).proven, f"vertex {index}: {what}"))
    lines = tuple(("proven: " if ok else "NOT PROVEN: ") + text for ok, text in results)
    return QuadraticStabilityReport(valid=all(ok for ok, _ in results), lines=lines)
