"""The compiled (numba) diagonal-D path against the Python reference path and slycot's ab13md:
objective and gradient, Osborne balancing, the complex and mixed bounds, and the batch entry."""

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
from robust_pi.mu.jit.bound import diagonal_layout, general_layout
from robust_pi.mu.jit.general import general_objective
from robust_pi.mu.jit.kernels import smoothed_objective
from robust_pi.mu import lower
from robust_pi.mu.mixed_lower import mixed_lower_bound
from robust_pi.mu.scalings import certified_upper, lmi_matrix, structure_violation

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


@pytest.mark.parametrize("blk", [MIXED[1], NON_SQUARE])
def test_compiled_objective_equals_the_python_reference(blk):
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(4)
    m, layout, reference = _matrix(rng, structure), diagonal_layout(structure), SmoothedDG(structure)
    for _ in range(3):
        x = 0.3 * rng.standard_normal(reference.size)
        value, grad = smoothed_objective(x, m, layout.row_block, layout.col_block, layout.g_rows, layout.g_cols,
                                         layout.blocks, 0.05)
        ref_value, ref_grad = (v[0] for v in reference.value_and_gradient(x[None], m[None], 0.05))
        assert value == pytest.approx(ref_value, rel=1e-12)
        assert np.abs(grad - ref_grad).max() <= 1e-10 * np.abs(ref_grad).max()


def test_unsmoothed_gradient_matches_central_differences():
    """t = 0: lambda_max and its eigenvector gradient (at a random point the top eigenvalue is simple)."""
    structure = BlockStructure.from_blk(NON_SQUARE)
    rng = np.random.default_rng(8)
    m, layout = _matrix(rng, structure), diagonal_layout(structure)
    x = 0.3 * rng.standard_normal(layout.blocks + len(layout.g_rows))
    args = (m, layout.row_block, layout.col_block, layout.g_rows, layout.g_cols, layout.blocks, 0.0)
    value, grad = smoothed_objective(x, *args)
    numeric = np.array([(smoothed_objective(x + 1e-6 * e, *args)[0] - smoothed_objective(x - 1e-6 * e, *args)[0]) / 2e-6
                        for e in np.eye(len(x))])
    assert np.abs(numeric - grad).max() <= 1e-6 * max(1.0, np.abs(grad).max())
    assert np.sqrt(value) == pytest.approx(certified_upper(m, layout.scalings(np.exp(2 * x[:layout.blocks]),
                                                                           x[layout.blocks:], structure.matrix_shape)),
                                           rel=1e-12)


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
    compiled = np.array([abs(f[0, 0]) ** 2 for f in osborne_factors(m, structure)])
    assert np.allclose(compiled, d2, rtol=1e-12)


@pytest.mark.parametrize("blk", COMPLEX + [[[1, 0], [2, 1], [1, 3]]])
def test_compiled_complex_bound_matches_reference_and_ab13md(blk):
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(21)
    for _ in range(4):
        m = _matrix(rng, structure)
        fast, ref = complex_upper_bound(m, structure), complex_upper_bound(m, structure, compiled=False)
        assert fast.upper == certified_upper(m, fast.scalings)
        assert fast.upper <= ref.upper * (1 + 1e-7)
        assert fast.upper >= ref.upper * (1 - 1e-7)
        if structure.matrix_shape[0] == structure.matrix_shape[1] and all(b.rows == b.cols for b in structure.blocks):
            assert fast.upper == pytest.approx(_ab13md(m, structure), rel=1e-7)


@pytest.mark.parametrize("blk", MIXED)
def test_compiled_mixed_bound_matches_ab13md_and_beats_the_python_path(blk):
    """Default (compiled, last stage t = 1e-6): within 1e-6 of ab13md; the Python reference path
    (two smoothed stages) is at most 1e-4 looser, and never tighter than the compiled result by
    more than rounding."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(31)
    for _ in range(4):
        m = _matrix(rng, structure)
        fast = mu_bounds(m, structure)
        cb = complex_upper_bound(m, structure, optimise=False)
        assert fast.upper_method == "mixed-DG" and fast.upper == certified_upper(m, fast.scalings)
        assert structure_violation(structure, fast.scalings) <= 1e-9 * np.abs(fast.scalings.d_right).max()
        assert fast.upper == pytest.approx(_ab13md(m, structure), rel=1e-6)
        f = structure.block_diag(list(cb.factors), "left")
        m_tilde = f @ m @ np.linalg.inv(f) / cb.upper
        python = fast_dg_scalings(m_tilde, structure, compiled=False)
        python_value = certified_upper(m_tilde, python) * cb.upper
        assert fast.upper <= python_value * (1 + 1e-9) and python_value <= fast.upper * (1 + 1e-4)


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
    assert diagonal_layout(structure) is None or results[-1][0] == 0.0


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


@pytest.mark.parametrize("blk", [REPEATED, [[-3, 0], [-2, 0], [1, 1]]])
def test_compiled_general_objective_equals_the_python_reference(blk):
    """Repeated scalars (full Hermitian D = F^*F and G blocks): jit.general vs smoothed_dg.SmoothedDG."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(61)
    m, reference = _matrix(rng, structure), SmoothedDG(structure)
    for t in (0.05, 1e-4):
        x = reference.identity() + 0.2 * rng.standard_normal(reference.size)
        value, grad = general_objective(x, m, general_layout(structure), t)
        ref_value, ref_grad = (v[0] for v in reference.value_and_gradient(x[None], m[None], t))
        assert value == pytest.approx(ref_value, rel=1e-12)
        assert np.abs(grad - ref_grad).max() <= 1e-10 * np.abs(ref_grad).max()


@pytest.mark.parametrize("blk", [REPEATED, [[2, 0], [1, 0], [2, 2]]])
def test_compiled_repeated_scalar_bounds_are_no_looser_than_the_python_path(blk):
    """Complex D bound and mixed D-G bound with repeated scalars: compiled vs the numpy reference (batched_bfgs.py),
    both certified on M (the compiled mixed path ends at t = 1e-6, the reference at 1e-4)."""
    structure = BlockStructure.from_blk(blk)
    rng = np.random.default_rng(71)
    for _ in range(3):
        m = _matrix(rng, structure)
        fast, ref = complex_upper_bound(m, structure), complex_upper_bound(m, structure, compiled=False)
        assert fast.upper == certified_upper(m, fast.scalings)
        assert ref.upper * (1 - 1e-6) <= fast.upper <= ref.upper * (1 + 1e-9)
        if not structure.has_real:
            continue
        cb = complex_upper_bound(m, structure, optimise=False)
        f_left, f_right = structure.block_diag(list(cb.factors), "left"), structure.block_diag(list(cb.factors), "right")
        m_tilde = f_left @ m @ np.linalg.inv(f_right) / cb.upper
        values = [certified_upper(m_tilde, fast_dg_scalings(m_tilde, structure, compiled=c)) for c in (True, False)]
        assert values[0] <= values[1] * (1 + 1e-9)
        result = mu_bounds(m, structure)
        assert result.upper == certified_upper(m, result.scalings) and result.lower <= result.upper
        assert structure_violation(structure, result.scalings) <= 1e-9 * np.abs(result.scalings.d_right).max()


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
    layout = diagonal_layout(structure)
    scalings = layout.scalings(np.array([1.0, 1e-20, 3.0, 0.5]), rng.standard_normal(2), structure.matrix_shape)
    value = certified_upper(m, scalings)
    t = 1.0 / np.sqrt(np.diag(scalings.d_right).real)  # congruence: the sign of the LMI is kept
    assert np.linalg.eigvalsh(t[:, None] * lmi_matrix(m, scalings, value) * t[None, :]).max() <= 0.0
    assert value >= mixed_lower_bound(m, structure).lower
