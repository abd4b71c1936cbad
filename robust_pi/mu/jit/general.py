"""Compiled (numba) smoothed D-G objective for any structure, repeated scalars included.

The objective and packing of smoothed_dg.SmoothedDG (its docstring gives the math): per block, D_i =
exp(2 a_i) I for 1x1 scalars and full blocks, D_i = F_i^* F_i (F_i complex k x k, entries
Re then Im, row-major) for k x k repeated scalars; G_i Hermitian k x k on real blocks (diagonal,
then the real and imaginary parts of the strict upper triangle, row-major). With
F = blockdiag(F_i) on M's columns (D_R = F^* F), the pencil (A, D_R) reduces to
S = F^{-*} A F^{-1}; its eigenvectors u_k give the D_R-orthonormal x_k = F^{-1} u_k.

``lay`` = (real, k, row_start, row_stop, col_start, col_stop, d_offset, g_offset, nb): per block
whether it is real, the size of its D block (1 for 1x1 and full blocks), its rows and columns of
M, and where its D and G parameters start in x (g_offset = -1 without G).

Maintenance: as for jit/kernels.py, numba's cache is keyed by each function's own file; after
editing this file clear robust_pi/mu/__pycache__/jit_bfgs*.nbi/.nbc (its callers) as well.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robust_pi.mu.jit.kernels import LOG_CLIP, smoothed_max


@njit(cache=True)
def _factor(x, offset, k):
    """F_i (k x k) from its 2 k^2 parameters."""
    f = np.empty((k, k), dtype=np.complex128)
    for i in range(k):
        for j in range(k):
            f[i, j] = x[offset + i * k + j] + 1j * x[offset + k * k + i * k + j]
    return f


@njit(cache=True)
def _hermitian(x, offset, k):
    """G_i (k x k Hermitian) from its k^2 parameters."""
    g = np.zeros((k, k), dtype=np.complex128)
    half = k * (k - 1) // 2
    q = 0
    for i in range(k):
        g[i, i] = x[offset + i]
        for j in range(i + 1, k):
            g[i, j] = x[offset + k + q] + 1j * x[offset + k + half + q]
            g[j, i] = np.conj(g[i, j])
            q += 1
    return g


@njit(cache=True)
def general_objective(x, m, lay, t):
    """(f_t(x), gradient); t <= 0: lambda_max and its eigenvector gradient (smoothed_dg.SmoothedDG)."""
    real, ksize, r0, r1, c0, c1, d_off, g_off, nb = lay
    nr, nc = m.shape
    d_left = np.zeros((nr, nr), dtype=np.complex128)
    f_inv = np.zeros((nc, nc), dtype=np.complex128)
    g = np.zeros((nc, nr), dtype=np.complex128)
    for i in range(nb):
        k = ksize[i]
        if k == 1:
            d = np.exp(2.0 * min(max(x[d_off[i]], -LOG_CLIP), LOG_CLIP))
            for r in range(r0[i], r1[i]):
                d_left[r, r] = d
            for c in range(c0[i], c1[i]):
                f_inv[c, c] = 1.0 / np.sqrt(d)
        else:
            f = _factor(x, d_off[i], k)
            d_left[r0[i]:r1[i], r0[i]:r1[i]] = np.conj(f).T.copy() @ f
            f_inv[c0[i]:c1[i], c0[i]:c1[i]] = np.linalg.inv(f)
        if real[i]:
            g[c0[i]:c1[i], r0[i]:r1[i]] = _hermitian(x, g_off[i], k)
    gm = g @ m
    mh = np.conj(m).T.copy()
    a = mh @ (d_left @ m) + 1j * (gm - np.conj(gm).T)
    s = np.conj(f_inv).T.copy() @ a @ f_inv
    s = 0.5 * (s + np.conj(s).T)
    lam, u = np.linalg.eigh(s)
    value, w = smoothed_max(lam, t)
    vecs = f_inv @ u
    y = m @ vecs
    grad = np.zeros(x.shape[0])
    for i in range(nb):
        k = ksize[i]
        yi = y[r0[i]:r1[i]]
        xi = vecs[c0[i]:c1[i]]
        if k == 1:
            trace = 0.0
            for q in range(nc):
                trace += w[q] * ((np.abs(yi[:, q]) ** 2).sum() - lam[q] * (np.abs(xi[:, q]) ** 2).sum())
            grad[d_off[i]] = 2.0 * np.exp(2.0 * min(max(x[d_off[i]], -LOG_CLIP), LOG_CLIP)) * trace
        else:
            p = (yi * w) @ np.conj(yi).T - (xi * (w * lam)) @ np.conj(xi).T
            z = 2.0 * (_factor(x, d_off[i], k) @ p)
            for a_ in range(k):
                for b_ in range(k):
                    grad[d_off[i] + a_ * k + b_] = z[a_, b_].real
                    grad[d_off[i] + k * k + a_ * k + b_] = z[a_, b_].imag
        if real[i]:
            pg = (yi * w) @ np.conj(xi).T
            h = 1j * (pg - np.conj(pg).T)
            half = k * (k - 1) // 2
            q = 0
            for a_ in range(k):
                grad[g_off[i] + a_] = h[a_, a_].real
                for b_ in range(a_ + 1, k):
                    grad[g_off[i] + k + q] = 2.0 * h[a_, b_].real
                    grad[g_off[i] + k + half + q] = 2.0 * h[a_, b_].imag
                    q += 1
    return value, grad
