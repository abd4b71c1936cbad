"""The two quasi-Newton drivers of the D-G bound on one compiled objective: what replacing one by the other costs.

    PYTHONPATH=. python benchmarks/bench_bfgs_drivers.py [--matrices 4] [--repeats 3] [--json]

The mixed D-G bound is minimised by the numba driver (robust_pi.mu.jit.bfgs.optimise: one matrix,
Armijo backtracking, the inverse Hessian carried from one temperature to the next, a relative
decrease stop) in ``mu_bounds``, ``mixed_bounds_batch`` and ``mu_sweep``, and by the numpy driver
(robust_pi.mu.batched_bfgs: a batch axis, every temperature from the identity, gradient-norm and
line-search stops) in the grid D/G step of D-K (robust_pi.mu.grid_dstep). Here both drive the same
compiled objective (robust_pi.mu.jit.general.general_objective, the packing of
robust_pi.mu.smoothed_dg.SmoothedDG) from D = I, G = 0 on the pre-balanced, normalised matrix of
fast_dg.fast_mixed_bound, with the compiled path's temperatures (1e-2, 1e-4, 1e-6) and 100
iterations per stage:

* "numba": ``compiled_general`` (the numba driver);
* "numpy, one": ``batched_bfgs`` on a batch of one matrix, the objective evaluated by the compiled kernel;
* "numpy, batch": ``batched_bfgs`` on all ``--matrices`` matrices at once (time per matrix).

Printed per structure: best-of-``--repeats`` milliseconds per matrix, and the largest relative
difference of the certified bound (``certified_upper`` of the scalings found) between the numpy
driver and the numba one. The first call of each kernel (compile or cache load) is excluded.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from robust_pi.mu.batched_bfgs import batched_bfgs
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import complex_upper_bound
from robust_pi.mu.jit.bound import MIXED_TEMPERATURES, MAX_ITER, compiled_general, general_layout
from robust_pi.mu.jit.general import general_objective
from robust_pi.mu.scalings import certified_upper
from robust_pi.mu.smoothed_dg import SmoothedDG

STRUCTURES = {
    "4x4 mixed": [[-1, 0], [-1, 0], [1, 0], [1, 1]],
    "8x8 mixed": [[-1, 0], [-1, 0], [-1, 0], [1, 0], [1, 0], [1, 1], [2, 2]],
    "6x5 heading (repeated real)": [[-1, 0], [-2, 0], [1, 1], [1, 2]],
}


def _balanced(m: np.ndarray, structure: BlockStructure) -> np.ndarray:
    """M~ = F_L M F_R^{-1} / s for the Osborne factors F and s = their bound (fast_dg.fast_mixed_bound)."""
    cb = complex_upper_bound(m, structure, optimise=False)
    f_left = structure.block_diag(list(cb.factors), "left")
    f_right = structure.block_diag(list(cb.factors), "right")
    return np.ascontiguousarray(f_left @ m @ np.linalg.inv(f_right) / cb.upper)


def _numba(ms: np.ndarray, layout: SmoothedDG, lay: tuple) -> np.ndarray:
    return np.array([compiled_general(m, lay, layout.identity(), MIXED_TEMPERATURES, MAX_ITER) for m in ms])


def _numpy(ms: np.ndarray, layout: SmoothedDG, lay: tuple) -> np.ndarray:
    X = np.tile(layout.identity(), (len(ms), 1))
    for t in MIXED_TEMPERATURES:
        def fun(x, rows, t=t):
            values, grads = zip(*(general_objective(np.ascontiguousarray(xi), ms[k], lay, t) for xi, k in zip(x, rows)))
            return np.array(values), np.array(grads)
        X, _ = batched_bfgs(fun, X, max_iter=MAX_ITER, gtol=1e-3 * t)
    return X


def _best_ms(fn, repeats: int, per: int) -> tuple[float, np.ndarray]:
    best, out = np.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return 1e3 * best / per, out


def run(matrices: int, repeats: int) -> dict:
    rng = np.random.default_rng(0)
    results = {}
    for name, blk in STRUCTURES.items():
        structure = BlockStructure.from_blk(blk)
        n, m = structure.matrix_shape
        ms = np.stack([_balanced(rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m)), structure)
                       for _ in range(matrices)])
        layout, lay = SmoothedDG(structure), general_layout(structure)
        _numba(ms[:1], layout, lay), _numpy(ms[:1], layout, lay)          # compile / load the kernels
        t_numba, x_numba = _best_ms(lambda: _numba(ms, layout, lay), repeats, matrices)
        t_one, x_one = _best_ms(lambda: np.concatenate([_numpy(ms[k:k + 1], layout, lay) for k in range(matrices)]),
                                repeats, matrices)
        t_batch, x_batch = _best_ms(lambda: _numpy(ms, layout, lay), repeats, matrices)
        bound = lambda X: np.array([certified_upper(mk, layout.scalings_of(x)) for mk, x in zip(ms, X)])  # noqa: E731
        ref = bound(x_numba)
        results[name] = {"numba_ms": t_numba, "numpy_one_ms": t_one, "numpy_batch_ms": t_batch,
                         "max_rel_bound_difference": float(max(np.abs(bound(x_one) / ref - 1).max(),
                                                               np.abs(bound(x_batch) / ref - 1).max()))}
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--matrices", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    results = run(args.matrices, args.repeats)
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f"{'structure':30s} {'numba ms':>9s} {'numpy one':>10s} {'numpy batch':>12s} {'max rel diff':>13s}")
    for name, r in results.items():
        print(f"{name:30s} {r['numba_ms']:9.2f} {r['numpy_one_ms']:10.2f} {r['numpy_batch_ms']:12.2f} "
              f"{r['max_rel_bound_difference']:13.2e}")


if __name__ == "__main__":
    main()
