"""The mixed D-G upper bound as a parametrised convex problem, built once and re-solved.

For a fixed level beta the LMI of Fan, Tits & Doyle (IEEE TAC 36(1), 1991; see scalings.py)
M^* D_L M + j(G M - M^* G^*) - beta^2 D_R <= 0 is posed as

    minimise t  s.t.  beta^2 D_R + t I - j(G M - M^* G^*) - sum_b x_b P_b >= 0,
                      trace(D_R) = sum(m),  D_i >= delta I,  -g_max I <= G_i <= g_max I,

with every D_i expanded in a Hermitian basis, D_i = sum_b x_b B_b (one real x_b for a full or
1x1 block; k^2 for a k x k repeated scalar), so that M^* D_L M = sum_b x_b P_b with the
parameters P_b = M_i^* B_b M_i (M_i = the rows of M of block i), computed in numpy at each solve.
Every product is then scalar variable x parameter, or G_i x parameter M_i: the problem is DPP
(cvxpy canonicalises it once, ``is_dpp()``), and the PSD cone is only sum(m) x sum(m) (a Schur
complement form would double it, and Clarabel's cost grows with the cube of the cone size).

The problem is always feasible (status "optimal" when the solver works; the sign of t says
whether the LMI holds at beta; docs/math.md §gkyp notes that Clarabel reports infeasible pure
feasibility problems as errors). The trace normalisation makes t an O(1) margin on both sides of
the optimum (the LMI is homogeneous in (D, G)); D >= delta I and |G| <= g_max only restrict the
search (any returned point is a valid certificate, re-checked in scalings.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.scalings import Scalings


class _Cvxpy:
    """cvxpy, imported at its first use here: the package imports this module on the way to the
    solver-free D step (mu.grid_dstep), which needs no cvxpy, and a tune run's design then does not
    pay for the import (robust_pi.tuning.run: the certificate imports it in the helper process)."""

    def __getattr__(self, name: str):
        import cvxpy

        return getattr(cvxpy, name)


cp = _Cvxpy()


@dataclass(frozen=True, kw_only=True)
class LmiOptions:
    """``delta``: smallest eigenvalue allowed in D (trace(D_R) = sum m); ``g_max``: bound on |G|
    (M is pre-balanced to unit size, so G is O(1) at the optimum); ``solver_tol``: Clarabel's
    feasibility and gap tolerances (its 1e-8 default stalls short of it on these complex SDPs,
    whose real embedding is degenerate; the tolerance affects only tightness, since every bound
    is re-certified by scalings.py)."""

    delta: float = 1e-6
    g_max: float = 100.0
    solver_tol: float = 1e-6


@dataclass(frozen=True, kw_only=True)
class LmiSolve:
    """One solve at level beta: ``t`` < 0 means the LMI holds strictly at beta with ``scalings``."""

    beta: float
    t: float
    scalings: Scalings


class DGProblem:
    """The DPP problem for one block structure; ``solve(M, beta)`` only updates parameters."""

    def __init__(self, structure: BlockStructure, options: LmiOptions = LmiOptions()):
        self.structure = structure
        n, m = structure.matrix_shape
        self.beta2 = cp.Parameter(nonneg=True, name="beta2")
        self.t = cp.Variable(name="t")
        self._basis = _hermitian_bases(structure)
        self._x = [cp.Variable(len(basis)) for basis in self._basis]
        self._p = [[cp.Parameter((m, m), complex=True) for _ in basis] for basis in self._basis]
        self._m_rows = [cp.Parameter((b.rows, m), complex=True) if b.kind == "real" else None for b in structure.blocks]
        self._g = [_g_variable(b.rows) if b.kind == "real" else None for b in structure.blocks]
        d_blocks = [x[0] if len(basis) == 1 else sum(x[i] * basis[i] for i in range(len(basis)))
                    for x, basis in zip(self._x, self._basis)]
        self._d_blocks = d_blocks
        self.d_right = _embed(structure, d_blocks, "right")
        constraints = [cp.real(cp.trace(self.d_right)) == m]
        constraints += [d >= options.delta if d.ndim == 0 else _psd(d - options.delta * np.eye(d.shape[0]))
                        for d in d_blocks]
        gm = 0
        for block, g, rows, cs in zip(structure.blocks, self._g, self._m_rows, structure.col_slices()):
            if g is not None:
                k = block.rows
                constraints += _g_bounds(g, options.g_max)
                gm = gm + (_selector(m, cs) @ g @ rows if g.ndim == 2 else g * (_selector(m, cs) @ rows))
        quad = sum(x[i] * p for x, ps in zip(self._x, self._p) for i, p in enumerate(ps))
        top = self.beta2 * self.d_right + self.t * np.eye(m) - quad
        if structure.has_real:
            top = top - 1j * (gm - gm.H)
        constraints.append(_psd(top))
        self.problem = cp.Problem(cp.Minimize(self.t), constraints)
        tol = options.solver_tol
        self._solver_options = {"tol_gap_abs": tol, "tol_gap_rel": tol, "tol_feas": tol, "tol_ktratio": 1e-6,
                                "canon_backend": cp.SCIPY_CANON_BACKEND}  # some atoms here lack CPP support

    def set_matrix(self, m: np.ndarray) -> None:
        """Parameters from M: P_b = M_i^* B_b M_i per basis element, and the real blocks' rows."""
        m = np.asarray(m, dtype=complex)
        for block, basis, params, rs in zip(self.structure.blocks, self._basis, self._p, self.structure.row_slices()):
            rows = m[rs]
            for b, p in zip(basis, params):
                b_full = b if block.is_scalar else np.eye(rows.shape[0])
                p.value = rows.conj().T @ b_full @ rows
        for rows_param, rs in zip(self._m_rows, self.structure.row_slices()):
            if rows_param is not None:
                rows_param.value = m[rs]

    def solve(self, m: np.ndarray, beta: float) -> LmiSolve:
        """Solve at level beta. A status other than "optimal" is re-solved with the fallback
        settings (no equilibration; then a 3x looser tolerance); if none is "optimal",
        ``NumericalFailure`` (an inaccurate status is never used)."""
        self.set_matrix(m)
        self.beta2.value = float(beta) ** 2
        statuses = []
        for settings in self._attempts():
            try:
                self.problem.solve(solver=cp.CLARABEL, **settings)
            except cp.error.SolverError as exc:
                statuses.append(f"solver error: {exc}")
                continue
            if self.problem.status == cp.OPTIMAL:
                return LmiSolve(beta=float(beta), t=float(self.t.value), scalings=self._scalings())
            statuses.append(repr(self.problem.status))
        raise NumericalFailure("mixed mu upper bound (D-G LMI)", f"Clarabel status {', then '.join(statuses)}",
                               "rescale M or use the complex bound")

    def _attempts(self) -> list[dict]:
        base = self._solver_options
        looser = {k: (3 * v if k.startswith("tol_") and k != "tol_ktratio" else v) for k, v in base.items()}
        return [base, {**base, "equilibrate_enable": False}, looser]

    def _scalings(self) -> Scalings:
        blocks = [np.atleast_2d(np.asarray(d.value, dtype=complex)) for d in self._d_blocks]
        blocks = [0.5 * (d + d.conj().T) for d in blocks]
        g_blocks = [None if g is None else 0.5 * (np.atleast_2d(g.value) + np.atleast_2d(g.value).conj().T)
                    for g in self._g]
        return Scalings(d_left=self.structure.block_diag(blocks, "left"),
                        d_right=self.structure.block_diag(blocks, "right"), g=self.structure.g_matrix(g_blocks))


def _hermitian_bases(structure: BlockStructure) -> list[list[np.ndarray]]:
    """Per block: a real basis of the k x k Hermitian matrices (k = 1 for full blocks)."""
    out = []
    for block in structure.blocks:
        k = block.rows if block.is_scalar else 1
        basis = []
        for i in range(k):
            for j in range(i, k):
                e = np.zeros((k, k), dtype=complex)
                e[i, j] = e[j, i] = 1.0
                basis.append(e)
                if i != j:
                    f = np.zeros((k, k), dtype=complex)
                    f[i, j], f[j, i] = 1j, -1j
                    basis.append(f)
        out.append(basis)
    return out


def _g_variable(k: int):
    # a 1x1 Hermitian is a real scalar (cvxpy warns on 1x1 Hermitian variables)
    return cp.Variable((k, k), hermitian=True) if k > 1 else cp.Variable()


def _psd(expression):
    """expression >> 0 for a Hermitian matrix expression."""
    return 0.5 * (expression + expression.H) >> 0


def _g_bounds(g, g_max: float) -> list:
    if g.ndim == 0:
        return [g <= g_max, g >= -g_max]
    k = g.shape[0]
    return [_psd(g_max * np.eye(k) - g), _psd(g_max * np.eye(k) + g)]


def _selector(size: int, sl: slice) -> np.ndarray:
    e = np.zeros((size, sl.stop - sl.start))
    e[sl, :] = np.eye(sl.stop - sl.start)
    return e


def _embed(structure: BlockStructure, d_blocks, side: str):
    """D_R (side "right") from the per-block D_i (k x k, or 1x1 times I for full blocks)."""
    size = structure.matrix_shape[1]
    terms = []
    for block, d, sl in zip(structure.blocks, d_blocks, structure.col_slices()):
        e = _selector(size, sl)
        terms.append(e @ d @ e.T if d.ndim == 2 else d * (e @ e.T))
    return sum(terms[1:], terms[0])
