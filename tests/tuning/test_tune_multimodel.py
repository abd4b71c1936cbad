"""The multi-model γ is the H∞ norm of every corner loop (Bruinsma–Steinbuch), also when the
performance weight has a pole next to z = 1 (python-control's norm returned inf there): checked
against a dense frequency sweep (a lower bound, so γ ≥ sweep and within the sweep's resolution)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from dev_heading import dev_loop
from robust_pi.tuning.genplant import lower_lft, pi_controller
from robust_pi.tuning.multimodel import corner_plants, exact_gamma
from robust_pi.tuning.weights import TransferWeight


@pytest.mark.parametrize("performance", [TransferWeight(num=(1.0, 4.0), den=(1.0, 0.004)),
                                         TransferWeight(num=(45.0, 90.0), den=(1.0, 5.002, 0.01))])
def test_gamma_matches_a_dense_sweep(performance):
    loop = dev_loop()
    weights = SimpleNamespace(performance=performance, effort=TransferWeight(num=(0.1,), den=(1.0,)),
                              uncertainty_scale=1.0)
    problem = SimpleNamespace(loop=loop, formulation=SimpleNamespace(weights=weights), gp=None)
    plants = corner_plants(problem)
    kp, ki, T = 5.0, 5.0, loop.period
    gamma = exact_gamma(plants, kp, ki, T)
    w = np.logspace(-6, np.log10(0.9999 * np.pi / T), 4000)
    sweep = 0.0
    for plant in plants:
        cl = lower_lft(plant, pi_controller(kp, ki, T), n_meas=1, n_ctrl=1)
        A, B, C, D = (np.asarray(x, dtype=float) for x in (cl.A, cl.B, cl.C, cl.D))
        n = A.shape[0]
        sweep = max(sweep, max(np.linalg.norm(C @ np.linalg.solve(z * np.eye(n) - A, B) + D, 2)
                               for z in np.exp(1j * w * T)))
    assert np.isfinite(gamma)
    assert sweep <= gamma * (1 + 1e-9)
    assert gamma <= sweep * (1 + 1e-3)
