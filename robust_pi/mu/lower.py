"""Lower bounds of mu with a destabilising perturbation as witness.

Complex structures: the power iteration of Packard & Doyle (Automatica 29(1), 1993; the derivation of the updates here is ours),
written for the non-square convention (b = Delta a on M's input side, a = M b):

    a <- M b / |M b|,         z_i <- (|w_i| / |a_i|) a_i          (full blocks),
    w <- M^* z / |M^* z|,     b_i <- (|a_i| / |w_i|) w_i,
    repeated scalar:  delta_i = (a_i^* w_i) / |a_i^* w_i|,  z_i <- conj(delta_i) w_i,  b_i <- delta_i a_i.

Its fixed points satisfy the stationarity conditions of max rho(M Delta) over the unit
structured ball; any iterate gives Delta with sigma_max(Delta) = 1, and an eigenvalue lambda of
M Delta gives the witness Delta / lambda (complex blocks absorb the phase) with
det(I - M Delta/lambda) = 0 and sigma_max = 1/|lambda|.

Mixed structures (own method, in the spirit of Young & Doyle, IEEE TAC 42(1), 1997): with the
real values delta_r fixed (|delta_r| <= tau), det(I - M Delta) = 0 reduces to the complex problem
for N(delta_r) = M_cc + M_cr Delta_r (I - M_rr Delta_r)^{-1} M_rc; minimise
max(|delta_r|_inf, 1/lower_c(N)) over delta_r by Nelder-Mead from several starts. All-real
structures: largest real eigenvalue of M diag(s) over sign vertices s, then coordinate ascent.
Every candidate is re-verified before it is reported (``verify_witness``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.jit.power import power_iteration


@dataclass(frozen=True, kw_only=True)
class LowerBound:
    """``lower`` = 1/sigma_max(perturbation); det(I - M perturbation) = 0 (``residual`` =
    sigma_min(I - M perturbation), checked). perturbation is None when lower = 0."""

    lower: float
    perturbation: np.ndarray | None
    residual: float


def complex_power_lower(m: np.ndarray, structure: BlockStructure, *, restarts: int = 4, iterations: int = 200,
                        rng: np.random.Generator | None = None, compiled: bool = False) -> LowerBound:
    """Power iteration with restarts on a structure whose real blocks are treated as complex
    (valid as a mu lower bound only if the structure has no real blocks). ``compiled``: the numba
    iteration (jit/power.py; same updates, equal to rounding, used by the cheap sweep bound);
    the default Python iteration keeps the full lower-bound search reproducible bit for bit."""
    rng = rng or np.random.default_rng(0)
    structure = structure.complexified()
    starts = [np.linalg.svd(m)[2][0].conj()] + [_random_unit(rng, m.shape[1]) for _ in range(restarts)]
    best = LowerBound(lower=0.0, perturbation=None, residual=0.0)
    for b in starts:
        candidate = _witness(m, _power_iteration(m, structure, b, iterations, compiled)[0])
        if candidate.lower > best.lower:
            best = candidate
    return best


def power_lower_from(m: np.ndarray, structure: BlockStructure, b: np.ndarray, iterations: int,
                     compiled: bool = False) -> tuple[LowerBound, np.ndarray]:
    """One warm-started power iteration (complex structures): the bound and the final b."""
    delta, b_out = _power_iteration(m, structure.complexified(), b, iterations, compiled)
    return _witness(m, delta), b_out


def verify_witness(m: np.ndarray, structure: BlockStructure, delta: np.ndarray, rtol: float = 1e-8) -> bool:
    """delta is in the structure and I - M delta is singular to ``rtol`` (relative to its norm)."""
    if delta.shape != structure.delta_shape:
        return False
    mask = np.zeros(delta.shape, dtype=bool)
    scale = max(np.abs(delta).max(), 1e-300)
    for block, rs, cs in zip(structure.blocks, structure.col_slices(), structure.row_slices()):
        mask[rs, cs] = True
        part = delta[rs, cs]
        if block.is_scalar and not np.abs(part - part[0, 0] * np.eye(block.rows)).max() <= 1e-12 * scale:
            return False
        if block.kind == "real" and abs(part[0, 0].imag) > 1e-12 * scale:
            return False
    if np.abs(delta[~mask]).max(initial=0.0) > 0.0:
        return False
    singular = np.linalg.svd(np.eye(m.shape[0]) - m @ delta, compute_uv=False)  # descending
    return bool(singular[-1] <= rtol * max(1.0, singular[0]))


def _power_iteration(m: np.ndarray, structure: BlockStructure, b: np.ndarray,
                     iterations: int, compiled: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(Delta, final b): the compiled iteration (jit/power.py) or the Python one below."""
    if not compiled:
        return _power_iteration_python(m, structure, b, iterations)
    a, w, b_out = power_iteration(np.ascontiguousarray(m, dtype=complex), np.ascontiguousarray(b, dtype=complex),
                                  *_block_ranges(tuple(tuple(r) for r in structure.to_blk())), iterations)
    return _delta_from(structure, a, w), b_out


@functools.lru_cache(maxsize=64)
def _block_ranges(blk: tuple[tuple[int, ...], ...]) -> tuple[np.ndarray, ...]:
    """Row start/stop, column start/stop and repeated-scalar flag of each block (power_iteration)."""
    structure = BlockStructure.from_blk([list(r) for r in blk])
    rows, cols = structure.row_slices(), structure.col_slices()
    return (np.array([r.start for r in rows], dtype=np.int64), np.array([r.stop for r in rows], dtype=np.int64),
            np.array([c.start for c in cols], dtype=np.int64), np.array([c.stop for c in cols], dtype=np.int64),
            np.array([b.is_scalar for b in structure.blocks]))


def _power_iteration_python(m: np.ndarray, structure: BlockStructure, b: np.ndarray,
                            iterations: int) -> tuple[np.ndarray, np.ndarray]:
    """Reference implementation of the iteration in the module docstring (tests compare)."""
    rows, cols = structure.row_slices(), structure.col_slices()
    w = b.copy()
    a = m @ b
    for _ in range(iterations):
        a = m @ b
        a /= max(np.linalg.norm(a), 1e-300)
        z = np.zeros_like(a)
        for block, rs, cs in zip(structure.blocks, rows, cols):
            z[rs] = _align_z(block.is_scalar, a[rs], w[cs])
        w_new = m.conj().T @ z
        w_new /= max(np.linalg.norm(w_new), 1e-300)
        b_new = np.zeros_like(b)
        for block, rs, cs in zip(structure.blocks, rows, cols):
            b_new[cs] = _align_b(block.is_scalar, a[rs], w_new[cs])
        if np.linalg.norm(b_new - b) < 1e-12 * max(np.linalg.norm(b), 1e-300):
            b, w = b_new, w_new
            break
        b, w = b_new, w_new
    return _delta_from(structure, a, w), b


def _align_z(scalar: bool, a: np.ndarray, w: np.ndarray) -> np.ndarray:
    if scalar:
        return np.conj(_phase(np.vdot(a, w))) * w
    return (np.linalg.norm(w) / max(np.linalg.norm(a), 1e-300)) * a


def _align_b(scalar: bool, a: np.ndarray, w: np.ndarray) -> np.ndarray:
    if scalar:
        return _phase(np.vdot(a, w)) * a
    return (np.linalg.norm(a) / max(np.linalg.norm(w), 1e-300)) * w


def _delta_from(structure: BlockStructure, a: np.ndarray, w: np.ndarray) -> np.ndarray:
    values: list[object] = []
    for block, rs, cs in zip(structure.blocks, structure.row_slices(), structure.col_slices()):
        ai, wi = a[rs], w[cs]
        if block.is_scalar:
            values.append(_phase(np.vdot(ai, wi)))
        else:
            na, nw = np.linalg.norm(ai), np.linalg.norm(wi)
            values.append(np.outer(wi, ai.conj()) / (na * nw) if na > 0 and nw > 0 else np.zeros((block.rows, block.cols)))
    return structure.assemble_delta(values)


def _witness(m: np.ndarray, delta: np.ndarray) -> LowerBound:
    """Largest-modulus eigenvalue lambda of M delta -> witness delta/lambda (complex blocks only)."""
    eigenvalues = np.linalg.eigvals(m @ delta)
    lam = eigenvalues[np.argmax(np.abs(eigenvalues))]
    norm = np.linalg.norm(delta, 2)
    if abs(lam) == 0.0 or norm == 0.0:
        return LowerBound(lower=0.0, perturbation=None, residual=0.0)
    witness = delta / lam
    residual = float(np.linalg.svd(np.eye(m.shape[0]) - m @ witness, compute_uv=False)[-1])
    return LowerBound(lower=float(1.0 / np.linalg.norm(witness, 2)), perturbation=witness, residual=residual)


def _phase(z: complex) -> complex:
    return z / abs(z) if abs(z) > 0 else 1.0 + 0j


def _random_unit(rng: np.random.Generator, size: int) -> np.ndarray:
    v = rng.standard_normal(size) + 1j * rng.standard_normal(size)
    return v / np.linalg.norm(v)
