"""Robust stability over a union of cells (robust_pi.uncertain.weighting.cells): design and one certificate.

The union of the cells' uncertain plants is robustly stable under the PI iff every cell's loop is.
For the closed loops M_i(z) (Delta channels of cell i only, ``pipeline.closed_loop_matrices`` with
performance=False) the block-diagonal system M = diag(M_1, ..., M_m) with the block structure
diag(Delta_1, ..., Delta_m) has det(I - M Delta) = prod_i det(I - M_i Delta_i) at every frequency, so
mu_Delta(M) = max_i mu_Delta_i(M_i) and a certificate of mu(M) < beta at every frequency (GKYP cover,
exact re-check: robust_pi.certificate) proves mu(M_i) < beta for every cell at once. The stacked
system is an ordinary certificate subject (kind robust-stability), checked by the same solver-free
checker; which cell owns which channels is in ``claim.uncertainty`` (names ``cell<i>.<name>``) and
the cells' ranges in ``system.source.uncertain_plant``.

Design: ``robust-stability-max-kp`` (migo.py) with the grid peak of mu_RS taken as the largest over
the cells and the corner loops of every cell stable.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.linalg import block_diag

from robust_pi.tuning.genplant import build_generalised_plant
from robust_pi.tuning.loop import uncertain_loop
from robust_pi.tuning.pipeline import TuneProblem, closed_loop_matrices, grid_mu
from robust_pi.tuning.stability import StabilityTest


def cell_problems(problem: TuneProblem, cells) -> tuple[TuneProblem, ...]:
    """One TuneProblem per cell: the cell's discrete plant in place of the problem's, same weights and grid."""
    w = problem.formulation.weights
    out = []
    for cell in cells:
        loop = uncertain_loop(cell.discrete, evidence=problem.loop.evidence)
        gp = build_generalised_plant(loop, w.performance, w.effort, w.uncertainty_scale)
        out.append(replace(problem, loop=loop, gp=gp,
                           stable=StabilityTest.of(loop.corners + (loop.nominal,), loop.period)))
    return tuple(out)


def union_rs_peak(problems, kp: float, ki: float) -> tuple[float, ...]:
    """Grid peak of the mu_RS upper bound of every cell (their maximum is the union's)."""
    return tuple(float(np.max(grid_mu(p, kp, ki, performance=False))) for p in problems)


def stacked_loop(problems, kp: float, ki: float):
    """(A, B, C, D, blocks, names) of diag(M_1, ..., M_m) (module docstring)."""
    parts = [closed_loop_matrices(p, kp, ki, performance=False) for p in problems]
    A, B, C, D = (block_diag(*[part[i] for part in parts]) for i in range(4))
    blocks = [list(b) for p in problems for b in p.gp.blk_uncertainty]
    names = [f"cell{i}.{name}" for i, p in enumerate(problems) for name in p.loop.names]
    return A, B, C, D, blocks, names


def certify_union(problems, kp: float, ki: float, beta: float, *, source: dict | None = None, eps: float = 1e-6):
    """Certificate of robust stability of every cell at level beta (raises NegativeVerdict / NumericalFailure)."""
    from robust_pi.certificate import CoverOptions, certify_cover
    from robust_pi.tuning.certify_gains import LOW_BAND_SPLITS

    A, B, C, D, blocks, names = stacked_loop(problems, kp, ki)
    return certify_cover(A, B, C, D, blocks, beta, dt=problems[0].gp.period, kind="robust-stability", names=names,
                         source=source, eps=eps, cover=CoverOptions(low_band_splits=LOW_BAND_SPLITS))
