"""Parameter-dependent Lyapunov function by the discrete extended LMI (de Oliveira, Bernussou & Geromel 1999):
a polytope of constant matrices that is robustly stable although switching between its vertices is not (so no
common P exists) is proven with one P_v per vertex and one G, exactly; doctored matrices are refused."""

from __future__ import annotations

import numpy as np
import pytest

from robust_pi.certificate.check.extended import prove_extended_stability
from robust_pi.certificate.solve.extended import extended_lyapunov
from robust_pi.certificate.solve.quadratic import common_lyapunov
from robust_pi.errors import NegativeVerdict
from robust_pi.schedule_design.hull import PARAMETER_DEPENDENT, recheck

#: A(λ) = λ A1 + (1 − λ) A2 has eigenvalues 0.5 ± 0.9 √(λ(1 − λ)) ≤ 0.95: stable for every constant λ;
#: but ρ(A1 A2) = 1.26 > 1, so switching is unstable and no common quadratic Lyapunov function exists.
A1 = np.array([[0.5, 0.9], [0.0, 0.5]])
A2 = np.array([[0.5, 0.0], [0.9, 0.5]])


def test_constant_polytope_without_common_p_is_proven_with_a_parameter_dependent_one():
    assert max(abs(np.linalg.eigvals(A1 @ A2))) > 1.0
    for lam in np.linspace(0, 1, 21):
        assert max(abs(np.linalg.eigvals(lam * A1 + (1 - lam) * A2))) < 1.0
    with pytest.raises(NegativeVerdict):
        common_lyapunov([A1, A2], discrete=True)
    Ps, G = extended_lyapunov([[A1], [A2]])
    assert prove_extended_stability([[A1], [A2]], Ps, G).valid
    # the proof's consequence at interior points: P(λ) = λ P1 + (1 − λ) P2 is a Lyapunov matrix of A(λ)
    for lam in np.linspace(0, 1, 11):
        A, P = lam * A1 + (1 - lam) * A2, lam * Ps[0] + (1 - lam) * Ps[1]
        assert np.max(np.linalg.eigvalsh(A.T @ P @ A - P)) < 0
    attempt = {"proven": True, "method": PARAMETER_DEPENDENT,
               "parameter_dependent": {"vertex_matrices": [[A1.tolist()], [A2.tolist()]],
                                       "lyapunov_matrices": [P.tolist() for P in Ps], "slack_matrix": G.tolist()}}
    assert recheck(attempt)


def test_doctored_extended_lmi_matrices_are_refused():
    Ps, G = extended_lyapunov([[A1], [A2]])
    assert not prove_extended_stability([[A1], [A2]], Ps, -G).valid
    assert not prove_extended_stability([[A1], [A2]], [Ps[0], Ps[0]], G).valid     # one P for both: impossible
    skew = Ps[0].copy()
    skew[0, 1] += 1e-9                                                              # not symmetric
    assert not prove_extended_stability([[A1], [A2]], [skew, Ps[1]], G).valid
    assert not prove_extended_stability([[A1], [A2]], Ps[:1], G).valid
