"""Exact rational linear algebra for certificate checking (python-flint ``fmpq``).

Every IEEE double is a dyadic rational, so ``float.as_integer_ratio`` converts plant data and
scalings without error (docs/math.md §exact-check). Complex matrices are kept as a pair
(Re, Im) of ``fmpq_mat``; a Hermitian H = X + jY is positive definite iff the real symmetric
[[X, -Y], [Y, X]] is (each eigenvalue of H appears twice in it); definite.py proves definiteness.
Nothing here imports a solver or uses floating point for a decision.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from flint import fmpq, fmpq_mat


def to_fmpq(value: float | int | Fraction | fmpq) -> fmpq:
    """The exact rational value of a float (finite), int, Fraction or fmpq."""
    if isinstance(value, fmpq):
        return value
    if isinstance(value, Fraction):
        return fmpq(value.numerator, value.denominator)
    if isinstance(value, (int, np.integer)):
        return fmpq(int(value))
    num, den = float(value).as_integer_ratio()
    return fmpq(num, den)


def real_to_exact(matrix: np.ndarray) -> fmpq_mat:
    """Exact copy of a finite float matrix (no rounding)."""
    array = np.atleast_2d(np.asarray(matrix, dtype=float))
    return fmpq_mat([[to_fmpq(x) for x in row] for row in array]) if array.size else fmpq_mat(*array.shape)


def round_dyadic(matrix: np.ndarray, bits: int, *, peak: float | None = None) -> np.ndarray:
    """Round each entry to a multiple of 2^e with e = floor(log2 peak) - bits (peak: max |entry|).

    The result is a float matrix whose entries are exactly short dyadic rationals (denominator at
    most 2^(bits - e)), representable as doubles, so JSON round-trips them exactly. Relative
    rounding error per entry is at most 2^-bits of the matrix's largest entry."""
    array = np.asarray(matrix, dtype=float)
    if peak is None:
        peak = float(np.max(np.abs(array))) if array.size else 0.0
    if peak == 0.0:
        return np.zeros_like(array)
    step = 2.0 ** (int(np.floor(np.log2(peak))) - bits)
    return np.round(array / step) * step


def round_significant(matrix: np.ndarray, bits: int) -> np.ndarray:
    """Round each entry x to ``bits`` significant bits: a multiple of 2^(floor(log2|x|) - bits).

    Odd-symmetric (round(-x) = -round(x)), so symmetric/antisymmetric patterns survive exactly."""
    array = np.asarray(matrix, dtype=float)
    mantissa, exponent = np.frexp(array)
    return np.ldexp(np.round(np.ldexp(mantissa, bits)), exponent - bits)


@dataclass(frozen=True, kw_only=True)
class CMat:
    """An exact complex rational matrix Re + j Im."""

    re: fmpq_mat
    im: fmpq_mat

    @classmethod
    def from_complex(cls, matrix: np.ndarray) -> "CMat":
        array = np.atleast_2d(np.asarray(matrix, dtype=complex))
        return cls(re=real_to_exact(array.real), im=real_to_exact(array.imag))

    @classmethod
    def zeros(cls, rows: int, cols: int) -> "CMat":
        return cls(re=fmpq_mat(rows, cols), im=fmpq_mat(rows, cols))

    @property
    def shape(self) -> tuple[int, int]:
        return self.re.nrows(), self.re.ncols()

    def __add__(self, other: "CMat") -> "CMat":
        return CMat(re=self.re + other.re, im=self.im + other.im)

    def __sub__(self, other: "CMat") -> "CMat":
        return CMat(re=self.re - other.re, im=self.im - other.im)

    def __matmul__(self, other: "CMat") -> "CMat":
        return CMat(re=self.re * other.re - self.im * other.im, im=self.re * other.im + self.im * other.re)

    def scale(self, re: fmpq, im: fmpq = fmpq(0)) -> "CMat":
        """(re + j im) * self."""
        return CMat(re=self.re * re - self.im * im, im=self.re * im + self.im * re)

    def h(self) -> "CMat":
        """Conjugate transpose."""
        return CMat(re=self.re.transpose(), im=-self.im.transpose())

    def is_hermitian(self) -> bool:
        return self.re == self.re.transpose() and self.im == -self.im.transpose()


def block(rows: list[list[CMat]]) -> CMat:
    """Assemble a block matrix from a grid of CMat blocks (shapes must agree)."""
    re = [[x for part in row for x in _row(part.re, i)] for row in rows for i in range(row[0].shape[0])]
    im = [[x for part in row for x in _row(part.im, i)] for row in rows for i in range(row[0].shape[0])]
    return CMat(re=fmpq_mat(re), im=fmpq_mat(im))


def _row(matrix: fmpq_mat, i: int) -> list[fmpq]:
    return [matrix[i, j] for j in range(matrix.ncols())]


def hermitian_to_real(matrix: CMat) -> fmpq_mat:
    """[[Re H, -Im H], [Im H, Re H]]: real symmetric, definite iff H is (same eigenvalues, doubled)."""
    n = matrix.shape[0]
    out = fmpq_mat(2 * n, 2 * n)
    for i in range(n):
        for j in range(n):
            re, im = matrix.re[i, j], matrix.im[i, j]
            out[i, j] = re
            out[n + i, n + j] = re
            out[i, n + j] = -im
            out[n + i, j] = im
    return out
