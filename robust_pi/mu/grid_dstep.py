"""The D/G step of D-K iteration without a conic solver: batched BFGS on the smoothed bound.

Per frequency, from start scalings (D⁰, G⁰) (the previous D-K iterate's, or Osborne's with
G = 0), the problem is posed in the start's balanced coordinates: with D⁰_i = F_i* F_i
(Cholesky; F = √d for 1×1 and full blocks) and F_L, F_R block-diagonal in the structure,
M̂ = F_L M F_R⁻¹ / b (b the start's verified bound) has μ(M̂) = μ(M)/b (F commutes with Δ) and
the start becomes D̂ = I, Ĝ = F_R⁻* G⁰ F_L⁻¹ / b. Scalings (D̂, Ĝ) for M̂ map back to
D_L = F_L* D̂_L F_L, D_R = F_R* D̂_R F_R, G = b F_R* Ĝ F_L, which prove the bound b·β̂ for M
(the pencil is congruent). ``smoothed_dg`` gives the smoothed objective and its gradient;
``batched_bfgs`` minimises it for decreasing temperatures (relative to β̂² ≈ 1), each
warm-started. The bound returned per frequency is ``grid.scaled_bound`` of the mapped-back
scalings on the original M, and never worse than the start's (the better one is kept).
"""

from __future__ import annotations

import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.optim.batched_bfgs import batched_bfgs
from robust_pi.mu.grid import GridScalings, osborne_scalings, pick, scaled_bound
from robust_pi.mu.smoothed_dg import SmoothedDG, stage_gtol

TEMPERATURES = (1e-2, 1e-4)


def fast_dg_step(Ms: np.ndarray, structure: BlockStructure, warm: GridScalings | None = None, *,
                 temperatures: tuple[float, ...] = TEMPERATURES, max_iter: int = 40) -> GridScalings:
    """Scalings for each M_k in ``Ms`` (N, Σn, Σm) with verified bounds (module docstring)."""
    start = osborne_scalings(Ms, structure)
    if warm is not None:
        start = pick(start, GridScalings(d_left=warm.d_left, d_right=warm.d_right, g=warm.g,
                                          upper=scaled_bound(Ms, warm.d_left, warm.d_right, warm.g), fallbacks=0))
    ok = np.isfinite(start.upper) & (start.upper > 0)
    if not np.any(ok):
        return start
    layout = SmoothedDG(structure)
    f_left, f_right = _factors(start.d_right[ok], structure)
    b = start.upper[ok]
    m_hat = f_left @ Ms[ok] @ np.linalg.inv(f_right) / b[:, None, None]
    g_hat = np.conj(np.swapaxes(np.linalg.inv(f_right), 1, 2)) @ start.g[ok] @ np.linalg.inv(f_left) / b[:, None, None]
    X = layout.start([None if not real else g_hat[:, cs, rs] for (k, real, rs, cs, *_) in layout.parts])
    X = np.repeat(X, len(b), axis=0) if len(X) == 1 < len(b) else X   # no real block: D = I, one row per matrix
    for t in temperatures:
        X, _ = batched_bfgs(lambda x, rows: layout.value_and_gradient(x, m_hat[rows], t), X,
                            max_iter=max_iter, gtol=stage_gtol(t))
    dl_h, dr_h, g_h = layout.scalings(X)
    fLH, fRH = (np.conj(np.swapaxes(f, 1, 2)) for f in (f_left, f_right))
    dl, dr, g = (np.array(start.d_left), np.array(start.d_right), np.array(start.g))
    dl[ok], dr[ok] = fLH @ dl_h @ f_left, fRH @ dr_h @ f_right
    g[ok] = b[:, None, None] * (fRH @ g_h @ f_left)
    dl, dr = 0.5 * (dl + np.conj(np.swapaxes(dl, 1, 2))), 0.5 * (dr + np.conj(np.swapaxes(dr, 1, 2)))
    found = GridScalings(d_left=dl, d_right=dr, g=g, upper=scaled_bound(Ms, dl, dr, g), fallbacks=0)
    best = pick(start, found)
    return GridScalings(d_left=best.d_left, d_right=best.d_right, g=best.g, upper=best.upper, fallbacks=0)


def _factors(d_right: np.ndarray, structure: BlockStructure) -> tuple[np.ndarray, np.ndarray]:
    """Block-diagonal F_L (N, Σn, Σn), F_R (N, Σm, Σm) with D_i = F_i* F_i per block of D_R."""
    n, m = structure.matrix_shape
    N = d_right.shape[0]
    f_left, f_right = np.zeros((N, n, n), dtype=complex), np.zeros((N, m, m), dtype=complex)
    for block, rs, cs in zip(structure.blocks, structure.row_slices(), structure.col_slices()):
        if block.is_scalar and block.rows > 1:
            d = d_right[:, cs, cs]
            f = np.conj(np.swapaxes(np.linalg.cholesky(0.5 * (d + np.conj(np.swapaxes(d, 1, 2)))), 1, 2))
            f_left[:, rs, rs], f_right[:, cs, cs] = f, f
        else:
            s = np.sqrt(d_right[:, cs.start, cs.start].real)
            f_left[:, rs, rs] = s[:, None, None] * np.eye(rs.stop - rs.start)
            f_right[:, cs, cs] = s[:, None, None] * np.eye(cs.stop - cs.start)
    return f_left, f_right
