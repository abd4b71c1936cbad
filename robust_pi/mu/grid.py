"""D-G scalings of a whole frequency grid at once and the bound they prove, per frequency.

For D ≻ 0 commuting with the structure and Hermitian G on the real blocks, β² = λ_max of the
Hermitian-definite pencil (H, D_R), H = M* D_L M + j(G M − M* G*), bounds μ(M) (Fan, Tits & Doyle,
IEEE TAC 36(1), 1991; the single-matrix form is ``scalings.certified_upper``). ``scaled_bound``
evaluates it for a stack of matrices; the grid D/G steps (``grid_dstep``, ``grid_lmi``) report
only values computed by it, so whatever their optimisers return, each bound is valid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.osborne import block_factors


@dataclass(frozen=True, kw_only=True)
class GridScalings:
    d_left: np.ndarray     # (N, Σn, Σn)
    d_right: np.ndarray    # (N, Σm, Σm)
    g: np.ndarray          # (N, Σm, Σn)
    upper: np.ndarray      # (N,) verified upper bounds for the matrices they were fitted to
    fallbacks: int         # frequencies where the LMI was not solved to "optimal" (Osborne D used)


def scaled_bound(Ms: np.ndarray, dl: np.ndarray, dr: np.ndarray, g: np.ndarray) -> np.ndarray:
    """β_k = sqrt λ_max(H_k, D_R,k), H = M* D_L M + j(G M − M* G*): the bound these scalings prove
    (+∞ where D_R is not positive definite)."""
    gm = g @ Ms
    H = np.conj(np.swapaxes(Ms, 1, 2)) @ dl @ Ms + 1j * (gm - np.conj(np.swapaxes(gm, 1, 2)))
    out = np.full(Ms.shape[0], np.inf)
    ok = np.linalg.eigvalsh(dr)[:, 0] > 0.0
    Li = np.linalg.inv(np.linalg.cholesky(dr[ok]))
    lam = np.linalg.eigvalsh(Li @ H[ok] @ np.conj(np.swapaxes(Li, 1, 2)))[:, -1]
    out[ok] = np.sqrt(np.maximum(lam, 0.0))
    return out


def verified(Ms: np.ndarray, s: GridScalings) -> np.ndarray:
    """The bounds the scalings ``s`` prove for the matrices ``Ms`` (``scaled_bound``)."""
    return scaled_bound(Ms, s.d_left, s.d_right, s.g)


def pick(a: GridScalings, b: GridScalings) -> GridScalings:
    """Per frequency, the scalings with the lower verified bound."""
    take = b.upper < a.upper
    sel = lambda x, y: np.where(take[:, None, None], y, x)  # noqa: E731
    return GridScalings(d_left=sel(a.d_left, b.d_left), d_right=sel(a.d_right, b.d_right), g=sel(a.g, b.g),
                        upper=np.where(take, b.upper, a.upper), fallbacks=b.fallbacks)


def osborne(M: np.ndarray, structure: BlockStructure, sweeps: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Osborne's per-block factors (``osborne.block_factors``) spread over M's rows and columns:
    the rows of block i are scaled by f_i, the columns of block j by 1/f_j."""
    f = block_factors(M, structure, sweeps)
    rows, cols = structure.row_slices(), structure.col_slices()
    return (np.concatenate([np.full(r.stop - r.start, fi) for r, fi in zip(rows, f)]),
            np.concatenate([np.full(c.stop - c.start, fi) for c, fi in zip(cols, f)]))


def osborne_scalings(Ms: np.ndarray, structure: BlockStructure) -> GridScalings:
    """The Osborne-balanced complex D-scaling with G = 0 at every frequency (valid, loose)."""
    fs = [osborne(M, structure) for M in Ms]
    dl = np.array([np.diag(fl**2).astype(complex) for fl, _ in fs])
    dr = np.array([np.diag(fr**2).astype(complex) for _, fr in fs])
    g = np.zeros((Ms.shape[0], Ms.shape[2], Ms.shape[1]), dtype=complex)
    return GridScalings(d_left=dl, d_right=dr, g=g, upper=scaled_bound(Ms, dl, dr, g), fallbacks=0)
