"""The D/G step proves valid upper bounds: ≥ a brute-force lower bound, = σ̄ for one full block,
never above the Osborne complex bound, and the LMI problem is DPP."""

from __future__ import annotations

import numpy as np
import pytest

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.grid import osborne_scalings
from robust_pi.mu.grid_lmi import LevelLmi, dg_step


def _lower_bound_complex(M, rng, samples=3000):
    """max over sampled unit-modulus diagonal Δ of ρ(MΔ): a lower bound of complex-diagonal μ
    (Δ/λ with λ the top eigenvalue is a destabilising perturbation of norm 1/ρ)."""
    phases = np.exp(2j * np.pi * rng.random((samples, M.shape[0])))
    return max(np.max(np.abs(np.linalg.eigvals(M * p[None, :]))) for p in phases)


def test_bounds_sandwich_on_random_matrices():
    rng = np.random.default_rng(3)
    Ms = rng.standard_normal((4, 3, 3)) + 1j * rng.standard_normal((4, 3, 3))
    complex_s = BlockStructure.from_blk([[1, 0], [1, 0], [1, 0]])
    mixed_s = BlockStructure.from_blk([[-1, 0], [-1, 0], [1, 0]])
    lmi = LevelLmi(mixed_s)
    assert lmi.problem.is_dpp()
    complex_b = dg_step(Ms, LevelLmi(complex_s), passes=3).upper
    mixed_b = dg_step(Ms, lmi, passes=3).upper
    osborne_b = osborne_scalings(Ms, complex_s).upper
    for M, cb, mb, ob in zip(Ms, complex_b, mixed_b, osborne_b):
        assert _lower_bound_complex(M, rng) <= cb * (1 + 1e-9)    # valid upper bound
        assert cb <= ob * (1 + 1e-12)                               # never worse than the start
        assert mb <= cb * (1 + 1e-6)                                # G can only help for real blocks


def test_single_full_block_bound_is_the_largest_singular_value():
    rng = np.random.default_rng(4)
    M = rng.standard_normal((2, 1)) + 1j * rng.standard_normal((2, 1))
    s = dg_step(M[None], LevelLmi(BlockStructure.from_blk([[1, 2]])))
    assert s.upper[0] == pytest.approx(np.linalg.norm(M, 2), rel=1e-6)
