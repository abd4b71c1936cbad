"""K step of the full-order D-K baseline: γ-suboptimal H∞ synthesis by a bounded bisection on γ.

For a given γ, SLICOT SB10FD (slycot ``sb10fd``) builds the central controller of Glover & Doyle
(Systems & Control Letters 11, 1988) from the two H∞ Riccati equations, or reports that one of
them has no stabilising solution / the coupling condition ρ(XY) < γ² fails (γ not admissible).
python-control's ``hinfsyn`` calls SB10AD instead, whose own γ iteration did not return within
7 minutes on the D-scaled heading plant (its Y-Riccati reciprocal condition number was 3e-17 on
the unscaled plant: the plant mixes poles at −1.6e4 and −1e-3 rad/s in the w-plane); SB10FD at a
fixed γ takes under a millisecond, so the iteration here is ours and bounded:

* bracket: γ_hi doubles from ``start`` until admissible (at most ``max_doublings`` times);
* bisection in log γ between the largest rejected and the smallest accepted value until
  γ_hi/γ_lo − 1 ≤ ``rel_tol`` (at most ``max_bisections`` steps);
* "accepted" means SB10FD succeeded **and** the closed loop F_l(P, K) is stable (eigenvalues)
  **and** its H∞ norm (slycot AB13DD via python-control ``linfnorm``) is ≤ γ (1 + 1e-6): the
  controller is re-checked, SLICOT's verdict alone is not trusted.

The controller returned is the one at ``backoff`` · γ_min (default 1.005): central controllers
at γ → γ_opt have nearly singular descriptor terms and very fast poles (Zhou, Doyle & Glover
1996, §16.9), so some back-off is the usual remedy. Measured on the default scenario (first D
step from the tuned PI): back-off 1.005 gave verified μ 0.914, 1.02 gave 0.922, 1.05 gave 0.940;
every controller is re-verified on the discrete plant, so conditioning cannot hide there.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import slycot

from robust_pi.errors import NumericalFailure
from robust_pi.tuning.genplant import lower_lft


@dataclass(frozen=True, kw_only=True)
class HinfOptions:
    start: float = 1.0
    rel_tol: float = 1e-3
    backoff: float = 1.005
    max_doublings: int = 60
    max_bisections: int = 40


@dataclass(frozen=True, kw_only=True)
class HinfResult:
    controller: control.StateSpace   # continuous, u = K y (positive-feedback lower LFT, as hinfsyn)
    gamma: float                     # verified H∞ norm of F_l(P, K)
    gamma_min: float                 # smallest admissible γ found by the bisection (± rel_tol)
    evaluations: int


def hinf_bisection(P: control.StateSpace, *, n_meas: int = 1, n_ctrl: int = 1,
                   options: HinfOptions = HinfOptions()) -> HinfResult:
    """γ-suboptimal H∞ controller of the continuous plant P (last n_ctrl inputs, n_meas outputs)."""
    mats = tuple(np.asarray(x, dtype=float) for x in (P.A, P.B, P.C, P.D))
    count = 0
    lo, hi, hi_k = 0.0, float(options.start), None
    for _ in range(options.max_doublings):
        count += 1
        hi_k = _admissible(mats, hi, n_meas, n_ctrl)
        if hi_k is not None:
            break
        lo, hi = hi, 2.0 * hi
    if hi_k is None:
        raise NumericalFailure("full-order K step", f"no admissible gamma up to {hi:g}",
                               "check stabilisability/detectability and the rank of D12, D21")
    for _ in range(options.max_bisections):
        if lo > 0 and hi / lo - 1.0 <= options.rel_tol:
            break
        mid = np.sqrt(lo * hi) if lo > 0 else 0.5 * hi
        count += 1
        if _admissible(mats, mid, n_meas, n_ctrl) is not None:
            hi = mid
        else:
            lo = mid
    target = options.backoff * hi
    count += 1
    K = _admissible(mats, target, n_meas, n_ctrl)
    if K is None:            # the back-off level must be admissible if γ_min is; keep the bracket's own
        K, target = _admissible(mats, hi, n_meas, n_ctrl), hi
    gamma = _closed_norm(mats, K, n_meas, n_ctrl)
    return HinfResult(controller=K, gamma=gamma, gamma_min=hi, evaluations=count)


def _admissible(mats, gamma: float, n_meas: int, n_ctrl: int) -> control.StateSpace | None:
    A, B, C, D = mats
    try:
        Ak, Bk, Ck, Dk, _ = slycot.sb10fd(A.shape[0], B.shape[1], C.shape[0], n_ctrl, n_meas, gamma, A, B, C, D)
    except (slycot.exceptions.SlycotError, ValueError, np.linalg.LinAlgError):
        return None
    if not all(np.all(np.isfinite(x)) for x in (Ak, Bk, Ck, Dk)):   # SB10FD can return NaN without an error
        return None
    K = control.ss(Ak, Bk, Ck, Dk)
    norm = _closed_norm(mats, K, n_meas, n_ctrl)
    return K if norm <= gamma * (1.0 + 1e-6) else None


def _closed_norm(mats, K: control.StateSpace, n_meas: int, n_ctrl: int) -> float:
    """‖F_l(P, K)‖∞, +∞ when the closed loop is not stable (eigenvalue test)."""
    cl = lower_lft(control.ss(*mats), K, n_meas=n_meas, n_ctrl=n_ctrl)
    if cl.nstates and np.max(np.linalg.eigvals(cl.A).real) >= 0.0:
        return float("inf")
    return float(control.linfnorm(cl)[0])
