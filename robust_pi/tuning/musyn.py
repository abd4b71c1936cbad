"""Structured μ-synthesis of the heading PI (Kp, Ki) by D-K iteration with a structured K step.

The robust-performance μ upper bound at grid frequency ω_k for D-G scalings (D_k, G_k)
is β_k(θ) = sqrt λ_max(M_k* D_L M_k + j(G M_k − M_k* G*), D_R) with
M_k = M(e^{jω_k T}; θ) (Fan, Tits & Doyle 1991; ``mu.grid.scaled_bound``). D-K iteration (docs/math.md §musyn; MATLAB musyn with tunable blocks does the same):

* D/G step: for fixed θ, at each ω_k, the D-G scalings minimising the bound, warm-started from
  the previous iterate's. ``d_step="fast"`` (default): batched BFGS on the smoothed generalised
  eigenvalue (``mu.grid_dstep``, no conic solver; the first step from Osborne scalings with the
  ``mu.grid_dstep.TEMPERATURES``, later ones warm with ``later_temperatures``). ``d_step="lmi"``: the
  convex LMI of ``mu.grid_lmi.dg_step`` (cvxpy + Clarabel) at a per-frequency level refined by Dinkelbach passes
  (2 in the first step, ``later_passes`` after). Either way the bound reported is the verified one
  (generalised-eigenvalue check of the returned scalings);
* K step: for frozen scalings, minimise max_k β_k(θ) over θ = log(Kp, Ki) inside the
  formulation's box, subject to nominal and corner closed-loop stability (``k_step``: CasADi
  gradient + nonsmooth BFGS by default, Nelder–Mead as a fallback that ``k_steps`` reports).

The D step at a new level is not guaranteed to lower the verified peak, so the best iterate
(gains with their verified peak) is kept; the iteration stops when the verified peak no longer
decreases by more than ``tolerance`` (relative) or after ``dk_iterations``. Restarts: D-K is
nonconvex (measured on the default problem, 2026-12-15: runs from 10 start points ended between
0.869 and 1.327), so a whole D-K run is made from every start point (given ones and seeded
stabilising log-uniform draws) and the run with the lowest verified peak is kept (``runs`` lists
each start with its result). The numbers are upper bounds at the grid points only;
the every-frequency statement is the certificate (robust_pi.certificate) for the final gains.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Callable, Literal

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.mu.grid import GridScalings
from robust_pi.mu.grid_lmi import dg_step, level_lmi
from robust_pi.mu.grid_dstep import TEMPERATURES, fast_dg_step
from robust_pi.tuning.freqdata import FrequencyData, closed_loop_response, frequency_data
from robust_pi.tuning.k_gradient import LoopGradient
from robust_pi.tuning.k_step import KStepMethod, k_step

if TYPE_CHECKING:   # the generalised plant module imports python-control
    from robust_pi.tuning.genplant import GeneralisedPlant


class MusynStatus(str, Enum):
    CONVERGED = "converged"              # relative decrease of the peak below tolerance
    ITERATION_LIMIT = "iteration-limit"  # stopped after dk_iterations


@dataclass(frozen=True, kw_only=True)
class MusynOptions:
    restarts: int = 2
    seed: int = 0
    tolerance: float = 1e-3
    dk_iterations: int = 4
    d_step: Literal["fast", "lmi"] = "fast"     # D/G step optimiser (module docstring)
    later_passes: int = 1       # "lmi": Dinkelbach passes of the D steps after the first
    later_temperatures: tuple[float, ...] = (1e-4,)   # "fast": smoothing of the warm D steps
    k_method: KStepMethod = KStepMethod.CASADI_BFGS


@dataclass(frozen=True, kw_only=True)
class MusynResult:
    kp: float
    ki: float
    mu_grid: float              # peak over the grid of the verified upper bounds
    omega: np.ndarray
    upper: np.ndarray           # per-frequency upper bounds for the final gains and scalings
    history: tuple[float, ...]  # peak after each D/G step
    status: MusynStatus
    starts: tuple[tuple[float, float], ...]
    first: GridScalings         # the first D/G step's scalings, at starts[0] (reusable, e.g. for the baseline)
    k_steps: tuple[KStepMethod, ...] = ()   # method that produced each K step's accepted point (kept run)
    runs: tuple[tuple[tuple[float, float], float], ...] = ()   # (start, its run's verified peak) per start


def structured_musyn(gp: GeneralisedPlant, omega: np.ndarray, kp_range, ki_range, *,
                     starts: list[tuple[float, float]], stable: Callable[[float, float], bool],
                     options: MusynOptions, beside=None) -> MusynResult:
    """Minimise the peak robust-performance μ upper bound over (Kp, Ki); module docstring. ``beside``:
    a helper process (robust_pi.io.fork_worker.ForkWorker) that may make one of the D-K runs (``musyn_on_grid``)."""
    fd = frequency_data(gp.system, np.asarray(omega, dtype=float), gp.period)
    return musyn_on_grid(fd, gp.blocks(performance=True), kp_range, ki_range, starts=starts, stable=stable,
                         options=options, beside=beside)


def musyn_on_grid(fd: FrequencyData, structure, kp_range, ki_range, *, starts: list[tuple[float, float]],
                  stable: Callable[[float, float], bool], options: MusynOptions, beside=None) -> MusynResult:
    """``structured_musyn`` on given frequency data and block structure (M = G11 + P q on the grid).

    The D-K runs are independent (``_dk_runs``: each frequency of each run is its own row of the batched
    D step, so a run's numbers do not depend on the runs beside it); with a forked ``beside`` (fast D
    step, two or more start points) the last start's run is made there while the others run here."""
    lmi = level_lmi(structure) if options.d_step == "lmi" else None
    points = _starts(starts, kp_range, ki_range, stable, options)
    args = (kp_range, ki_range, stable, options)
    there = None
    if beside is not None and beside.forked and lmi is None and len(points) > 1:
        there = beside.submit_first(dk_runs, fd, structure, points[-1:], *args)   # this process will wait for it
        points_here = points[:-1]
    else:
        points_here = points
    gradient = LoopGradient(fd) if options.k_method == KStepMethod.CASADI_BFGS else None
    results = _dk_runs(fd, structure, lmi, gradient, points_here, *args)
    if there is not None:
        results += there.result()
    best = min(results, key=lambda r: r.mu_grid)                   # first of equals: deterministic
    return MusynResult(kp=best.kp, ki=best.ki, mu_grid=best.mu_grid, omega=best.omega, upper=best.upper,
                       history=best.history, status=best.status, starts=tuple(points), first=results[0].first,
                       k_steps=best.k_steps, runs=tuple((pt, r.mu_grid) for pt, r in zip(points, results)))


@dataclass(kw_only=True)
class _Run:
    """Mutable state of one D-K run (internal)."""

    start: tuple[float, float]
    theta: tuple[float, float]
    warm: GridScalings | None = None
    first: GridScalings | None = None
    best: tuple | None = None
    history: list = field(default_factory=list)
    methods: list = field(default_factory=list)
    status: MusynStatus = MusynStatus.ITERATION_LIMIT
    active: bool = True


def dk_runs(fd: FrequencyData, structure, points, kp_range, ki_range, stable, options: MusynOptions) -> list[MusynResult]:
    """``_dk_runs`` with the fast D step and the options' K-step gradient, from picklable inputs (a job
    for another process)."""
    gradient = LoopGradient(fd) if options.k_method == KStepMethod.CASADI_BFGS else None
    return _dk_runs(fd, structure, None, gradient, points, kp_range, ki_range, stable, options)


def _dk_runs(fd: FrequencyData, structure, lmi, gradient, points, kp_range, ki_range, stable,
             options: MusynOptions) -> list[MusynResult]:
    """One D-K run from every point (module docstring), in lockstep: the D steps of all active runs
    are one batched call (every frequency of every run is its own row, so the numbers are those of
    separate calls); the K steps are per run."""
    runs = [_Run(start=(float(p[0]), float(p[1])), theta=(float(p[0]), float(p[1]))) for p in points]
    for it in range(options.dk_iterations):
        active = [r for r in runs if r.active]
        if not active:
            break
        for run, scal in zip(active, _d_steps(fd, structure, lmi, active, it, options)):
            run.first = scal if run.first is None else run.first
            peak = float(np.max(scal.upper))
            run.history.append(peak)
            if run.best is not None and peak >= run.best[1] * (1.0 - options.tolerance):
                run.status, run.active = MusynStatus.CONVERGED, False   # no (relative) improvement
                if peak < run.best[1]:
                    run.best = (run.theta, peak, scal)    # lower by less than the tolerance: still the best
                continue
            run.best = (run.theta, peak, scal)
            if it == options.dk_iterations - 1:
                run.active = False                        # a K step now would never be evaluated
                continue
            step = k_step(fd, scal, run.theta, kp_range, ki_range, stable, method=options.k_method, gradient=gradient)
            run.theta, run.warm = step.theta, scal
            run.methods.append(step.method)
    return [MusynResult(kp=r.best[0][0], ki=r.best[0][1], mu_grid=r.best[1], omega=fd.omega, upper=r.best[2].upper,
                        history=tuple(r.history), status=r.status, starts=(r.start,), first=r.first,
                        k_steps=tuple(r.methods)) for r in runs]


def _d_steps(fd: FrequencyData, structure, lmi, runs: list[_Run], it: int, options: MusynOptions) -> list[GridScalings]:
    """The D/G step of every run at its current gains, warm-started from its previous scalings."""
    Ms = [closed_loop_response(fd, *r.theta) for r in runs]
    if lmi is not None:
        return [dg_step(M, lmi, r.warm, passes=2 if it == 0 else options.later_passes) for M, r in zip(Ms, runs)]
    warm = None if it == 0 else GridScalings(
        d_left=np.concatenate([r.warm.d_left for r in runs]), d_right=np.concatenate([r.warm.d_right for r in runs]),
        g=np.concatenate([r.warm.g for r in runs]), upper=np.concatenate([r.warm.upper for r in runs]), fallbacks=0)
    scal = fast_dg_step(np.concatenate(Ms), structure, warm,
                        temperatures=TEMPERATURES if it == 0 else options.later_temperatures)
    N = fd.omega.size
    return [GridScalings(d_left=scal.d_left[k * N:(k + 1) * N], d_right=scal.d_right[k * N:(k + 1) * N],
                         g=scal.g[k * N:(k + 1) * N], upper=scal.upper[k * N:(k + 1) * N], fallbacks=0)
            for k in range(len(runs))]


def _starts(given, kp_range, ki_range, stable, options: MusynOptions) -> list[tuple[float, float]]:
    """Stabilising given starts inside the box (repeats dropped: each is a whole D-K run), then
    ``restarts`` seeded stabilising draws."""
    inside = list(dict.fromkeys((float(kp), float(ki)) for kp, ki in given
                                if kp_range[0] <= kp <= kp_range[1] and ki_range[0] <= ki <= ki_range[1]
                                and stable(kp, ki)))
    rng = np.random.default_rng(options.seed)
    draws: list[tuple[float, float]] = []
    for _ in range(200 * max(options.restarts, 1)):
        if len(draws) >= options.restarts:
            break
        kp, ki = (float(np.exp(rng.uniform(np.log(r[0]), np.log(r[1])))) for r in (kp_range, ki_range))
        if stable(kp, ki):
            draws.append((kp, ki))
    if not inside + draws:
        raise NumericalFailure("structured mu-synthesis (start points)", "no stabilising PI found in the gain box",
                               "widen controller.kp_range / ki_range")
    return inside + draws
