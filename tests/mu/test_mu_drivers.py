"""The two D-G drivers (docs/architecture.md §optimisers) on the same compiled objective give the same
certified bound: the numba driver of mu/jit/bfgs.py (``compiled_general``) and the numpy driver
``batched_bfgs`` of the D-K grid step, on the default loop's responses (tests/tuning/data/README.md).

Tolerance: each driver stops near the minimiser of the last smoothed stage t = 1e-6, whose bound is
about 1.5 t above the D-G optimum (jit/bound.py, MIXED_TEMPERATURES), so two runs differ by a
few 1e-7 at most; 1e-6 relative is asserted."""

from pathlib import Path

import numpy as np
import pytest

from robust_pi.mu.batched_bfgs import batched_bfgs
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import complex_upper_bound
from robust_pi.mu.jit.bound import MAX_ITER, MIXED_TEMPERATURES, compiled_general, general_layout
from robust_pi.mu.jit.general import general_objective
from robust_pi.mu.scalings import certified_upper
from robust_pi.mu.smoothed_dg import SmoothedDG

DATA = np.load(Path(__file__).parents[1] / "tuning" / "data" / "default_loop_M.npz")


def _balanced(m: np.ndarray, structure: BlockStructure) -> np.ndarray:
    cb = complex_upper_bound(m, structure, optimise=False)
    f_left = structure.block_diag(list(cb.factors), "left")
    f_right = structure.block_diag(list(cb.factors), "right")
    return np.ascontiguousarray(f_left @ m @ np.linalg.inv(f_right) / cb.upper)


def _numpy_driver(ms: np.ndarray, layout: SmoothedDG, lay: tuple) -> np.ndarray:
    X = np.tile(layout.identity(), (len(ms), 1))
    for t in MIXED_TEMPERATURES:
        def fun(x, rows, t=t):
            values, grads = zip(*(general_objective(np.ascontiguousarray(xi), ms[k], lay, t) for xi, k in zip(x, rows)))
            return np.array(values), np.array(grads)
        X, _ = batched_bfgs(fun, X, max_iter=MAX_ITER, gtol=1e-3 * t)
    return X


@pytest.mark.parametrize("gains", [0, 1])
def test_numba_and_numpy_drivers_certify_the_same_bound(gains):
    structure = BlockStructure.from_blk(DATA["blk"].tolist())
    ms = np.stack([_balanced(m, structure) for m in DATA["Ms"][gains][::6]])
    layout, lay = SmoothedDG(structure), general_layout(structure)
    numpy_x = _numpy_driver(ms, layout, lay)
    for m, x in zip(ms, numpy_x):
        numba_x = compiled_general(m, lay, layout.identity(), MIXED_TEMPERATURES, MAX_ITER)
        assert numba_x is not None
        numba_bound = certified_upper(m, layout.scalings_of(numba_x))
        numpy_bound = certified_upper(m, layout.scalings_of(x))
        assert numba_bound <= 1.0 + 1e-12 and numpy_bound <= 1.0 + 1e-12   # never above the balanced start
        assert numpy_bound == pytest.approx(numba_bound, rel=1e-6)
