"""The smoothed mixed D-G bound with a batch axis: many matrices at once, with its gradient (no conic solver).

The one implementation of this objective in robust_pi: the grid D/G step (``grid_dstep``, also
behind ``bounds.mixed_bounds_batch``) evaluates a whole stack of matrices per call, the
single-matrix bounds of ``fast_dg`` and (without G, at t = 0) ``complex_bound`` a batch of one;
optim/batched_bfgs.py minimises it.

For D ≻ 0 commuting with the structure and Hermitian G on the real blocks, β(D, G)² = λ_max of
the Hermitian-definite pencil (A, D_R), A = M* D_L M + j(G M − M* G*) (Fan, Tits & Doyle, IEEE TAC
36(1), 1991): any (D, G) prove μ(M) ≤ β, so whatever an optimiser returns is a valid bound once
re-checked (``grid.scaled_bound``, ``scalings.certified_upper``). λ_max is replaced by the log-sum-exp f_t = t log Σ_k
exp(λ_k/t) ≥ λ_max, f_t − λ_max ≤ t log m (Nesterov, Math. Program. 103, 2005), whose gradient is
df = Σ_k w_k x_k* (dA − λ_k dD_R) x_k (w = softmax(λ/t), X D_R-orthonormal eigenvectors, Y = M X):
per block, dD_i ↦ S_i = Y_i W Y_i* − X_i W Λ X_i* (Y_i the block's rows, X_i its columns) and
dG_i ↦ h_i = j(P_i − P_i*), P_i = Y_i W X_i*. Every row of a parameter array is one matrix's
problem (e.g. one frequency's), so one numpy call evaluates a whole design grid.

Parameters per block: D_i = exp(2a_i) for 1×1 scalars and full blocks, D_i = F_i* F_i (F_i complex
k×k, 2k² reals) for k×k repeated scalars; G_i real for a 1×1 real block, Hermitian k×k (k²
reals: diagonal, Re and Im of the strict upper triangle) for a k×k one. Gradients: ∂/∂a_i =
2 d_i tr S_i, ∂/∂F_i = 2 F_i S_i (real and imaginary parts), ∂/∂G_i from h_i.
"""

from __future__ import annotations

import functools

import numpy as np

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.scalings import Scalings


#: Largest condition number of a k×k factor F_i (cond D_i ≤ MAX_CONDITION²) accepted by the objective:
#: near-singular D_R makes the pencil's computed eigenvalues meaningless (seen: a spurious value below
#: the μ lower bound), so such rows evaluate to +∞ and the line search backtracks.
MAX_CONDITION = 1e7



def stage_gtol(t: float) -> float:
    """Gradient-norm stop of the stage at temperature t: 1e-3 t, or 1e-10 at t = 0 (λ_max itself)."""
    return 1e-3 * t if t > 0.0 else 1e-10


class SmoothedDG:
    """Packing of per-matrix (D, G) into rows of a real array, and the batched objective."""

    def __init__(self, structure: BlockStructure, *, with_g: bool = True):
        """``with_g=False``: D only (G = 0, no G parameters): the complex D-scaling bound, whose
        λ_max(F_R⁻* M* D_L M F_R⁻¹) is σ_max(F_L M F_R⁻¹)² (complex_bound.py)."""
        self.structure = structure
        self.n, self.m = structure.matrix_shape
        self.parts = []                            # (k, has G, rows slice, cols slice, d offset, g offset)
        pos = 0
        for b, rs, cs in zip(structure.blocks, structure.row_slices(), structure.col_slices()):
            k = b.rows if b.is_scalar else 1
            self.parts.append([k, with_g and b.kind == "real", rs, cs, pos, None])
            pos += 1 if k == 1 else 2 * k * k
        for part in self.parts:
            if part[1]:
                part[5] = pos
                pos += part[0] ** 2
        self.size = pos
        # blocks with one D parameter (1x1 scalars and full blocks) are handled together
        ones = [p for p in self.parts if p[0] == 1]
        self.multi = [i for i, p in enumerate(self.parts) if p[0] > 1]
        self.one_off = np.array([p[4] for p in ones], dtype=int)
        self.one_rows = _indices([np.arange(p[2].start, p[2].stop) for p in ones])
        self.one_cols = _indices([np.arange(p[3].start, p[3].stop) for p in ones])
        self.row_map = _indices([np.full(p[2].stop - p[2].start, i) for i, p in enumerate(ones)])
        self.col_map = _indices([np.full(p[3].stop - p[3].start, i) for i, p in enumerate(ones)])
        self.row_sum = np.eye(len(ones))[self.row_map]              # (rows, blocks) indicator
        self.col_sum = np.eye(len(ones))[self.col_map]
        real_ones = [p for p in ones if p[1]]
        self.g1_off = np.array([p[5] for p in real_ones], dtype=int)
        self.g1_row = np.array([p[2].start for p in real_ones], dtype=int)
        self.g1_col = np.array([p[3].start for p in real_ones], dtype=int)

    def start(self, g_blocks: list[np.ndarray | None]) -> np.ndarray:
        """Rows with D = I and the given G blocks ((N, k, k) Hermitian, None off real blocks)."""
        N = next(g.shape[0] for g in g_blocks if g is not None) if any(g is not None for g in g_blocks) else 1
        X = np.zeros((N, self.size))
        for (k, real, rs, cs, d_off, g_off), g in zip(self.parts, g_blocks):
            if k > 1:
                X[:, d_off:d_off + k * k] = np.eye(k).ravel()
            if real and g is not None:
                X[:, g_off:g_off + k * k] = _pack_hermitian(g)
        return X

    def identity(self) -> np.ndarray:
        """One row: D = I, G = 0."""
        return self.start([None] * len(self.parts))[0]

    def scalings_of(self, x: np.ndarray) -> Scalings:
        """The ``Scalings`` of one parameter row."""
        dl, dr, g = self.scalings(np.asarray(x, dtype=float)[None])
        return Scalings(d_left=dl[0], d_right=dr[0], g=g[0])

    def scalings(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(D_L, D_R, G) of every row."""
        dl, finv, g, f1, factors, _ = self._assemble(X)
        dr = np.zeros((X.shape[0], self.m, self.m), dtype=complex)
        dr[:, self.one_cols, self.one_cols] = (f1**2)[:, self.col_map]
        for i, f in zip(self.multi, factors):
            cs = self.parts[i][3]
            dr[:, cs, cs] = np.conj(np.swapaxes(f, 1, 2)) @ f
        return dl, dr, g

    def _assemble(self, X: np.ndarray):
        N = X.shape[0]
        dl = np.zeros((N, self.n, self.n), dtype=complex)
        finv = np.zeros((N, self.m, self.m), dtype=complex)
        g = np.zeros((N, self.m, self.n), dtype=complex)
        f1 = np.exp(np.clip(X[:, self.one_off], -30.0, 30.0))
        dl[:, self.one_rows, self.one_rows] = (f1**2)[:, self.row_map]
        finv[:, self.one_cols, self.one_cols] = (1.0 / f1)[:, self.col_map]
        g[:, self.g1_col, self.g1_row] = X[:, self.g1_off]
        factors, singular = [], np.zeros(N, dtype=bool)
        for i in self.multi:
            k, real, rs, cs, d_off, g_off = self.parts[i]
            f = (X[:, d_off:d_off + k * k] + 1j * X[:, d_off + k * k:d_off + 2 * k * k]).reshape(N, k, k)
            d = np.conj(np.swapaxes(f, 1, 2)) @ f
            dl[:, rs, rs] = d
            ev = np.linalg.eigvalsh(d)                  # σ(F)² = eigenvalues of F* F
            singular |= ~(ev[:, 0] > ev[:, -1] / MAX_CONDITION**2)
            finv[:, cs, cs] = np.linalg.inv(np.where(singular[:, None, None], np.eye(k), f))
            factors.append(f)
            if real:
                g[:, cs, rs] = _unpack_hermitian(X[:, g_off:g_off + k * k], k)
        return dl, finv, g, f1, factors, singular

    def value_and_gradient(self, X: np.ndarray, Ms: np.ndarray, temperature: float) -> tuple[np.ndarray, np.ndarray]:
        """f_t per row (+∞ where a factor is near-singular, ``MAX_CONDITION``) and its gradient (module
        docstring); ``temperature`` 0 gives λ_max and the gradient of its eigenvector (valid where
        the top eigenvalue is simple)."""
        with np.errstate(all="ignore"):
            dl, finv, g, f1, factors, singular = self._assemble(X)
            MH = np.conj(np.swapaxes(Ms, 1, 2))
            gm = g @ Ms
            A = MH @ dl @ Ms + 1j * (gm - np.conj(np.swapaxes(gm, 1, 2)))
            At = np.conj(np.swapaxes(finv, 1, 2)) @ A @ finv
            At = 0.5 * (At + np.conj(np.swapaxes(At, 1, 2)))
            bad = singular | ~np.all(np.isfinite(At.reshape(X.shape[0], -1)), axis=1)
            At[bad] = np.eye(self.m)
            lam, U = np.linalg.eigh(At)
        top = lam[:, -1]
        if temperature > 0.0:
            w = np.exp((lam - top[:, None]) / temperature)
            total = w.sum(axis=1)
            w /= total[:, None]
            value = top + temperature * np.log(total)
        else:                                  # t = 0: λ_max itself, gradient from its eigenvector
            w = np.zeros_like(lam)
            w[:, -1] = 1.0
            value = top.copy()
        vecs = finv @ U
        Y = Ms @ vecs
        grad = np.zeros_like(X)
        rows = np.einsum("krj,kj->kr", np.abs(Y[:, self.one_rows, :]) ** 2, w) @ self.row_sum
        cols = np.einsum("kcj,kj->kc", np.abs(vecs[:, self.one_cols, :]) ** 2, w * lam) @ self.col_sum
        grad[:, self.one_off] = 2.0 * f1**2 * (rows - cols)
        p1 = np.einsum("kij,kij,kj->ki", Y[:, self.g1_row, :], np.conj(vecs[:, self.g1_col, :]), w)
        grad[:, self.g1_off] = -2.0 * p1.imag                 # h = j(P − P̄) = −2 Im P for a 1×1 G
        for i, f in zip(self.multi, factors):
            k, real, rs, cs, d_off, g_off = self.parts[i]
            yi, xi = Y[:, rs, :], vecs[:, cs, :]
            S = (yi * w[:, None, :]) @ np.conj(np.swapaxes(yi, 1, 2)) \
                - (xi * (w * lam)[:, None, :]) @ np.conj(np.swapaxes(xi, 1, 2))
            Z = 2.0 * f @ S
            grad[:, d_off:d_off + 2 * k * k] = np.concatenate([Z.real.reshape(-1, k * k), Z.imag.reshape(-1, k * k)], 1)
            if real:
                P = (yi * w[:, None, :]) @ np.conj(np.swapaxes(xi, 1, 2))
                grad[:, g_off:g_off + k * k] = _hermitian_gradient(1j * (P - np.conj(np.swapaxes(P, 1, 2))), k)
        value[bad] = np.inf
        return value, grad


def _indices(parts: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(parts).astype(int) if parts else np.zeros(0, dtype=int)


@functools.lru_cache(maxsize=None)
def _triu(k: int) -> tuple[np.ndarray, np.ndarray]:
    return np.triu_indices(k, 1)


def _pack_hermitian(g: np.ndarray) -> np.ndarray:
    """(N, k, k) Hermitian → (N, k²): diagonal, Re and Im of the strict upper triangle."""
    k = g.shape[1]
    iu = _triu(k)
    return np.concatenate([np.real(np.diagonal(g, axis1=1, axis2=2)), g[:, iu[0], iu[1]].real,
                           g[:, iu[0], iu[1]].imag], axis=1)


def _unpack_hermitian(v: np.ndarray, k: int) -> np.ndarray:
    N = v.shape[0]
    iu = _triu(k)
    half = len(iu[0])
    g = np.zeros((N, k, k), dtype=complex)
    g[:, np.arange(k), np.arange(k)] = v[:, :k]
    g[:, iu[0], iu[1]] = v[:, k:k + half] + 1j * v[:, k + half:]
    g[:, iu[1], iu[0]] = v[:, k:k + half] - 1j * v[:, k + half:]
    return g


def _hermitian_gradient(h: np.ndarray, k: int) -> np.ndarray:
    """Gradient in the packed coordinates of a Hermitian G from h with df = Re tr(h dG)."""
    iu = _triu(k)
    return np.concatenate([np.real(np.diagonal(h, axis1=1, axis2=2)), 2.0 * h[:, iu[0], iu[1]].real,
                           2.0 * h[:, iu[0], iu[1]].imag], axis=1)
