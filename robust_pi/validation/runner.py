"""Run a scenario's manoeuvres on the nonlinear slip plant for one heading-PI gain set.

``runs == 1``: the nominal parameters, one run per manoeuvre.
``runs > 1``: Monte Carlo: ``runs`` parameter sets drawn uniformly from the scenario's ranges
with ``numpy.random.default_rng(seed)`` (``robust_pi.scenario.sample``), simulated as one batch
per manoeuvre; the same draw is used for every manoeuvre. Deterministic for a given seed. Run
j's gyro noise is its own stream of ``seed`` (robust_pi.model.noise_streams), as in a chunked
``simulate`` job (robust_pi.validation.chunks), which therefore gives every run the same result.

With ``controller`` (a robust_pi.model.lti.LtiStage K(z), value = K(z) e) the firmware runs that
state-space heading controller in the PI's incremental form instead of the PI (kp, ki unused);
with ``schedule`` (a gain table, robust_pi.export.schedule.ScheduleTable) it runs the gain-scheduled
PI, gains interpolated at every step (kp, ki unused).

Each manoeuvre is an independent job (``simulate_manoeuvre``, a pure function of picklable
values that redraws the parameters from the seed); with a ``concurrent.futures.Executor`` the
jobs run in parallel and give the same numbers as the serial loop.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from robust_pi.model.experiments import Trajectory, metrics, simulate
from robust_pi.model.lti import LtiStage
from robust_pi.scenario import ParameterDraw, Scenario, nominal_draw, sample
from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec


@dataclass(frozen=True, kw_only=True)
class ManoeuvreRun:
    """One manoeuvre's batch: the trajectory and the engine's per-run metrics (batch order).

    The trajectory holds every run (row j = run j), or, when ``shown`` is set (a chunked job,
    robust_pi.validation.chunks), only run ``shown``; ``band`` is then the (2, steps) min and max
    over all runs of the heading deviation psi_true - psi_ref."""

    name: str
    trajectory: Trajectory
    per_run: tuple[dict, ...]
    band: np.ndarray | None = None
    shown: int | None = None

    def row(self, run: int) -> int:
        """The trajectory row of run ``run``."""
        if self.shown is None:
            return run
        if run != self.shown:
            raise ValueError(f"{self.name}: the trajectory holds run {self.shown} only, not run {run}")
        return 0


@dataclass(frozen=True, kw_only=True)
class ValidationRun:
    scenario: Scenario
    kp: float
    ki: float
    seed: int
    draw: ParameterDraw
    manoeuvres: tuple[ManoeuvreRun, ...]
    controller: LtiStage | None = None
    heading_enabled: bool = True
    schedule: object | None = None

    @property
    def runs(self) -> int:
        return self.draw.n


def parameter_draw(scenario: Scenario, runs: int, seed: int) -> ParameterDraw:
    """Nominal for one run, else ``runs`` uniform draws from ``default_rng(seed)``."""
    return nominal_draw(scenario) if runs == 1 else sample(scenario, np.random.default_rng(seed), runs)


def simulate_manoeuvre(scenario: Scenario, name: str, *, kp: float, ki: float, runs: int, seed: int,
                       heading_enabled: bool = True, controller: LtiStage | None = None,
                       schedule=None) -> ManoeuvreRun:
    """One manoeuvre's batch (the job a worker runs)."""
    draw = parameter_draw(scenario, runs, seed)
    inputs = engine_inputs(scenario, kp=kp, ki=ki, heading_enabled=heading_enabled, draw=draw)
    firmware = inputs.firmware if controller is None else replace(inputs.firmware, heading_controller=controller)
    if schedule is not None:
        firmware = replace(firmware, heading_schedule=schedule)
    spec = manoeuvre_spec(scenario.manoeuvre(name))
    trajectory = simulate(inputs.plant, firmware, inputs.sensors, inputs.floor, spec, seed=seed, batch=draw.n,
                          first_run=0)
    return ManoeuvreRun(name=name, trajectory=trajectory, per_run=tuple(metrics(trajectory, spec)))


def run_validation(scenario: Scenario, *, kp: float, ki: float, manoeuvres: tuple[str, ...], runs: int, seed: int,
                   heading_enabled: bool = True, progress: Callable[[str], None] | None = None,
                   executor: Executor | None = None, controller: LtiStage | None = None,
                   schedule=None) -> ValidationRun:
    """Simulate ``manoeuvres`` (names; validated first) with gains (kp, ki), ``controller`` or
    ``schedule``, serially or on ``executor``."""
    names = tuple(scenario.manoeuvre(name).name for name in manoeuvres)
    job = dict(kp=kp, ki=ki, runs=runs, seed=seed, heading_enabled=heading_enabled, controller=controller,
               schedule=schedule)
    report = progress or (lambda name: None)
    done = []
    if executor is None:
        for name in names:
            done.append(simulate_manoeuvre(scenario, name, **job))
            report(name)
    else:
        futures = [executor.submit(simulate_manoeuvre, scenario, name, **job) for name in names]
        for name, future in zip(names, futures):
            done.append(future.result())
            report(name)
    return ValidationRun(scenario=scenario, kp=kp, ki=ki, seed=seed, draw=parameter_draw(scenario, runs, seed),
                         manoeuvres=tuple(done), controller=controller, heading_enabled=heading_enabled,
                         schedule=schedule)
