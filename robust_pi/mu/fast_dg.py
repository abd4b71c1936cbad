"""Fast mixed D-G upper bound without a conic solver: quasi-Newton on the generalised eigenvalue.

For D_i > 0 (commuting with the structure) and Hermitian G_i on the real blocks, the smallest
beta satisfying the Fan-Tits-Doyle LMI (scalings.py) is beta(D, G)^2 = lambda_max of the
Hermitian-definite pencil (A, B) = (M^* D_L M + j(G M - M^* G^*), D_R). Any D, G give a valid
bound, so this path is sound whatever the optimiser does: the value returned is recomputed by
``certified_upper`` on the original M.

lambda_max is not smooth where eigenvalues coalesce (typical at the optimum with real blocks),
so BFGS minimises the log-sum-exp surrogate f_t = t log sum_k exp(lambda_k / t) >= lambda_max
(Nesterov, Math. Program. 103, 2005) for a decreasing sequence of t, each warm-started. With
B-orthonormal eigenvectors X (X^* D_R X = I), Y = M X and softmax weights w_k, the derivative is
df = sum_k w_k x_k^* (dA - lambda_k dB) x_k, i.e. per block
  dD_i: Re tr((Y_i W Y_i^* - X_i W Lambda X_i^*) dD_i) (Y_i rows of block i, X_i its columns),
  dG_i: Re tr(j(P_i - P_i^*) dG_i), P_i = Y_i W X_i^*      (W = diag(w)).
Parameters: D_i = exp(2 a_i) for 1x1 and full blocks, D_i = F_i^* F_i (F_i complex k x k, full
Hermitian D) for k x k repeated scalars; G_i Hermitian k x k (full blocks for repeated reals).
M is pre-balanced by the complex-bound factors and normalised, as in mixed_bound.py.
This Python objective is the reference implementation; by default the same objective runs
compiled (jit_kernels.py for 1x1 scalars and full blocks, jit_general.py with repeated scalars)
with the numba BFGS of jit_bfgs.py.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.optimize

from robust_pi.errors import NumericalFailure
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import ComplexBound
from robust_pi.mu.jit_bound import (MIXED_TEMPERATURES, balanced_normalised, compiled_dg, compiled_general,
                                   diagonal_layout, general_layout, mapped_back)
from robust_pi.mu.mixed_bound import MixedBound, map_back
from robust_pi.mu.scalings import Scalings, certified_upper, well_conditioned

TEMPERATURES = (1e-2, 1e-4)
#: relative shifts tried when the optimised D_R is ill-conditioned (fast_mixed_bound)
REGULARISATION = (1e-10, 1e-8, 1e-6)


class FastDG:
    """Packing of (D, G) into a real vector and the smoothed objective with its gradient."""

    def __init__(self, structure: BlockStructure):
        self.structure = structure
        self.k = [b.rows if b.is_scalar else 1 for b in structure.blocks]
        self.real = [b.kind == "real" for b in structure.blocks]
        self.d_size = [1 if k == 1 else 2 * k * k for k in self.k]
        self.g_size = [k * k if r else 0 for k, r in zip(self.k, self.real)]
        self.size = sum(self.d_size) + sum(self.g_size)
        self.triu = [np.triu_indices(k, 1) for k in self.k]
        self.rs, self.cs = structure.row_slices(), structure.col_slices()
        # all blocks 1x1 scalars or full: D_L, D_R diagonal, G diagonal (vectorised objective)
        self.diagonal = all(k == 1 for k in self.k)
        self.row_block = np.concatenate([np.full(r.stop - r.start, i) for i, r in enumerate(self.rs)])
        self.col_block = np.concatenate([np.full(c.stop - c.start, i) for i, c in enumerate(self.cs)])
        self.g_rows = np.array([r.start for r, real in zip(self.rs, self.real) if real], dtype=int)
        self.g_cols = np.array([c.start for c, real in zip(self.cs, self.real) if real], dtype=int)

    def start(self) -> np.ndarray:
        """D = I, G = 0."""
        parts = [np.zeros(1) if k == 1 else np.concatenate([np.eye(k).ravel(), np.zeros(k * k)]) for k in self.k]
        return np.concatenate(parts + [np.zeros(sum(self.g_size))])

    def unpack(self, x: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray | None]]:
        """(F or exp(a) per block, D_i per block, G_i per block or None)."""
        factors, d_blocks, g_blocks, pos = [], [], [], 0
        for k in self.k:
            if k == 1:
                f = np.exp(np.clip(x[pos:pos + 1], -30.0, 30.0)).reshape(1, 1).astype(complex)
                pos += 1
            else:
                f = (x[pos:pos + k * k] + 1j * x[pos + k * k:pos + 2 * k * k]).reshape(k, k)
                pos += 2 * k * k
            factors.append(f)
            d_blocks.append(f.conj().T @ f)
        for k, r, iu in zip(self.k, self.real, self.triu):
            if not r:
                g_blocks.append(None)
                continue
            v = x[pos:pos + k * k]
            pos += k * k
            if k == 1:
                g_blocks.append(v.reshape(1, 1).astype(complex))
                continue
            g = np.diag(v[:k]).astype(complex)
            half = len(iu[0])
            g[iu] = v[k:k + half] + 1j * v[k + half:]
            g_blocks.append(g + np.triu(g, 1).conj().T)
        return factors, d_blocks, g_blocks

    def scalings(self, x: np.ndarray) -> Scalings:
        return self._assemble(*self.unpack(x)[1:])

    def _assemble(self, d_blocks: list[np.ndarray], g_blocks: list[np.ndarray | None]) -> Scalings:
        n, m = self.structure.matrix_shape
        d_left, d_right = np.zeros((n, n), dtype=complex), np.zeros((m, m), dtype=complex)
        g = np.zeros((m, n), dtype=complex)
        for k, d, gi, rs, cs in zip(self.k, d_blocks, g_blocks, self.rs, self.cs):
            if k == 1:
                d_left[rs, rs] = d[0, 0] * np.eye(rs.stop - rs.start)
                d_right[cs, cs] = d[0, 0] * np.eye(cs.stop - cs.start)
            else:
                d_left[rs, rs] = d_right[cs, cs] = d
            if gi is not None:
                g[cs, rs] = gi
        return Scalings(d_left=d_left, d_right=d_right, g=g)

    def value_and_gradient(self, x: np.ndarray, m: np.ndarray, temperature: float) -> tuple[float, np.ndarray]:
        """f_t(x) and its gradient (module docstring)."""
        if self.diagonal:
            return self._diagonal_value_and_gradient(x, m, temperature)
        factors, d_blocks, g_blocks = self.unpack(x)
        sc = self._assemble(d_blocks, g_blocks)
        gm = sc.g @ m
        a = m.conj().T @ sc.d_left @ m + 1j * (gm - gm.conj().T)
        try:
            lam, vecs = scipy.linalg.eigh(0.5 * (a + a.conj().T), sc.d_right, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            return 1e300, np.zeros_like(x)
        top = lam[-1]
        w = np.exp((lam - top) / temperature)
        total = w.sum()
        value = top + temperature * np.log(total)
        w /= total
        y = m @ vecs
        d_grad, g_grad = [], []
        for k, f, g, rs, cs, iu in zip(self.k, factors, g_blocks, self.rs, self.cs, self.triu):
            yi, xi = y[rs], vecs[cs]
            if k == 1:  # d_i I on n_i rows and m_i columns (non-square full blocks: n_i != m_i)
                trace = np.sum(w * np.abs(yi) ** 2) - np.sum(w * lam * np.abs(xi) ** 2)
                d_grad.append([2.0 * f[0, 0].real ** 2 * trace])
            else:
                z = 2.0 * f @ ((yi * w) @ yi.conj().T - (xi * (w * lam)) @ xi.conj().T)
                d_grad.append(np.concatenate([z.real.ravel(), z.imag.ravel()]))
            if g is not None:
                p = (yi * w) @ xi.conj().T
                h = 1j * (p - p.conj().T)
                g_grad.append(np.concatenate([np.diag(h).real, 2 * h[iu].real, 2 * h[iu].imag]))
        return float(value), np.concatenate(d_grad + g_grad)

    def _diagonal_value_and_gradient(self, x: np.ndarray, m: np.ndarray, temperature: float) -> tuple[float, np.ndarray]:
        """Same as the general case when every D_i is d_i I (d_i = exp(2 a_i)) and G is diagonal:
        the pencil is reduced with D_R^{-1/2} and all per-block sums are vectorised."""
        nb = len(self.k)
        d = np.exp(2.0 * np.clip(x[:nb], -30.0, 30.0))
        g = x[nb:]
        gm = np.zeros((m.shape[1], m.shape[1]), dtype=complex)
        gm[self.g_cols] = g[:, None] * m[self.g_rows]
        a = (m.conj().T * d[self.row_block]) @ m + 1j * (gm - gm.conj().T)
        scale = 1.0 / np.sqrt(d[self.col_block])
        try:
            lam, u = np.linalg.eigh(scale[:, None] * a * scale[None, :])
        except np.linalg.LinAlgError:
            return 1e300, np.zeros_like(x)
        top = lam[-1]
        w = np.exp((lam - top) / temperature)
        total = w.sum()
        w /= total
        vecs = scale[:, None] * u
        y = m @ vecs
        trace = (np.bincount(self.row_block, weights=np.abs(y) ** 2 @ w, minlength=nb)
                 - np.bincount(self.col_block, weights=np.abs(vecs) ** 2 @ (w * lam), minlength=nb))
        p = np.sum(y[self.g_rows] * vecs[self.g_cols].conj() * w, axis=1)
        return float(top + temperature * np.log(total)), np.concatenate([2.0 * d * trace, -2.0 * p.imag])


def fast_dg_scalings(m_tilde: np.ndarray, structure: BlockStructure, *, max_iter: int = 100,
                     temperatures: tuple[float, ...] | None = None, compiled: bool = True) -> Scalings:
    """D, G for the (pre-balanced, normalised) matrix ``m_tilde`` found by BFGS on f_t with
    decreasing t. Only a candidate: callers certify it with ``certified_upper``.
    ``compiled`` (default): numba BFGS (jit_bfgs.py) on the diagonal objective (1x1 scalars and
    full blocks, jit_kernels.py) or on the general one (repeated scalars, jit_general.py), with
    temperatures MIXED_TEMPERATURES = (1e-2, 1e-4, 1e-6) unless given (t = 0 is lambda_max
    itself); ``compiled=False`` (or a failure of the compiled linear algebra): scipy BFGS on the
    objective below with TEMPERATURES (which must be > 0 there)."""
    diagonal = diagonal_layout(structure) if compiled else None
    if diagonal is not None:
        d, g = compiled_dg(m_tilde, diagonal, MIXED_TEMPERATURES if temperatures is None else temperatures, max_iter)
        return diagonal.scalings(d, g, structure.matrix_shape)
    layout = FastDG(structure)
    if compiled:  # repeated scalars: the same objective compiled (jit_general.py), same packing
        x = compiled_general(m_tilde, general_layout(structure), layout.start(),
                             MIXED_TEMPERATURES if temperatures is None else temperatures, max_iter)
        if x is not None and np.all(np.isfinite(x)):
            scalings = layout.scalings(x)
            if well_conditioned(scalings.d_right):
                return scalings
        # the compiled run drove D_R towards singular (D-G infimum not attained): Python path
    temperatures = tuple(t for t in (temperatures or ()) if t > 0.0) or TEMPERATURES
    x = layout.start()
    for t in temperatures:
        result = scipy.optimize.minimize(layout.value_and_gradient, x, args=(m_tilde, t), jac=True, method="BFGS",
                                         options={"maxiter": max_iter, "gtol": 1e-3 * t})
        if np.all(np.isfinite(result.x)) and result.fun < 1e299:
            x = result.x
    return layout.scalings(x)


def fast_mixed_bound(m: np.ndarray, structure: BlockStructure, complex_bound: ComplexBound) -> MixedBound:
    """Certified mixed bound from the fast path: M is balanced by the complex-bound factors and
    normalised by its value (as in mixed_bound.py), the BFGS scalings are mapped back and the
    bound is ``certified_upper`` on the original M; never worse than the complex bound. If the
    optimised D_R is ill-conditioned, D + eps I (REGULARISATION) is certified too and the best kept."""
    scale = complex_bound.upper
    best = MixedBound(upper=scale, scalings=complex_bound.scalings, bracket_low=0.0, solves=0)
    if scale <= 0.0:
        return best
    diagonal = diagonal_layout(structure)
    if diagonal is not None:  # diagonal F: balance and map back elementwise
        d0 = np.array([abs(f[0, 0]) ** 2 for f in complex_bound.factors])
        d, g = compiled_dg(balanced_normalised(m, diagonal, d0, scale), diagonal)
        scalings = mapped_back(diagonal, d, g, d0, scale, structure.matrix_shape)
    else:
        f_left = structure.block_diag(list(complex_bound.factors), "left")
        f_right = structure.block_diag(list(complex_bound.factors), "right")
        m_tilde = f_left @ np.linalg.solve(f_right.T, m.T).T / scale
        scalings = map_back(fast_dg_scalings(m_tilde, structure), f_left, f_right, scale)
    for eps in (0.0, *REGULARISATION):  # the shifted candidates only while D_R is ill-conditioned
        candidate = scalings if eps == 0.0 else _regularised(scalings, eps)
        try:
            value = certified_upper(m, candidate)
        except NumericalFailure:  # D_R numerically singular: these scalings prove nothing
            continue
        if value < best.upper:
            best = MixedBound(upper=value, scalings=candidate, bracket_low=0.0, solves=0)
        if well_conditioned(candidate.d_right):
            break
    return best


def _regularised(s: Scalings, eps: float) -> Scalings:
    """D + eps |D| I on both sides (still commuting with the structure, and positive definite),
    for optima approached with D_R singular (the D-G infimum is then not attained)."""
    shift = eps * float(np.abs(s.d_right).max())
    return Scalings(d_left=s.d_left + shift * np.eye(s.d_left.shape[0]),
                    d_right=s.d_right + shift * np.eye(s.d_right.shape[0]), g=s.g)
