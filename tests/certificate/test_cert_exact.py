"""Exact rational arithmetic: conversion, rounding, Hermitian embedding, definiteness proofs.

Cross-checks: LDL^T pivots against Sylvester's leading minors (exact, fmpq_mat.det) and against
numpy eigenvalues where they are far from zero.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from flint import fmpq, fmpq_mat
from hypothesis import given, settings
from hypothesis import strategies as st

from robust_pi.certificate.check.definite import (leading_minors, ldl_pivots, prove_negative_definite, prove_positive_definite,
                                            prove_positive_semidefinite)
from robust_pi.certificate.check.exact import CMat, hermitian_to_real, real_to_exact, round_dyadic, round_significant, to_fmpq


def test_float_to_rational_is_exact():
    assert to_fmpq(0.1) == fmpq(3602879701896397, 36028797018963968)
    assert Fraction(0.1) == Fraction(3602879701896397, 36028797018963968)
    assert to_fmpq(-2.5) == fmpq(-5, 2) and to_fmpq(3) == fmpq(3)


small_ints = st.integers(min_value=-6, max_value=6)


@settings(max_examples=60, deadline=None)
@given(st.lists(small_ints, min_size=16, max_size=16))
def test_ldl_agrees_with_leading_minors(entries):
    """Random integer symmetric 4x4: LDL^T proves PD iff all leading minors are > 0, and the first
    failing pivot is where the first non-positive minor is (pivot_k = minor_k / minor_{k-1})."""
    X = np.array(entries, dtype=float).reshape(4, 4)
    S = real_to_exact(X + X.T)
    proof = ldl_pivots(S)
    minors = leading_minors(S)
    assert proof.proven == all(m > 0 for m in minors)
    if not proof.proven:
        assert proof.failed_pivot == next(k for k, m in enumerate(minors) if m <= 0)
    previous = fmpq(1)
    for pivot, minor in zip(proof.pivots, minors):
        assert pivot == minor / previous
        previous = minor


def test_failed_pivot_index_is_reported():
    S = fmpq_mat([[2, 1, 0], [1, 2, 0], [0, 0, -1]])
    proof = prove_positive_definite(S)
    assert not proof.proven and proof.failed_pivot == 2 and proof.pivots[-1] == -1
    assert prove_negative_definite(-fmpq_mat([[2, 1], [1, 2]])).proven


def test_tiny_margin_is_resolved_exactly():
    """diag(1, 1e-300) minus nothing: floats would call it singular-ish; the exact pivot is 1e-300 > 0."""
    S = real_to_exact(np.array([[1.0, 0.0], [0.0, 1e-300]]))
    assert prove_positive_definite(S).proven
    assert not prove_positive_definite(real_to_exact(np.array([[1.0, 1.0], [1.0, 1.0]]))).proven


def test_hermitian_embedding_preserves_definiteness():
    rng = np.random.default_rng(0)
    for shift in (0.5, -0.5):
        Z = rng.standard_normal((3, 3)) + 1j * rng.standard_normal((3, 3))
        H = Z @ Z.conj().T
        H = H - (np.linalg.eigvalsh(H).min() - shift) * np.eye(3)  # smallest eigenvalue = shift
        H = 0.5 * (H + H.conj().T)  # exactly Hermitian in floating point
        real = hermitian_to_real(CMat.from_complex(H))
        assert prove_positive_definite(real).proven == (shift > 0)
        R = np.array([[float(real[i, j].p) / float(real[i, j].q) for j in range(6)] for i in range(6)])
        assert np.allclose(np.sort(np.linalg.eigvalsh(R)), np.sort(np.repeat(np.linalg.eigvalsh(H), 2)))


def test_semidefinite_prover():
    singular = real_to_exact(np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]))
    assert prove_positive_semidefinite(singular).proven
    assert not prove_positive_definite(singular).proven
    zero_diag = real_to_exact(np.array([[0.0, 1.0], [1.0, 2.0]]))  # zero diagonal, non-zero row
    assert not prove_positive_semidefinite(zero_diag).proven
    assert not prove_positive_semidefinite(real_to_exact(np.diag([1.0, -1e-20]))).proven


def test_asymmetric_matrix_is_never_proven():
    assert not prove_positive_definite(fmpq_mat([[2, 1], [0, 2]])).proven


@pytest.mark.parametrize("bits", [8, 30, 48])
def test_rounding_is_dyadic_bounded_and_odd(bits):
    rng = np.random.default_rng(bits)
    X = rng.standard_normal((4, 4)) * 10.0 ** rng.integers(-5, 5, (4, 4))
    R = round_significant(X, bits)
    assert np.all(np.abs(R - X) <= np.abs(X) * 2.0 ** -bits)
    assert np.array_equal(round_significant(-X, bits), -R)
    for x in R.ravel():  # each is k * 2^e with |k| < 2^(bits+1): a short dyadic rational
        num, den = float(x).as_integer_ratio()
        odd = abs(num) // (abs(num) & -abs(num)) if num else 0
        assert odd < 2 ** (bits + 1) and den & (den - 1) == 0
    D = round_dyadic(X, bits)
    assert np.all(np.abs(D - X) <= np.max(np.abs(X)) * 2.0 ** -bits)
