"""Fast mixed D-G upper bound without a conic solver: quasi-Newton on the generalised eigenvalue.

For D_i > 0 (commuting with the structure) and Hermitian G_i on the real blocks, the smallest
beta satisfying the Fan-Tits-Doyle LMI (scalings.py) is beta(D, G)^2 = lambda_max of the
Hermitian-definite pencil (A, B) = (M^* D_L M + j(G M - M^* G^*), D_R). Any D, G give a valid
bound, so this path is sound whatever the optimiser does: the value returned is recomputed by
``certified_upper`` on the original M.

lambda_max is not smooth where eigenvalues coalesce (typical at the optimum with real blocks),
so BFGS minimises the log-sum-exp surrogate f_t = t log sum_k exp(lambda_k / t) >= lambda_max
(Nesterov, Math. Program. 103, 2005) for a decreasing sequence of t, each warm-started. With
B-orthonormal eigenvectors X (X^* D_R X = I), Y = M X and softmax weights w_k, the derivative is
df = sum_k w_k x_k^* (dA - lambda_k dB) x_k, i.e. per block
  dD_i: Re tr((Y_i W Y_i^* - X_i W Lambda X_i^*) dD_i) (Y_i rows of block i, X_i its columns),
  dG_i: Re tr(j(P_i - P_i^*) dG_i), P_i = Y_i W X_i^*      (W = diag(w)).
Parameters: D_i = exp(2 a_i) for 1x1 and full blocks, D_i = F_i^* F_i (F_i complex k x k, full
Hermitian D) for k x k repeated scalars; G_i Hermitian k x k (full blocks for repeated reals).
M is pre-balanced by the complex-bound factors and normalised, as in mixed_bound.py.
The objective is smoothed_dg.SmoothedDG (with a batch axis; the packing is its docstring's),
minimised by optim/batched_bfgs.py (a batch of one here; ``bounds.mixed_bounds_batch`` hands it a whole
stack of matrices through grid_dstep.py).
"""

from __future__ import annotations

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.optim.batched_bfgs import batched_bfgs
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import ComplexBound
from robust_pi.mu.mixed_bound import MixedBound, map_back
from robust_pi.mu.scalings import Scalings, certified_upper, well_conditioned
from robust_pi.mu.smoothed_dg import SmoothedDG, stage_gtol

#: smoothing temperatures (relative to the normalised level 1), each stage warm-started from the
#: last: the bound at the optimum of f_t is ~1.5 t above the D-G optimum on random 4x4..16x16
#: cases (a cluster of eigenvalues coalesces there), so the last stage 1e-6 gives ~2e-7
TEMPERATURES = (1e-2, 1e-4, 1e-6)
#: relative shifts tried when the optimised D_R is ill-conditioned (fast_mixed_bound)
REGULARISATION = (1e-10, 1e-8, 1e-6)


def fast_dg_scalings(m_tilde: np.ndarray, structure: BlockStructure, *, max_iter: int = 100,
                     temperatures: tuple[float, ...] = TEMPERATURES) -> Scalings:
    """D, G for the (pre-balanced, normalised) matrix ``m_tilde`` found by BFGS (optim/batched_bfgs.py, a
    batch of one) on f_t of smoothed_dg.py for each t of ``temperatures`` in turn from D = I, G = 0
    (t = 0 is lambda_max itself). Only a candidate: callers certify it with ``certified_upper``."""
    layout = SmoothedDG(structure)
    ms, X = m_tilde[None], layout.identity()[None]
    for t in temperatures:
        X, _ = batched_bfgs(lambda x, rows: layout.value_and_gradient(x, ms[rows], t), X,
                            max_iter=max_iter, gtol=stage_gtol(t))
    return layout.scalings_of(X[0])


def fast_mixed_bound(m: np.ndarray, structure: BlockStructure, complex_bound: ComplexBound) -> MixedBound:
    """Certified mixed bound from the fast path: M is balanced by the complex-bound factors and
    normalised by its value (as in mixed_bound.py), the BFGS scalings are mapped back and the
    bound is ``certified_upper`` on the original M; never worse than the complex bound. If the
    optimised D_R is ill-conditioned, D + eps I (REGULARISATION) is certified too and the best kept."""
    scale = complex_bound.upper
    best = MixedBound(upper=scale, scalings=complex_bound.scalings, bracket_low=0.0, solves=0)
    if scale <= 0.0:
        return best
    f_left = structure.block_diag(list(complex_bound.factors), "left")
    f_right = structure.block_diag(list(complex_bound.factors), "right")
    m_tilde = f_left @ np.linalg.solve(f_right.T, m.T).T / scale
    scalings = map_back(fast_dg_scalings(m_tilde, structure), f_left, f_right, scale)
    for eps in (0.0, *REGULARISATION):  # the shifted candidates only while D_R is ill-conditioned
        candidate = scalings if eps == 0.0 else _regularised(scalings, eps)
        try:
            value = certified_upper(m, candidate)
        except NumericalFailure:  # D_R numerically singular: these scalings prove nothing
            continue
        if value < best.upper:
            best = MixedBound(upper=value, scalings=candidate, bracket_low=0.0, solves=0)
        if well_conditioned(candidate.d_right):
            break
    return best


def _regularised(s: Scalings, eps: float) -> Scalings:
    """D + eps |D| I on both sides (still commuting with the structure, and positive definite),
    for optima approached with D_R singular (the D-G infimum is then not attained)."""
    shift = eps * float(np.abs(s.d_right).max())
    return Scalings(d_left=s.d_left + shift * np.eye(s.d_left.shape[0]),
                    d_right=s.d_right + shift * np.eye(s.d_right.shape[0]), g=s.g)
