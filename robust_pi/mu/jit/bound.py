"""Python side of the compiled diagonal-D bounds (kernels: jit/kernels.py, jit/bfgs.py).

For structures whose blocks are all 1x1 scalars or full complex blocks (``diagonal_layout`` is
not None), the complex D-scaling bound and the mixed D-G bound are optimised inside numba;
everything returned is certified here on the original M by ``certified_upper`` (one generalised
Hermitian eigenvalue solve, scipy), so the compiled optimiser cannot make a bound unsound.
Repeated scalar blocks (k x k, k > 1: full Hermitian D and G) stay on the Python path
(complex_bound.py, fast_dg.py), which is also the reference the compiled path is tested against.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.osborne import block_factors
from robust_pi.mu.jit.bfgs import DIAGONAL, GENERAL, balance, diagonal_bounds_batch, map_back, optimise
from robust_pi.mu.scalings import Scalings

#: temperatures of the compiled mixed D-G path (relative to the normalised level 1): the bound at
#: the optimum of f_t is ~1.5 t above the D-G optimum on random 4x4..16x16 cases (a cluster of
#: eigenvalues coalesces there), so the last stage 1e-6 gives ~2e-7; appending t = 0 (lambda_max
#: itself) gives ~1e-9 for ~1.6x the evaluations
MIXED_TEMPERATURES = (1e-2, 1e-4, 1e-6)
#: the complex D bound: BFGS on lambda_max directly (its optimum is usually smooth)
COMPLEX_TEMPERATURES = (0.0,)
MAX_ITER = 100
#: Gauss-Seidel sweeps of the Osborne start of the single-matrix bounds
OSBORNE_SWEEPS = 20
_EMPTY_DIAGONAL = (np.zeros(0, dtype=np.int64),) * 4 + (0,)  # unused layout arguments
_EMPTY_GENERAL = (np.zeros(0, dtype=np.bool_),) + (np.zeros(0, dtype=np.int64),) * 7 + (0,)


@dataclass(frozen=True, kw_only=True)
class DiagonalLayout:
    """Block index of each row / column of M; row / column of each 1x1 real block (G)."""

    row_block: np.ndarray
    col_block: np.ndarray
    g_rows: np.ndarray
    g_cols: np.ndarray
    blocks: int

    def kernel_args(self) -> tuple:
        """The layout tuple of jit.bfgs.diagonal_objective."""
        return (self.row_block, self.col_block, self.g_rows, self.g_cols, self.blocks)

    def without_g(self) -> "DiagonalLayout":
        empty = np.zeros(0, dtype=np.int64)
        return DiagonalLayout(row_block=self.row_block, col_block=self.col_block, g_rows=empty, g_cols=empty,
                              blocks=self.blocks)

    def scalings(self, d: np.ndarray, g: np.ndarray, shape: tuple[int, int]) -> Scalings:
        """D_L = diag(d_i I), D_R = diag(d_i I), G with g_i at (column, row) of real block i."""
        n, m = shape
        gm = np.zeros((m, n), dtype=complex)
        gm[self.g_cols, self.g_rows] = g
        return Scalings(d_left=np.diag(d[self.row_block]).astype(complex),
                        d_right=np.diag(d[self.col_block]).astype(complex), g=gm)


def diagonal_layout(structure: BlockStructure) -> DiagonalLayout | None:
    """The layout if every block is a 1x1 scalar or a full block, else None."""
    return _cached_layout(tuple(tuple(r) for r in structure.to_blk()))


def block_index(structure: BlockStructure) -> tuple[np.ndarray, np.ndarray]:
    """Block index of each row and of each column of M (any structure)."""
    return _cached_index(tuple(tuple(r) for r in structure.to_blk()))


@functools.lru_cache(maxsize=64)
def _cached_index(blk: tuple[tuple[int, ...], ...]) -> tuple[np.ndarray, np.ndarray]:
    structure = BlockStructure.from_blk([list(r) for r in blk])
    rows = [np.full(r.stop - r.start, i, dtype=np.int64) for i, r in enumerate(structure.row_slices())]
    cols = [np.full(c.stop - c.start, i, dtype=np.int64) for i, c in enumerate(structure.col_slices())]
    return np.concatenate(rows), np.concatenate(cols)


@functools.lru_cache(maxsize=64)
def _cached_layout(blk: tuple[tuple[int, ...], ...]) -> DiagonalLayout | None:
    structure = BlockStructure.from_blk([list(r) for r in blk])
    if any(b.is_scalar and b.rows > 1 for b in structure.blocks):
        return None
    row_block, col_block = block_index(structure)
    real = [b.kind == "real" for b in structure.blocks]
    g_rows = np.array([r.start for r, k in zip(structure.row_slices(), real) if k], dtype=np.int64)
    g_cols = np.array([c.start for c, k in zip(structure.col_slices(), real) if k], dtype=np.int64)
    return DiagonalLayout(row_block=row_block, col_block=col_block, g_rows=g_rows, g_cols=g_cols,
                          blocks=len(structure.blocks))


def osborne_d2(m: np.ndarray, structure: BlockStructure, sweeps: int = OSBORNE_SWEEPS) -> np.ndarray:
    """Osborne's per-block d_i = f_i^2 (robust_pi.mu.osborne), the start of the compiled bounds."""
    return block_factors(m, structure, sweeps) ** 2


def compiled_complex_d(m: np.ndarray, layout: DiagonalLayout, start_d2: np.ndarray, max_iter: int = 200) -> np.ndarray:
    """d per block for the complex D bound: BFGS on lambda_max from ``start_d2`` (Osborne's, ``osborne_d2``)."""
    m = np.ascontiguousarray(m, dtype=complex)
    lay = layout.without_g()
    balanced, scale = balance(m, lay.row_block, lay.col_block, np.asarray(start_d2, dtype=float))
    if not (scale > 0.0 and np.isfinite(scale)):
        return np.asarray(start_d2, dtype=float)
    x = optimise(DIAGONAL, balanced, lay.kernel_args(), _EMPTY_GENERAL, np.zeros(lay.blocks),
                 np.array(COMPLEX_TEMPERATURES), max_iter)
    return map_back(x, np.asarray(start_d2, dtype=float), scale, lay.row_block, lay.g_rows, lay.blocks)[0]


def compiled_dg(m_tilde: np.ndarray, layout: DiagonalLayout, temperatures: tuple[float, ...] = MIXED_TEMPERATURES,
                max_iter: int = MAX_ITER) -> tuple[np.ndarray, np.ndarray]:
    """(d, g) per block from BFGS at D = I, G = 0 on an already balanced, normalised matrix."""
    x = optimise(DIAGONAL, np.ascontiguousarray(m_tilde, dtype=complex), layout.kernel_args(), _EMPTY_GENERAL,
                 np.zeros(layout.blocks + len(layout.g_rows)), np.asarray(temperatures, dtype=float), max_iter)
    return np.exp(2.0 * np.clip(x[:layout.blocks], -30.0, 30.0)), x[layout.blocks:].copy()


def compiled_batch(ms: np.ndarray, structure: BlockStructure, layout: DiagonalLayout, temperatures: tuple[float, ...],
                   max_iter: int = MAX_ITER) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(d per matrix and block, g per matrix and real block, Osborne-balanced complex bound)."""
    ms = np.ascontiguousarray(ms, dtype=complex)
    d0s = np.array([osborne_d2(m, structure) for m in ms]).reshape(len(ms), layout.blocks)
    return diagonal_bounds_batch(ms, d0s, layout.row_block, layout.col_block,
                                 layout.g_rows, layout.g_cols, layout.blocks, np.asarray(temperatures, dtype=float),
                                 max_iter)


def balanced_normalised(m: np.ndarray, layout: DiagonalLayout, d0: np.ndarray, scale: float) -> np.ndarray:
    """M~ = F_L M F_R^{-1} / s for F = sqrt(d0) per block (elementwise: diagonal F)."""
    f = np.sqrt(d0)
    return m * (f[layout.row_block][:, None] / f[layout.col_block][None, :]) / scale


def mapped_back(layout: DiagonalLayout, d: np.ndarray, g: np.ndarray, d0: np.ndarray, scale: float,
                shape: tuple[int, int]) -> Scalings:
    """Scalings for M from those of M~ (d~, g~): d = d0 d~, g = s d0 g~ (mixed_bound.map_back)."""
    return layout.scalings(d0 * d, scale * d0[layout.row_block[layout.g_rows]] * g, shape)


def general_layout(structure: BlockStructure, with_g: bool = True) -> tuple:
    """The layout tuple of jit.general.general_objective, in smoothed_dg.SmoothedDG's parameter order
    (all D parameters block by block, then the G parameters of the real blocks)."""
    return _cached_general(tuple(tuple(r) for r in structure.to_blk()), with_g)


@functools.lru_cache(maxsize=64)
def _cached_general(blk: tuple[tuple[int, ...], ...], with_g: bool) -> tuple:
    structure = BlockStructure.from_blk([list(r) for r in blk])
    ksize = np.array([b.rows if b.is_scalar else 1 for b in structure.blocks], dtype=np.int64)
    real = np.array([with_g and b.kind == "real" for b in structure.blocks])
    d_size = np.where(ksize == 1, 1, 2 * ksize * ksize)
    d_off = np.concatenate([[0], np.cumsum(d_size)[:-1]]).astype(np.int64)
    g_size = np.where(real, ksize * ksize, 0)
    g_off = np.where(real, d_size.sum() + np.concatenate([[0], np.cumsum(g_size)[:-1]]), -1).astype(np.int64)
    rows, cols = structure.row_slices(), structure.col_slices()
    def ints(values: list[int]) -> np.ndarray:
        return np.array(values, dtype=np.int64)

    return (real, ksize, ints([r.start for r in rows]), ints([r.stop for r in rows]), ints([c.start for c in cols]),
            ints([c.stop for c in cols]), d_off, g_off, len(structure.blocks))


def compiled_general(m: np.ndarray, lay: tuple, x0: np.ndarray, temperatures: tuple[float, ...],
                     max_iter: int = MAX_ITER) -> np.ndarray | None:
    """BFGS on jit.general.general_objective from x0; None if the compiled linear algebra failed
    (a singular F_i met on the way), so that callers fall back to the Python path."""
    try:
        return optimise(GENERAL, np.ascontiguousarray(m, dtype=complex), _EMPTY_DIAGONAL, lay,
                        np.asarray(x0, dtype=float), np.asarray(temperatures, dtype=float), max_iter)
    except (np.linalg.LinAlgError, ZeroDivisionError, ValueError):
        return None
