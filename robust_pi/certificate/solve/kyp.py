"""The (generalised) KYP LMI certifying a mixed-mu upper bound over frequency, built in cvxpy.

For M(lambda) = C (lambda I - A)^{-1} B + D_m and constant scalings (D, G) in the structure
(robust_pi.mu.blocks), the multiplier

    Pi = [[D_L, -j G^H], [j G, -beta^2 D_R]]   gives   [M; I]^* Pi [M; I]
       = M^* D_L M + j (G M - M^* G^H) - beta^2 D_R,

the Fan-Tits-Doyle / Young mixed-mu quantity (docs/math.md §mixed-dg). If it is negative definite at a
frequency, mu(M) < beta there. The frequency-wise inequality on a region Lambda(Phi, Psi)
(check/regions.py) follows from the LMI (Rantzer 1996 for Psi = 0; Iwasaki & Hara 2005, Theorem 1)

    L = E^T (Phi (x) P + Psi (x) Q) E + F^T Pi F  <  0,   E = [[A, B], [I, 0]],  F = [[C, D_m], [0, I]],

with P Hermitian and Q >= 0: multiply by zeta = [(lambda I - A)^{-1} B; I] on both sides; E zeta =
[lambda; 1] (x) X, so the first term is X^*((v^* Phi v) P + (v^* Psi v) Q) X >= 0 on the region and
F zeta = [M(lambda); I]. L is polynomial in the data: no inversion, so it can be checked exactly.

The problem is posed with a slack (Clarabel reports infeasible feasibility problems as errors):
minimise t subject to L <= t I, t >= -1, D_i >= I, Q >= 0 (homogeneous: a strictly feasible
level reaches t = -1; an infeasible one stops at its best t > 0). beta^2 and Psi are
cvxpy Parameters, so one build is re-solved for every level and interval (DPP).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.mu.blocks import BlockStructure


#: Clarabel settings tried in turn until one ends with status optimal (never "optimal_inaccurate").
#: KYP LMIs are degenerate at their optimum; on infeasible levels the default 1e-8 tolerances
#: sometimes stall where 1e-7 or a larger static regularisation converge. A positive result is
#: re-proven exactly anyway; these only decide whether a level is reported as not certifiable.
#: Every attempt runs Clarabel single-threaded: the LMIs are small (tens of rows), so threads only
#: add synchronisation (a complex-Psi piece measured 0.55 s with all cores, 0.2 s with one, same
#: iterations and result; benchmarks/README.md "tune").
SINGLE_THREAD = {"max_threads": 1}
SOLVER_ATTEMPTS = tuple({**SINGLE_THREAD, **attempt} for attempt in (
    {},
    {"tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7},
    {"static_regularization_constant": 1e-7},
    {"max_iter": 500, "max_step_fraction": 0.9},
))


@dataclass(frozen=True, kw_only=True)
class KypOptions:
    """Optional bounds (None: unbounded). Experiments on lightly damped discrete systems showed that
    bounds on D, P, Q make Clarabel stall ("InsufficientProgress") on infeasible levels, while the
    unbounded slack form with t >= -1 and D >= I solved feasible and infeasible levels to status
    optimal; so the default is no bounds."""

    d_max: float | None = None
    p_max: float | None = None


@dataclass(frozen=True, kw_only=True)
class KypScalings:
    """Decoded solver output: per-block D_i (k x k, or 1 x 1 for a full block), G_i (k x k on real
    blocks, None elsewhere), P, Q (None for an every-frequency piece) and the slack t."""

    d_blocks: tuple[np.ndarray, ...]
    g_blocks: tuple[np.ndarray | None, ...]
    P: np.ndarray
    Q: np.ndarray | None
    slack: float


@dataclass(frozen=True, kw_only=True)
class KypProblem:
    """A built problem: set ``beta2`` and ``psi`` (psi11, psi12_re, psi12_im, psi22), then ``solve``."""

    problem: cp.Problem
    beta2: cp.Parameter
    psi: tuple[cp.Parameter, cp.Parameter, cp.Parameter, cp.Parameter]
    variables: dict
    real: bool = False

    def solve(self, beta: float, psi: tuple[float, float, float, float] | None) -> KypScalings:
        """Solve at level beta on the region psi (None: every frequency); status must be optimal."""
        if self.real and psi is not None and psi[2] != 0:
            raise ValueError("the real form needs a real Psi (psi12_im = 0)")
        self.beta2.value = float(beta) ** 2
        for param, value in zip(self.psi, psi or (0.0, 0.0, 0.0, 0.0)):
            param.value = float(value)
        outcomes = []
        for settings in SOLVER_ATTEMPTS:
            outcome = attempt_solve(self.problem, settings)
            if outcome == cp.OPTIMAL:
                return self.decode(with_q=psi is not None)
            outcomes.append(outcome)
        raise NumericalFailure("KYP LMI solve", f"Clarabel outcomes {outcomes} (none optimal)", "rescale the system")

    def _g_value(self, g, block_is_real: bool) -> np.ndarray | None:
        """G_i as a complex Hermitian matrix (j S_i in the real form), None off real blocks."""
        if g is None:
            return None if not block_is_real else np.zeros((1, 1), dtype=complex)
        value = np.atleast_2d(np.asarray(g.value, dtype=complex))
        return 1j * value if self.real else value

    def decode(self, *, with_q: bool) -> KypScalings:
        v = self.variables
        return KypScalings(
            d_blocks=tuple(np.atleast_2d(np.asarray(d.value, dtype=complex)) for d in v["d"]),
            g_blocks=tuple(self._g_value(g, block_is_real) for g, block_is_real in zip(v["g"], v["real_blocks"])),
            P=np.asarray(v["P"].value, dtype=complex),
            Q=np.asarray(v["Q"].value, dtype=complex) if with_q else None,
            slack=float(v["t"].value))


def attempt_solve(problem: cp.Problem, settings: dict) -> str:
    """One Clarabel solve; returns the cvxpy status ("solver error" if Clarabel raised)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # an inaccurate status is handled by the caller
            problem.solve(solver=cp.CLARABEL, **settings)
    except cp.error.SolverError:
        return "solver error"
    return problem.status


def build_kyp_problem(A: np.ndarray, B: np.ndarray, C: np.ndarray, Dm: np.ndarray,
                      structure: BlockStructure, *, discrete: bool, real: bool = False,
                      options: KypOptions = KypOptions()) -> KypProblem:
    """Build (once) the slack-minimising KYP/GKYP problem for M = (A, B, C, Dm) and a structure.

    ``real=True`` (only for a real Psi; psi12_im must stay 0) restricts to real symmetric P, Q, D
    and G = j S with S real skew-symmetric, so that Pi and L are real: no loss for real (A, B, C,
    D_m), since conj L(P, Q, D, G) = L(conj P, conj Q, conj D, -conj G) when Psi is real, and the
    average of the two solutions is feasible (convexity). Half the size of the complex problem."""
    n, q = A.shape[0], B.shape[1]
    beta2 = cp.Parameter(nonneg=True, name="beta2")
    psi = tuple(cp.Parameter(name=name) for name in ("psi11", "psi12_re", "psi12_im", "psi22"))
    kind = {"symmetric": True} if real else {"hermitian": True}
    P = cp.Variable((n, n), name="P", **kind)
    Q = cp.Variable((n, n), name="Q", **kind)
    t = cp.Variable(name="t")
    d_vars, g_vars, cons = _scaling_variables(structure, options, real)
    D_L, D_R, G = _assemble(structure, d_vars, g_vars)
    if real:  # G = j S: -j G^H = -S^T and j G = -S
        Pi = cp.bmat([[D_L, -G.T], [-G, -beta2 * D_R]])
    else:
        Pi = cp.bmat([[D_L, -1j * G.H], [1j * G, -beta2 * D_R]])
    E = np.block([[A, B], [np.eye(n), np.zeros((n, q))]])
    F = np.block([[C, Dm], [np.zeros((q, n)), np.eye(q)]])
    X = _kron_terms(P, Q, psi, discrete, real)
    L = E.T @ X @ E + F.T @ Pi @ F
    L = cp.symmetric_wrap((L + L.T) / 2) if real else cp.hermitian_wrap((L + L.H) / 2)
    eye = np.eye(n)
    cons += [L << t * np.eye(n + q), t >= -1, Q >> 0]
    if options.p_max is not None:
        cons += [Q << options.p_max * eye, P << options.p_max * eye, P >> -options.p_max * eye]
    problem = cp.Problem(cp.Minimize(t), cons)
    variables = {"d": d_vars, "g": g_vars, "P": P, "Q": Q, "t": t,
                 "real_blocks": [b.kind == "real" for b in structure.blocks]}
    return KypProblem(problem=problem, beta2=beta2, psi=psi, variables=variables, real=real)


def _kron_terms(P, Q, psi, discrete: bool, real: bool):
    """Phi (x) P + Psi (x) Q as a 2 x 2 block matrix."""
    p11, p12r, p12i, p22 = psi
    if real:
        off = p12r * Q
        return cp.bmat([[P + p11 * Q, off], [off, -P + p22 * Q]] if discrete else
                       [[p11 * Q, P + off], [P + off, p22 * Q]])
    if discrete:
        top = [P + p11 * Q, p12r * Q + 1j * (p12i * Q)]
        bottom = [p12r * Q - 1j * (p12i * Q), -P + p22 * Q]
    else:
        top = [p11 * Q, P + p12r * Q + 1j * (p12i * Q)]
        bottom = [P + p12r * Q - 1j * (p12i * Q), p22 * Q]
    return cp.bmat([top, bottom])


def _scaling_variables(structure: BlockStructure, options: KypOptions, real: bool):
    """Per-block D_i >= I (Hermitian, or real symmetric) and G_i on real blocks: Hermitian, or in the
    real form the skew part S_i = V - V^T (G_i = j S_i; none for a 1 x 1 real block, where S = 0)."""
    d_vars, g_vars, cons = [], [], []
    for block in structure.blocks:
        if block.is_scalar:
            k = block.rows
            d = cp.Variable((k, k), **({"symmetric": True} if real else {"hermitian": True}))
            cons += [d >> np.eye(k)] + ([] if options.d_max is None else [d << options.d_max * np.eye(k)])
        else:
            d = cp.Variable()
            cons += [d >= 1] + ([] if options.d_max is None else [d <= options.d_max])
        d_vars.append(d)
        g_vars.append(_g_variable(block.rows, real) if block.kind == "real" else None)
    return d_vars, g_vars, cons


def _g_variable(k: int, real: bool):
    if not real:
        return cp.Variable((k, k), hermitian=True)
    if k == 1:
        return None
    V = cp.Variable((k, k))
    return V - V.T


def _assemble(structure: BlockStructure, d_vars, g_vars):
    """D_L (sum n), D_R (sum m) block diagonal and G (sum m x sum n), as cvxpy expressions."""
    left, right = [], []
    for block, d in zip(structure.blocks, d_vars):
        left.append(d if block.is_scalar else d * np.eye(block.cols))
        right.append(d if block.is_scalar else d * np.eye(block.rows))
    D_L, D_R = _block_diag(left), _block_diag(right)
    rows = []
    for i, (bi, g) in enumerate(zip(structure.blocks, g_vars)):
        rows.append([g if (i == j and g is not None) else np.zeros((bi.rows, bj.cols))
                     for j, bj in enumerate(structure.blocks)])
    return D_L, D_R, cp.bmat(rows)


def _block_diag(parts):
    sizes = [p.shape[0] for p in parts]
    return cp.bmat([[parts[i] if i == j else np.zeros((sizes[i], sizes[j])) for j in range(len(parts))]
                    for i in range(len(parts))])
