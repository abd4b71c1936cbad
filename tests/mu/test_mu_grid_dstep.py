"""The solver-free grid D/G step (grid_dstep, smoothed_dg, batched_bfgs): exact gradients, valid bounds,
and agreement with the LMI optimum of the independent μ engine (robust_pi.mu, cvxpy + Clarabel)
on the default tune problem's closed-loop matrices (tests/tuning/data/README.md)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.bounds import MuOptions, mu_bounds
from robust_pi.optim.batched_bfgs import batched_bfgs
from robust_pi.mu.grid import osborne_scalings, scaled_bound
from robust_pi.mu.grid_dstep import fast_dg_step
from robust_pi.mu.smoothed_dg import SmoothedDG

DATA = np.load(Path(__file__).parents[1] / "tuning" / "data" / "default_loop_M.npz")
STRUCTURE = BlockStructure.from_blk([list(map(int, b)) for b in DATA["blk"]])


def test_gradient_matches_central_differences():
    rng = np.random.default_rng(0)
    Ms = DATA["Ms"][0, ::6]
    layout = SmoothedDG(STRUCTURE)
    X = 0.3 * rng.standard_normal((Ms.shape[0], layout.size))
    _, grad = layout.value_and_gradient(X, Ms, 0.1)
    h = 1e-6
    for j in range(layout.size):
        E = np.zeros_like(X)
        E[:, j] = h
        fd = (layout.value_and_gradient(X + E, Ms, 0.1)[0] - layout.value_and_gradient(X - E, Ms, 0.1)[0]) / (2 * h)
        assert np.allclose(fd, grad[:, j], rtol=1e-4, atol=1e-6 * np.abs(grad).max())


def test_scalings_of_the_layout_reproduce_the_objective_at_zero_temperature_limit():
    """The packed (D, G) evaluated by the independent eigenvalue check give the smoothed value's λ_max."""
    rng = np.random.default_rng(1)
    Ms = DATA["Ms"][1, ::5]
    layout = SmoothedDG(STRUCTURE)
    X = 0.3 * rng.standard_normal((Ms.shape[0], layout.size))
    value, _ = layout.value_and_gradient(X, Ms, 1e-9)
    assert np.allclose(np.sqrt(value), scaled_bound(Ms, *layout.scalings(X)), rtol=1e-9)


def test_batched_bfgs_solves_independent_problems_and_never_increases():
    rng = np.random.default_rng(2)
    centres = rng.standard_normal((5, 3))
    scales = np.array([1.0, 10.0, 100.0])

    def fun(X, rows):
        r = X - centres[rows]
        return np.sum(scales * r**2, axis=1) + 0.1 * np.sum(r**4, axis=1), 2 * scales * r + 0.4 * r**3

    X0 = np.zeros((5, 3))
    f0, _ = fun(X0, np.arange(5))
    X, f = batched_bfgs(fun, X0, max_iter=200, gtol=1e-10)
    assert np.all(f <= f0)
    assert np.allclose(X, centres, atol=1e-6)


def test_fast_bounds_are_valid_and_never_worse_than_the_start():
    Ms = DATA["Ms"][0]
    fast = fast_dg_step(Ms, STRUCTURE)
    assert np.all(fast.upper <= osborne_scalings(Ms, STRUCTURE).upper * (1 + 1e-12))
    assert np.allclose(fast.upper, scaled_bound(Ms, fast.d_left, fast.d_right, fast.g), rtol=1e-12)
    warm = fast_dg_step(DATA["Ms"][1], STRUCTURE, fast)            # warm start from other gains' scalings
    assert np.all(np.isfinite(warm.upper))


@pytest.mark.parametrize("which", [0, 1])
def test_fast_step_matches_the_lmi_optimum_of_the_mu_engine(which):
    """Per frequency near the peak and elsewhere: LMI optimum (bracketed to 2e-5) − tolerance ≤ fast
    ≤ LMI optimum × (1 + 1e-3), and fast ≥ the μ lower bound (a verified destabilising witness)."""
    Ms = DATA["Ms"][which]
    fast = fast_dg_step(Ms, STRUCTURE).upper
    peak = int(np.argmax(fast))
    picks = sorted({peak, 3, len(Ms) - 3})
    for k in picks:
        ref = mu_bounds(Ms[k], STRUCTURE, MuOptions(mixed="lmi"))
        assert fast[k] >= ref.lower * (1 - 1e-9)
        assert fast[k] >= ref.upper * (1 - 1e-4)
        assert fast[k] <= ref.upper * (1 + 1e-3)


@pytest.mark.parametrize("blk", [[[-2, 0]], [[2, 0], [1, 1]], [[-1, 0], [-1, 0], [1, 0]], [[1, 2], [-3, 0]]])
def test_other_structures_give_valid_bounds_no_worse_than_osborne(blk):
    """Only repeated blocks, no real blocks, only scalars, non-square full blocks: the step runs and
    its verified bound is ≤ Osborne's and ≥ a sampled lower bound: |λ| for an eigenvalue λ of MΔ,
    Δ structured with σ̄(Δ_i) = 1, is a lower bound of μ when Δ/λ is in the structure — always for
    complex structures; with real blocks M and Δ are taken real and only real λ count."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(5)
    n, m = structure.matrix_shape
    real = structure.has_real
    Ms = rng.standard_normal((3, n, m)) + (0 if real else 1j * rng.standard_normal((3, n, m)))
    fast = fast_dg_step(Ms.astype(complex), structure)
    assert np.all(fast.upper <= osborne_scalings(Ms.astype(complex), structure).upper * (1 + 1e-12))
    for M, upper in zip(Ms, fast.upper):
        lower = 0.0
        for _ in range(300):
            delta = _real_structured(structure, rng) if real else structure.random_delta(rng)
            lam = np.linalg.eigvals(M @ delta)
            lam = lam[np.abs(lam.imag) <= 1e-12 * np.abs(lam)] if real else lam
            lower = max(lower, float(np.max(np.abs(lam), initial=0.0)))
        assert 0 < lower <= upper * (1 + 1e-9)


def _real_structured(structure, rng):
    """A real Δ in the structure with σ̄(Δ_i) = 1 per block (real scalars ±1, real unit-norm full blocks)."""
    values = []
    for block in structure.blocks:
        if block.kind == "full":
            z = rng.standard_normal((block.rows, block.cols))
            values.append(z / np.linalg.norm(z, 2))
        else:
            values.append(rng.choice([-1.0, 1.0]))
    return structure.assemble_delta(values).real
