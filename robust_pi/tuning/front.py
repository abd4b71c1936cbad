r"""The launch-vs-margin front: what each degree of guaranteed margin costs on the nonlinear plant.

A family of designs in the manner of MIGO (robust_pi.tuning.migo): for each required margin x in
``REQUIRED_MARGINS`` the largest Kp with grid μ_RS <= goal/x (μ_RS the upper bound of robust-stability
μ over the uncertainty blocks, design-grid frequencies), then the largest Ki among the pairs within
``kp_slack`` of that Kp (``migo.choose``; the formulation's ``objective.kp_slack``), over a pool of evaluated pairs: the max-Kp design's own
batched μ_RS values when the formulation is ``robust-stability-max-kp``, otherwise ``POOL_KP`` x
``POOL_KI`` log-spaced pairs spanning the tuned and the traditional gains (one batched D/G step,
``migo.rs_peaks``; only pairs whose corner loops are stable). The *margin* of a point is 1/μ_RS: every
normalised range of the identified set may grow by that factor with the loop still stable, as far as
the grid bound shows (it is not the every-frequency certificate, which is about the chosen design alone).

Each point, the chosen (tuned) design and the traditional PI are then run on the nonlinear slip plant
(robust_pi.validation.outcome's cases, fewer of them): the worst ``split-friction-launch`` peak and the
worst ``heading-step`` IAE over the same ``runs`` parameter draws at the scenario's latency, and every
outcome manoeuvre at the heavy / slow-wheel corner at +0 and +x samples of latency (a failure there is
an unstable or oscillating run). The draws at +x, part of the full validation's verdict, are not run
here. Each run gets the gyro-noise row its case has in the full validation's batch, so the figures of
the tuned and the traditional PI equal the validation's; given the validation (``validation``),
``margin_front`` reads the points whose gains it ran from it instead of simulating them again.

``front_pool`` (the pool's μ_RS and the family, no simulation) and the simulations are separate
steps, so a caller can compute the first before the validation (robust_pi.tuning.run: on a first
run it overlaps the engine's background compile, robust_pi.model.engine.precompile).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from robust_pi.model.experiments import simulate
from robust_pi.model.metrics import heading_metrics
from robust_pi.scenario import ParameterDraw, sample
from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec
from robust_pi.validation.outcome import (DRAWS, LAUNCH, TURN, ControllerOutcome, Outcome, OutcomeOptions,
                                         cases, outcome_manoeuvres)

#: required margins x of the family (μ_RS <= goal/x); 1.06 is the max-Kp design's RS_HEADROOM
REQUIRED_MARGINS = (1.20, 1.15, 1.10, 1.06, 1.03, 1.00)
POOL_KP, POOL_KI = 10, 5


@dataclass(frozen=True, kw_only=True)
class FrontPoint:
    label: str
    kp: float
    ki: float
    mu_rs: float                        # grid peak of the μ_RS upper bound
    required: float | None = None       # the family's required margin x (None: not a family point)
    launch_peak_deg: float = float("nan")
    heading_step_iae_deg_s: float = float("nan")
    corner_failures: tuple[str, ...] = ()   # "manoeuvre (corner +x): verdict"

    @property
    def margin(self) -> float:
        return 1.0 / self.mu_rs


@dataclass(frozen=True, kw_only=True)
class FrontPool:
    """The front before its simulations: the family, the chosen design and the traditional PI with their μ_RS."""
    family: tuple[FrontPoint, ...]
    chosen: FrontPoint
    baseline: FrontPoint
    pool_size: int
    pool_source: str                    # "design" (the max-Kp design's values) or "grid"


@dataclass(frozen=True, kw_only=True)
class MarginFront(FrontPool):
    """The pool's points with their nonlinear figures (``simulate_points`` or the validation), the
    objective's goal and Kp slack, and the options the figures were simulated with."""
    goal: float
    kp_slack: float
    options: OutcomeOptions


def pool_grid(problem, tuned: tuple[float, float]) -> list[tuple[float, float]]:
    """``POOL_KP`` x ``POOL_KI`` log-spaced pairs: Kp from a quarter of the smaller to twice the larger of the
    tuned and traditional Kp, Ki from a quarter of the smaller to the larger Ki; inside kp_range x ki_range."""
    c = problem.formulation.controller
    (kt, it), (kb, ib) = tuned, problem.baseline
    kp = np.geomspace(max(c.kp_range[0], min(kt, kb) / 4), min(c.kp_range[1], 2 * max(kt, kb)), POOL_KP)
    ki = np.geomspace(max(c.ki_range[0], min(it, ib) / 4), min(c.ki_range[1], max(it, ib)), POOL_KI)
    return [(float(a), float(b)) for a in kp for b in ki]


def _pool(problem, tuned, design_pool):
    """((kp, ki), μ_RS) of the pool, and the μ_RS of the tuned and traditional PI (one batched D/G step)."""
    from robust_pi.tuning.migo import rs_peaks

    extra = [tuple(tuned), tuple(problem.baseline)]
    if design_pool:
        pool, source = list(design_pool), "design"
        peaks = rs_peaks(problem, extra)
    else:
        pairs = [p for p in pool_grid(problem, tuned) if problem.stable(*p)]
        peaks = rs_peaks(problem, pairs + extra)
        pool, source = list(zip(pairs, map(float, peaks[:-2]))), "grid"
        peaks = peaks[-2:]
    return pool, source, float(peaks[0]), float(peaks[1])


def family(pool, goal: float, kp_slack: float) -> list[FrontPoint]:
    """One point per required margin that some pair of the pool meets."""
    from robust_pi.tuning.migo import choose

    pairs = [p for p, _ in pool]
    peaks = np.array([m for _, m in pool])
    points = []
    for x in REQUIRED_MARGINS:
        i, feasible = choose(pairs, peaks, [True] * len(pairs), goal / x, kp_slack)
        if feasible:
            points.append(FrontPoint(label="max-Kp family", kp=pairs[i][0], ki=pairs[i][1],
                                     mu_rs=float(peaks[i]), required=x))
    return points


def _stack(parts: list[ParameterDraw]) -> ParameterDraw:
    columns = {path: np.concatenate([p.values[path] for p in parts]) for path in parts[0].values}
    return ParameterDraw(n=sum(p.n for p in parts), values=MappingProxyType(columns))


def simulate_points(scenario, points: list[FrontPoint], options: OutcomeOptions) -> list[FrontPoint]:
    """The nonlinear figures and corner failures of the module docstring, one engine batch per manoeuvre."""
    draws = sample(scenario, np.random.default_rng(options.seed), options.runs)
    corner = options.corner.draw(scenario, 1)
    figures = {i: {} for i in range(len(points))}
    failures = {i: [] for i in range(len(points))}
    for manoeuvre in outcome_manoeuvres(scenario):
        full = cases(manoeuvre, options)
        kept = [c for c in full if c.parameters != DRAWS or c.extra_latency == 0]
        assert list(full[:len(kept)]) == kept     # the kept cases lead the full batch: same noise rows
        parts = [draws if c.parameters == DRAWS else corner for c in kept]
        sizes = [p.n for p in parts]
        one = _stack(parts)
        n, total = one.n, sum(draws.n if c.parameters == DRAWS else 1 for c in full)
        inputs = engine_inputs(scenario, kp=1.0, ki=1.0, draw=_stack([one] * len(points)))
        firmware = replace(inputs.firmware, heading_kp=np.repeat([p.kp for p in points], n),
                           heading_ki=np.repeat([p.ki for p in points], n))
        extra = np.tile(np.concatenate([np.full(s, c.extra_latency) for c, s in zip(kept, sizes)]), len(points))
        sensors = replace(inputs.sensors, yaw_latency_samples=inputs.sensors.yaw_latency_samples + extra)
        spec = manoeuvre_spec(scenario.manoeuvre(manoeuvre))
        runs = heading_metrics(simulate(inputs.plant, firmware, sensors, inputs.floor, spec, seed=options.seed,
                                        batch=inputs.batch, noise_rows=(total, np.tile(np.arange(n), len(points)))),
                               spec)
        offsets = np.cumsum([0] + sizes)
        for i in range(len(points)):
            mine = runs[i * n:(i + 1) * n]
            for j, c in enumerate(kept):
                chunk = mine[offsets[j]:offsets[j + 1]]
                if c.parameters == DRAWS:
                    figures[i][manoeuvre] = chunk
                    continue
                failures[i] += [f"{manoeuvre} ({c.label}): {v}" for r in chunk for v in ("unstable", "oscillating")
                                if r[v]]
    return [replace(p, launch_peak_deg=_worst(figures[i][LAUNCH], "peak_heading_deg"),
                    heading_step_iae_deg_s=_worst(figures[i][TURN], "iae_deg_s"),
                    corner_failures=tuple(failures[i])) for i, p in enumerate(points)]


def _worst(per_run: list[dict], key: str) -> float:
    values = [r[key] for r in per_run]
    return float("inf") if not all(np.isfinite(v) for v in values) else float(max(values))


def front_pool(problem, tuned: tuple[float, float], *, design_pool=()) -> FrontPool:
    """The pool's μ_RS (one batched D/G step), the family it gives, the chosen design and the traditional PI."""
    o = problem.formulation.objective
    pool, source, mu_tuned, mu_base = _pool(problem, tuned, design_pool)
    chosen = FrontPoint(label="chosen (tuned)", kp=float(tuned[0]), ki=float(tuned[1]), mu_rs=mu_tuned)
    base = FrontPoint(label="traditional (scenario baseline)", kp=float(problem.baseline[0]),
                      ki=float(problem.baseline[1]), mu_rs=mu_base)
    return FrontPool(family=tuple(family(pool, o.goal, float(o.kp_slack))), chosen=chosen, baseline=base,
                     pool_size=len(pool), pool_source=source)


def from_validation(point: FrontPoint, outcome: ControllerOutcome, options: OutcomeOptions) -> FrontPoint:
    """``point`` with the figures and corner failures of the validation's outcome of the same gains, run
    with ``options``: the front's cases are the validation's corner cases and its draws at +0, with the
    same noise rows (module docstring), in the same order."""
    failures = tuple(f"{f.manoeuvre} ({f.case.label}): {f.verdict}" for f in outcome.failures
                     if f.case.parameters == options.corner.name)
    return replace(point, launch_peak_deg=float(outcome.launch_peak_deg),
                   heading_step_iae_deg_s=float(outcome.heading_step_iae_deg_s), corner_failures=failures)


def _validated(point: FrontPoint, validation: Outcome | None, options: OutcomeOptions) -> FrontPoint | None:
    """``point`` read from ``validation`` if it ran these gains (as a fixed PI) with these options, else None."""
    if validation is None or validation.options != options:
        return None
    same = [c for c in validation.controllers if c.schedule is None and (c.kp, c.ki) == (point.kp, point.ki)]
    return from_validation(point, same[0], options) if same else None


def margin_front(problem, tuned: tuple[float, float], *, options: OutcomeOptions, design_pool=(),
                 pool: FrontPool | None = None, validation: Outcome | None = None) -> MarginFront:
    """The family, the chosen design and the traditional PI with their margins and nonlinear figures.

    ``pool``: ``front_pool``'s result, if already computed; ``validation``: the tune's validation
    (robust_pi.validation.outcome.run_outcome): a point whose gains it ran with ``options`` is read
    from it instead of simulated again."""
    o = problem.formulation.objective
    pool = pool or front_pool(problem, tuned, design_pool=design_pool)
    points = [*pool.family, pool.chosen, pool.baseline]
    read = [_validated(p, validation, options) for p in points]
    todo = [p for p, r in zip(points, read) if r is None]
    simulated = iter(simulate_points(problem.scenario, todo, options) if todo else [])
    done = [r if r is not None else next(simulated) for r in read]
    return MarginFront(family=tuple(done[:-2]), chosen=done[-2], baseline=done[-1], pool_size=pool.pool_size,
                       pool_source=pool.pool_source, goal=float(o.goal), kp_slack=float(o.kp_slack), options=options)
