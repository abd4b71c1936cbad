"""Exact power-of-two input/output scaling of M that conditions the (G)KYP LMI.

The mixed-mu LMI is invariant under scalings commuting with the structure, but the solver is not:
a closed loop whose frequency response has sigma_max(M) ~ 3e3 while mu(M) ~ 0.9 needs D_i spread
over ~1e7 under the normalisation D_i >= I, and Clarabel then stops at "optimal_inaccurate" or
returns a slack that wrongly looks infeasible. Scaling the block channels first removes that spread:

    M' = S_L M S_R^-1,  S_L = diag(s_i I_{n_i}),  S_R = diag(s_i I_{m_i}),  s_i = 2^{k_i},

i.e. B' = B S_R^-1, C' = S_L C, D' = S_L D S_R^-1 (exact in floating point: powers of two). With
T = diag(I_x, S_R^-1), E' = E T and F' = diag(S_L, S_R) F T, so for any P, Q the KYP matrix obeys

    L'(P, Q, D', G') = T^T L(P, Q, D, G) T,   D_i = s_i^2 D'_i,  G_i = s_i^2 G'_i

(S_L D'_L S_L = D_L and S_R G' S_L = G because each block's scaling is a scalar times the identity
on that block). L' < 0 iff L < 0 (congruence). The multipliers are mapped back exactly (times
4^{k_i}) and the exact checker re-proves them on the unscaled system of the certificate, so this
transformation is a conditioning device only and is not part of the certified data.

The exponents k_i come from Osborne's block balancing (robust_pi.mu.complex_bound.osborne_factors,
the complex-D scaling heuristic) of M at the frequencies of interest, averaged in log2, rounded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import osborne_factors


#: |k_i| at most this (s_i^2 = 4^k_i stays far from float overflow and underflow).
MAX_EXPONENT = 60


@dataclass(frozen=True, kw_only=True)
class IoScaling:
    """Per-block exponents k_i: s_i = 2^{k_i}."""

    exponents: tuple[int, ...]

    @property
    def identity(self) -> bool:
        return all(k == 0 for k in self.exponents)

    def left_right(self, structure: BlockStructure) -> tuple[np.ndarray, np.ndarray]:
        """The diagonals of S_L (length sum n_i, M's rows) and S_R (length sum m_i, M's columns)."""
        s = [2.0 ** k for k in self.exponents]
        left = np.concatenate([np.full(b.cols, v) for b, v in zip(structure.blocks, s)])
        right = np.concatenate([np.full(b.rows, v) for b, v in zip(structure.blocks, s)])
        return left, right

    def system(self, B: np.ndarray, C: np.ndarray, D: np.ndarray, structure: BlockStructure):
        """(B', C', D') = (B S_R^-1, S_L C, S_L D S_R^-1), exact (powers of two)."""
        left, right = self.left_right(structure)
        return B / right, left[:, None] * C, left[:, None] * D / right

    def matrix(self, M: np.ndarray, structure: BlockStructure) -> np.ndarray:
        """S_L M S_R^-1 of a frequency response."""
        left, right = self.left_right(structure)
        return left[:, None] * M / right

    def unscale(self, blocks: tuple, structure: BlockStructure) -> tuple:
        """D_i or G_i of the scaled problem -> of the original one (times 4^{k_i}, exact)."""
        return tuple(None if b is None else b * 4.0 ** k for b, k in zip(blocks, self.exponents))


def osborne_scaling(responses, structure: BlockStructure) -> IoScaling:
    """Exponents from the log2-average of Osborne's block factors of the given M(lambda)'s,
    normalised so the last block (the performance block, if any) keeps k = 0."""
    logs = []
    for M in responses:
        if not np.all(np.isfinite(M)):
            continue
        factors = osborne_factors(M, structure)
        logs.append([float(np.log2(abs(f[0, 0]))) for f in factors])
    if not logs:
        return IoScaling(exponents=tuple(0 for _ in structure.blocks))
    mean = np.mean(np.array(logs), axis=0)
    mean = np.clip(mean - mean[-1], -MAX_EXPONENT, MAX_EXPONENT)
    return IoScaling(exponents=tuple(int(np.rint(v)) for v in mean))
