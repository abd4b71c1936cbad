"""Block structures in mussv's BLK convention (docs/formats.md §mu-problem)."""

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.mu.blocks import Block, BlockStructure


def test_shapes_and_slices_follow_blk_convention():
    s = BlockStructure.from_blk([[-2, 0], [1, 0], [2, 3]])
    assert s.delta_shape == (5, 6)
    assert s.matrix_shape == (6, 5)
    assert [sl.stop - sl.start for sl in s.row_slices()] == [2, 1, 3]
    assert [sl.stop - sl.start for sl in s.col_slices()] == [2, 1, 2]
    assert s.to_blk() == [[-2, 0], [1, 0], [2, 3]]
    assert s.has_real and not s.all_real


@pytest.mark.parametrize("rows, match", [
    ([[-2, 3]], "real full block"),
    ([[0, 0]], "zero-size"),
    ([[2, -1]], "zero-size"),
    ([[1.5, 0]], "integers"),
    ([["1", 0]], "integers"),
    ([[True, 0]], "integers"),
    ([[1, 0, 0]], r"expected \[a, b\]"),
    ([], "non-empty"),
    ("blocks", "non-empty"),
])
def test_malformed_blocks_are_rejected_with_key(rows, match):
    with pytest.raises(BadInputError, match=match) as info:
        BlockStructure.from_blk(rows, source="p.json")
    assert "p.json" in str(info.value)


def test_check_matrix_shape_and_finiteness():
    s = BlockStructure.from_blk([[1, 0], [2, 1]])
    assert s.check_matrix(np.ones((2, 3))).dtype == complex
    with pytest.raises(BadInputError, match=r"shape \(2, 3\)"):
        s.check_matrix(np.ones((3, 2)), "p.json")
    bad = np.ones((2, 3))
    bad[0, 0] = np.nan
    with pytest.raises(BadInputError, match="NaN or Inf"):
        s.check_matrix(bad, "p.json")


def test_random_delta_is_structured_with_unit_blocks():
    s = BlockStructure.from_blk([[-2, 0], [1, 0], [2, 3]])
    delta = s.random_delta(np.random.default_rng(1), norm=0.5)
    assert delta.shape == s.delta_shape
    real = delta[0:2, 0:2]
    assert np.allclose(real, real[0, 0] * np.eye(2)) and abs(real[0, 0].imag) == 0
    assert abs(abs(delta[2, 2]) - 0.5) < 1e-12
    assert abs(np.linalg.norm(delta[3:5, 3:6], 2) - 0.5) < 1e-12
    assert np.count_nonzero(delta[0:2, 2:]) == 0


def test_scalings_commute_with_delta():
    """D_R Delta = Delta D_L for D assembled from d_pattern (the defining property)."""
    rng = np.random.default_rng(2)
    s = BlockStructure.from_blk([[-2, 0], [2, 0], [2, 3]])
    per_block = []
    for kind, k, _ in s.d_pattern():
        if kind == "full-hermitian":
            x = rng.standard_normal((k, k)) + 1j * rng.standard_normal((k, k))
            per_block.append(x @ x.conj().T + np.eye(k))
        else:
            per_block.append(np.array([[2.5]]))
    d_left, d_right = s.block_diag(per_block, "left"), s.block_diag(per_block, "right")
    delta = s.random_delta(rng)
    assert np.allclose(d_right @ delta, delta @ d_left)


def test_block_rejects_nonsquare_scalar():
    with pytest.raises(BadInputError, match="square"):
        Block(kind="real", rows=2, cols=3)
