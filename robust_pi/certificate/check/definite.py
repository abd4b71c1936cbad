"""Exact proofs of definiteness of rational symmetric matrices (python-flint ``fmpq``).

A rational symmetric S is positive definite iff every pivot of Gaussian elimination without
pivoting (LDL^T) is > 0; by Sylvester's criterion the k-th pivot is the ratio of the k-th and
(k-1)-th leading principal minors (docs/math.md §exact-check; NCSOStools' rational LDL^T,
described there). Semidefiniteness uses diagonal pivoting. No floating point decides anything.
"""

from __future__ import annotations

from dataclasses import dataclass

from flint import fmpq, fmpq_mat


@dataclass(frozen=True, kw_only=True)
class DefinitenessProof:
    """Outcome of an exact LDL^T: ``proven`` iff every pivot has the required sign.

    ``failed_pivot`` is the 0-based index of the first pivot that does not (None when proven);
    ``pivots`` are the pivots computed up to and including that one."""

    proven: bool
    failed_pivot: int | None
    pivots: tuple[fmpq, ...]


def ldl_pivots(matrix: fmpq_mat) -> DefinitenessProof:
    """Exact LDL^T of a rational symmetric matrix: proven positive definite iff all pivots > 0.

    Gaussian elimination without pivoting on S: pivot k is S_kk after eliminating rows < k, equal
    to det(S[:k+1, :k+1]) / det(S[:k, :k]). Stops at the first pivot <= 0."""
    n = matrix.nrows()
    if matrix != matrix.transpose():
        return DefinitenessProof(proven=False, failed_pivot=0, pivots=())
    work = [[matrix[i, j] for j in range(n)] for i in range(n)]
    pivots: list[fmpq] = []
    for k in range(n):
        pivot = work[k][k]
        pivots.append(pivot)
        if pivot <= 0:
            return DefinitenessProof(proven=False, failed_pivot=k, pivots=tuple(pivots))
        _eliminate(work, k, pivot)
    return DefinitenessProof(proven=True, failed_pivot=None, pivots=tuple(pivots))


def _eliminate(work: list[list[fmpq]], k: int, pivot: fmpq) -> None:
    """Schur complement update of rows/columns > k (symmetric, so only j >= i is computed)."""
    n = len(work)
    row_k = work[k]
    for i in range(k + 1, n):
        factor = row_k[i] / pivot
        if factor == 0:
            continue
        row_i = work[i]
        for j in range(i, n):
            row_i[j] -= factor * row_k[j]
            work[j][i] = row_i[j]


def prove_positive_definite(matrix: fmpq_mat) -> DefinitenessProof:
    """Exact proof that a rational symmetric matrix is positive definite."""
    return ldl_pivots(matrix)


def prove_negative_definite(matrix: fmpq_mat) -> DefinitenessProof:
    """Exact proof that a rational symmetric matrix is negative definite (LDL^T of -S)."""
    return ldl_pivots(-matrix)


def prove_positive_semidefinite(matrix: fmpq_mat) -> DefinitenessProof:
    """Exact proof of S >= 0 by LDL^T with diagonal pivoting.

    At each step the largest remaining diagonal entry is the pivot. If it is < 0, S is not PSD; if
    it is 0, S is PSD only if the whole remaining Schur complement is zero (a PSD matrix with a zero
    diagonal entry has a zero row). ``failed_pivot`` counts elimination steps."""
    n = matrix.nrows()
    if matrix != matrix.transpose():
        return DefinitenessProof(proven=False, failed_pivot=0, pivots=())
    work = [[matrix[i, j] for j in range(n)] for i in range(n)]
    remaining = list(range(n))
    pivots: list[fmpq] = []
    for step in range(n):
        best = max(remaining, key=lambda i: work[i][i])
        pivot = work[best][best]
        pivots.append(pivot)
        if pivot < 0 or (pivot == 0 and any(work[i][j] != 0 for i in remaining for j in remaining)):
            return DefinitenessProof(proven=False, failed_pivot=step, pivots=tuple(pivots))
        if pivot == 0:
            break
        remaining.remove(best)
        for i in remaining:
            factor = work[best][i] / pivot
            for j in remaining:
                work[i][j] -= factor * work[best][j]
    return DefinitenessProof(proven=True, failed_pivot=None, pivots=tuple(pivots))


def leading_minors(matrix: fmpq_mat) -> list[fmpq]:
    """Sylvester's leading principal minors det(S[:k, :k]), k = 1..n (exact; a cross-check)."""
    n = matrix.nrows()
    return [fmpq_mat([[matrix[i, j] for j in range(k)] for i in range(k)]).det() for k in range(1, n + 1)]
