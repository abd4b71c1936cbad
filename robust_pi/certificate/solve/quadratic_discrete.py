r"""A common discrete-time Lyapunov matrix for slow, badly scaled vertex matrices (cvxpy + Clarabel).

Why the plain LMI A_vᵀ P A_v − P ≺ t I ends "optimal_inaccurate" on sampled loops: with a fast sample
rate the slowest closed-loop pole is close to 1 (ρ = 0.9988 for a PI zero at 0.2 rad/s and T = 5 ms), so
the decrease P − A_vᵀ P A_v is about (1 − ρ²) P ≈ 0.0025 P, the coefficients of A ⊗ A − I lose three
digits to cancellation, and the states' units differ by orders (yaw in rad, correction in rad/s at
Kp ≈ 50), so any P has a condition number of 10⁶–10¹⁰ and the solver's margin drowns in round-off.
Three remedies, none of which changes what is proven:

1. **Balance** (diagonal similarity S): S⁻¹ A_v S with S from ``scipy.linalg.matrix_balance`` of
   Σ_v |A_v − I| equalises row and column norms (Parlett & Reinsch 1969).
2. **Delta form**: with Ā_v = A_v − I the LMI is Ā_vᵀP + PĀ_v + Ā_vᵀPĀ_v ≺ −c I, algebraically the same
   inequality with coefficients formed without cancellation (Middleton & Goodwin, *Digital Control and
   Estimation: a Unified Approach*, 1990, ch. 2). The LMI is homogeneous in P, so the margin is only a
   normalisation: c = 1 − ρ_max² (ρ_max the largest vertex spectral radius) with P ⪰ I, minimising
   γ with P ⪯ γ I (the condition number of P).
3. **Whitening**: coordinates in which a guess of P is I: first the sum of the vertices' own
   Lyapunov solutions X_v − A_vᵀX_vA_v = I (or a P given by the caller, e.g. the nominal plant's),
   then the first answer P = L Lᵀ itself (z = Lᵀ w); the answer accepted is the re-solve's, with status
   "optimal". Balanced coordinates alone are the last resort.

The returned P is in the original coordinates (P = Tᵀ⁻¹ P_z T⁻¹ with T = S L⁻ᵀ, rounded to ``bits``
significant bits) and is re-proven exactly by robust_pi.certificate.check.quadratic on the given
vertex matrices, so the transformation needs no trust. A final solver status other than "optimal"
(also "optimal_inaccurate" and "infeasible_inaccurate") is a NumericalFailure; "infeasible" is a
NegativeVerdict (Clarabel's infeasibility certificate, not re-checked exactly: it is reported, never
claimed as a proof).
"""

from __future__ import annotations

import warnings
from typing import Sequence

import cvxpy as cp
import numpy as np
import scipy.linalg

from robust_pi.errors import NegativeVerdict, NumericalFailure

STEP = "common discrete Lyapunov LMI"


def balancing_similarity(mats: Sequence[np.ndarray]) -> np.ndarray:
    """Diagonal S (powers of 2, so S⁻¹ A S is exact) balancing Σ_v |A_v − I|."""
    n = mats[0].shape[0]
    total = sum(np.abs(A - np.eye(n)) for A in mats)
    _, (scale, _) = scipy.linalg.matrix_balance(total, permute=False, separate=True)
    return np.diag(scale)


def decay_margin(mats: Sequence[np.ndarray]) -> float:
    """c = 1 − ρ_max² (NegativeVerdict if a vertex is not Schur stable: then no P exists)."""
    rho = max(float(np.max(np.abs(np.linalg.eigvals(A)))) for A in mats)
    if rho >= 1.0:
        raise NegativeVerdict(f"no common quadratic Lyapunov function: a vertex matrix has spectral radius {rho:.6g} >= 1")
    return 1.0 - rho * rho


def solve_delta_form(mats: Sequence[np.ndarray], margin: float) -> tuple[str, np.ndarray | None]:
    """min γ s.t. I ⪯ P ⪯ γ I, Ā_vᵀP + PĀ_v + Ā_vᵀPĀ_v ⪯ −margin I (Ā_v = A_v − I); (status, P)."""
    n = mats[0].shape[0]
    P, gamma = cp.Variable((n, n), symmetric=True), cp.Variable()
    cons = [P >> np.eye(n), P << gamma * np.eye(n)]
    for A in mats:
        D = A - np.eye(n)
        L = D.T @ P + P @ D + D.T @ P @ D
        cons.append(cp.symmetric_wrap((L + L.T) / 2) << -margin * np.eye(n))
    status = solve_quietly(cp.Problem(cp.Minimize(gamma), cons))
    value = None if P.value is None else 0.5 * (P.value + P.value.T)
    return status, value


def solve_quietly(problem) -> str:
    """Solve ``problem`` with Clarabel, cvxpy's UserWarnings silenced: its status, or "solver error (...)"."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            return f"solver error ({exc})"
    return problem.status


def whitening(P: np.ndarray) -> np.ndarray:
    """T = L⁻ᵀ for P = L Lᵀ: in z = T⁻¹ξ the quadratic form ξᵀPξ is zᵀz."""
    return np.linalg.inv(np.linalg.cholesky(0.5 * (P + P.T)).T)


def lyapunov_sum(mats: Sequence[np.ndarray]) -> np.ndarray:
    """Σ_v X_v with X_v − A_vᵀ X_v A_v = I solved per vertex (in balanced coordinates, mapped back): a P
    that fits every vertex's own slow directions, used only to choose coordinates."""
    n = mats[0].shape[0]
    S = balancing_similarity(mats)
    Sinv = np.linalg.inv(S)
    X = sum(scipy.linalg.solve_discrete_lyapunov((Sinv @ A @ S).T, np.eye(n)) for A in mats)
    X = X / np.max(np.linalg.eigvalsh(0.5 * (X + X.T)))
    return Sinv.T @ X @ Sinv


def starting_coordinates(mats, start) -> list[tuple[str, np.ndarray]]:
    """Similarities T (ξ = T z) to try in turn: the given P's whitening, the vertex Lyapunov sum's, the balancing."""
    out = [] if start is None else [("whitened by the given P", whitening(np.asarray(start, dtype=float)))]
    try:
        out.append(("whitened by the vertices' Lyapunov sum", whitening(lyapunov_sum(mats))))
    except (np.linalg.LinAlgError, ValueError):
        pass
    return out + [("balanced", balancing_similarity(mats))]


def solve_in(mats, T: np.ndarray, margin: float, name: str) -> tuple[str, np.ndarray | None]:
    """Solve in z = T⁻¹ξ, re-solve once whitened by the answer; (status, P in the original coordinates)."""
    for stage in (name, f"{name}, then by the first answer"):
        Tinv = np.linalg.inv(T)
        status, Pz = solve_delta_form([Tinv @ A @ T for A in mats], margin)
        if status == cp.INFEASIBLE:
            raise NegativeVerdict(f"no common quadratic Lyapunov function: Clarabel reports the LMI infeasible "
                                  f"(coordinates {stage}, margin c = {margin:.3g})")
        if Pz is None:
            return status, None
        if status == cp.OPTIMAL and stage != name:
            return status, Tinv.T @ Pz @ Tinv
        try:
            T = T @ whitening(Pz)
        except np.linalg.LinAlgError:
            return status, None
    return status, None


def conditioned_lyapunov(vertices: Sequence[np.ndarray], *, start: np.ndarray | None = None) -> np.ndarray:
    """A float P (original coordinates) with A_vᵀ P A_v − P ≺ 0 by the solver; not yet proven (module docstring).

    ``start``: a Lyapunov matrix of nearby vertices (e.g. the nominal plant's), whose whitening is tried first."""
    mats = [np.asarray(v, dtype=float) for v in vertices]
    margin = decay_margin(mats)
    statuses = []
    for name, T in starting_coordinates(mats, start):
        status, P = solve_in(mats, T, margin, name)
        if P is not None:
            return P
        statuses.append(f"{name}: {status}")
    raise NumericalFailure(STEP, "no optimal solver status in any coordinates (" + "; ".join(statuses) + ")",
                           "the vertex set may be too large (the hull is close to losing quadratic stability)")
