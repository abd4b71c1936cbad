"""Block structures of the structured singular value, in MATLAB ``mussv``'s BLK convention.

A row ``[-k, 0]`` is a k x k repeated real scalar delta*I_k (delta real); ``[k, 0]`` a k x k
repeated complex scalar; ``[m, n]`` a full complex m x n block. Delta = diag(Delta_1, ..., Delta_b)
is (sum m_i) x (sum n_i) and M is (sum n_i) x (sum m_i), so that I - M Delta is square
(docs/formats.md §mu-problem; Packard & Doyle, Automatica 29(1), 1993).

Scalings that commute with the structure (Packard & Doyle 1993; Fan, Tits & Doyle,
IEEE TAC 36(1), 1991): D_L (sum n square, acts on M's rows) and D_R (sum m square, on M's columns)
with D_R Delta = Delta D_L. A full block gives d_i I_{n_i} in D_L and d_i I_{m_i} in D_R; a
repeated scalar block gives the same full Hermitian D_i > 0 in both. G (sum m x sum n) is
non-zero only on real blocks, where it is a full Hermitian k x k block.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np

from robust_pi.errors import BadInputError

Kind = Literal["real", "complex", "full"]


@dataclass(frozen=True, kw_only=True)
class Block:
    """One uncertainty block: Delta_i is ``rows`` x ``cols`` (m_i x n_i)."""

    kind: Kind
    rows: int
    cols: int

    def __post_init__(self) -> None:
        if self.kind not in ("real", "complex", "full"):
            raise BadInputError(f"unknown block kind {self.kind!r}", key="kind")
        if self.rows < 1 or self.cols < 1:
            raise BadInputError(f"block sizes must be >= 1, got {self.rows}x{self.cols}", key="rows")
        if self.kind != "full" and self.rows != self.cols:
            raise BadInputError("a repeated scalar block is square", key="cols")

    @property
    def is_scalar(self) -> bool:
        """Repeated scalar (real or complex): its scalings are full Hermitian blocks."""
        return self.kind != "full"

    def to_blk(self) -> list[int]:
        if self.kind == "real":
            return [-self.rows, 0]
        if self.kind == "complex":
            return [self.rows, 0]
        return [self.rows, self.cols]


@dataclass(frozen=True, kw_only=True)
class BlockStructure:
    """Delta = diag(Delta_1, ..., Delta_b); see the module docstring for shapes."""

    blocks: tuple[Block, ...]

    def __post_init__(self) -> None:
        if not self.blocks:
            raise BadInputError("a block structure needs at least one block", key="blocks")

    @classmethod
    def from_blk(cls, rows: object, *, source: str | None = None, key: str = "blocks") -> "BlockStructure":
        """Parse BLK rows ``[[-k,0] | [k,0] | [m,n], ...]``; every error names ``source``/``key``."""
        if not isinstance(rows, (list, tuple)) or len(rows) == 0:
            raise BadInputError("expected a non-empty list of [a, b] rows", source=source, key=key)
        return cls(blocks=tuple(_parse_row(row, source, f"{key}[{i}]") for i, row in enumerate(rows)))

    def to_blk(self) -> list[list[int]]:
        return [block.to_blk() for block in self.blocks]

    @property
    def delta_shape(self) -> tuple[int, int]:
        """Shape of Delta: (sum m_i, sum n_i)."""
        return sum(b.rows for b in self.blocks), sum(b.cols for b in self.blocks)

    @property
    def matrix_shape(self) -> tuple[int, int]:
        """Shape of M: (sum n_i, sum m_i)."""
        m, n = self.delta_shape
        return n, m

    @property
    def has_real(self) -> bool:
        return any(b.kind == "real" for b in self.blocks)

    @property
    def all_real(self) -> bool:
        return all(b.kind == "real" for b in self.blocks)

    def complexified(self) -> "BlockStructure":
        """The same structure with every real block made complex (a superset: mu can only grow)."""
        return BlockStructure(blocks=tuple(Block(kind="complex", rows=b.rows, cols=b.cols) if b.kind == "real" else b
                                           for b in self.blocks))

    def row_slices(self) -> tuple[slice, ...]:
        """Rows of M (= columns of Delta) belonging to each block: sizes n_i."""
        return _slices([b.cols for b in self.blocks])

    def col_slices(self) -> tuple[slice, ...]:
        """Columns of M (= rows of Delta) belonging to each block: sizes m_i."""
        return _slices([b.rows for b in self.blocks])

    def check_matrix(self, matrix: object, source: str | None = None, key: str = "matrix") -> np.ndarray:
        """M as a finite complex array of shape ``matrix_shape``, else ``BadInputError``."""
        array = np.asarray(matrix, dtype=complex)
        if array.ndim != 2 or array.shape != self.matrix_shape:
            raise BadInputError(
                f"blocks {self.to_blk()} need M of shape {self.matrix_shape} (sum n x sum m), got {array.shape}",
                source=source, key=key)
        if not np.all(np.isfinite(array)):
            raise BadInputError("matrix has NaN or Inf entries", source=source, key=key)
        return array

    def d_pattern(self) -> list[tuple[str, int, int]]:
        """Per block: ("full-hermitian", k, k) for repeated scalars, ("scalar", n_i, m_i) for full
        blocks (d_i I_{n_i} in D_L and d_i I_{m_i} in D_R)."""
        return [("full-hermitian", b.rows, b.rows) if b.is_scalar else ("scalar", b.cols, b.rows)
                for b in self.blocks]

    def g_pattern(self) -> list[tuple[str, int, int]]:
        """Per block: ("full-hermitian", k, k) on real blocks, ("zero", m_i, n_i) elsewhere."""
        return [("full-hermitian", b.rows, b.rows) if b.kind == "real" else ("zero", b.rows, b.cols)
                for b in self.blocks]

    def assemble_delta(self, values: Sequence[object]) -> np.ndarray:
        """Delta from per-block values: a scalar for repeated blocks, an m_i x n_i array for full."""
        if len(values) != len(self.blocks):
            raise ValueError(f"need {len(self.blocks)} block values, got {len(values)}")
        delta = np.zeros(self.delta_shape, dtype=complex)
        for block, value, rs, cs in zip(self.blocks, values, self.col_slices(), self.row_slices()):
            delta[rs, cs] = _block_value(block, value)
        return delta

    def random_delta(self, rng: np.random.Generator, norm: float = 1.0) -> np.ndarray:
        """A random Delta in the structure with sigma_max(Delta_i) = norm for every block."""
        values: list[object] = []
        for block in self.blocks:
            if block.kind == "real":
                values.append(norm * rng.choice([-1.0, 1.0]))
            elif block.kind == "complex":
                values.append(norm * np.exp(2j * np.pi * rng.random()))
            else:
                z = rng.standard_normal((block.rows, block.cols)) + 1j * rng.standard_normal((block.rows, block.cols))
                values.append(norm * z / np.linalg.norm(z, 2))
        return self.assemble_delta(values)

    def block_diag(self, blocks: Sequence[np.ndarray], side: Literal["left", "right"]) -> np.ndarray:
        """Assemble D_L (side "left", sizes n_i) or D_R (side "right", sizes m_i) from per-block
        matrices given in ``d_pattern`` form (k x k Hermitian, or a 1x1 d_i for full blocks)."""
        size = self.matrix_shape[0] if side == "left" else self.matrix_shape[1]
        out = np.zeros((size, size), dtype=complex)
        slices = self.row_slices() if side == "left" else self.col_slices()
        for block, value, sl in zip(self.blocks, blocks, slices):
            value = np.atleast_2d(np.asarray(value, dtype=complex))
            out[sl, sl] = value if block.is_scalar else value[0, 0] * np.eye(sl.stop - sl.start)
        return out

    def g_matrix(self, blocks: Sequence[np.ndarray | None]) -> np.ndarray:
        """Assemble G (sum m x sum n) from per-block k x k Hermitian values (None off real blocks)."""
        out = np.zeros(self.delta_shape, dtype=complex)
        for block, value, rs, cs in zip(self.blocks, blocks, self.col_slices(), self.row_slices()):
            if block.kind == "real" and value is not None:
                out[rs, cs] = value
        return out


def _parse_row(row: object, source: str | None, key: str) -> Block:
    if not isinstance(row, (list, tuple)) or len(row) != 2:
        raise BadInputError(f"expected [a, b], got {row!r}", source=source, key=key)
    if any(isinstance(v, bool) or not isinstance(v, (int, np.integer)) for v in row):
        raise BadInputError(f"block sizes must be integers, got {row!r}", source=source, key=key)
    a, b = int(row[0]), int(row[1])
    if a < 0 and b == 0:
        return Block(kind="real", rows=-a, cols=-a)
    if a > 0 and b == 0:
        return Block(kind="complex", rows=a, cols=a)
    if a > 0 and b > 0:
        return Block(kind="full", rows=a, cols=b)
    if a < 0:
        raise BadInputError(f"{row!r}: a real full block is not supported (real blocks are [-k, 0])", source=source, key=key)
    raise BadInputError(f"{row!r}: zero-size block", source=source, key=key)


@functools.lru_cache(maxsize=256)
def _cached_slices(sizes: tuple[int, ...]) -> tuple[slice, ...]:
    edges = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    return tuple(slice(int(lo), int(hi)) for lo, hi in zip(edges[:-1], edges[1:]))


def _slices(sizes: list[int]) -> tuple[slice, ...]:
    return _cached_slices(tuple(sizes))


def _block_value(block: Block, value: object) -> np.ndarray:
    if block.kind == "full":
        array = np.asarray(value, dtype=complex)
        if array.shape != (block.rows, block.cols):
            raise ValueError(f"full block needs a {block.rows}x{block.cols} value, got {array.shape}")
        return array
    scalar = complex(value)  # type: ignore[arg-type]
    if block.kind == "real" and scalar.imag != 0.0:
        raise ValueError(f"real block got complex value {scalar}")
    return scalar * np.eye(block.rows)
