"""Exact assembly of the certificate's matrix inequalities (no solver, no inversion, no floats).

KYP / GKYP matrix (solved for in solve/kyp.py; Rantzer 1996; Iwasaki & Hara 2005, Theorem 1):

    L = E^T (Phi (x) P + Psi (x) Q) E + F^T Pi F,   E = [[A, B], [I, 0]],   F = [[C, D_m], [0, I]],
    Pi = [[D_L, -j G^H], [j G, -beta^2 D_R]],

polynomial in (A, B, C, D_m, P, Q, D, G, beta^2), so it is exact in rational arithmetic. Nominal
stability: A^T P0 + P0 A < 0 (continuous) or A^T P0 A - P0 < 0 (discrete) with P0 > 0 (Lyapunov).
"""

from __future__ import annotations

from flint import fmpq, fmpq_mat

from robust_pi.certificate.check.exact import CMat, block, real_to_exact
from robust_pi.certificate.check.regions import PsiExact, phi_matrix
from robust_pi.certificate.check.structure import ExactBlock, embed_d, embed_g


def identity(n: int) -> CMat:
    eye = fmpq_mat(n, n)
    for i in range(n):
        eye[i, i] = 1
    return CMat(re=eye, im=fmpq_mat(n, n))


def real_cmat(matrix) -> CMat:
    """A float matrix as an exact CMat (zero imaginary part)."""
    re = real_to_exact(matrix)
    return CMat(re=re, im=fmpq_mat(re.nrows(), re.ncols()))


def multiplier(blocks: tuple[ExactBlock, ...], d_blocks: list[CMat], g_blocks: list[CMat | None],
               beta2: fmpq) -> CMat:
    """Pi = [[D_L, -j G^H], [j G, -beta^2 D_R]] (so [M; I]^* Pi [M; I] is the mixed-mu quantity)."""
    D_L, D_R = embed_d(blocks, d_blocks, "left"), embed_d(blocks, d_blocks, "right")
    G = embed_g(blocks, g_blocks)
    return block([[D_L, G.h().scale(fmpq(0), fmpq(-1))], [G.scale(fmpq(0), fmpq(1)), D_R.scale(-beta2)]])


def kyp_matrix(A: CMat, B: CMat, C: CMat, Dm: CMat, Pi: CMat, P: CMat, Q: CMat | None,
               psi: PsiExact | None, discrete: bool) -> CMat:
    """The exact (G)KYP matrix L; Q/psi None for the every-frequency KYP (Psi = 0)."""
    n, q = A.shape[0], B.shape[1]
    E = block([[A, B], [identity(n), CMat.zeros(n, q)]])
    F = block([[C, Dm], [CMat.zeros(q, n), identity(q)]])
    X = _kron(P, Q, psi, discrete)
    return E.h() @ X @ E + F.h() @ Pi @ F


def _kron(P: CMat, Q: CMat | None, psi: PsiExact | None, discrete: bool) -> CMat:
    """Phi (x) P + Psi (x) Q as a 2 x 2 block matrix."""
    f11, f12, f21, f22 = (fmpq(x) for x in phi_matrix(discrete))
    parts = [[P.scale(f11), P.scale(f12)], [P.scale(f21), P.scale(f22)]]
    if Q is not None and psi is not None:
        p11, p12r, p12i, p22 = psi
        extra = [[Q.scale(p11), Q.scale(p12r, p12i)], [Q.scale(p12r, -p12i), Q.scale(p22)]]
        parts = [[parts[i][j] + extra[i][j] for j in range(2)] for i in range(2)]
    return block(parts)


def at_infinity(Dm: CMat, Pi: CMat) -> CMat:
    """[D_m; I]^* Pi [D_m; I]: the mixed-mu quantity at omega = infinity (M(j inf) = D_m)."""
    q = Dm.shape[1]
    stacked = block([[Dm], [identity(q)]])
    return stacked.h() @ Pi @ stacked


def lyapunov_matrix(A: CMat, P0: CMat, discrete: bool) -> CMat:
    """A^T P0 + P0 A (continuous) or A^T P0 A - P0 (discrete); stability needs it negative definite."""
    if discrete:
        return A.h() @ P0 @ A - P0
    return A.h() @ P0 + P0 @ A
