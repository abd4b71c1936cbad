"""Verification of a discrete heading controller on the true discrete plant, and its reduction.

``verify``: closed-loop stability by eigenvalues (spectral radius < 1) of F_l(G, K) and the mixed
μ upper bound of the robust-performance channels on a frequency grid (real blocks real; D-G
scalings of ``mu.grid_lmi.dg_step`` with 3 Dinkelbach passes, the evaluation ``pipeline.grid_mu`` gives the
structured PI). ``reduce_controller``: balanced truncation (Moore 1981; Zhou, Doyle & Glover
1996, ch. 7) of the controller's w-plane image — the bilinear map keeps the Hankel singular
values — re-verified on the true plant like any other controller.
"""

from __future__ import annotations

import warnings

import control
import numpy as np

from robust_pi.mu.grid_lmi import dg_step, level_lmi
from robust_pi.fullorder.wplane import w_plane
from robust_pi.tuning.genplant import GeneralisedPlant, lower_lft


def verify(gp: GeneralisedPlant, K: control.StateSpace, omega: np.ndarray, lmi=None):
    """(μ peak, M on the grid) of F_l(G, K) on the true discrete plant; (inf, None) if unstable."""
    cl = lower_lft(gp.system, K, n_meas=1, n_ctrl=1)
    if np.max(np.abs(np.linalg.eigvals(cl.A))) >= 1.0:
        return float("inf"), None
    A, B, C, D = (np.asarray(x, dtype=float) for x in (cl.A, cl.B, cl.C, cl.D))
    z = np.exp(1j * np.asarray(omega) * gp.period)
    Ms = np.stack([C @ np.linalg.solve(zk * np.eye(A.shape[0]) - A, B) + D for zk in z])
    lmi = level_lmi(gp.blocks(performance=True)) if lmi is None else lmi
    return float(np.max(dg_step(Ms, lmi, passes=3).upper)), Ms


def reduce_controller(gp: GeneralisedPlant, K: control.StateSpace, omega: np.ndarray, lmi=None):
    """Balanced truncation of the w-plane controller (Tustin preserves Hankel singular values):
    the smallest order whose tail bound 2 Σ σ_i is ≤ 1e-3 σ_1, re-verified on the true plant;
    (K_r, μ) or None when K is not stable in the w-plane or nothing can be truncated."""
    T = K.dt
    Kc = control.ss(*w_plane(K, T))
    if np.max(np.linalg.eigvals(Kc.A).real) >= 0.0:
        return None
    with warnings.catch_warnings():          # a near-integrator pole makes the Gramians ill-conditioned:
        warnings.simplefilter("ignore", RuntimeWarning)   # sqrt of a negative round-off -> NaN, checked below
        hsv = control.hsvd(Kc)
    if not np.all(np.isfinite(hsv)):
        return None
    tail = 2.0 * np.cumsum(hsv[::-1])[::-1]
    r = next((i for i in range(1, hsv.size) if tail[i] <= 1e-3 * hsv[0]), hsv.size)
    if r >= hsv.size:
        return None
    Kr = control.c2d(control.balred(Kc, r, method="truncate"), T, method="tustin")
    mu, _ = verify(gp, Kr, omega, lmi)
    return Kr, mu
