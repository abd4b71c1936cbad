"""The solver-free upper bounds (BFGS of optim/batched_bfgs.py on the objective of smoothed_dg.py) against
finite differences, the textbook Osborne iteration and slycot's ab13md: the complex and mixed
bounds of one matrix, the batch entry (one batched call, also on the default loop's responses),
and the compiled power iteration of the lower bound against its numpy reference."""

from pathlib import Path

import numpy as np
import pytest
import slycot

from robust_pi.errors import BadInputError
from robust_pi.mu.bounds import mixed_bounds_batch
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.bounds import mu_bounds
from robust_pi.mu.complex_bound import complex_upper_bound, osborne_factors
from robust_pi.mu.fast_dg import fast_dg_scalings
from robust_pi.mu.smoothed_dg import SmoothedDG
from robust_pi.mu import lower
from robust_pi.mu.mixed_lower import mixed_lower_bound
from robust_pi.mu.scalings import Scalings, certified_upper, lmi_matrix, structure_violation

MIXED = [[[-1, 0], [-1, 0], [1, 0], [1, 1]], [[-1, 0], [-1, 0], [-1, 0], [1, 0], [1, 0], [1, 1], [2, 2]]]
COMPLEX = [[[1, 0]] * 4, [[1, 0]] * 4 + [[2, 2], [2, 2]]]
NON_SQUARE = [[-1, 0], [2, 1], [1, 0], [1, 3]]


def _matrix(rng, structure):
    n, m = structure.matrix_shape
    return rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m))


def _ab13md(m, structure):
    sizes = np.array([b.rows for b in structure.blocks])
    kinds = np.array([1 if b.kind == "real" else 2 for b in structure.blocks])
    return slycot.ab13md(m, sizes, kinds)[0]


def _diagonal_scalings(structure, d, g):
    """D_L, D_R with d_i on block i, G with g_k at (column, row) of the k-th 1x1 real block."""
    rows = np.concatenate([np.full(r.stop - r.start, i) for i, r in enumerate(structure.row_slices())])
    cols = np.concatenate([np.full(c.stop - c.start, i) for i, c in enumerate(structure.col_slices())])
    real = [(r.start, c.start) for b, r, c in zip(structure.blocks, structure.row_slices(), structure.col_slices())
            if b.kind == "real"]
    n, m = structure.matrix_shape
    gm = np.zeros((m, n), dtype=complex)
    for (r, c), v in zip(real, g):
        gm[c, r] = v
    return Scalings(d_left=np.diag(np.asarray(d)[rows]).astype(complex),
                    d_right=np.diag(np.asarray(d)[cols]).astype(complex), g=gm)


@pytest.mark.parametrize("t", [0.0, 0.05])
def test_objective_gradient_matches_central_differences(t):
    """t = 0: lambda_max and its eigenvector gradient (at a random point the top eigenvalue is
    simple); t > 0 the smoothed maximum. At t = 0 sqrt(f) is the certified bound of those scalings."""
    structure = BlockStructure.from_blk(NON_SQUARE)
    rng = np.random.default_rng(8)
    m, objective = _matrix(rng, structure), SmoothedDG(structure)
    x = 0.3 * rng.standard_normal(objective.size)

    def f(v):
        value, grad = objective.value_and_gradient(v[None], m[None], t)
        return value[0], grad[0]

    value, grad = f(x)
    numeric = np.array([(f(x + 1e-6 * e)[0] - f(x - 1e-6 * e)[0]) / 2e-6 for e in np.eye(len(x))])
    assert np.abs(numeric - grad).max() <= 1e-6 * max(1.0, np.abs(grad).max())
    if t == 0.0:
        assert np.sqrt(value) == pytest.approx(certified_upper(m, objective.scalings_of(x)), rel=1e-12)


def test_osborne_is_the_textbook_iteration():
    structure = BlockStructure.from_blk(NON_SQUARE)
    m = _matrix(np.random.default_rng(2), structure)
    rows, cols = structure.row_slices(), structure.col_slices()
    b = np.array([[np.linalg.norm(m[r, c]) ** 2 for c in cols] for r in rows])
    np.fill_diagonal(b, 0.0)
    d2 = np.ones(len(rows))
    for _ in range(20):
        for i in range(len(rows)):
            d2[i] = np.sqrt((b[:, i] @ d2) / (b[i] @ (1.0 / d2)))
        d2 /= np.exp(np.mean(np.log(d2)))
    ours = np.array([abs(f[0, 0]) ** 2 for f in osborne_factors(m, structure)])
    assert np.allclose(ours, d2, rtol=1e-12)


@pytest.mark.parametrize("blk", COMPLEX + [[[1, 0], [2, 1], [1, 3]]])
def test_complex_bound_is_certified_and_matches_ab13md(blk):
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(21)
    for _ in range(4):
        m = _matrix(rng, structure)
        bound = complex_upper_bound(m, structure)
        assert bound.upper == certified_upper(m, bound.scalings)
        assert bound.upper <= complex_upper_bound(m, structure, optimise=False).upper
        if structure.matrix_shape[0] == structure.matrix_shape[1] and all(b.rows == b.cols for b in structure.blocks):
            assert bound.upper == pytest.approx(_ab13md(m, structure), rel=2e-7)


@pytest.mark.parametrize("blk", MIXED)
def test_mixed_bound_matches_ab13md(blk):
    """Last smoothed stage t = 1e-6 (fast_dg.TEMPERATURES): within 1e-6 of ab13md, certified, and
    the scalings commute with the structure."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(31)
    for _ in range(4):
        m = _matrix(rng, structure)
        fast = mu_bounds(m, structure)
        assert fast.upper_method == "mixed-DG" and fast.upper == certified_upper(m, fast.scalings)
        assert structure_violation(structure, fast.scalings) <= 1e-9 * np.abs(fast.scalings.d_right).max()
        assert fast.upper == pytest.approx(_ab13md(m, structure), rel=1e-6)
        cb = complex_upper_bound(m, structure, optimise=False)
        f = structure.block_diag(list(cb.factors), "left")
        m_tilde = f @ m @ np.linalg.inv(f) / cb.upper
        two_stages = certified_upper(m_tilde, fast_dg_scalings(m_tilde, structure, temperatures=(1e-2, 1e-4))) * cb.upper
        assert fast.upper <= two_stages * (1 + 1e-9) and two_stages <= fast.upper * (1 + 1e-4)


@pytest.mark.parametrize("blk", [MIXED[0], COMPLEX[0], NON_SQUARE, [[-2, 0], [1, 0], [2, 2]]])
def test_batch_equals_one_matrix_at_a_time_and_is_sound(blk):
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(41)
    ms = np.stack([_matrix(rng, structure) for _ in range(4)] + [np.zeros(structure.matrix_shape)])
    results = mixed_bounds_batch(ms, structure)
    assert len(results) == len(ms)
    for m, (upper, scalings) in zip(ms, results):
        assert upper == certified_upper(m, scalings)
        one = mu_bounds(m, structure, lower=mixed_lower_bound(m, structure))
        assert one.lower <= upper * (1 + 1e-12)
        assert upper == pytest.approx(one.upper, rel=1e-6, abs=1e-12)
    assert results[-1][0] == 0.0


def test_batch_rejects_bad_input():
    structure = BlockStructure.from_blk(MIXED[0])
    assert mixed_bounds_batch(np.zeros((0, 4, 4)), structure) == []
    with pytest.raises(BadInputError):
        mixed_bounds_batch(np.zeros((4, 4)), structure)
    with pytest.raises(BadInputError):
        mixed_bounds_batch(np.zeros((2, 3, 4)), structure)
    bad = np.zeros((2, 4, 4), dtype=complex)
    bad[1, 0, 0] = np.nan
    with pytest.raises(BadInputError, match="NaN"):
        mixed_bounds_batch(bad, structure)


@pytest.mark.parametrize("blk", [[[1, 0]] * 4, [[2, 0], [1, 0], [2, 3], [1, 1]]])
def test_compiled_power_iteration_equals_the_python_reference(blk):
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(51)
    m = _matrix(rng, structure)
    for iterations in (1, 7, 60):
        b = rng.standard_normal(m.shape[1]) + 1j * rng.standard_normal(m.shape[1])
        b /= np.linalg.norm(b)
        delta, b_out = lower._power_iteration(m, structure, b, iterations)
        delta_ref, b_ref = lower._power_iteration_python(m, structure, b, iterations)
        assert np.abs(delta - delta_ref).max() <= 1e-12 and np.abs(b_out - b_ref).max() <= 1e-12


REPEATED = [[-2, 0], [2, 0], [2, 1], [-1, 0]]
DATA = np.load(Path(__file__).parents[1] / "tuning" / "data" / "default_loop_M.npz")


@pytest.mark.parametrize("blk", [REPEATED, [[2, 0], [1, 0], [2, 2]]])
def test_repeated_scalar_bounds_are_certified(blk):
    """Complex D bound and mixed D-G bound with repeated scalars (full Hermitian D = F^*F and G blocks)."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(71)
    for _ in range(3):
        m = _matrix(rng, structure)
        bound = complex_upper_bound(m, structure)
        assert bound.upper == certified_upper(m, bound.scalings)
        assert bound.upper <= complex_upper_bound(m, structure, optimise=False).upper
        result = mu_bounds(m, structure)
        assert result.upper == certified_upper(m, result.scalings) and result.lower <= result.upper
        assert result.upper <= bound.upper
        assert structure_violation(structure, result.scalings) <= 1e-9 * np.abs(result.scalings.d_right).max()


@pytest.mark.parametrize("gains", [0, 1])
def test_batch_on_the_default_loop_equals_one_matrix_at_a_time(gains):
    """The default loop's responses (tests/tuning/data/README.md; repeated real scalar): one batched
    call against ``mu_bounds`` matrix by matrix, both certified. Each stops near the minimiser of
    the last stage t = 1e-6, about 1.5 t above the D-G optimum, from different Osborne starts
    (8 and 20 sweeps), so they differ by a few 1e-7 at most: 1e-6 relative is asserted."""
    structure = BlockStructure.from_blk(DATA["blk"].tolist())
    ms = DATA["Ms"][gains][::6]
    for m, (upper, scalings) in zip(ms, mixed_bounds_batch(ms, structure)):
        assert upper == certified_upper(m, scalings)
        one = mu_bounds(m, structure)
        assert upper == pytest.approx(one.upper, rel=1e-6)


def test_mixed_lower_bound_with_a_non_square_block_before_a_real_one():
    """Regression: the relaxation's real entries were read off Delta's main diagonal, which is
    wrong (and out of range) when a non-square full block precedes a real block."""
    structure = BlockStructure.from_blk(REPEATED)
    rng = np.random.default_rng(72)
    for _ in range(3):
        m = _matrix(rng, structure)
        low = mixed_lower_bound(m, structure)
        assert low.perturbation is not None and 0.0 < low.lower
        assert lower.verify_witness(m, structure, low.perturbation, rtol=1e-7)
        assert low.lower <= mu_bounds(m, structure, lower=low).upper * (1 + 1e-12)


def test_dg_optimum_at_singular_d_is_still_certified_tightly():
    """[[-2,0],[2,1]], seed 1171 (found by hypothesis): both optimisers drive D_R to singular
    (the D-G infimum is not attained); the regularised scalings D + eps I certify a bound at the
    verified lower bound instead of falling back to the merely balanced complex bound (3.8 vs 1.83)."""
    structure = BlockStructure.from_blk([[-2, 0], [2, 1]])
    rng = np.random.default_rng(1171)
    n, m_cols = structure.matrix_shape
    m = rng.standard_normal((n, m_cols)) + 1j * rng.standard_normal((n, m_cols))
    result = mu_bounds(m, structure)
    assert result.upper == certified_upper(m, result.scalings)
    assert result.lower <= result.upper <= result.lower * (1 + 1e-6)


def test_ill_conditioned_d_right_is_re_verified_on_the_lmi_matrix():
    """With cond(D_R) ~ 1e20 the pencil's eigenvalue is unreliable; the returned level must
    satisfy the LMI (standard Hermitian eigenvalue solve) and stay above the verified lower bound."""
    structure = BlockStructure.from_blk([[-1, 0], [-1, 0], [1, 0], [1, 1]])
    rng = np.random.default_rng(5)
    m = _matrix(rng, structure)
    scalings = _diagonal_scalings(structure, [1.0, 1e-20, 3.0, 0.5], rng.standard_normal(2))
    value = certified_upper(m, scalings)
    t = 1.0 / np.sqrt(np.diag(scalings.d_right).real)  # congruence: the sign of the LMI is kept
    assert np.linalg.eigvalsh(t[:, None] * lmi_matrix(m, scalings, value) * t[None, :]).max() <= 0.0
    assert value >= mixed_lower_bound(m, structure).lower
