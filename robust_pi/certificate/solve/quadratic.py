"""Find a common Lyapunov matrix for a set of vertex matrices (cvxpy + Clarabel), then round it.

Slack form (as kyp.py): minimise t subject to I <= P, A_v^T P + P A_v <= t I (continuous) or
A_v^T P A_v - P <= t I (discrete), both affine in P; t >= -1. Accepted only with status optimal and t <= -eps; the rounded P is then re-proven
exactly by ``quadratic.prove_quadratic_stability`` before it is returned. Discrete vertices go through
quadratic_discrete.conditioned_lyapunov instead (balancing, delta form, whitening: sampled loops with
poles near 1 are otherwise solved "optimal_inaccurate"), then the same rounding and exact re-check.
"""

from __future__ import annotations

import warnings
from typing import Sequence

import cvxpy as cp
import numpy as np

from robust_pi.certificate.check.exact import round_significant
from robust_pi.certificate.check.quadratic import prove_quadratic_stability
from robust_pi.errors import NegativeVerdict, NumericalFailure


def common_lyapunov(vertices: Sequence[np.ndarray], *, discrete: bool, eps: float = 1e-7, bits: int = 48,
                    start: np.ndarray | None = None) -> np.ndarray:
    """A rounded symmetric P proving quadratic stability of the hull of ``vertices`` (exactly re-checked).

    NegativeVerdict when the best slack is > -eps (continuous; discrete: the LMI is infeasible or a vertex
    is unstable; ``start`` see quadratic_discrete.conditioned_lyapunov), NumericalFailure when Clarabel does not end with status optimal or rounding broke the proof."""
    mats = [np.asarray(v, dtype=float) for v in vertices]
    if discrete:
        from robust_pi.certificate.solve.quadratic_discrete import conditioned_lyapunov

        return _rounded_and_proven(mats, conditioned_lyapunov(mats, start=start), discrete=True, bits=bits)
    n = mats[0].shape[0]
    P, t = cp.Variable((n, n), symmetric=True), cp.Variable()
    cons = [P >> np.eye(n), t >= -1]
    for A in mats:
        L = A.T @ P @ A - P if discrete else A.T @ P + P @ A
        cons.append(cp.symmetric_wrap((L + L.T) / 2) << t * np.eye(n))
    problem = cp.Problem(cp.Minimize(t), cons)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise NumericalFailure("common Lyapunov LMI", str(exc), "rescale the vertex matrices") from None
    if problem.status != cp.OPTIMAL:
        raise NumericalFailure("common Lyapunov LMI", f"solver status {problem.status!r}", "rescale the vertex matrices")
    if float(t.value) > -eps:
        raise NegativeVerdict(f"no common quadratic Lyapunov function: best slack t = {float(t.value):.3g} "
                              f"(needs <= -{eps:g}); the hull may contain an unstable matrix")
    return _rounded_and_proven(mats, P.value, discrete=discrete, bits=bits)


def _rounded_and_proven(mats, P: np.ndarray, *, discrete: bool, bits: int) -> np.ndarray:
    """P symmetrised and rounded to ``bits`` significant bits, returned only if the exact check proves it."""
    rounded = round_significant(0.5 * (P + P.T), bits)
    report = prove_quadratic_stability(mats, rounded, discrete=discrete)
    if not report.valid:
        raise NumericalFailure("exact re-check of the rounded Lyapunov matrix",
                               next(line for line in report.lines if line.startswith("NOT")), "increase bits or eps")
    return rounded
