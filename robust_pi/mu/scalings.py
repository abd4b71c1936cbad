"""D-G scalings and the eigenvalue check that turns them into an upper bound of mu.

Fan, Tits & Doyle (IEEE TAC 36(1), 1991), in the LMI form of Young, Newlin & Doyle: if D_L, D_R
commute with the structure (D_R Delta = Delta D_L, both > 0) and G is Hermitian on the real
blocks and zero elsewhere, then

    M^* D_L M + j (G M - M^* G^*) - beta^2 D_R <= 0   implies   mu(M) <= beta.

(G is sum(m) x sum(n); on square structures G^* = G and this is the textbook form.) For given
scalings the smallest such beta is sqrt(lambda_max) of the Hermitian pencil
(M^* D_L M + j(G M - M^* G^*), D_R); ``certified_upper`` computes it by one generalised
Hermitian eigenvalue solve, independently of whichever optimiser produced the scalings.
With G = 0 this is sigma_max(D_L^{1/2} M D_R^{-1/2}), the complex D-scaling bound.
When D_R is ill-conditioned (cond > WELL_CONDITIONED) the pencil's eigenvalues lose accuracy
(optimisers drive D towards singular matrices when the D-G infimum is not attained); then the
level is re-verified on the LMI matrix itself by a standard Hermitian eigenvalue solve.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from robust_pi.errors import NumericalFailure
from robust_pi.io.jsonio import complex_to_json
from robust_pi.mu.blocks import BlockStructure

#: cond(D_R) above which the generalised eigenvalue is not trusted and the level is re-verified
WELL_CONDITIONED = 1e8


@dataclass(frozen=True, kw_only=True)
class Scalings:
    """Scalings proving an upper bound: D_L (sum n square), D_R (sum m square), G (sum m x sum n)."""

    d_left: np.ndarray
    d_right: np.ndarray
    g: np.ndarray

    @property
    def has_g(self) -> bool:
        return bool(np.any(self.g != 0))

    def to_json(self) -> dict:
        return {"D_left": complex_to_json(self.d_left), "D_right": complex_to_json(self.d_right),
                "G": complex_to_json(self.g)}


def lmi_matrix(m: np.ndarray, scalings: Scalings, beta: float) -> np.ndarray:
    """The Hermitian matrix M^* D_L M + j(G M - M^* G^*) - beta^2 D_R (must be <= 0)."""
    return _pencil_top(m, scalings) - beta**2 * scalings.d_right


def certified_upper(m: np.ndarray, scalings: Scalings) -> float:
    """Smallest beta for which these scalings satisfy the LMI: an upper bound of mu(M).

    Raises ``NumericalFailure`` if D_R is not numerically positive definite (then the scalings
    prove nothing)."""
    top = _pencil_top(m, scalings)
    d_right = 0.5 * (scalings.d_right + scalings.d_right.conj().T)
    try:
        eigenvalues = scipy.linalg.eigh(top, d_right, eigvals_only=True)
    except np.linalg.LinAlgError as exc:
        raise NumericalFailure("mu upper bound check", f"D_R is not positive definite ({exc})",
                               "rescale the problem") from None
    beta = float(np.sqrt(max(0.0, float(eigenvalues[-1]))))
    d_eig = np.linalg.eigvalsh(d_right)
    if not d_eig[0] > 0.0:
        raise NumericalFailure("mu upper bound check", "D_R is not positive definite", "rescale the problem")
    return beta if d_eig[-1] <= WELL_CONDITIONED * d_eig[0] else _verified_level(top, d_right, beta)


def well_conditioned(d_right: np.ndarray) -> bool:
    """D_R positive definite with cond(D_R) <= WELL_CONDITIONED."""
    d_eig = np.linalg.eigvalsh(0.5 * (d_right + d_right.conj().T))
    return bool(d_eig[0] > 0.0 and d_eig[-1] <= WELL_CONDITIONED * d_eig[0])


def _verified_level(top: np.ndarray, d_right: np.ndarray, beta: float) -> float:
    """For ill-conditioned D_R the pencil's eigenvalues can be far off (even below mu); instead the
    smallest level b (to 1e-12 relative, by doubling then bisection from the pencil's value) with
    lambda_max(T (top - b^2 D_R) T) <= 0 by a standard Hermitian eigenvalue solve (backward stable),
    T = diag(D_R)^{-1/2} (a congruence: same sign pattern, equilibrated entries)."""
    t = 1.0 / np.sqrt(np.real(np.diag(d_right)))
    top_t, d_t = t[:, None] * top * t[None, :], t[:, None] * d_right * t[None, :]

    def holds(b: float) -> bool:
        return bool(np.linalg.eigvalsh(top_t - b * b * d_t)[-1] <= 0.0)

    if holds(beta):
        return beta
    low, high = beta, max(2.0 * beta, 1e-150)
    for _ in range(1000):
        if holds(high):
            break
        low, high = high, 2.0 * high
        if high > 1e150:
            break
    if not holds(high):
        raise NumericalFailure("mu upper bound check", "no level satisfies the LMI for these scalings",
                               "the scalings prove nothing")
    while high - low > 1e-12 * high:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if holds(mid) else (mid, high)
    return high


def structure_violation(structure: BlockStructure, scalings: Scalings) -> float:
    """Largest deviation from the required pattern: ||D_R Delta - Delta D_L|| over random Delta,
    Hermitian-ness and G outside the real blocks (0 for well-formed scalings)."""
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(3):
        delta = structure.random_delta(rng)
        worst = max(worst, float(np.linalg.norm(scalings.d_right @ delta - delta @ scalings.d_left)))
    mask = np.ones(structure.delta_shape, dtype=bool)
    for block, rs, cs in zip(structure.blocks, structure.col_slices(), structure.row_slices()):
        if block.kind == "real":
            mask[rs, cs] = False
            worst = max(worst, float(np.linalg.norm(scalings.g[rs, cs] - scalings.g[rs, cs].conj().T)))
    return max(worst, float(np.abs(scalings.g[mask]).max(initial=0.0)))


def identity_scalings(structure: BlockStructure) -> Scalings:
    n, m = structure.matrix_shape
    return Scalings(d_left=np.eye(n, dtype=complex), d_right=np.eye(m, dtype=complex),
                    g=np.zeros((m, n), dtype=complex))


def _pencil_top(m: np.ndarray, s: Scalings) -> np.ndarray:
    gm = s.g @ m
    top = m.conj().T @ s.d_left @ m + 1j * (gm - gm.conj().T)
    return 0.5 * (top + top.conj().T)
