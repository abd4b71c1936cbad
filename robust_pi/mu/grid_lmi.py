"""The D/G step of D-K iteration: per-frequency D-G scalings from one convex LMI each.

Fan, Tits & Doyle (IEEE TAC 36(1), 1991): if D ≻ 0 commutes with the structure and G = G* lives
on the real blocks, M* D_L M + j(G M − M* G*) − β² D_R ⪯ 0 ⟹ μ(M) ≤ β. At a fixed level β₀ the
condition is an LMI in (D, G); written with a Schur complement,

    [ β₀² D_R + t I − j(G M − M* G*)    M* D_L ]
    [ D_L M                             D_L    ]  ⪰ 0     (D_L ≻ 0)

it is linear in the variables with M entering only multiplied by them (DPP: the cvxpy problem is
built once and re-solved with M as a parameter). We minimise t (trace D_R = Σm fixes the scale):
t < 0 proves μ(M) < β₀; near β₀ = μ the minimiser is (close to) the optimal scaling, so each
frequency gets its own level, refined by a Dinkelbach iteration (``dg_step``). Whatever the solver
returns, the bound reported at each frequency is the generalised-eigenvalue check
β² = λ_max(H, D_R) of ``grid.scaled_bound`` for the returned scalings: a valid upper bound of μ there.
A solve whose status is not "optimal" is never used (an inaccurate solve counts as a failure): that
frequency falls back to the Osborne-balanced D with G = 0 (a valid, looser bound) and is counted.
"""

from __future__ import annotations

import warnings

import numpy as np

from robust_pi.mu.blocks import Block, BlockStructure
from robust_pi.mu.grid import GridScalings, osborne, osborne_scalings, pick, scaled_bound, verified


#: Clarabel's defaults (1e-8) stall a digit short on these small SDPs; the tolerance affects only
#: how tight the scalings are, since every bound is re-verified by ``scaled_bound``.
SOLVER_OPTIONS = {"tol_gap_abs": 1e-7, "tol_gap_rel": 1e-7, "tol_feas": 1e-7, "tol_ktratio": 1e-6, "max_iter": 500,
                  "max_threads": 1}   # single-threaded: one small SDP per frequency


#: Each pass solves at a level slightly below the current bound: at exactly the optimum the LMI
#: sits on the boundary (t = 0), where Clarabel tends to report "inaccurate"; just below it the
#: minimiser of t is still the scaling that brings the bound down.
LEVEL_FACTOR = 0.97


class LevelLmi:
    """min t s.t. the Schur-form LMI at level β₀ (module docstring), built once per structure."""

    def __init__(self, structure: BlockStructure, *, relaxation: bool = True):
        import cvxpy as cp            # here, not at module level: the solver-free D step needs no cvxpy

        self.structure = structure
        # the same structure with real blocks treated as complex (G = 0): a valid, looser bound
        # used where the mixed LMI is not solved to "optimal"
        self.relaxed = (LevelLmi(BlockStructure(blocks=tuple(Block(kind="complex", rows=b.rows, cols=b.cols)
                                                             if b.kind == "real" else b for b in structure.blocks)),
                                 relaxation=False) if relaxation and structure.has_real else None)
        n, m = structure.matrix_shape
        self.M = cp.Parameter((n, m), complex=True)
        self.beta2 = cp.Parameter(nonneg=True)
        self.t = cp.Variable()
        parts_l, parts_r, parts_g, cons = [], [], [], []
        for block in structure.blocks:
            if block.is_scalar:
                d = cp.Variable((block.rows, block.rows), hermitian=True) if block.rows > 1 else cp.Variable((1, 1))
                cons.append(d >> 1e-6 * np.eye(block.rows))
                parts_l.append(d)
                parts_r.append(d)
            else:
                d = cp.Variable(nonneg=True)
                cons.append(d >= 1e-6)
                parts_l.append(d * np.eye(block.cols))
                parts_r.append(d * np.eye(block.rows))
            if block.kind == "real":
                g = cp.Variable((block.rows, block.rows), hermitian=True) if block.rows > 1 else cp.Variable((1, 1))
                cons += [g << 100 * np.eye(block.rows), g >> -100 * np.eye(block.rows)]
            else:
                g = np.zeros((block.rows, block.cols))
            parts_g.append(g)
        self.d_left, self.d_right = cp.bmat(_diag(parts_l)), cp.bmat(_diag(parts_r))
        self.g = cp.bmat(_diag(parts_g))
        cons.append(cp.real(cp.trace(self.d_right)) == m)
        gm = self.g @ self.M
        top = self.beta2 * self.d_right + self.t * np.eye(m) - 1j * (gm - gm.H)
        schur = cp.bmat([[top, self.M.H @ self.d_left], [self.d_left @ self.M, self.d_left]])
        cons.append(0.5 * (schur + schur.H) >> 0)
        self.problem = cp.Problem(cp.Minimize(self.t), cons)

    def solve(self, M: np.ndarray, beta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
        """Scalings (D_L, D_R, G) for M at level β, solved on the Osborne-balanced F_L M F_R⁻¹ and
        mapped back: D_L = F_L D̃_L F_L, D_R = F_R D̃_R F_R, G = F_R G̃ F_L (F block-scalar, so it
        commutes with the structure and the LMI is congruent). The flag is False when Clarabel did
        not report "optimal" (e.g. "optimal_inaccurate"): then the returned scalings are those of
        the complex relaxation (real blocks as complex, G = 0), or if that fails too the Osborne D
        with G = 0 — valid complex-μ bounds, never the inaccurate solution."""
        import cvxpy as cp

        f_left, f_right = osborne(M, self.structure)
        self.M.value = (f_left[:, None] * np.asarray(M, dtype=complex)) / f_right[None, :]
        self.beta2.value = float(beta) ** 2
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)       # "may be inaccurate": handled below
                self.problem.solve(solver=cp.CLARABEL, **SOLVER_OPTIONS)
            solved = self.problem.status == cp.OPTIMAL
        except cp.error.SolverError:
            solved = False
        if not solved and self.relaxed is not None:   # never use an inaccurate solve
            dl, dr, g, ok = self.relaxed.solve(M, beta)
            return dl, dr, g, False
        if not solved:           # never use an inaccurate solve: fall back to the Osborne D, G = 0
            return np.diag(f_left**2).astype(complex), np.diag(f_right**2).astype(complex), \
                np.zeros((f_right.size, f_left.size), dtype=complex), False
        dl, dr = (_herm(f[:, None] * np.asarray(v.value, dtype=complex) * f[None, :])
                  for f, v in ((f_left, self.d_left), (f_right, self.d_right)))
        g = f_right[:, None] * np.asarray(self.g.value, dtype=complex) * f_left[None, :]
        return dl, dr, g, True


_LMIS: dict = {}


def level_lmi(structure: BlockStructure) -> LevelLmi:
    """The ``LevelLmi`` of ``structure``, built (and its DPP problem compiled by cvxpy) once per process:
    the compile costs about a second per instance, a re-solve with new parameter values does not."""
    if structure not in _LMIS:
        _LMIS[structure] = LevelLmi(structure)
    return _LMIS[structure]


def _herm(v: np.ndarray) -> np.ndarray:
    return 0.5 * (v + v.conj().T)


def dg_step(Ms: np.ndarray, lmi: LevelLmi, warm: GridScalings | None = None, *, passes: int = 2) -> GridScalings:
    """Scalings for each M_k in ``Ms`` (N, Σn, Σm) with verified bounds.

    Each frequency has its own level β_k, updated by the Dinkelbach iteration for this generalised
    eigenvalue problem (Dinkelbach, Management Sci. 13(7), 1967; Crouzeix & Ferland 1991): solve
    the LMI at β_k, set β_k ← the bound the new scalings prove; β_k never increases (the best
    scalings per frequency are kept) and converges to the optimal D-G bound. The start is, per
    frequency, the better of the Osborne complex bound and the ``warm`` scalings (e.g. the
    previous D-K iterate's), both evaluated on these Ms."""
    N = Ms.shape[0]
    best = osborne_scalings(Ms, lmi.structure)
    if warm is not None:
        best = pick(best, GridScalings(d_left=warm.d_left, d_right=warm.d_right, g=warm.g,
                                        upper=verified(Ms, warm), fallbacks=0))
    fallbacks = 0
    for _ in range(passes):
        dl, dr, g, ok = zip(*(lmi.solve(M, max(LEVEL_FACTOR * beta, 1e-9)) for M, beta in zip(Ms, best.upper)))
        dl, dr, g = np.array(dl), np.array(dr), np.array(g)
        upper = scaled_bound(Ms, dl, dr, g)
        fallbacks += int(N - sum(ok))
        best = pick(best, GridScalings(d_left=dl, d_right=dr, g=g, upper=upper, fallbacks=fallbacks))
    return GridScalings(d_left=best.d_left, d_right=best.d_right, g=best.g, upper=verified(Ms, best),
                        fallbacks=fallbacks)


def _diag(parts) -> list[list]:
    """Block-diagonal layout for cp.bmat (zero blocks sized from their neighbours)."""
    shapes = [p.shape if p.shape else (1, 1) for p in parts]
    return [[parts[i] if i == j else np.zeros((shapes[i][0], shapes[j][1])) for j in range(len(parts))]
            for i in range(len(parts))]
