"""Block structure as the exact checker sees it: BLK rows and exact scaling embeddings.

Deliberately independent of robust_pi.mu.blocks (which the solver side uses), so the checker
re-derives the shapes itself: a row [-k, 0] is a repeated real scalar (M has k rows and k columns
for it), [k, 0] a repeated complex scalar, [m, n] a full complex m x n block Delta_i, for which M
has n rows and m columns (docs/formats.md §mu-problem, MATLAB mussv convention). The scalings that commute with the
structure (docs/math.md §mu-upper-bound): D_L (sum n square) and D_R (sum m square) hold a full Hermitian D_i
on both sides for a scalar block and d_i I_n, d_i I_m for a full block; G (sum m x sum n) is a
Hermitian k x k block on real blocks and zero elsewhere.
"""

from __future__ import annotations

from dataclasses import dataclass

from robust_pi.certificate.check.exact import CMat
from robust_pi.errors import BadInputError


@dataclass(frozen=True, kw_only=True)
class ExactBlock:
    """One block: kind "real" | "complex" | "full"; Delta_i is m x n."""

    kind: str
    m: int
    n: int

    @property
    def d_size(self) -> int:
        """Size of the stored D_i (1 for a full block's scalar d_i)."""
        return 1 if self.kind == "full" else self.m


def parse_blk(rows: object, source: str, key: str) -> tuple[ExactBlock, ...]:
    """BLK rows -> blocks; anything else is a BadInputError naming ``key``."""
    if not isinstance(rows, list) or not rows:
        raise BadInputError("expected a non-empty list of [a, b] rows", source=source, key=key)
    return tuple(_parse_row(row, source, f"{key}[{i}]") for i, row in enumerate(rows))


def _parse_row(row: object, source: str, key: str) -> ExactBlock:
    if (not isinstance(row, list) or len(row) != 2
            or any(isinstance(v, bool) or not isinstance(v, int) for v in row)):
        raise BadInputError(f"expected [a, b] with integers, got {row!r}", source=source, key=key)
    a, b = row
    if a < 0 and b == 0:
        return ExactBlock(kind="real", m=-a, n=-a)
    if a > 0 and b == 0:
        return ExactBlock(kind="complex", m=a, n=a)
    if a > 0 and b > 0:
        return ExactBlock(kind="full", m=a, n=b)
    raise BadInputError(f"{row!r} is not a block ([-k,0], [k,0] or [m,n] with m, n > 0)", source=source, key=key)


def matrix_shape(blocks: tuple[ExactBlock, ...]) -> tuple[int, int]:
    """Shape of M: (sum n_i, sum m_i)."""
    return sum(b.n for b in blocks), sum(b.m for b in blocks)


def embed_d(blocks: tuple[ExactBlock, ...], d_blocks: list[CMat], side: str) -> CMat:
    """D_L (side "left", sizes n_i) or D_R (side "right", sizes m_i), block diagonal."""
    sizes = [b.n if side == "left" else b.m for b in blocks]
    out = CMat.zeros(sum(sizes), sum(sizes))
    start = 0
    for block, d, size in zip(blocks, d_blocks, sizes):
        for i in range(size):
            for j in range(size):
                if block.kind == "full":
                    value_re, value_im = (d.re[0, 0], d.im[0, 0]) if i == j else (0, 0)
                else:
                    value_re, value_im = d.re[i, j], d.im[i, j]
                out.re[start + i, start + j] = value_re
                out.im[start + i, start + j] = value_im
        start += size
    return out


def embed_g(blocks: tuple[ExactBlock, ...], g_blocks: list[CMat | None]) -> CMat:
    """G (sum m x sum n), non-zero only on the diagonal real blocks."""
    rows, cols = sum(b.m for b in blocks), sum(b.n for b in blocks)
    out = CMat.zeros(rows, cols)
    r0 = c0 = 0
    for block, g in zip(blocks, g_blocks):
        if block.kind == "real" and g is not None:
            for i in range(block.m):
                for j in range(block.n):
                    out.re[r0 + i, c0 + j] = g.re[i, j]
                    out.im[r0 + i, c0 + j] = g.im[i, j]
        r0, c0 = r0 + block.m, c0 + block.n
    return out
