"""Compiled (numba) power iteration for the complex mu lower bound (lower.py states the updates).

The same iteration as ``lower._power_iteration_python`` (the reference it is tested against), for
any complex structure: per block the row range of M (``row_start``/``row_stop``), the column range
(``col_start``/``col_stop``) and whether it is a repeated scalar (``scalar``). Returns the final
a, w (which define Delta) and b. Nothing here is trusted: the witness built from a, w is verified
(lower.verify_witness) before it is reported.
"""

from __future__ import annotations

import numpy as np
from numba import njit

TINY = 1e-300


@njit(cache=True)
def _phase(z):
    return z / abs(z) if abs(z) > 0.0 else 1.0 + 0.0j


@njit(cache=True)
def power_iteration(m, b0, row_start, row_stop, col_start, col_stop, scalar, iterations):
    """(a, w, b) after at most ``iterations`` sweeps (stops when b moves by < 1e-12 |b|)."""
    b = b0.copy()
    w = b0.copy()
    a = m @ b
    mh = np.conj(m).T.copy()
    nb = row_start.shape[0]
    for _ in range(iterations):
        a = m @ b
        a /= max(np.linalg.norm(a), TINY)
        z = np.zeros_like(a)
        for i in range(nb):
            ai, wi = a[row_start[i]:row_stop[i]], w[col_start[i]:col_stop[i]]
            if scalar[i]:
                z[row_start[i]:row_stop[i]] = np.conj(_phase(np.vdot(ai, wi))) * wi
            else:
                z[row_start[i]:row_stop[i]] = (np.linalg.norm(wi) / max(np.linalg.norm(ai), TINY)) * ai
        w_new = mh @ z
        w_new /= max(np.linalg.norm(w_new), TINY)
        b_new = np.zeros_like(b)
        for i in range(nb):
            ai, wi = a[row_start[i]:row_stop[i]], w_new[col_start[i]:col_stop[i]]
            if scalar[i]:
                b_new[col_start[i]:col_stop[i]] = _phase(np.vdot(ai, wi)) * ai
            else:
                b_new[col_start[i]:col_stop[i]] = (np.linalg.norm(ai) / max(np.linalg.norm(wi), TINY)) * wi
        done = np.linalg.norm(b_new - b) < 1e-12 * max(np.linalg.norm(b), TINY)
        b, w = b_new, w_new
        if done:
            break
    return a, w, b
