"""Complex D-scaling upper bound: mu(M) <= inf_F sigma_max(F_L M F_R^{-1}).

F = blockdiag(F_i) commutes with the structure (F_R Delta = Delta F_L): a full block gets
f_i I, a repeated (real or complex) scalar block a full invertible k x k F_i, so D = F^* F is a
full Hermitian block (Packard & Doyle, Automatica 29(1), 1993). For any such F the
value sigma_max(F_L M F_R^{-1}) is an upper bound of mu (also of mixed mu: real blocks are a
subset of complex ones), so the optimiser needs no care for soundness: it is re-checked.

Algorithm: Osborne balancing of the block-norm matrix (start), then BFGS (optim/batched_bfgs.py, a
batch of one) on the parameters of F, minimising lambda_max(F_R^{-*} M^* F_L^* F_L M F_R^{-1}) =
sigma^2 of the scaled matrix (the objective of smoothed_dg.SmoothedDG without G), smoothed by
log-sum-exp at decreasing temperatures and then at t = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.optim.batched_bfgs import batched_bfgs
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.osborne import block_factors
from robust_pi.mu.scalings import Scalings, certified_upper
from robust_pi.mu.smoothed_dg import SmoothedDG

_LOG_CLIP = 30.0
#: smoothing temperatures of the D optimisation (relative to the start's λ_max = 1; 0 is λ_max itself)
TEMPERATURES = (1e-2, 1e-4, 1e-6, 0.0)


@dataclass(frozen=True, kw_only=True)
class ComplexBound:
    """sigma_max of the scaled matrix for the returned F (``upper``), and the scalings D = F^*F."""

    upper: float
    scalings: Scalings
    factors: tuple[np.ndarray, ...]
    optimised: bool = True


def complex_upper_bound(m: np.ndarray, structure: BlockStructure, *, start: tuple[np.ndarray, ...] | None = None,
                        max_iter: int = 200, optimise: bool = True) -> ComplexBound:
    """Best D found by Osborne balancing then BFGS (optionally warm-started from ``start``);
    ``optimise=False`` stops after balancing (still a valid, usually looser, bound).
    ``upper`` is certified_upper on M of the returned scalings."""
    layout = _Layout(structure)
    factors = start if start is not None else osborne_factors(m, structure)
    if layout.size > 1 and optimise:
        x0 = layout.pack(factors)
        x = _optimised_d(m, structure, x0, max_iter)
        factors = layout.unpack(x if _sigma_max(x, m, layout) <= _sigma_max(x0, m, layout) else x0)
    scalings = factors_to_scalings(structure, factors)
    return ComplexBound(upper=certified_upper(m, scalings), scalings=scalings, factors=factors,
                        optimised=optimise or layout.size <= 1)


def osborne_factors(m: np.ndarray, structure: BlockStructure, sweeps: int = 20) -> tuple[np.ndarray, ...]:
    """Osborne's per-block factors f_i (robust_pi.mu.osborne) as F_i = f_i I (k x k for a k x k
    repeated scalar block, 1 x 1 otherwise)."""
    return tuple(v * np.eye(1 if not blk.is_scalar else blk.rows, dtype=complex)
                 for v, blk in zip(block_factors(m, structure, sweeps), structure.blocks))


def factors_to_scalings(structure: BlockStructure, factors: tuple[np.ndarray, ...]) -> Scalings:
    """D_i = F_i^* F_i assembled into D_L and D_R (G = 0)."""
    per_block = [f.conj().T @ f for f in factors]
    n, m = structure.matrix_shape
    return Scalings(d_left=structure.block_diag(per_block, "left"), d_right=structure.block_diag(per_block, "right"),
                    g=np.zeros((m, n), dtype=complex))


class _Layout:
    """Packing of the F_i into a real vector: log f_i for 1x1 factors, Re/Im entries for k x k."""

    def __init__(self, structure: BlockStructure):
        self.structure = structure
        self.sizes = [blk.rows if blk.is_scalar else 1 for blk in structure.blocks]
        self.size = sum(1 if k == 1 else 2 * k * k for k in self.sizes)

    def pack(self, factors: tuple[np.ndarray, ...]) -> np.ndarray:
        parts = []
        for k, f in zip(self.sizes, factors):
            parts.append([np.log(abs(f[0, 0]))] if k == 1 else np.concatenate([f.real.ravel(), f.imag.ravel()]))
        return np.concatenate(parts)

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        out, pos = [], 0
        for k in self.sizes:
            if k == 1:
                out.append(np.array([[np.exp(np.clip(x[pos], -_LOG_CLIP, _LOG_CLIP))]], dtype=complex))
                pos += 1
            else:
                n2 = k * k
                out.append((x[pos:pos + n2] + 1j * x[pos + n2:pos + 2 * n2]).reshape(k, k))
                pos += 2 * n2
        return tuple(out)

    def full(self, factors: tuple[np.ndarray, ...], side: str) -> np.ndarray:
        return self.structure.block_diag(list(factors), side)  # F_i itself (not Hermitian in general)


def _optimised_d(m: np.ndarray, structure: BlockStructure, x0: np.ndarray, max_iter: int) -> np.ndarray:
    """BFGS (optim/batched_bfgs.py, a batch of one) on λ_max of the pencil (M^* D_L M, D_R), i.e. σ² of
    the scaled matrix, for M divided by the start's σ (so λ_max = 1 at x0): the objective of
    smoothed_dg.SmoothedDG without G (same parameters and packing as _Layout), smoothed at each
    temperature of ``TEMPERATURES`` in turn, each stage from the last one's point. Where the optimum
    has a multiple top eigenvalue (usual), λ_max itself stalls at once (its eigenvector gradient
    is not a descent direction there); the smoothed stages approach it."""
    scale = _sigma_max(x0, m, _Layout(structure))
    if not (scale > 0.0 and np.isfinite(scale)):
        return x0
    objective, ms, X = SmoothedDG(structure, with_g=False), (m / scale)[None], x0[None]
    for t in TEMPERATURES:
        X, _ = batched_bfgs(lambda x, rows: objective.value_and_gradient(x, ms[rows], t), X,
                            max_iter=max_iter, gtol=1e-3 * t if t > 0.0 else 1e-9)
    return X[0]


def _sigma_max(x: np.ndarray, m: np.ndarray, layout: _Layout) -> float:
    """sigma_max(F_L M F_R^{-1}) for the factors packed in x (+inf where F_R is singular)."""
    factors = layout.unpack(x)
    try:
        return float(np.linalg.norm(layout.full(factors, "left") @ m @ np.linalg.inv(layout.full(factors, "right")), 2))
    except np.linalg.LinAlgError:
        return np.inf
