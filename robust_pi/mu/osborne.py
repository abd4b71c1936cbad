"""Osborne's balancing of the block-norm matrix: the one implementation in robust_pi.

For M partitioned by the structure into blocks M_ij (rows of block i, columns of block j) and
B_ij = ||M_ij||_F^2, per-block factors f (rows of block i scaled by f_i, columns of block j by
1/f_j) that minimise sum_{i != j} B_ij f_i^2 / f_j^2 are found by Gauss-Seidel sweeps of the
stationarity condition (Osborne, J. ACM 7, 1960):

    f_i^4 = sum_{j != i} B_ji f_j^2 / sum_{j != i} B_ij / f_j^2,

then normalised to geometric mean 1 (the objective is invariant under a common factor, so the
normalisation does not change the sweeps' result, only its scale). D_i = f_i^2 is the classical
start of the complex D-scaling bound mu(M) <= sigma_max(F_L M F_R^{-1}) (Packard & Doyle,
Automatica 29(1), 1993). Callers: the grid D/G steps (``grid.osborne``), the complex bound
(``complex_bound.osborne_factors``)
and the certificate's power-of-two channel scaling.
"""

from __future__ import annotations

import numpy as np

from robust_pi.mu.blocks import BlockStructure


def block_factors(M: np.ndarray, structure: BlockStructure, sweeps: int) -> np.ndarray:
    """f per block of ``structure`` after ``sweeps`` Gauss-Seidel sweeps (module docstring)."""
    rows, cols = structure.row_slices(), structure.col_slices()
    B = np.array([[np.linalg.norm(M[r, c]) for c in cols] for r in rows]) ** 2 + 1e-300
    f = np.ones(len(rows))
    for _ in range(sweeps):
        for i in range(len(f)):
            num = sum(B[j, i] * f[j] ** 2 for j in range(len(f)) if j != i)
            den = sum(B[i, j] / f[j] ** 2 for j in range(len(f)) if j != i)
            if num > 0 and den > 0:
                f[i] = (num / den) ** 0.25
    f /= np.exp(np.mean(np.log(f)))
    return f
