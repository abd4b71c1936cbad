"""D step of the full-order D-K baseline, part 1: per-frequency D scalings and their absorption.

Classical (complex) D-K (Doyle 1985; Zhou, Doyle & Glover 1996, §11.4 and ch. 10): every
uncertainty block is treated as complex and the scaling is **diagonal** — one positive d per
channel of a repeated scalar block (a diagonal D commutes with δ I, so it is an admissible,
if not the fullest, scaling) and d I for a full block; the performance block's d is fixed to 1
(D is defined up to scale). At each design frequency the scalings minimise the complex bound
σ̄(D_L^{1/2} M D_R^{-1/2}) (``d_data``; no G: real blocks are complex in the D step; the
controller is afterwards verified with mixed μ, real blocks real).

With the fits F_i(s), |F_i(jν)| ≈ d_i(ν)^{1/2} (``fit``), the scaled plant is

    P_D = diag(F_z(s), I_{e}) · P · diag(F_w(s)⁻¹, I_{u})

(F_z on the z rows channel by channel, F_w⁻¹ on the matching w columns), so that
F_l(P_D, K) = F_z F_l(P, K) F_w⁻¹ and ‖F_l(P_D, K)‖∞ bounds the complex μ of F_l(P, K).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import minimize

from robust_pi.mu.blocks import Block, BlockStructure
from robust_pi.fullorder.fit import MagnitudeFit, fit_magnitude


@dataclass(frozen=True, kw_only=True)
class Channels:
    """The diagonal D's channels: rows (z) and columns (w) of M that channel i scales."""

    structure: BlockStructure                    # every scalar channel a 1×1 complex block, full blocks kept
    rows: tuple[slice, ...]
    cols: tuple[slice, ...]


@dataclass(frozen=True, kw_only=True)
class DData:
    d: np.ndarray          # (N, n_channels − 1): per-frequency d_i / d_performance
    mu: np.ndarray         # (N,) complex upper bound these scalings prove (all blocks complex, diagonal D)


def channels_of(structure: BlockStructure) -> Channels:
    blocks, rows, cols = [], [], []
    for block, r, c in zip(structure.blocks, structure.row_slices(), structure.col_slices()):
        if block.kind == "full":
            blocks.append(block)
            rows.append(r)
            cols.append(c)
            continue
        for j in range(block.rows):
            blocks.append(Block(kind="complex", rows=1, cols=1))
            rows.append(slice(r.start + j, r.start + j + 1))
            cols.append(slice(c.start + j, c.start + j + 1))
    return Channels(structure=BlockStructure(blocks=tuple(blocks)), rows=tuple(rows), cols=tuple(cols))


def d_data(Ms: np.ndarray, channels: Channels, *, regularisation: float = 1e-4, bound: float = 13.8) -> DData:
    """Per-frequency diagonal complex D, normalised so that the performance channel's d is 1.

    With D = diag(e^{x_i}) per channel, log σ̄(D_L^{1/2} M D_R^{-1/2}) is convex in x (Sezginer &
    Overton, Systems & Control Letters 15, 1990); its gradient at a simple top singular triplet
    (σ, u, v) is ½(Σ_{rows i}|u_r|² − Σ_{cols i}|v_c|²). We minimise it plus ``regularisation``·Σx²
    (L-BFGS-B, |x_i| ≤ ``bound``, warm-started from the previous frequency): where a channel barely
    couples, the unregularised optimum drifts to 1e±12 (seen on the default scenario) and no
    low-order fit could follow it; the penalty costs at most ~``regularisation``·bound² in log μ.
    ``mu`` is the bound the returned scalings prove, σ̄ itself (no penalty)."""
    n_free = len(channels.rows) - 1
    x, ds, mus = np.zeros(n_free), [], []
    for M in Ms:
        fun = lambda v, M=M: _objective(M, channels, v, regularisation)  # noqa: E731
        x = minimize(fun, x, jac=True, method="L-BFGS-B", bounds=[(-bound, bound)] * n_free,
                     options={"maxiter": 500, "gtol": 1e-9}).x
        ds.append(np.exp(x))
        mus.append(np.exp(_objective(M, channels, x, 0.0)[0]))
    return DData(d=np.array(ds), mu=np.array(mus))


def _objective(M: np.ndarray, channels: Channels, x: np.ndarray, reg: float):
    """log σ̄(e^{X_L/2} M e^{−X_R/2}) + reg Σ x², and its gradient (module docstring of d_data)."""
    left, right = np.zeros(M.shape[0]), np.zeros(M.shape[1])
    for xi, r, c in zip(x, channels.rows, channels.cols):
        left[r], right[c] = xi, xi
    A = np.exp(0.5 * left)[:, None] * M * np.exp(-0.5 * right)[None, :]
    U, s, Vh = np.linalg.svd(A)
    u, v = np.abs(U[:, 0]) ** 2, np.abs(Vh[0, :]) ** 2
    grad = np.array([0.5 * (u[r].sum() - v[c].sum()) for r, c in zip(channels.rows[:-1], channels.cols[:-1])])
    return float(np.log(s[0]) + reg * x @ x), grad + 2.0 * reg * x


def fit_scalings(nu: np.ndarray, data: DData, Ms: np.ndarray, channels: Channels, *, max_order: int = 2,
                 tolerance: float = 0.05, rounds: int = 4) -> tuple[MagnitudeFit, ...]:
    """One stable minimum-phase F_i per channel with |F_i(jν)| ≈ sqrt(d_i), weights w_k = μ_k/max μ.

    A log-magnitude fit is blind to where its error matters, so the fits are then checked on the
    closed loop they will scale: σ̄(F_z(jν_k) M_k F_w(jν_k)⁻¹) on the grid must stay within 2 % of
    max_k μ_k; at frequencies where it does not, the weights are raised ×10 and all channels refit
    (at most ``rounds`` times; the last fits are returned either way, the verification decides)."""
    w = data.mu / np.max(data.mu)
    for _ in range(rounds):
        fits = tuple(fit_magnitude(nu, np.sqrt(data.d[:, i]), w, max_order=max_order, tolerance=tolerance)
                     for i in range(data.d.shape[1]))
        bad = fitted_bound(nu, fits, Ms, channels) > 1.02 * np.max(data.mu)
        if not np.any(bad):
            break
        w = np.where(bad, 10.0 * w, w)
    return fits


def fitted_bound(nu: np.ndarray, fits: tuple[MagnitudeFit, ...], Ms: np.ndarray, channels: Channels) -> np.ndarray:
    """σ̄(F_z(jν_k) M_k F_w(jν_k)⁻¹) per grid point: what the K step will see for this closed loop."""
    left, right = np.ones(Ms.shape[:2], dtype=complex), np.ones((Ms.shape[0], Ms.shape[2]), dtype=complex)
    for f, r, c in zip(fits, channels.rows, channels.cols):
        g = f.response(nu)
        left[:, r], right[:, c] = g[:, None], g[:, None]
    return np.linalg.svd(left[:, :, None] * Ms / right[:, None, :], compute_uv=False)[:, 0]


def scaled_plant(P: control.StateSpace, fits: tuple[MagnitudeFit, ...], channels: Channels) -> control.StateSpace:
    """diag(F_z, 1) P diag(F_w⁻¹, 1) for the generalised plant P (inputs [w; d; u], outputs [z; e])."""
    n_out, n_in = P.noutputs, P.ninputs
    left = _diag_filters([(r, f.system()) for r, f in zip(channels.rows, fits)], n_out)
    right = _diag_filters([(c, f.inverse()) for c, f in zip(channels.cols, fits)], n_in)
    # minreal (SLICOT TB01PD: orthogonal staircase transformations) and not a diagonal balancing:
    # with gebal's diagonal similarity SB10FD's X-Riccati condition fell to 5e-15 and admissibility
    # flipped with γ; in the staircase coordinates it is 1e-9..1e-10 and monotone (default scenario).
    return control.minreal(left * P * right, verbose=False)


def _diag_filters(parts, size: int) -> control.StateSpace:
    """Block-diagonal system of ``size`` channels: the given filters on their slices, 1 elsewhere."""
    covered = {i: (sl, F) for sl, F in parts for i in range(sl.start, sl.stop)}
    systems = [covered[i][1] if i in covered else control.ss([], [], [], [[1.0]]) for i in range(size)]
    out = systems[0]
    for s in systems[1:]:
        out = control.append(out, s)
    return out
