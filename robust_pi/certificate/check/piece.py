"""Exact checks of one proof piece: a constant-multiplier KYP / GKYP inequality (or a dynamic one).

For a piece on an interval [lo, hi] (every frequency: "all"): D_i > 0, Q >= 0, Hermitian P, G,
the region (continuous: Psi built exactly from the interval; discrete: the stored arc contains
theta = omega dt over the interval, regions.py), and the (G)KYP matrix L < 0 (kyp.py), plus, for
a continuous-time piece reaching omega = infinity through the high band, the inequality at
infinity. A piece with dynamic multipliers goes to dynamic.py. Also the nominal-stability checks
(P0 > 0 and the Lyapunov inequality). Definiteness is an exact LDL^T (definite.py).
"""

from __future__ import annotations

from flint import fmpq

from robust_pi.certificate.check.definite import prove_negative_definite, prove_positive_definite, prove_positive_semidefinite
from robust_pi.certificate.check.dynamic import check_dynamic_piece
from robust_pi.certificate.check.exact import CMat, hermitian_to_real, to_fmpq
from robust_pi.certificate.check.kyp import at_infinity, kyp_matrix, lyapunov_matrix, multiplier, real_cmat
from robust_pi.certificate.check.regions import arc_covers, continuous_psi, discrete_psi
from robust_pi.certificate.check.structure import ExactBlock
from robust_pi.certificate.model import ALL, Piece


def check_stability(A: CMat, lyapunov, discrete: bool):
    """(ok, text): P0 > 0 and A^T P0 + P0 A < 0 (continuous) or A^T P0 A - P0 < 0 (discrete)."""
    P0 = real_cmat(lyapunov)
    yield _definite(P0, positive=True), "P0 > 0 (Lyapunov matrix of A)"
    what = "A^T P0 A - P0 < 0" if discrete else "A^T P0 + P0 A < 0"
    yield _definite(lyapunov_matrix(A, P0, discrete), positive=False), f"{what} (A is {'Schur' if discrete else 'Hurwitz'} stable)"


def check_piece(index: int, piece: Piece, blocks: tuple[ExactBlock, ...], system, beta2: fmpq, discrete: bool, dt):
    """(ok, text) for each inequality of piece ``index``; stops at the first structural failure."""
    name = f"piece {index} ({'every frequency' if piece.interval == ALL else interval_text(*piece.interval, discrete)})"
    if piece.dynamic is not None:
        yield from check_dynamic_piece(name, piece, blocks, system, beta2, discrete)
        return
    d = [CMat.from_complex(x) for x in piece.d_blocks]
    g = [None if x is None else CMat.from_complex(x) for x in piece.g_blocks]
    P = CMat.from_complex(piece.P)
    Q = None if piece.Q is None else CMat.from_complex(piece.Q)
    hermitian = all(x.is_hermitian() for x in d + [y for y in g if y is not None] + [P] + ([Q] if Q is not None else []))
    yield hermitian, f"{name}: D_i, G_i, P, Q are Hermitian"
    if not hermitian:
        return
    for i, di in enumerate(d):
        yield _definite(di, positive=True), f"{name}: D_{i} > 0"
    psi = None
    if Q is not None:
        yield prove_positive_semidefinite(hermitian_to_real(Q)).proven, f"{name}: Q >= 0"
        psi, ok, text = _region(piece, discrete, dt)
        yield ok, f"{name}: {text}"
        if not ok:
            return
    A, B, C, Dm = system
    Pi = multiplier(blocks, d, g, beta2)
    proof = prove_negative_definite(hermitian_to_real(kyp_matrix(A, B, C, Dm, Pi, P, Q, psi, discrete)))
    pivot = "" if proof.proven or not proof.pivots else \
        f" (exact LDL^T of -L: pivot {proof.failed_pivot} = {float(proof.pivots[-1]):.3g} is not > 0)"
    yield proof.proven, f"{name}: KYP matrix L < 0{pivot}"
    if not discrete and piece.interval != ALL and piece.interval[1] is None:
        yield _definite(at_infinity(Dm, Pi), positive=False), f"{name}: mixed-mu inequality at omega = infinity"


def _region(piece: Piece, discrete: bool, dt):
    lo, hi = piece.interval
    lo_q, hi_q = to_fmpq(lo), None if hi is None else to_fmpq(hi)
    if not discrete:
        if lo_q == 0 and hi_q is None:
            return None, False, "a continuous-time interval [0, infinity) must be the piece 'all'"
        return continuous_psi(lo_q, hi_q), True, "Psi built exactly from the interval"
    c_re, c_im, r = (to_fmpq(x) for x in piece.arc)
    ok = arc_covers(c_re, c_im, r, lo_q * dt, None if hi_q is None else hi_q * dt)
    return discrete_psi(c_re, c_im, r), ok, "the stored arc contains theta = omega*dt over the interval"


def _definite(matrix: CMat, *, positive: bool) -> bool:
    real = hermitian_to_real(matrix)
    return (prove_positive_definite(real) if positive else prove_negative_definite(real)).proven


def interval_text(lo, hi, discrete: bool) -> str:
    top = ("pi/dt" if discrete else "infinity") if hi is None else f"{float(hi):g}"
    return f"[{float(lo):g}, {top}] rad/s"
