"""The solver-free mixed D-G path (robust_pi/mu/fast_dg.py): gradient, soundness, and accuracy
against the LMI optimum on random cases (the evidence for making it the default under "auto")."""

import numpy as np
import pytest

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.bounds import MuOptions, mu_bounds
from robust_pi.mu.mixed_lower import cheap_lower_bound
from robust_pi.mu.scalings import certified_upper, lmi_matrix, structure_violation
from robust_pi.mu.smoothed_dg import SmoothedDG

# square mixed (as in the benchmark), repeated real scalars with full D and G, non-square full block
CASES = [[[-1, 0], [-1, 0], [1, 0], [1, 1]],
         [[-1, 0], [-1, 0], [-1, 0], [1, 0], [1, 0], [1, 1], [2, 2]],
         [[-2, 0], [-2, 0], [1, 0], [2, 2]],
         [[-2, 0], [2, 1], [-1, 0]]]


def _matrix(rng, structure):
    n, m = structure.matrix_shape
    return rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m))


def _eigenvalue_rounding(m: np.ndarray, sc) -> float:
    """16 n eps ||D_R^-1/2 A D_R^-1/2||_2 for the D-G pencil A = M^* D_L M + j(G M - M^* G^H) against D_R."""
    gm = sc.g @ m
    a = m.conj().T @ sc.d_left @ m + 1j * (gm - gm.conj().T)
    w, v = np.linalg.eigh(0.5 * (sc.d_right + sc.d_right.conj().T))
    half = v @ np.diag(w ** -0.5) @ v.conj().T
    return 16 * a.shape[0] * np.finfo(float).eps * np.linalg.norm(half @ a @ half, 2)


def _one(layout, x, m, t):
    value, grad = layout.value_and_gradient(x[None], m[None], t)
    return value[0], grad[0]


@pytest.mark.parametrize("blk", [[[-2, 0], [2, 0], [2, 1], [-1, 0]], [[-1, 0], [1, 0], [2, 1], [-1, 0], [1, 1]]])
def test_gradient_matches_central_differences(blk):
    """Repeated scalars (full D = F^*F, Hermitian G) and 1x1 / full blocks (vectorised part)."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(3)
    m = _matrix(rng, structure)
    layout = SmoothedDG(structure)
    x = layout.identity() + 0.2 * rng.standard_normal(layout.size)
    value, grad = _one(layout, x, m, 0.05)
    h = 1e-6
    numeric = np.array([(_one(layout, x + h * e, m, 0.05)[0] - _one(layout, x - h * e, m, 0.05)[0]) / (2 * h)
                        for e in np.eye(layout.size)])
    assert np.abs(numeric - grad).max() <= 1e-6 * max(1.0, np.abs(grad).max())
    # log-sum-exp >= lambda_max in exact arithmetic, with equality to rounding when one eigenvalue
    # dominates; both sides come from backward-stable Hermitian eigensolves of the same pencil, each
    # within about n * eps * ||D_R^-1/2 A D_R^-1/2|| of the true eigenvalue (Golub & Van Loan, Matrix
    # Computations, 4th ed., section 8.7), so allow twice that, times 8.
    scalings = layout.scalings_of(x)
    assert value >= certified_upper(m, scalings) ** 2 - _eigenvalue_rounding(m, scalings)


def test_a_batch_is_its_rows_one_at_a_time():
    """The batch axis changes nothing: each row's value and gradient as if evaluated alone."""
    structure = BlockStructure.from_blk([[-2, 0], [2, 0], [2, 1], [-1, 0]])
    rng = np.random.default_rng(4)
    layout = SmoothedDG(structure)
    ms = np.stack([_matrix(rng, structure) for _ in range(3)])
    X = layout.identity() + 0.2 * rng.standard_normal((3, layout.size))
    values, grads = layout.value_and_gradient(X, ms, 0.05)
    for x, m, v, g in zip(X, ms, values, grads):
        one = _one(layout, x, m, 0.05)
        assert one[0] == pytest.approx(v, rel=1e-12)
        assert np.abs(one[1] - g).max() <= 1e-10 * np.abs(g).max()


@pytest.mark.parametrize("blk", CASES)
def test_fast_path_is_within_1e_4_of_the_lmi_optimum(blk):
    """Fast (default) vs the LMI path at rtol 1e-6 on 5 random matrices each: never more than
    1e-4 above it (it may be below: the LMI path stops at Clarabel's 1e-6 tolerances and its
    bounds on D and G), and never below the verified lower bound of mu."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(11)
    for _ in range(5):
        m = _matrix(rng, structure)
        low = cheap_lower_bound(m, structure)
        fast = mu_bounds(m, structure, lower=low)
        lmi = mu_bounds(m, structure, MuOptions(mixed="lmi", rtol=1e-6), lower=low)
        assert fast.upper_method == "mixed-DG"
        assert lmi.lower <= fast.upper <= lmi.upper * (1 + 1e-4)
        # the reported value is the eigenvalue check of the returned scalings, which have the structure
        assert certified_upper(m, fast.scalings) == fast.upper
        assert structure_violation(structure, fast.scalings) <= 1e-9 * np.abs(fast.scalings.d_right).max()
        assert np.linalg.eigvalsh(lmi_matrix(m, fast.scalings, fast.upper * (1 + 1e-9))).max() <= 0.0


def test_repeated_real_blocks_get_full_d_and_g():
    structure = BlockStructure.from_blk([[-2, 0], [1, 0]])
    m = _matrix(np.random.default_rng(5), structure)
    s = mu_bounds(m, structure).scalings
    assert abs(s.d_right[0, 1]) > 1e-8 and abs(s.g[0, 1]) > 1e-8


@pytest.mark.parametrize("kind", ["zero", "decoupled"])
def test_degenerate_matrices_keep_a_certified_bound(kind):
    """M = 0, and M with a zero block row/column (the optimal D runs off to a limit): the result
    is still the eigenvalue check of its scalings and not below the verified lower bound."""
    structure = BlockStructure.from_blk([[-1, 0], [-1, 0], [1, 0], [1, 1]])
    m = _matrix(np.random.default_rng(9), structure)
    if kind == "zero":
        m[:] = 0.0
    else:
        m[0, 1:] = 0.0
        m[1:, 0] = 0.0
    bounds = mu_bounds(m, structure)
    assert bounds.lower <= bounds.upper
    assert certified_upper(m, bounds.scalings) == bounds.upper
    lmi = mu_bounds(m, structure, MuOptions(mixed="lmi"))
    assert bounds.upper <= lmi.upper * (1 + 1e-4) + 1e-12
