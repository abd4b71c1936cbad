"""A hand-tuned PI that is not robust is certified as failing, with a witness.

On the development loop, a sluggish hand-tuned PI (Kp = 0.5 1/s, Ki = 0.1 1/s²) violates the
nominal performance requirement: σ̄ of the performance sub-block M_pp(e^{jωT}) exceeds 1 at low
frequency. With every uncertainty at 0 and Δ_p the matching singular-vector perturbation of norm
1/σ̄, det(I − M Δ) = 0, so σ̄(M_pp) is a lower bound of the robust-performance μ: no certificate
at β = 1 can exist, and the certifier must refuse one.
"""

from __future__ import annotations

import numpy as np
import pytest

from robust_pi.certificate import certify_all_frequencies
from robust_pi.errors import NegativeVerdict, NumericalFailure
from dev_heading import dev_loop
from robust_pi.tuning.genplant import build_generalised_plant, closed_loop
from robust_pi.tuning.stability import StabilityTest
from robust_pi.tuning.weights import TransferWeight

KP, KI = 0.5, 0.1


def test_sluggish_pi_has_a_destabilising_witness_and_no_certificate():
    loop = dev_loop()
    assert StabilityTest.of(loop.corners + (loop.nominal,), loop.period)(KP, KI)
    gp = build_generalised_plant(loop, TransferWeight(num=(1.0, 4.0), den=(1.0, 0.004)),
                                 TransferWeight(num=(0.1,), den=(1.0,)))
    M = closed_loop(gp, KP, KI)
    structure = gp.blocks(performance=True)
    rows, cols = structure.row_slices()[-1], structure.col_slices()[-1]
    w = 0.05
    Mw = M(np.exp(1j * w * loop.period))
    U, s, Vh = np.linalg.svd(Mw[rows, cols])
    assert s[0] > 1.0
    delta = np.zeros(structure.delta_shape, dtype=complex)
    delta[cols, rows] = np.outer(Vh[0].conj(), U[:, 0].conj()) / s[0]       # Δ_p = v u*/σ̄
    assert abs(np.linalg.det(np.eye(Mw.shape[0]) - Mw @ delta)) < 1e-9
    assert np.linalg.norm(delta, 2) == pytest.approx(1.0 / s[0])
    with pytest.raises((NegativeVerdict, NumericalFailure)):
        certify_all_frequencies(M.A, M.B, M.C, M.D, [list(b) for b in gp.blk_robust_performance], 1.0,
                                dt=loop.period, kind="robust-performance")
