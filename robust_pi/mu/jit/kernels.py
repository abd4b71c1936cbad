"""Compiled (numba) kernels of the diagonal-D bounds: the pencil eigenvalues and the smoothed objective.

"Diagonal" structures are those whose blocks are all 1x1 scalars (real or complex) or full
complex blocks: every D_i is d_i I (on n_i rows and m_i columns) and every G_i is a real scalar
g_i (on a 1x1 real block). These are the structures slycot's ab13md takes. The layout is given by
``row_block`` / ``col_block`` (block index of each row / column of M) and ``g_rows`` / ``g_cols``
(row / column of M where each real block sits; empty for the complex D bound).

Objective (fast_dg.py's module docstring has the derivation): with d = exp(2 a),
A = M^* D_L M + j(G M - M^* G^*), the pencil (A, D_R) is reduced to S = D_R^{-1/2} A D_R^{-1/2}
with eigenvalues lambda_k and eigenvectors u_k; x_k = D_R^{-1/2} u_k, y_k = M x_k. The
log-sum-exp smoothing f_t = lambda_max + t log sum_k exp((lambda_k - lambda_max)/t) >= lambda_max
(Nesterov, Math. Program. 103, 2005) has, with softmax weights w_k,
    df/da_i = 2 d_i (sum_k w_k |y_k|^2 on block i's rows - sum_k w_k lambda_k |x_k|^2 on its columns),
    df/dg_i = -2 Im(sum_k w_k y_k[row_i] conj(x_k[col_i])).
With no G this is sigma_max(D_L^{1/2} M D_R^{-1/2})^2 smoothed: the complex D-scaling bound.

Maintenance: numba's cache is keyed by each function's source file; after editing this file,
stale caches of callers in other files (jit/bfgs.py) may need clearing (__pycache__/jit_bfgs*.nbi,
*.nbc); tests/mu/test_mu_compiled.py compares the compiled results with the Python reference.
"""

from __future__ import annotations

import numpy as np
from numba import njit

LOG_CLIP = 30.0


@njit(cache=True)
def pencil_eig(x, m, row_block, col_block, g_rows, g_cols, nb):
    """Eigenvalues (ascending), x_k = D_R^{-1/2} u_k (columns) and d of the reduced pencil at x."""
    nr, nc = m.shape
    d = np.exp(2.0 * np.minimum(np.maximum(x[:nb], -LOG_CLIP), LOG_CLIP))
    weighted = np.empty((nr, nc), dtype=np.complex128)
    for r in range(nr):
        weighted[r] = d[row_block[r]] * m[r]
    a = np.conj(m).T.copy() @ weighted
    for k in range(g_rows.shape[0]):
        g, r, c = x[nb + k], g_rows[k], g_cols[k]
        for j in range(nc):
            a[c, j] += 1j * g * m[r, j]
            a[j, c] -= 1j * g * np.conj(m[r, j])
    scale = np.empty(nc)
    for c in range(nc):
        scale[c] = 1.0 / np.sqrt(d[col_block[c]])
    s = np.empty((nc, nc), dtype=np.complex128)
    for i in range(nc):
        for j in range(i, nc):
            v = 0.5 * (a[i, j] + np.conj(a[j, i])) * scale[i] * scale[j]
            s[i, j] = v
            s[j, i] = np.conj(v)
    lam, u = np.linalg.eigh(s)
    vecs = np.empty((nc, nc), dtype=np.complex128)
    for i in range(nc):
        vecs[i] = scale[i] * u[i]
    return lam, vecs, d


@njit(cache=True)
def smoothed_max(lam, t):
    """(f_t, softmax weights) for ascending eigenvalues lam: f_t = t log sum_k exp(lam_k / t) >= lam_max,
    computed from the top one (no overflow); t <= 0 gives lam_max and the weight on the top eigenvalue."""
    nc = lam.shape[0]
    top = lam[nc - 1]
    w = np.zeros(nc)
    if t > 0.0:
        w = np.exp((lam - top) / t)
    else:
        w[nc - 1] = 1.0
    total = w.sum()
    w /= total
    return top + (t * np.log(total) if t > 0.0 else 0.0), w


@njit(cache=True)
def smoothed_objective(x, m, row_block, col_block, g_rows, g_cols, nb, t):
    """(f_t(x), gradient) of the module docstring; t <= 0 gives lambda_max and the gradient
    from its eigenvector alone (valid where the top eigenvalue is simple)."""
    lam, vecs, d = pencil_eig(x, m, row_block, col_block, g_rows, g_cols, nb)
    nc = lam.shape[0]
    value, w = smoothed_max(lam, t)
    y = m @ vecs
    grad = np.zeros(x.shape[0])
    for r in range(y.shape[0]):
        acc = 0.0
        for k in range(nc):
            acc += w[k] * (y[r, k].real ** 2 + y[r, k].imag ** 2)
        grad[row_block[r]] += acc
    for c in range(nc):
        acc = 0.0
        for k in range(nc):
            acc += w[k] * lam[k] * (vecs[c, k].real ** 2 + vecs[c, k].imag ** 2)
        grad[col_block[c]] -= acc
    for i in range(nb):
        grad[i] *= 2.0 * d[i]
    for j in range(g_rows.shape[0]):
        p = 0.0j
        for k in range(nc):
            p += w[k] * y[g_rows[j], k] * np.conj(vecs[g_cols[j], k])
        grad[nb + j] = -2.0 * p.imag
    return value, grad
