"""Lower bound of mixed real/complex mu with a verified destabilising perturbation.

Split Delta into real blocks Delta_r = diag(delta_i I) and the rest Delta_c. With u = Delta y and
y = M u partitioned conformably, y_r = (I - M_rr Delta_r)^{-1} M_rc u_c, so

    det(I - M Delta) = det(I - M_rr Delta_r) det(I - N(Delta_r) Delta_c),
    N(Delta_r) = M_cc + M_cr Delta_r (I - M_rr Delta_r)^{-1} M_rc.

For fixed real values, the complex power iteration (lower.py) on N gives Delta_c; the pair
destabilises M with sigma_max = max(|delta|_inf, sigma_max(Delta_c)). We minimise
phi(delta) = max(|delta|_inf, 1/lower_c(N(delta))) by Nelder-Mead from 1 + ``starts`` starts
(zero, the real parts of the complex relaxation's witness, then random points) — a local search,
so the result is a lower bound, and it is re-verified. All-real structures: mu_R(M) = max over
|delta_i| <= 1 of the largest real eigenvalue modulus of M Delta_r (the characterisation used by
Young & Doyle, IEEE TAC 42(1), 1997); we search the sign vertices, then refine by Nelder-Mead.
"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.optimize

from robust_pi.mu.blocks import Block, BlockStructure
from robust_pi.mu.lower import LowerBound, complex_power_lower, power_lower_from, verify_witness


def mixed_lower_bound(m: np.ndarray, structure: BlockStructure, *, rng: np.random.Generator | None = None,
                      starts: int = 1) -> LowerBound:
    """Best verified lower bound found; ``lower`` = 0 with no perturbation if none was found."""
    rng = rng or np.random.default_rng(0)
    if not np.any(m):  # mu(0) = 0: no perturbation is destabilising (the searches below divide by mu)
        return LowerBound(lower=0.0, perturbation=None, residual=0.0)
    if not structure.has_real:
        candidate = complex_power_lower(m, structure, rng=rng)
    else:
        split = _Split(m, structure)
        candidate = split.all_real(rng) if structure.all_real else split.mixed(rng, starts)
    if candidate.perturbation is None or not verify_witness(m, structure, candidate.perturbation, rtol=1e-7):
        candidate = LowerBound(lower=0.0, perturbation=None, residual=0.0)
    if structure.has_real and not structure.all_real and not np.any(np.imag(m)):
        real = real_matrix_lower(m, structure, rng)
        if real.lower > candidate.lower:
            return real
    return candidate


def real_matrix_lower(m: np.ndarray, structure: BlockStructure, rng: np.random.Generator) -> LowerBound:
    """For a real M (w = 0, or pi/dt, of a real system) with real and complex blocks: real
    perturbations are in the set, so the all-real search (sign vertices, then Nelder-Mead) over
    every scalar block taken as a real scalar, the full blocks at zero, is a lower bound too —
    often far better than the mixed search there, whose complex sub-problem has real data."""
    scalar = [b.is_scalar for b in structure.blocks]
    if not any(scalar):
        return LowerBound(lower=0.0, perturbation=None, residual=0.0)
    rows = _indices([s for s, k in zip(structure.row_slices(), scalar) if k])
    cols = _indices([s for s, k in zip(structure.col_slices(), scalar) if k])
    sub = BlockStructure(blocks=tuple(Block(kind="real", rows=b.rows, cols=b.cols)
                                      for b, k in zip(structure.blocks, scalar) if k))
    found = _Split(m[np.ix_(rows, cols)], sub).all_real(rng)
    if found.perturbation is None:
        return LowerBound(lower=0.0, perturbation=None, residual=0.0)
    values, it = [], iter(_split_values(sub, found.perturbation))
    for block, k in zip(structure.blocks, scalar):
        values.append(complex(next(it)) if k else np.zeros((block.rows, block.cols)))
    delta = structure.assemble_delta(values)
    if not verify_witness(m, structure, delta, rtol=1e-7):
        return LowerBound(lower=0.0, perturbation=None, residual=0.0)
    residual = float(np.linalg.svd(np.eye(m.shape[0]) - m @ delta, compute_uv=False)[-1])
    return LowerBound(lower=found.lower, perturbation=delta, residual=residual)


class _Split:
    def __init__(self, m: np.ndarray, structure: BlockStructure):
        self.m, self.structure = m, structure
        rows, cols = structure.row_slices(), structure.col_slices()
        real = [b.kind == "real" for b in structure.blocks]
        self.real_sizes = [b.rows for b, r in zip(structure.blocks, real) if r]
        self.r_rows = _indices([s for s, r in zip(rows, real) if r])
        self.r_cols = _indices([s for s, r in zip(cols, real) if r])
        self.c_rows = _indices([s for s, r in zip(rows, real) if not r])
        self.c_cols = _indices([s for s, r in zip(cols, real) if not r])
        self.real = real
        self._warm: np.ndarray | None = None
        self.iterations = 25
        self.compiled = False  # numba power iteration (cheap_lower_bound); Python in the full search
        if not structure.all_real:
            self.sub = BlockStructure(blocks=tuple(b for b, r in zip(structure.blocks, real) if not r))

    def delta_r(self, values: np.ndarray) -> np.ndarray:
        return np.diag(np.repeat(np.asarray(values, dtype=float), self.real_sizes)).astype(complex)

    def reduced(self, values: np.ndarray) -> np.ndarray | None:
        m, dr = self.m, self.delta_r(values)
        if dr.size == 0:
            return m[np.ix_(self.c_rows, self.c_cols)]
        loop = np.eye(len(self.r_rows)) - m[np.ix_(self.r_rows, self.r_cols)] @ dr
        if np.linalg.cond(loop) > 1e12:
            return None
        right = np.linalg.solve(loop, m[np.ix_(self.r_rows, self.c_cols)])
        return m[np.ix_(self.c_rows, self.c_cols)] + m[np.ix_(self.c_rows, self.r_cols)] @ dr @ right

    def phi(self, values: np.ndarray) -> tuple[float, LowerBound | None]:
        n = self.reduced(values)
        if n is None:
            return np.inf, None
        if self._warm is None or self._warm.shape[0] != n.shape[1]:
            self._warm = np.linalg.svd(n)[2][0].conj()
        sub, b = power_lower_from(n, self.sub, self._warm, self.iterations, self.compiled)
        if np.all(np.isfinite(b)) and np.linalg.norm(b) > 0:
            self._warm = b / np.linalg.norm(b)
        if sub.lower <= 0:
            return np.inf, None
        return max(float(np.abs(values).max(initial=0.0)), 1.0 / sub.lower), sub

    def mixed(self, rng: np.random.Generator, starts: int) -> LowerBound:
        relaxed = complex_power_lower(self.m, self.structure, rng=rng)
        x_starts = [np.zeros(len(self.real_sizes))]
        if relaxed.perturbation is not None:
            # entry delta_i of each real block: Delta's rows are M's columns and its columns M's rows
            first = np.cumsum([0] + self.real_sizes[:-1])
            x_starts.append(relaxed.perturbation[self.r_cols[first], self.r_rows[first]].real)
        scale = 1.0 / max(relaxed.lower, 1e-12)
        x_starts += [scale * rng.uniform(-1, 1, len(self.real_sizes)) for _ in range(starts)]
        x_starts = x_starts[: 1 + starts]
        best_x, best_phi = None, np.inf
        for x0 in x_starts:
            # phi = inf where I - M_rr Delta_r is singular: NM's convergence test then computes inf - inf
            with np.errstate(invalid="ignore"):
                result = scipy.optimize.minimize(lambda x: self.phi(x)[0], x0, method="Nelder-Mead",
                                                 options={"xatol": 1e-10, "fatol": 1e-12, "maxfev": 150})
            if result.fun < best_phi:
                best_x, best_phi = result.x, float(result.fun)
        if best_x is None or not np.isfinite(best_phi):
            return LowerBound(lower=0.0, perturbation=None, residual=0.0)
        self.iterations = 200
        _, sub = self.phi(best_x)
        if sub is None:
            return LowerBound(lower=0.0, perturbation=None, residual=0.0)
        return self._assemble(best_x, sub.perturbation)

    def _assemble(self, values: np.ndarray, delta_c: np.ndarray | None) -> LowerBound:
        per_block, it_r, k = [], iter(values), 0
        c_blocks = [] if delta_c is None else _split_values(self.sub, delta_c)
        for is_real in self.real:
            if is_real:
                per_block.append(float(next(it_r)))
            else:
                per_block.append(c_blocks[k])
                k += 1
        delta = self.structure.assemble_delta(per_block)
        residual = float(np.linalg.svd(np.eye(self.m.shape[0]) - self.m @ delta, compute_uv=False)[-1])
        norm = np.linalg.norm(delta, 2)
        return LowerBound(lower=float(1.0 / norm) if norm > 0 else 0.0, perturbation=delta, residual=residual)

    def all_real_vertices(self) -> LowerBound:
        r = len(self.real_sizes)
        best_s, best_lam = None, 0.0
        for s in itertools.product([-1.0, 1.0], repeat=min(r, 8)):
            s = np.resize(np.array(s), r)
            lam = self._real_eig(s)
            if abs(lam) > abs(best_lam):
                best_s, best_lam = s, lam
        return LowerBound(lower=0.0, perturbation=None, residual=0.0) if best_s is None else self._assemble(best_s / best_lam, None)

    def all_real(self, rng: np.random.Generator) -> LowerBound:
        r = len(self.real_sizes)
        vertices = itertools.product([-1.0, 1.0], repeat=r) if r <= 8 else (rng.choice([-1.0, 1.0], r) for _ in range(256))
        best_s, best_lam = None, 0.0
        for s in vertices:
            lam = self._real_eig(np.array(s))
            if abs(lam) > abs(best_lam):
                best_s, best_lam = np.array(s), lam
        start = best_s if best_s is not None else np.ones(r)
        result = scipy.optimize.minimize(lambda s: -abs(self._real_eig(np.clip(s, -1, 1))), start, method="Nelder-Mead",
                                         options={"maxfev": 200 * r})
        s_opt = np.clip(result.x, -1, 1)
        lam = self._real_eig(s_opt)
        if abs(lam) > abs(best_lam):
            best_s, best_lam = s_opt, lam
        if best_s is None or best_lam == 0.0:
            return LowerBound(lower=0.0, perturbation=None, residual=0.0)
        return self._assemble(best_s / best_lam, None)

    def _real_eig(self, s: np.ndarray) -> float:
        """Largest-modulus (numerically) real eigenvalue of M Delta_r(s), 0 if none."""
        eigenvalues = np.linalg.eigvals(self.m @ self.delta_r(s))
        real = eigenvalues[np.abs(eigenvalues.imag) <= 1e-10 * np.maximum(1.0, np.abs(eigenvalues))]
        return float(real[np.argmax(np.abs(real))].real) if real.size else 0.0


def _indices(slices: list[slice]) -> np.ndarray:
    return np.concatenate([np.arange(s.start, s.stop) for s in slices]) if slices else np.zeros(0, dtype=int)


def _split_values(structure: BlockStructure, delta: np.ndarray) -> list[object]:
    out: list[object] = []
    for block, rs, cs in zip(structure.blocks, structure.col_slices(), structure.row_slices()):
        part = delta[rs, cs]
        out.append(part if block.kind == "full" else complex(part[0, 0]))
    return out




def cheap_lower_bound(m: np.ndarray, structure: BlockStructure, warm: dict | None = None) -> LowerBound:
    """A fast verified lower bound for sweeps: power iteration for complex structures; for mixed
    ones the complex problem with the real blocks at 0 (N(0) = M_cc), or the real-eigenvalue
    vertex search when every block is real. ``warm`` (a dict kept by the caller) carries the
    power-iteration vector from one frequency to the next."""
    warm = {} if warm is None else warm
    if not structure.has_real:
        start = warm.get("b")
        if start is None or start.shape[0] != m.shape[1] or not np.all(np.isfinite(start)):
            start = np.linalg.svd(m)[2][0].conj()
        candidate, b = power_lower_from(m, structure, start, 40, compiled=True)
        warm["b"] = b / max(np.linalg.norm(b), 1e-300)
        if candidate.lower > 0 and verify_witness(m, structure, candidate.perturbation, rtol=1e-7):
            return candidate
        candidate = complex_power_lower(m, structure, restarts=0, iterations=60, compiled=True)
        ok = candidate.perturbation is not None and verify_witness(m, structure, candidate.perturbation, rtol=1e-7)
        return candidate if ok else LowerBound(lower=0.0, perturbation=None, residual=0.0)
    split = _Split(m, structure)
    split.compiled = True
    split._warm = warm.get("b_sub")
    if structure.all_real:
        candidate = split.all_real_vertices()
    else:
        _, sub = split.phi(np.zeros(len(split.real_sizes)))
        warm["b_sub"] = split._warm
        candidate = split._assemble(np.zeros(len(split.real_sizes)), None if sub is None else sub.perturbation)
        if sub is None:
            candidate = LowerBound(lower=0.0, perturbation=None, residual=0.0)
    if candidate.perturbation is None or not verify_witness(m, structure, candidate.perturbation, rtol=1e-7):
        return LowerBound(lower=0.0, perturbation=None, residual=0.0)
    return candidate
