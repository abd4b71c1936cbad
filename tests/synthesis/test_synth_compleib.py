"""A few small COMPleib plants in CI (the full set: benchmarks/bench_hinfstruct.py).

References (tests/data/compleib_subset.json, see benchmarks/data/compleib.PROVENANCE.md):
``sof_ours`` is a certified multistart static-feedback value, ``sof_published`` the HIFOO /
hinfstruct values of Guo et al. (NeurIPS 2023, Table 1). The issue's target is γ ≤ 1.01 ×
reference; the full-order optimum is a lower bound (its LMI value is ~0.3 % uncertain).

Static output feedback is nonconvex: a multistart reaches the reference only if some start falls
in its basin, so the number of starts decides how reliably a test passes, on any machine (the
floating-point path of a BFGS run, and with it the basin it ends in, differs between BLAS builds).
HE4 has many local minima (23.05, 23.3, 23.6, 23.8, 24–37 besides the reference basin at 22.84);
measured over 56 random starts (seeds 0–7 with 4 restarts, seed 0 with 24), a start of scale 1
ends within 1.01 × the reference 9 times in 28, one of scale 10 twice in 28, so 4 restarts miss
with probability ≈ 0.68² · 0.93² ≈ 0.4 (seed 0 does here: 23.78). 24 restarts (12 of each scale)
miss with probability ≈ 0.68¹² · 0.93¹² ≈ 0.4 %, at ≈ 60 s of CPU (slow)."""

import control
import numpy as np
import pytest

from robust_pi.synthesis import StaticGain, SynthesisStatus, hinfstruct
from robust_pi.synthesis.compleib import full_order_lower_bound, static_reference
from robust_pi.synthesis.verify import closed_loop_numpy

from helpers_synth import compleib


@pytest.mark.parametrize("name, restarts", [("AC4", 2), ("AC15", 4), ("AC17", 1), ("NN2", 1), ("REA1", 2),
                                            pytest.param("HE4", 24, marks=pytest.mark.slow)])
def test_static_hinfstruct_reaches_reference(name, restarts):
    plant, entry = compleib(name)
    block = StaticGain(nu=plant.nu, ny=plant.ny)
    result = hinfstruct([plant], block, seed=0, restarts=restarts)
    assert result.status is SynthesisStatus.SUCCESS and result.stable
    assert result.gamma <= 1.01 * static_reference(entry)
    bound = full_order_lower_bound(entry)
    if bound is not None:
        assert result.gamma >= bound * (1 - 3e-3)
    A, B, C, D = closed_loop_numpy(plant, *block.numeric(result.theta))
    assert np.linalg.eigvals(A).real.max() < 0
    third_opinion = float(control.norm(control.ss(A, B, C, D), "inf"))
    assert third_opinion == pytest.approx(result.gamma, rel=1e-6)


def test_same_seed_same_answer():
    plant, _ = compleib("NN2")
    block = StaticGain(nu=plant.nu, ny=plant.ny)
    first = hinfstruct([plant], block, seed=3, restarts=2)
    second = hinfstruct([plant], block, seed=3, restarts=2)
    np.testing.assert_array_equal(first.theta, second.theta)
    assert first.gamma == second.gamma
