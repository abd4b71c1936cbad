r"""The outcome of heading-PI gain sets on a scenario: a short Monte Carlo of the slip manoeuvres.

For each named gain set (Kp, Ki) the scenario's outcome manoeuvres — every manoeuvre with a slip
event (a floor patch, an unloaded wheel or a weak motor) and the heading step — are run on the
nonlinear slip plant (robust_pi.model.experiments) in four cases:

* ``draws +0``: ``runs`` parameter sets drawn uniformly from the scenario's ranges
  (``numpy.random.default_rng(seed)``), the yaw latency among them, drawn from its range
  [L_lo, L_hi] (only the launch and the heading step: the figures are read there);
* ``draws +x``: the same parameter sets at L_hi + x samples (x = ``extra_latency``, 1 by default),
  beyond the top of the latency range;
* ``corner +0`` and ``corner +x``: the heavy / slow-wheel corner (robust_pi.validation.corner; its
  latency is L_hi) at L_hi and L_hi + x.

Figures: the worst ``split-friction-launch`` peak heading deviation and the worst ``heading-step``
IAE over the draws at their drawn latencies (robust_pi.model.metrics; ``inf`` when a run diverged). Verdict: the gain
set is *robust* when no run of any case is unstable or in sustained oscillation (a limit cycle,
robust_pi.model.oscillation); each offending run is listed as a ``Failure``. This is a simulation
verdict on finitely many runs, not a proof.

A controller is a fixed pair (Kp, Ki), a gain schedule (an object with ``e_breakpoints``,
``de_breakpoints``, ``kp``, ``ki``: robust_pi.export.schedule.ScheduleTable), which the engine
interpolates at every step (robust_pi.model.engine.schedule_pack), or a state-space heading
controller K(z) (a robust_pi.model.lti.LtiStage, value = K(z) e, e.g. the full-order D-K design),
which the firmware runs in the PI's incremental form (robust_pi.model.firmware.heading_ss); for the
last two the ``kp``/``ki`` figures are NaN (``schedule`` holds a schedule).

Every gain set sees the same parameter sets, latencies and gyro noise (one engine batch per
manoeuvre and gain set, seeded with ``seed``), so the figures differ only by the gains. Near the
edge of the robust set the verdict can depend on the gyro-noise realisation (a lightly damped mode
just above or below the oscillation rule's thresholds): it is a verdict on these runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.model.experiments import simulate
from robust_pi.model.lti import LtiStage
from robust_pi.model.metrics import heading_metrics
from robust_pi.scenario import ParameterDraw, sample
from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec
from robust_pi.validation.corner import HEAVY_SLOW_WHEEL, Corner

LAUNCH, TURN = "split-friction-launch", "heading-step"
LATENCY = "sensors.yaw_latency"
DRAWS = "draws"


@dataclass(frozen=True, kw_only=True)
class OutcomeOptions:
    runs: int = 16            #: parameter draws
    seed: int = 0             #: of the draw and of the gyro noise
    extra_latency: int = 1    #: samples of yaw latency beyond the range's top in the "+x" cases
    corner: Corner = HEAVY_SLOW_WHEEL


@dataclass(frozen=True, kw_only=True)
class Case:
    """Which parameters (``DRAWS`` or a corner's name) at which added yaw latency (samples)."""

    parameters: str
    extra_latency: int

    @property
    def label(self) -> str:
        return f"{self.parameters} +{self.extra_latency}"


@dataclass(frozen=True, kw_only=True)
class Failure:
    """A run of ``manoeuvre`` in ``case`` (run index within the case) that was unstable or oscillating."""

    manoeuvre: str
    case: Case
    run: int
    verdict: str              #: "unstable" or "oscillating"


@dataclass(frozen=True, kw_only=True)
class ControllerOutcome:
    name: str
    kp: float
    ki: float
    launch_peak_deg: float          #: worst split-friction-launch peak over the draws (drawn latency)
    heading_step_iae_deg_s: float   #: worst heading-step IAE over the draws (drawn latency)
    failures: tuple[Failure, ...]
    schedule: object | None = None  #: the gain schedule (kp, ki NaN), None for a fixed PI

    @property
    def robust(self) -> bool:
        return not self.failures


@dataclass(frozen=True, kw_only=True)
class Outcome:
    scenario: str
    latency: tuple[float, float]    #: the scenario's yaw latency range [L_lo, L_hi], samples
    options: OutcomeOptions
    corner_values: dict             #: the corner's parameters that differ from nominal (SI)
    manoeuvres: tuple[str, ...]
    controllers: tuple[ControllerOutcome, ...]

    def controller(self, name: str) -> ControllerOutcome:
        return next(c for c in self.controllers if c.name == name)


def outcome_manoeuvres(scenario) -> tuple[str, ...]:
    """The slip manoeuvres (a patch, unload or weak motor) and the heading step, in file order."""
    names = tuple(m.name for m in scenario.manoeuvres
                  if m.patches or m.unloads or m.weak_motors or m.name == TURN)
    for needed in (LAUNCH, TURN):
        if needed not in names:
            raise BadInputError(f"the outcome needs the manoeuvre {needed!r}; this scenario has "
                                f"{list(scenario.manoeuvre_names)}", source=scenario.source, key="manoeuvres")
    return names


def cases(manoeuvre: str, options: OutcomeOptions) -> tuple[Case, ...]:
    """The cases of one manoeuvre in batch order: the corner first, so that its runs get the first
    rows of gyro noise whatever the number of draws (its verdict does not depend on ``runs``)."""
    x, corner = options.extra_latency, options.corner.name
    figures = (Case(parameters=DRAWS, extra_latency=0),) if manoeuvre in (LAUNCH, TURN) else ()
    return (Case(parameters=corner, extra_latency=0), Case(parameters=corner, extra_latency=x), *figures,
            Case(parameters=DRAWS, extra_latency=x))


def _case_draw(scenario, case: Case, draws: ParameterDraw, options: OutcomeOptions) -> ParameterDraw:
    return draws if case.parameters == DRAWS else options.corner.draw(scenario, 1)


def _joined(parts: list[ParameterDraw]) -> ParameterDraw:
    columns = {path: np.concatenate([p.values[path] for p in parts]) for path in parts[0].values}
    return ParameterDraw(n=sum(p.n for p in parts), values=MappingProxyType(columns))


def case_latencies(scenario, chosen: tuple[Case, ...], parts: list[ParameterDraw]) -> np.ndarray:
    """Yaw latency (samples) of every run: the drawn one in a +0 case, the range's top + x in a +x case."""
    top = scenario.parameters()[LATENCY].hi
    return np.concatenate([np.full(p.n, top + c.extra_latency) if c.extra_latency else np.asarray(p.values[LATENCY])
                           for c, p in zip(chosen, parts)])


def simulate_cases(scenario, kp: float, ki: float, manoeuvre: str, draws: ParameterDraw,
                   options: OutcomeOptions, schedule=None, controller: LtiStage | None = None) -> dict[Case, list[dict]]:
    """Per-run metrics of every case of one manoeuvre for one gain set, or for ``schedule`` or the
    state-space ``controller`` instead of the PI (then kp, ki are unused), as one engine batch."""
    chosen = cases(manoeuvre, options)
    parts = [_case_draw(scenario, c, draws, options) for c in chosen]
    inputs = engine_inputs(scenario, kp=kp, ki=ki, draw=_joined(parts))
    firmware = inputs.firmware
    if schedule is not None:
        firmware = replace(firmware, heading_schedule=schedule)
    if controller is not None:
        firmware = replace(firmware, heading_controller=controller)
    sensors = replace(inputs.sensors, yaw_latency_samples=case_latencies(scenario, chosen, parts))
    spec = manoeuvre_spec(scenario.manoeuvre(manoeuvre))
    per_run = heading_metrics(simulate(inputs.plant, firmware, sensors, inputs.floor, spec,
                                       seed=options.seed, batch=inputs.batch), spec)
    offsets = np.cumsum([0] + [p.n for p in parts])
    return {c: per_run[offsets[i]:offsets[i + 1]] for i, c in enumerate(chosen)}


def _failures(manoeuvre: str, results: dict[Case, list[dict]]) -> list[Failure]:
    found = []
    for case, per_run in results.items():
        for j, r in enumerate(per_run):
            found += [Failure(manoeuvre=manoeuvre, case=case, run=j, verdict=v)
                      for v in ("unstable", "oscillating") if r[v]]
    return found


def _worst(per_run: list[dict], key: str) -> float:
    values = [r[key] for r in per_run]
    return math.inf if not all(math.isfinite(v) for v in values) else max(values)


def controller_outcome(scenario, name: str, kp: float, ki: float, options: OutcomeOptions,
                       draws: ParameterDraw | None = None, schedule=None,
                       controller: LtiStage | None = None) -> ControllerOutcome:
    """Figures and verdict of one gain set, or of ``schedule`` or the state-space ``controller``
    (kp, ki unused; module docstring)."""
    draws = draws or sample(scenario, np.random.default_rng(options.seed), options.runs)
    baseline = Case(parameters=DRAWS, extra_latency=0)
    failures, figures = [], {}
    if schedule is not None:
        kp = ki = math.nan
    for manoeuvre in outcome_manoeuvres(scenario):
        results = simulate_cases(scenario, kp, ki, manoeuvre, draws, options, schedule, controller)
        failures += _failures(manoeuvre, results)
        figures[manoeuvre] = results.get(baseline)
    kp, ki = (math.nan, math.nan) if controller is not None else (float(kp), float(ki))
    return ControllerOutcome(name=name, kp=kp, ki=ki,
                             launch_peak_deg=_worst(figures[LAUNCH], "peak_heading_deg"),
                             heading_step_iae_deg_s=_worst(figures[TURN], "iae_deg_s"), failures=tuple(failures),
                             schedule=schedule)


def _one(scenario, name: str, value, options: OutcomeOptions, draws: ParameterDraw) -> ControllerOutcome:
    if isinstance(value, LtiStage):
        return controller_outcome(scenario, name, 0.0, 0.0, options, draws, controller=value)
    if hasattr(value, "e_breakpoints"):
        return controller_outcome(scenario, name, math.nan, math.nan, options, draws, schedule=value)
    kp, ki = value
    return controller_outcome(scenario, name, kp, ki, options, draws)


def run_outcome(scenario, gains: dict[str, object], options: OutcomeOptions = OutcomeOptions()) -> Outcome:
    """The outcome of each named controller on ``scenario``: ``gains[name]`` is a pair (kp, ki)
    (1/s, 1/s^2), a gain schedule or a state-space controller (module docstring)."""
    _check(options)
    draws = sample(scenario, np.random.default_rng(options.seed), options.runs)
    return outcome_of(scenario, tuple(_one(scenario, name, value, options, draws) for name, value in gains.items()),
                      options)


def named_outcome(scenario, name: str, value, options: OutcomeOptions = OutcomeOptions()) -> ControllerOutcome:
    """The outcome of one named controller, as ``run_outcome`` computes it among others: every controller
    sees the same draws and noise, so computing them one at a time (e.g. in another process) changes nothing."""
    _check(options)
    return _one(scenario, name, value, options, sample(scenario, np.random.default_rng(options.seed), options.runs))


def outcome_of(scenario, controllers: tuple[ControllerOutcome, ...], options: OutcomeOptions) -> Outcome:
    """The ``Outcome`` of controllers' outcomes computed with ``options`` (``named_outcome``), in report order."""
    values = options.corner.values(scenario)
    corner = {p: values[p] for p in options.corner.ends}
    return Outcome(scenario=scenario.name, latency=(scenario.sensors.yaw_latency.lo, scenario.sensors.yaw_latency.hi),
                   options=options, corner_values=corner, manoeuvres=outcome_manoeuvres(scenario), controllers=controllers)


def _check(options: OutcomeOptions) -> None:
    if options.runs < 1 or options.extra_latency < 1:
        raise BadInputError(f"need runs >= 1 and extra_latency >= 1, got {options.runs}, {options.extra_latency}",
                            key="OutcomeOptions")
