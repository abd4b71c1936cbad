r"""The robust-stability map of the fixed incremental PI over a log grid of gains.

For every (Kp, Ki) of a ``points`` × ``points`` log-spaced grid over the formulation's
kp_range × ki_range: the grid peak over frequency of the mixed-μ upper bound of the robust-stability
problem (uncertainty blocks only, the identified set; robust_pi.tuning.migo.rs_peaks, one batched D/G
step), +∞ where the nominal or a corner loop is unstable. This is the frozen-point robust objective
of the ``robust-stability-max-kp`` formulation evaluated on a grid; the joint schedule design (joint.py)
interpolates log μ_RS between the grid points (a B-spline through the samples, capped at ``CAP_FACTOR`` × the
highest level asked for, also where the loop is unstable), and its result is then re-evaluated exactly at each cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.errors import NumericalFailure

CAP_FACTOR = 1.6   #: the map is capped at CAP_FACTOR × the highest level asked for (and there where unstable):
                   #: above any constraint, and low enough to keep the spline from ringing at the cap


@dataclass(frozen=True, kw_only=True)
class RsMap:
    log_kp: np.ndarray        #: (n,) natural log of Kp, ascending
    log_ki: np.ndarray        #: (m,)
    mu: np.ndarray            #: (n, m) grid peak of μ_RS, +inf where unstable

    def capped_log(self, cap: float) -> np.ndarray:
        return np.log(np.minimum(self.mu, cap))


def rs_map(problem, points: int) -> RsMap:
    """The map over the formulation's controller ranges (module docstring)."""
    from robust_pi.tuning.migo import rs_peaks

    c = problem.formulation.controller
    kps, kis = np.geomspace(*c.kp_range, points), np.geomspace(*c.ki_range, points)
    pairs = [(float(a), float(b)) for a in kps for b in kis]
    stable = np.array([problem.stable(*p) for p in pairs])
    mu = np.full(len(pairs), np.inf)
    if stable.any():
        mu[stable] = rs_peaks(problem, [p for p, ok in zip(pairs, stable) if ok])
    if np.isnan(mu).any():
        raise NumericalFailure("robust-stability map", "the D/G step returned NaN")
    return RsMap(log_kp=np.log(kps), log_ki=np.log(kis), mu=mu.reshape(points, points))


def exact_rs(problem, pairs) -> np.ndarray:
    """μ_RS grid peak at each (Kp, Ki) (+inf where a corner loop is unstable)."""
    from robust_pi.tuning.migo import rs_peaks

    out = np.full(len(pairs), np.inf)
    ok = [i for i, p in enumerate(pairs) if problem.stable(*p)]
    if ok:
        out[ok] = rs_peaks(problem, [pairs[i] for i in ok])
    return out
