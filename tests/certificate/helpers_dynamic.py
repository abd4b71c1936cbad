"""Every-frequency certificates with dynamic D-G multipliers, for the tests of the exact checker.

The checker (robust_pi.certificate.check.dynamic) verifies a piece with dynamic multipliers; this
helper produces such pieces so that the checks can be exercised on real solver output. Constant
D, G over every frequency are conservative (for a real scalar block of a real system the constant
G vanishes); the GKYP cover fixes this with many pieces, dynamic multipliers with one:
D_i(lambda), G_i(lambda) built on the basis psi = [1; 1/(lambda - p_j)]. Default basis: one real
pole at the median modulus of A's eigenvalues (continuous: p = -w_c; discrete: the pole
e^{-w_c dt} of the same time constant).

Solved in cvxpy. Real form (real data, real poles: as for the constant real form in
robust_pi.certificate.solve.kyp, conjugation and averaging lose nothing): X_i real symmetric,
Y_i = j S_i with S_i real antisymmetric, so that Pi~ = [[X_L, -S~^T], [-S~, -beta^2 X_R]] is real.
Slack form: minimise t subject to L_H <= t I (the KYP matrix of the augmented system H), the
positivity KYP matrices of every D_i <= -I (normalisation), t >= -1. A solve is used only with
status optimal and t <= -eps; the certificate then goes through the exact checker like any other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import cvxpy as cp
import numpy as np

from robust_pi.certificate.check.dynamic import augmented_system, basis_realisation, index_maps
from robust_pi.certificate.check.exact import CMat, to_fmpq
from robust_pi.certificate.check.kyp import real_cmat
from robust_pi.certificate.check.structure import parse_blk
from robust_pi.certificate.model import ALL, Certificate, DynamicBasis, Piece
from robust_pi.certificate.solve.balance import balancing_coordinates
from robust_pi.certificate.solve.certificate import assemble_certificate, check_kind, piece_solver, validated_system
from robust_pi.certificate.solve.kyp import SOLVER_ATTEMPTS, attempt_solve
from robust_pi.certificate.solve.piece import round_hermitian
from robust_pi.errors import BadInputError, NegativeVerdict, NumericalFailure
from robust_pi.mu.blocks import BlockStructure


@dataclass(frozen=True, kw_only=True)
class DynamicScalings:
    """X_i, Y_i (complex Hermitian; Y None off real blocks), P of H, positivity P_i, slack t."""

    X: tuple[np.ndarray, ...]
    Y: tuple[np.ndarray | None, ...]
    P: np.ndarray
    positivity: tuple[np.ndarray, ...]
    slack: float


def to_float(m: CMat) -> np.ndarray:
    rows, cols = m.shape
    return np.array([[float(m.re[i, j]) for j in range(cols)] for i in range(rows)]).reshape(rows, cols)


def solve_dynamic(A, B, C, Dm, structure: BlockStructure, beta: float, poles, *, discrete: bool) -> DynamicScalings:
    """Solve the dynamic-multiplier KYP problem for (A, B, C, Dm) (already in good coordinates)."""
    blocks = parse_blk(structure.to_blk(), "<structure>", "blocks")
    r, poles_q = len(poles), [to_fmpq(x) for x in poles]
    H = [to_float(m) for m in augmented_system(*(real_cmat(x) for x in (A, B, C, Dm)), poles_q)]
    A_H, B_H, C_H, D_H = H
    nH, q = A_H.shape[0], B_H.shape[1]
    p = C.shape[0]
    X, S, cons = [], [], []
    for b in blocks:
        size = (r + 1) * b.d_size
        X.append(cp.Variable((size, size), symmetric=True))
        k = (r + 1) * b.m
        S.append(_skew(k) if b.kind == "real" else None)
    Pi = _multiplier(blocks, X, S, beta ** 2, r, p, q)
    P = cp.Variable((nH, nH), symmetric=True)
    t = cp.Variable()
    L = _kyp(A_H, B_H, np.hstack([C_H, D_H]), Pi, P, discrete)
    cons += [L << t * np.eye(nH + q), t >= -1]
    positivity = []
    for b, Xi in zip(blocks, X):
        Pi_pos = cp.Variable((r * b.d_size, r * b.d_size), symmetric=True)
        Ap, Bp, Cp, Dp = (to_float(m) for m in basis_realisation(poles_q, b.d_size))
        Lp = _kyp(Ap, Bp, np.hstack([Cp, Dp]), -Xi, Pi_pos, discrete)
        cons.append(Lp << -np.eye(Lp.shape[0]))
        positivity.append(Pi_pos)
    problem = cp.Problem(cp.Minimize(t), cons)
    outcomes = []
    for settings in SOLVER_ATTEMPTS:
        outcomes.append(attempt_solve(problem, settings))
        if outcomes[-1] == cp.OPTIMAL:
            break
    else:
        raise NumericalFailure("dynamic-multiplier KYP solve", f"Clarabel outcomes {outcomes}", "use fewer poles")
    return DynamicScalings(X=tuple(np.asarray(x.value, dtype=complex) for x in X),
                           Y=tuple(None if s is None else 1j * np.asarray(s.value, dtype=float) for s in S),
                           P=np.asarray(P.value, dtype=complex), positivity=tuple(np.asarray(x.value, dtype=complex) for x in positivity),
                           slack=float(t.value))


def _skew(k: int):
    V = cp.Variable((k, k))
    return V - V.T


def _kyp(A, B, F, Pi, P, discrete: bool):
    n, q = A.shape[0], B.shape[1]
    E = np.block([[A, B], [np.eye(n), np.zeros((n, q))]])
    X = cp.bmat([[P, np.zeros((n, n))], [np.zeros((n, n)), -P]]) if discrete else \
        cp.bmat([[np.zeros((n, n)), P], [P, np.zeros((n, n))]])
    L = E.T @ X @ E + F.T @ Pi @ F
    return cp.symmetric_wrap((L + L.T) / 2)


def _multiplier(blocks, X, S, beta2: float, r: int, p: int, q: int):
    """Pi~ (real form) from per-block X_i and S_i through the index maps of dynamic_exact."""
    X_L, X_R, S_t = 0, 0, 0
    for b, Xi, Si, (left, right) in zip(blocks, X, S, index_maps(blocks, r)):
        T_L, T_R = _selector(left, (r + 1) * p), _selector(right, (r + 1) * q)
        W_L = Xi if b.kind != "full" else _expand(Xi, r, b.n)
        W_R = Xi if b.kind != "full" else _expand(Xi, r, b.m)
        X_L = X_L + T_L @ W_L @ T_L.T
        X_R = X_R + T_R @ W_R @ T_R.T
        if Si is not None:
            S_t = S_t + T_R @ Si @ T_L.T
    if isinstance(S_t, int):
        S_t = np.zeros(((r + 1) * q, (r + 1) * p))
    return cp.bmat([[X_L, -S_t.T], [-S_t, -beta2 * X_R]])


def _selector(positions: list[int], size: int) -> np.ndarray:
    T = np.zeros((size, len(positions)))
    T[positions, np.arange(len(positions))] = 1.0
    return T


def _expand(Xi, r: int, size: int):
    """X_i (x) I_size in basis-major order (the permutation matches dynamic_exact.expanded)."""
    return cp.kron(Xi, np.eye(size))


def certify_dynamic(A, B, C, D, blocks, beta: float, *, dt: float | None = None, poles: Sequence[float] | None = None,
                    eps: float = 1e-6, bits: int = 48, kind: str = "robust-stability", names=None, ranges=None,
                    source: dict | None = None) -> Certificate:
    """Certify mu(M) < beta at every frequency with dynamic D-G multipliers (one piece).
    NegativeVerdict if the best slack is > -eps; NumericalFailure if no solve is optimal."""
    system, structure = validated_system(A, B, C, D, blocks, source)
    check_kind(kind, structure)
    piece_solver(system, structure, dt=dt, eps=eps, bits=bits)  # proves A stable first (else NegativeVerdict)
    basis = tuple(float(p) for p in (poles if poles is not None else default_poles(system.A, dt)))
    _check_poles(basis, dt)
    coords = balancing_coordinates(system.A, system.B, system.C, discrete=dt is not None)
    s = solve_dynamic(*coords.system(system.A, system.B, system.C), system.D, structure, beta, basis,
                      discrete=dt is not None)
    if s.slack > -eps:
        raise NegativeVerdict(f"cannot certify mu < {beta:.6g} at every frequency with dynamic D, G on poles "
                              f"{list(basis)}: best slack t = {s.slack:.3g} (needs <= -{eps:g})")
    n = system.A.shape[0]
    unscale = np.eye(s.P.shape[0], dtype=complex)
    unscale[:n, :n] = coords.inverse  # H's states [x; filters]: x = T z, filters unchanged
    P = unscale.conj().T @ s.P @ unscale
    piece = Piece(interval=ALL, d_blocks=tuple(round_hermitian(x, bits) for x in s.X),
                  g_blocks=tuple(None if y is None else round_hermitian(y, bits) for y in s.Y),
                  P=round_hermitian(P, bits), Q=None, arc=None, slack=s.slack,
                  dynamic=DynamicBasis(poles=basis, positivity=tuple(round_hermitian(x, bits) for x in s.positivity)))
    return assemble_certificate(system, structure, beta, [piece], dt=dt, eps=eps, bits=bits, kind=kind,
                                names=names, ranges=ranges, method="kyp-dynamic-dg")


def default_poles(A: np.ndarray, dt: float | None) -> tuple[float]:
    mags = np.abs(np.linalg.eigvals(A) if dt is None else np.log(np.abs(np.linalg.eigvals(A)) + 1e-300) / dt)
    w_c = float(np.median(mags[mags > 0])) if np.any(mags > 0) else 1.0
    return (-w_c,) if dt is None else (float(np.exp(-w_c * dt)),)


def _check_poles(poles: tuple[float, ...], dt: float | None) -> None:
    if not poles or any((not -1 < p < 1) if dt is not None else p >= 0 for p in poles):
        raise BadInputError(f"basis poles must be real and stable ({'|p| < 1' if dt else 'p < 0'}), got {list(poles)}",
                            key="poles")
