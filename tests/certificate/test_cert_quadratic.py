"""Quadratic stability over a polytope of closed-loop matrices: found by LMI, proven exactly."""

from __future__ import annotations

import numpy as np
import pytest

from robust_pi.certificate.check.quadratic import prove_quadratic_stability
from robust_pi.certificate.solve.quadratic import common_lyapunov
from robust_pi.errors import NegativeVerdict

STABLE_HULL = [np.array([[-1.0, 1.0], [0.0, -1.0]]), np.array([[-1.0, 0.0], [1.0, -1.0]])]
#: Each vertex is stable (eigenvalues -1, -1) but the midpoint [[-1, 2], [2, -1]] has eigenvalue +1.
UNSTABLE_HULL = [np.array([[-1.0, 4.0], [0.0, -1.0]]), np.array([[-1.0, 0.0], [4.0, -1.0]])]


def test_common_lyapunov_is_found_and_proven_continuous_and_discrete():
    P = common_lyapunov(STABLE_HULL, discrete=False)
    assert prove_quadratic_stability(STABLE_HULL, P, discrete=False).valid
    discrete = [np.eye(2) + 0.1 * A for A in STABLE_HULL]  # Euler step: Schur stable vertices
    Pd = common_lyapunov(discrete, discrete=True)
    assert prove_quadratic_stability(discrete, Pd, discrete=True).valid
    # the proof covers the whole hull: random convex combinations are stable
    rng = np.random.default_rng(0)
    for _ in range(200):
        lam = rng.random()
        A = lam * STABLE_HULL[0] + (1 - lam) * STABLE_HULL[1]
        assert np.max(np.linalg.eigvals(A).real) < 0


def test_hull_with_an_unstable_member_has_no_common_lyapunov():
    midpoint = 0.5 * (UNSTABLE_HULL[0] + UNSTABLE_HULL[1])
    assert np.max(np.linalg.eigvals(midpoint).real) > 0
    with pytest.raises(NegativeVerdict, match="no common quadratic Lyapunov"):
        common_lyapunov(UNSTABLE_HULL, discrete=False)
    report = prove_quadratic_stability(UNSTABLE_HULL, np.eye(2), discrete=False)
    assert not report.valid and any(line.startswith("NOT PROVEN: vertex") for line in report.lines)


def test_tampered_lyapunov_matrix_is_rejected():
    P = common_lyapunov(STABLE_HULL, discrete=False)
    assert not prove_quadratic_stability(STABLE_HULL, -P, discrete=False).valid
    skew = P.copy()
    skew[0, 1] += 1e-6
    assert not prove_quadratic_stability(STABLE_HULL, skew, discrete=False).valid
