"""Fixed-structure H∞ synthesis (the hinfstruct class) by nonsmooth BFGS on CasADi derivatives.

Problem (Apkarian & Noll, IEEE TAC 51(1), 2006; HIFOO, Burke et al., IFAC 2006):
  minimise_θ  max_{soft goals g} ‖L_g T_{zw,i(g)}(θ) R_g‖∞
  subject to  every model's closed loop stable with margin: α_i(θ) ≤ -ε,
              every hard goal ‖·‖∞ ≤ 1,   θ within the block's bounds.
Each start runs up to three phases with the BFGS of robust_pi.optim.nonsmooth_bfgs on the functions of evaluator.py:
(1) stabilise — minimise the worst spectral abscissa until α ≤ -(ε + stabilise_target);
(2) hard goals — minimise the worst hard goal until ≤ 1 - hard_margin (if any);
(3) soft goals — minimise the worst soft goal with +inf outside the feasible set.
Bounds hold by the coordinates of coordinates.py. Start 0 is the block's default θ (zero gains),
the others random N(0, s²) in those coordinates from ``numpy.random.default_rng(seed)``, the
scale s cycling through ``start_scales`` (optimal gains span decades across plants). All
starts are explored briefly, the best one is polished, and it is re-verified independently (verify.py); ``gamma`` is that
verified value, ``design_gamma`` the optimiser's. Why BFGS and not an epigraph NLP: see
benchmarks/README.md (## hinfstruct).
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field

import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.optim.nonsmooth_bfgs import BfgsOptions, minimise
from robust_pi.synthesis.blocks import AbstractBlock
from robust_pi.synthesis.coordinates import BoundsMap
from robust_pi.synthesis.evaluator import Evaluator
from robust_pi.synthesis.goals import Goal, default_goals
from robust_pi.synthesis.plant import PartitionedPlant
from robust_pi.synthesis.verify import Verification, loop_abscissa, verify


class SynthesisStatus(enum.Enum):
    SUCCESS = "success"
    NOT_STABILISED = "not_stabilised"
    HARD_GOALS_NOT_MET = "hard_goals_not_met"


@dataclass(frozen=True, kw_only=True)
class HinfstructOptions:
    """Tolerances: ``stability_margin`` ε (α ≤ -ε; discrete: ρ ≤ 1 - ε), BFGS stopping.
    Every start runs at most ``explore_iter`` BFGS iterations per phase, stopping when the
    relative decrease over ``window`` iterations is below ``rtol``; the best start is then
    polished for up to ``max_iter`` more with the stricter ``polish_rtol``/``polish_window``
    (nonsmooth BFGS creeps along kinks: the COMPleib benchmark gained up to 4 % from it).
    ``time_limit`` (s of this process's CPU time, so that a shared machine does not change
    the answer as much as wall time would): no new start after it."""

    stability_margin: float = 1e-6
    stabilise_target: float = 1e-3
    hard_margin: float = 1e-4
    hard_slack: float = 1e-6
    max_iter: int = 2000
    explore_iter: int = 400
    rtol: float = 1e-6
    window: int = 20
    polish_rtol: float = 1e-8
    polish_window: int = 30
    norm_tol: float = 1e-9
    time_limit: float = np.inf
    start_scales: tuple[float, ...] = (1.0, 10.0)


@dataclass(frozen=True, kw_only=True)
class HinfstructResult:
    """Outcome; ``gamma`` is the verified worst soft goal (worst hard goal if none is soft),
    ``design_gamma`` the optimiser's value, ``goal_norms`` the verified norm of every goal (in
    the order given), ``start_values`` each start's design value, ``norm_fallbacks`` how often
    slycot's peak was caught low and recomputed (evaluator.py)."""

    status: SynthesisStatus
    theta: np.ndarray
    gains: dict
    gamma: float
    design_gamma: float
    goal_norms: tuple[float, ...]
    stable: bool
    spectral_abscissa: float
    iterations: int
    evaluations: int
    seconds: float
    restarts: int
    seed: int
    message: str = ""
    start_values: tuple[float, ...] = field(default=())
    norm_fallbacks: int = 0


@dataclass(frozen=True)
class _Start:
    p: np.ndarray
    design: float
    alpha: float
    hard: float
    iterations: int


def hinfstruct(plants: list[PartitionedPlant], block: AbstractBlock, *, goals: tuple[Goal, ...] | None = None,
               seed: int = 0, restarts: int = 3, options: HinfstructOptions = HinfstructOptions()) -> HinfstructResult:
    """Tune ``block`` on every model of ``plants`` (module docstring). ``restarts`` random
    starts are added to the default start."""
    plants = list(plants)
    _check_problem(plants, block)
    goals = default_goals(plants) if goals is None else tuple(goals)
    for goal in goals:
        goal.check(plants)
    began, cpu_began = time.perf_counter(), time.process_time()
    lower, upper = block.bounds()
    coords = BoundsMap(lower=lower, upper=upper)
    evaluator = Evaluator(plants, block, coords, goals, options.stability_margin, options.norm_tol, options.hard_slack)
    rng = np.random.default_rng(seed)
    p_default = coords.p(block.default_theta())
    starts = []
    for k in range(restarts + 1):
        p0 = p_default if k == 0 else p_default + options.start_scales[(k - 1) % len(options.start_scales)] * rng.standard_normal(block.n_params)
        starts.append(_run_start(evaluator, p0, goals, options, options.explore_iter, options.rtol, options.window))
        if time.process_time() - cpu_began > options.time_limit:
            break
    best = min(range(len(starts)), key=lambda k: (starts[k].design, starts[k].alpha))
    if np.isfinite(starts[best].design):
        polished = _run_start(evaluator, starts[best].p, goals, options, options.max_iter,
                              options.polish_rtol, options.polish_window)
        starts[best] = _Start(polished.p, polished.design, polished.alpha, polished.hard,
                              polished.iterations + starts[best].iterations)
    return _finish(plants, block, coords, goals, starts, evaluator, seed, restarts, began)


def _check_problem(plants: list[PartitionedPlant], block: AbstractBlock) -> None:
    if not plants:
        raise BadInputError("at least one plant is needed", key="plants")
    for i, plant in enumerate(plants):
        if (plant.nu, plant.ny) != (block.nu, block.ny):
            raise BadInputError(f"block is {block.nu}x{block.ny} (nu x ny) but plant {i} has nu={plant.nu}, ny={plant.ny}", key="structure")
        if plant.dt != block.dt or plant.dt != plants[0].dt:
            raise BadInputError(f"sample times differ: plant {i} dt={plant.dt}, block dt={block.dt}", key="dt")


def _run_start(evaluator: Evaluator, p0: np.ndarray, goals, options: HinfstructOptions, max_iter: int,
               rtol: float, window: int) -> _Start:
    def bfgs(stop_below=-np.inf):
        return BfgsOptions(max_iter=max_iter, rtol=rtol, window=window, stop_below=stop_below)

    values, p, iterations = evaluator.values(p0), p0, 0
    if values.alpha > -(options.stability_margin + options.stabilise_target):
        p, iterations = _stabilise(evaluator, p0, bfgs(-(options.stability_margin + options.stabilise_target)))
        values = evaluator.values(p)
        if values.alpha > -options.stability_margin:
            return _Start(p, np.inf, values.alpha, np.inf, iterations)
    has_soft = any(not goal.hard for goal in goals)
    if any(goal.hard for goal in goals) and values.hard > 1 - options.hard_margin:
        run = minimise(evaluator.hard, p, bfgs(1 - options.hard_margin if has_soft else -np.inf))
        p, iterations = run.x, iterations + run.iterations
        values = evaluator.values(p)
        if values.hard > evaluator.hard_level:
            return _Start(p, np.inf, values.alpha, values.hard, iterations)
    if has_soft:
        run = minimise(evaluator.soft, p, bfgs())
        p, iterations = run.x, iterations + run.iterations
        values = evaluator.values(p)
    design = values.soft if has_soft else values.hard
    return _Start(p, design, values.alpha, values.hard, iterations)


def _stabilise(evaluator: Evaluator, p0: np.ndarray, bfgs: BfgsOptions) -> tuple[np.ndarray, int]:
    """Minimise the spectral abscissa from p0. At a defective eigenvalue (e.g. zero gains with an
    integrator in the plant and one in the PI: a Jordan block at 0) α has no gradient and the
    line search stalls at once; then retry from up to three nearby points (a fixed generator,
    so results stay a function of the seed), as gradient sampling would."""
    run = minimise(evaluator.stabilise, p0, bfgs)
    best, iterations = run, run.iterations
    nearby = np.random.default_rng(12345)
    for k in range(3):
        if best.f <= bfgs.stop_below or run.iterations > 1:
            break
        start = p0 + 1e-2 * (k + 1) * max(1.0, float(np.linalg.norm(p0))) * nearby.standard_normal(p0.size)
        run = minimise(evaluator.stabilise, start, bfgs)
        iterations += run.iterations
        best = min(best, run, key=lambda r: r.f)
    return best.x, iterations


def _objective(verification: Verification, goals) -> float:
    soft = [n for n, g in zip(verification.goal_norms, goals) if not g.hard]
    return max(soft) if soft else max(verification.goal_norms)


def _refuse_if_no_norm_was_computed(evaluator: Evaluator) -> None:
    """No design is a verdict on the gains only if some H-infinity norm was computed: when every
    norm evaluation of the search failed numerically (slycot or LAPACK raised), the search saw no
    goal value at all, and "hard goals not met" would blame the plant for a numerical failure."""
    if evaluator.norm_failures and not evaluator.norm_evaluations:
        raise NumericalFailure("H-infinity norm evaluation (slycot ab13dd)",
                               f"all {evaluator.norm_failures} norm evaluations of the search failed",
                               "rescale the plant (balance its realisation) or check the slycot installation")


def _finish(plants, block, coords, goals, starts, evaluator, seed, restarts, began) -> HinfstructResult:
    iterations = sum(s.iterations for s in starts)
    order = sorted(range(len(starts)), key=lambda k: (starts[k].design, starts[k].alpha))
    best = starts[order[0]]
    theta = coords.theta(best.p)
    common = dict(iterations=iterations, evaluations=evaluator.count, restarts=restarts, seed=seed,
                  norm_fallbacks=evaluator.fallbacks,
                  start_values=tuple(float(s.design) for s in starts), gains=block.gains(theta), theta=theta)
    if not np.isfinite(best.design):
        _refuse_if_no_norm_was_computed(evaluator)
        alpha = loop_abscissa(plants, block, theta)
        status = SynthesisStatus.NOT_STABILISED if best.alpha > -evaluator.margin else SynthesisStatus.HARD_GOALS_NOT_MET
        message = (f"no start reached a closed loop stable with margin {evaluator.margin:g}; best spectral abscissa {alpha:.6g}"
                   if status is SynthesisStatus.NOT_STABILISED else f"hard goals not met; best worst hard goal {best.hard:.6g}")
        return HinfstructResult(status=status, gamma=np.inf, design_gamma=float(best.design),
                                goal_norms=tuple(np.inf for _ in goals), stable=bool(alpha < 0), spectral_abscissa=alpha,
                                seconds=time.perf_counter() - began, message=message, **common)
    checked = verify(plants, block, theta, goals)
    if not checked.stable:
        raise NumericalFailure("verification", f"optimiser reported a stable loop (alpha {best.alpha:.3g}) but eigenvalues say "
                               f"{checked.spectral_abscissa:.3g}", "increase stability_margin")
    hard_ok = all(n <= 1.0 for n, g in zip(checked.goal_norms, goals) if g.hard)
    status = SynthesisStatus.SUCCESS if hard_ok else SynthesisStatus.HARD_GOALS_NOT_MET
    return HinfstructResult(status=status, gamma=_objective(checked, goals), design_gamma=float(best.design),
                            goal_norms=checked.goal_norms, stable=True, spectral_abscissa=checked.spectral_abscissa,
                            seconds=time.perf_counter() - began, message="" if hard_ok else "a hard goal exceeds 1 after verification",
                            **common)
