"""Dynamic (frequency-dependent) D-G multipliers: the exact augmented system and the checks of a piece.

Basis psi(lambda) = [1; 1/(lambda - p_1); ...; 1/(lambda - p_r)] with real stable poles p_j, the
realisation A_psi = diag(p), B_psi = 1, C_psi = [0; I_r], D_psi = [1; 0]. Per block i the scalings
are D_i(lambda) = (psi (x) I_k)^* X_i (psi (x) I_k) (k = block size; k = 1 for a full block, used
as d_i(lambda) I) and, on real blocks, G_i(lambda) = (psi (x) I_k)^* Y_i (psi (x) I_k), Hermitian at
every frequency. With y = M u, y_hat = (psi (x) I_p) y and u_hat = (psi (x) I_q) u (basis-major
order: entry a*p + s is psi_a y_s), the mixed-mu quantity at lambda is

    u^* (M^* D_L M + j (G M - M^* G^H) - beta^2 D_R) u = [y_hat; u_hat]^* Pi~ [y_hat; u_hat],
    Pi~ = [[X_L, -j Y~^H], [j Y~, -beta^2 X_R]],

X_L, X_R, Y~ being X_i, Y_i placed by the index maps below. [y_hat; u_hat] = H(lambda) u for the
system H (state x, filter states of y, filter states of u) built here, polynomial in the data; so
the KYP lemma with a constant Pi~ applies (Rantzer 1996) and the checker needs no inversion. If
also D_i(lambda) > 0 at every frequency (a KYP inequality for psi and X_i, ``positivity_matrix``),
the pointwise argument of the constant case gives mu(M) < beta at every frequency.

``check_dynamic_piece`` proves, in order: the basis poles are stable (p_j < 0, or |p_j| < 1 in
discrete time), so the augmented system H is stable together with A (block triangular); X_i, Y_i,
P, P_i are Hermitian; for every block the positivity KYP matrix is negative definite (so
D_i(lambda) > 0 at every frequency, including infinity in continuous time); and the KYP matrix of
H with Pi~ is negative definite (so the mixed-mu inequality holds at every frequency with the
dynamic D, G).
"""

from __future__ import annotations

from flint import fmpq, fmpq_mat

from robust_pi.certificate.check.definite import prove_negative_definite
from robust_pi.certificate.check.exact import CMat, block, hermitian_to_real, to_fmpq
from robust_pi.certificate.check.kyp import identity
from robust_pi.certificate.check.regions import phi_matrix
from robust_pi.certificate.check.structure import ExactBlock
from robust_pi.certificate.model import Piece


def _real(rows: int, cols: int, entries: dict) -> CMat:
    re = fmpq_mat(rows, cols)
    for (i, j), value in entries.items():
        re[i, j] = value
    return CMat(re=re, im=fmpq_mat(rows, cols))


def basis_realisation(poles: list[fmpq], k: int) -> tuple[CMat, CMat, CMat, CMat]:
    """psi (x) I_k in basis-major order: (A, B, C, D) with r k states, k inputs, (r + 1) k outputs."""
    r = len(poles)
    A = _real(r * k, r * k, {(j * k + s, j * k + s): poles[j] for j in range(r) for s in range(k)})
    B = _real(r * k, k, {(j * k + s, s): 1 for j in range(r) for s in range(k)})
    C = _real((r + 1) * k, r * k, {(k + i, i): 1 for i in range(r * k)})
    D = _real((r + 1) * k, k, {(s, s): 1 for s in range(k)})
    return A, B, C, D


def augmented_system(A: CMat, B: CMat, C: CMat, Dm: CMat, poles: list[fmpq]):
    """H = [(psi (x) I_p) M; psi (x) I_q] as (A_H, B_H, C_H, D_H); states [x; xi_y; xi_u]."""
    n, q, p = A.shape[0], B.shape[1], C.shape[0]
    Ay, By, Cy, Dy = basis_realisation(poles, p)
    Au, Bu, Cu, Du = basis_realisation(poles, q)
    ny, nu = Ay.shape[0], Au.shape[0]
    Z = CMat.zeros
    A_H = block([[A, Z(n, ny), Z(n, nu)], [By @ C, Ay, Z(ny, nu)], [Z(nu, n), Z(nu, ny), Au]])
    B_H = block([[B], [By @ Dm], [Bu]])
    C_H = block([[Dy @ C, Cy, Z(Cy.shape[0], nu)], [Z(Cu.shape[0], n), Z(Cu.shape[0], ny), Cu]])
    D_H = block([[Dy @ Dm], [Du]])
    return A_H, B_H, C_H, D_H


def index_maps(blocks: tuple[ExactBlock, ...], r: int) -> list[tuple[list[int], list[int]]]:
    """Per block: positions in y_hat (size (r+1) p) and u_hat (size (r+1) q) of the block's own
    filtered signals, in the order (basis a, local index s) -> a * size + s of X_i / Y_i."""
    p, q = sum(b.n for b in blocks), sum(b.m for b in blocks)
    maps, row, col = [], 0, 0
    for b in blocks:
        left = [a * p + row + s for a in range(r + 1) for s in range(b.n)]
        right = [a * q + col + s for a in range(r + 1) for s in range(b.m)]
        maps.append((left, right))
        row, col = row + b.n, col + b.m
    return maps


def expanded(block_: ExactBlock, X: CMat, r: int, size: int) -> CMat:
    """X_i for a scalar block; X_i (x) I_size (basis-major) for a full block's scalar d_i(lambda)."""
    if block_.kind != "full":
        return X
    dim = (r + 1) * size
    out = CMat.zeros(dim, dim)
    for a in range(r + 1):
        for b in range(r + 1):
            for s in range(size):
                out.re[a * size + s, b * size + s] = X.re[a, b]
                out.im[a * size + s, b * size + s] = X.im[a, b]
    return out


def dynamic_multiplier(blocks, X_blocks: list[CMat], Y_blocks: list[CMat | None], beta2: fmpq, r: int) -> CMat:
    """Pi~ = [[X_L, -j Y~^H], [j Y~, -beta^2 X_R]] of size (r + 1)(p + q)."""
    p, q = sum(b.n for b in blocks), sum(b.m for b in blocks)
    X_L, X_R, Y = CMat.zeros((r + 1) * p, (r + 1) * p), CMat.zeros((r + 1) * q, (r + 1) * q), CMat.zeros((r + 1) * q, (r + 1) * p)
    for b, X, Yi, (left, right) in zip(blocks, X_blocks, Y_blocks, index_maps(blocks, r)):
        _place(X_L, expanded(b, X, r, b.n), left, left)
        _place(X_R, expanded(b, X, r, b.m), right, right)
        if b.kind == "real" and Yi is not None:
            _place(Y, Yi, right, left)
    return block([[X_L, Y.h().scale(fmpq(0), fmpq(-1))], [Y.scale(fmpq(0), fmpq(1)), X_R.scale(-beta2)]])


def _place(target: CMat, source: CMat, rows: list[int], cols: list[int]) -> None:
    for i, ti in enumerate(rows):
        for j, tj in enumerate(cols):
            target.re[ti, tj] = source.re[i, j]
            target.im[ti, tj] = source.im[i, j]


def kyp_matrix_general(A: CMat, B: CMat, C: CMat, D: CMat, Pi: CMat, P: CMat, discrete: bool) -> CMat:
    """E^T (Phi (x) P) E + [C D]^T Pi [C D] with E = [[A, B], [I, 0]]."""
    n, q = A.shape[0], B.shape[1]
    f11, f12, f21, f22 = (fmpq(x) for x in phi_matrix(discrete))
    E = block([[A, B], [identity(n), CMat.zeros(n, q)]])
    X = block([[P.scale(f11), P.scale(f12)], [P.scale(f21), P.scale(f22)]])
    F = block([[C, D]])
    return E.h() @ X @ E + F.h() @ Pi @ F


def positivity_matrix(poles: list[fmpq], X: CMat, k: int, P: CMat, discrete: bool) -> CMat:
    """KYP matrix for D_i(lambda) = (psi (x) I_k)^* X (psi (x) I_k) > 0 at every frequency: it is
    E^T (Phi (x) P) E - [C D]^T X [C D] for the basis realisation; negative definite => positivity."""
    A, B, C, D = basis_realisation(poles, k)
    return kyp_matrix_general(A, B, C, D, X.scale(fmpq(-1)), P, discrete)


def check_dynamic_piece(name: str, piece: Piece, blocks, system, beta2: fmpq, discrete: bool):
    """(ok, text) for each inequality of a dynamic piece."""
    poles = [to_fmpq(x) for x in piece.dynamic.poles]
    stable = all((-1 < p < 1) if discrete else (p < 0) for p in poles)
    yield stable, f"{name}: basis poles {list(piece.dynamic.poles)} are {'inside the unit circle' if discrete else 'negative'}"
    X = [CMat.from_complex(x) for x in piece.d_blocks]
    Y = [None if y is None else CMat.from_complex(y) for y in piece.g_blocks]
    P = CMat.from_complex(piece.P)
    pos = [CMat.from_complex(x) for x in piece.dynamic.positivity]
    hermitian = all(m.is_hermitian() for m in X + [y for y in Y if y is not None] + [P] + pos)
    yield hermitian, f"{name}: X_i, Y_i, P, P_i are Hermitian"
    if not (stable and hermitian):
        return
    for i, (b, Xi, Pi_pos) in enumerate(zip(blocks, X, pos)):
        matrix = positivity_matrix(poles, Xi, b.d_size, Pi_pos, discrete)
        yield _negative(matrix), f"{name}: D_{i}(lambda) > 0 at every frequency (positivity KYP matrix < 0)"
    r = len(poles)
    H = augmented_system(*system, poles)
    Pi = dynamic_multiplier(blocks, X, Y, beta2, r)
    yield _negative(kyp_matrix_general(*H, Pi, P, discrete)), f"{name}: KYP matrix of the augmented system < 0"


def _negative(matrix: CMat) -> bool:
    return prove_negative_definite(hermitian_to_real(matrix)).proven
