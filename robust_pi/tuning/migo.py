"""Robust stability as a hard constraint, proportional gain as the objective (``robust-stability-max-kp``).

A slip at launch is a load disturbance at the plant input. For the heading loop, the worst heading
deviation it causes is set by Kp almost alone (measured on the nonlinear plant: along a row of
constant Kp, Ki moves the launch peak by under 10 %, benchmarks/README.md "outcome: brute-force"),
while the heading step wants integral gain. In the manner of MIGO (Åström, Panagopoulos & Hägglund
1998; Hast, Åström, Bernhardsson & Boyd 2013: maximise load-disturbance rejection subject to a
robustness constraint) the design is

    maximise Kp   subject to   peak over the grid of μ_RS(M(Kp, Ki)) <= bound,  the corner loops stable,

μ_RS the mixed-μ upper bound over the uncertainty blocks only (no performance block; the grid's
D/G scalings, ``mu.grid_dstep``), bound = goal / ``RS_HEADROOM`` so that the certificate, which
covers every frequency, has room. The heading step is the soft goal: among the feasible pairs with
Kp >= (1 - ``kp_slack``) Kp_max, the largest Ki is taken (a faster turn at a launch peak at most
``kp_slack`` worse).

The search is a log-spaced grid over kp_range × ki_range (``points`` × ``points``), then the same
grid one step either side of the chosen pair: a grid optimum, not a proven one (the result says
how many pairs were evaluated). μ_RS of every pair of a stage comes from one batched D/G step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.tuning.freqdata import closed_loop_response, frequency_data

RS_HEADROOM = 1.06    # grid peak <= goal / 1.06: room for the certificate (grid-to-certificate gap 1-3 %) and for
                      # the certified performance level (level.LEVEL_HEADROOM = 1.04 on the robust-performance μ)


@dataclass(frozen=True, kw_only=True)
class MaxGainResult:
    kp: float
    ki: float
    mu_rs: float                       # grid peak of μ_RS at (kp, ki)
    bound: float
    feasible: bool                     # False: no evaluated pair met the bound (the least-μ pair is returned)
    evaluated: int                     # pairs whose μ_RS was computed (those with every corner loop stable)
    pool: tuple = ()                   # ((kp, ki), μ_RS) of every evaluated pair (robust_pi.tuning.front reuses them)


def rs_peaks(problem, pairs, *, performance: bool = False) -> np.ndarray:
    """Grid peak of the μ upper bound for every (Kp, Ki) in ``pairs`` (one batched D/G step).

    ``performance=False``: μ_RS (uncertainty blocks only); True: robust performance with the
    problem's W_p (its μ bounds μ_RS from above: μ of a principal block is at most μ of the whole).
    """
    from robust_pi.mu.grid_dstep import fast_dg_step

    fd = frequency_data(problem.gp.system, problem.omega, problem.gp.period)
    Ms = [closed_loop_response(fd, kp, ki) for kp, ki in pairs]
    Ms = np.concatenate(Ms if performance else [problem.gp.uncertainty_part(M) for M in Ms])
    upper = fast_dg_step(Ms, problem.gp.blocks(performance)).upper
    return upper.reshape(len(pairs), -1).max(axis=1)


def _grid(lo: float, hi: float, points: int) -> np.ndarray:
    return np.geomspace(lo, hi, points)


def choose(pairs, peaks, stable, bound: float, kp_slack: float):
    """Index of the chosen pair (the largest Kp with μ_RS <= bound and stable corners, then the largest Ki
    within ``kp_slack`` of it) and whether any pair met the bound (if none: the least-μ pair)."""
    ok = [i for i, (pair, mu) in enumerate(zip(pairs, peaks)) if mu <= bound and stable[i]]
    if not ok:
        return int(np.argmin(peaks)), False
    kp_max = max(pairs[i][0] for i in ok)
    near = [i for i in ok if pairs[i][0] >= (1.0 - kp_slack) * kp_max]
    return max(near, key=lambda i: (pairs[i][1], pairs[i][0])), True


def max_gain_design(problem, *, bound: float, kp_slack: float, points: int, cells=None) -> MaxGainResult:
    """The module docstring's search over the formulation's kp_range × ki_range.

    ``cells``: TuneProblems of a partitioned set (robust_pi.tuning.cell_union); the μ_RS of a pair is
    then the largest over the cells and every cell's corner loops must be stable.
    """
    c = problem.formulation.controller
    problems = (problem,) if cells is None else tuple(cells)
    kps, kis = _grid(*c.kp_range, points), _grid(*c.ki_range, points)
    pairs = [(float(kp), float(ki)) for kp in kps for ki in kis]
    evaluated, pool = 0, []
    for stage in range(2):
        stable = [all(p.stable(kp, ki) for p in problems) for kp, ki in pairs]
        peaks = np.full(len(pairs), np.inf)      # an unstable corner loop is infeasible whatever its μ bound
        kept = [i for i, ok in enumerate(stable) if ok]
        if kept:
            peaks[kept] = np.max([rs_peaks(p, [pairs[i] for i in kept]) for p in problems], axis=0)
        evaluated += len(kept)
        pool += [(pairs[i], float(peaks[i])) for i in kept]
        best, feasible = choose(pairs, peaks, stable, bound, kp_slack)
        kp, ki = pairs[best]
        if stage == 0:
            step_p, step_i = (kps[1] / kps[0]), (kis[1] / kis[0])
            lo_p, hi_p = max(c.kp_range[0], kp / step_p), min(c.kp_range[1], kp * step_p)
            lo_i, hi_i = max(c.ki_range[0], ki / step_i), min(c.ki_range[1], ki * step_i)
            pairs = [(kp, ki)] + [(float(a), float(b)) for a in _grid(lo_p, hi_p, 5) for b in _grid(lo_i, hi_i, 5)]
    return MaxGainResult(kp=kp, ki=ki, mu_rs=float(peaks[best]), bound=bound, feasible=feasible, evaluated=evaluated,
                          pool=tuple(pool))
