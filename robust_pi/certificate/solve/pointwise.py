"""The frequency-wise mixed-mu LMI at one frequency: a necessary condition for any piece.

If a GKYP piece with constant (D, G) holds on an interval, the frequency-wise inequality
M(j w)^* D_L M(j w) + j (G M - M^* G^H) - beta^2 D_R < 0 holds at every w of the interval (check/kyp.py).
So if at some w no (D >= I, G) satisfies it (minimum slack t > 0, status optimal), no cover piece
containing w can be certified at this beta, however fine the cover: the cover search can stop with
a negative verdict. This is a solver verdict about the D-G upper bound (not a lower bound on mu
and not an exact proof); it is used only to stop searching, never to certify.
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np

from robust_pi.mu.blocks import BlockStructure


def frequency_response(A, B, C, D, omega: float, dt: float | None) -> np.ndarray:
    """M(j w) (continuous) or M(e^{j w dt}) (discrete)."""
    lam = np.exp(1j * omega * dt) if dt is not None else 1j * omega
    return C @ np.linalg.solve(lam * np.eye(A.shape[0]) - A, B) + D


def pointwise_slack(M: np.ndarray, structure: BlockStructure, beta: float) -> float | None:
    """Minimum t with M^* D_L M + j(G M - M^* G^H) - beta^2 D_R <= t I, D_i >= I, t >= -1;
    None when Clarabel does not reach status optimal."""
    d_vars, g_vars, cons = [], [], []
    for block in structure.blocks:
        k = block.rows
        d = cp.Variable((k, k), hermitian=True) if block.is_scalar else cp.Variable()
        cons.append(d >> np.eye(k) if block.is_scalar else d >= 1)
        d_vars.append(d if block.is_scalar else d * np.eye(1))
        g_vars.append(cp.Variable((k, k), hermitian=True) if block.kind == "real" else None)
    D_L = _diag(structure, d_vars, "left")
    D_R = _diag(structure, d_vars, "right")
    G = _g(structure, g_vars)
    t = cp.Variable()
    H = M.conj().T @ D_L @ M + 1j * (G @ M - M.conj().T @ G.H) - beta ** 2 * D_R
    size = M.shape[1]
    cons += [cp.hermitian_wrap((H + H.H) / 2) << t * np.eye(size), t >= -1]
    problem = cp.Problem(cp.Minimize(t), cons)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        try:
            problem.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return None
    return float(t.value) if problem.status == cp.OPTIMAL else None


def _diag(structure: BlockStructure, d_vars, side: str):
    parts = []
    for block, d in zip(structure.blocks, d_vars):
        size = block.cols if side == "left" else block.rows
        parts.append(d if block.is_scalar else d[0, 0] * np.eye(size))
    sizes = [p.shape[0] for p in parts]
    return cp.bmat([[parts[i] if i == j else np.zeros((sizes[i], sizes[j])) for j in range(len(parts))]
                    for i in range(len(parts))])


def _g(structure: BlockStructure, g_vars):
    blocks = structure.blocks
    return cp.bmat([[g if (i == j and g is not None) else np.zeros((bi.rows, bj.cols))
                     for j, bj in enumerate(blocks)] for i, (bi, g) in enumerate(zip(blocks, g_vars))])
