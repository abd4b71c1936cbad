"""Several heading controllers on the same manoeuvres, parameter draw and noise (``robust-pi compare``).

Controllers (docs/cli.md §compare): ``traditional`` the scenario's baseline PI; ``robust`` a tuned PI;
``full-order-dk`` a robust-pi/controller@1 state-space K(z) (value = K(z) e), run by the firmware
in the PI's incremental form (robust_pi.model.firmware.heading_ss); ``scheduled`` a gain schedule
(robust_pi.export.schedule.ScheduleTable) run with the firmware's interpolated law (heading_law).
A controller that cannot be run is listed in ``unavailable`` with the reason, never replaced by
another. Every controller sees the same parameter draw and seed (runner.run_validation), so the
figures differ only by the controller.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.model.lti import LtiStage
from robust_pi.validation.metrics_doc import comparison_document
from robust_pi.validation.runner import run_validation

ORDER = ("traditional", "robust", "scheduled", "full-order-dk")


class ControllerKind(str, Enum):
    PI = "pi"
    STATE_SPACE = "state-space"
    SCHEDULED = "scheduled"


@dataclass(frozen=True, kw_only=True)
class ControllerSpec:
    """One controller to compare: a PI (kp, ki), a state-space K(z) (``stage``) or a gain schedule
    (``schedule``), and where it came from."""

    name: str
    kind: ControllerKind
    source: str
    kp: float = float("nan")
    ki: float = float("nan")
    stage: LtiStage | None = None
    schedule: object | None = None

    def describe(self) -> dict:
        base = {"kind": self.kind.value, "source": self.source}
        if self.kind is ControllerKind.PI:
            return {**base, "kp": self.kp, "ki": self.ki}
        if self.kind is ControllerKind.SCHEDULED:
            s = self.schedule
            return {**base, "e_y": s.e_breakpoints.tolist(), "de_y": s.de_breakpoints.tolist(), "kp": s.kp.tolist(),
                    "ki": s.ki.tolist()}
        return {**base, "order": self.stage.order}


@dataclass(frozen=True, kw_only=True)
class Comparison:
    scenario: str
    seed: int
    runs: int
    controllers: tuple[ControllerSpec, ...]
    results: dict                 # name -> ValidationRun
    unavailable: dict             # name -> reason

    def any_unstable(self) -> bool:
        return any(r["unstable"] for run in self.results.values() for m in run.manoeuvres for r in m.per_run)

    def any_oscillating(self) -> bool:
        return any(r["oscillating"] for run in self.results.values() for m in run.manoeuvres for r in m.per_run)


def pi_controller_spec(name: str, kp: float, ki: float, source: str) -> ControllerSpec:
    return ControllerSpec(name=name, kind=ControllerKind.PI, kp=float(kp), ki=float(ki), source=source)


def schedule_spec(name: str, table, source: str) -> ControllerSpec:
    """A gain schedule (an object with e_breakpoints, de_breakpoints, kp, ki: ScheduleTable)."""
    return ControllerSpec(name=name, kind=ControllerKind.SCHEDULED, schedule=table, source=source)


def state_space_spec(name: str, A, B, C, D, *, dt: float, period: float, source: str) -> ControllerSpec:
    """A state-space K(z) at sample time ``dt``; it must equal the scenario's control period ``period``."""
    if abs(dt - period) > 1e-12 * period:
        raise BadInputError(f"controller is for T = {dt:g} s but the scenario's control period is {period:g} s",
                            source=source, key="dt")
    stage = LtiStage.from_matrices(A, B, C, D)
    return ControllerSpec(name=name, kind=ControllerKind.STATE_SPACE, stage=stage, source=source)


def run_comparison(scenario, specs: tuple[ControllerSpec, ...], unavailable: dict, *, manoeuvres: tuple[str, ...],
                   runs: int, seed: int, executor=None, progress=None) -> Comparison:
    """Every spec on the same manoeuvres, draw and seed (serially or on ``executor``)."""
    results = {}
    for spec in specs:
        say = None if progress is None else (lambda m, n=spec.name: progress(f"{n}: {m}"))
        results[spec.name] = run_validation(scenario, kp=0.0 if np.isnan(spec.kp) else spec.kp,
                                            ki=0.0 if np.isnan(spec.ki) else spec.ki, manoeuvres=manoeuvres,
                                            runs=runs, seed=seed, progress=say, executor=executor,
                                            controller=spec.stage, schedule=spec.schedule)
    return Comparison(scenario=scenario.name, seed=seed, runs=runs, controllers=tuple(specs), results=results,
                      unavailable=dict(unavailable))


def comparison_metrics(c: Comparison) -> dict:
    """robust-pi/comparison@1 (docs/formats.md §comparison): ``controllers`` plus each controller's description, the
    ``unavailable`` controllers with their reasons, and the scenario, seed and runs."""
    doc = comparison_document({s.name: c.results[s.name] for s in c.controllers})
    for s in c.controllers:
        doc["controllers"][s.name]["controller"] = s.describe()
    doc.update(scenario=c.scenario, seed=c.seed, runs=c.runs, unavailable=dict(c.unavailable))
    return doc


def spec_margins(loop, spec: ControllerSpec) -> dict:
    """Classical margins of ``spec`` on the corners of the identified (k, tau) box (robust_pi.tuning.margins),
    as the ``margins`` object of a comparison@1 controller (docs/formats.md §comparison)."""
    from robust_pi.tuning.margins import controller_margins, corner_margins

    if spec.kind is ControllerKind.PI:
        m = corner_margins(loop, spec.kp, spec.ki)
    elif spec.kind is ControllerKind.SCHEDULED:
        return frozen_node_margins(loop, spec.schedule)
    else:
        S, n = spec.stage.packed(), spec.stage.order          # [[A, B], [C, D]]
        m = controller_margins(loop, (S[:n, :n], S[:n, n:], S[n:, :n], S[n:, n:]))
    return {"corners_stable": m.stable, "peak_sensitivity": m.peak_sensitivity if m.stable else None,
            "phase_margin_deg": m.phase_margin_deg if m.stable and np.isfinite(m.phase_margin_deg) else None,
            "worst_corner": m.worst_corner}


def frozen_node_margins(loop, table) -> dict:
    """The worst corner margins over the schedule's distinct frozen node gains (a frozen-point view only)."""
    from robust_pi.tuning.margins import corner_margins

    pairs = sorted({(float(p), float(i)) for p, i in zip(table.kp.ravel(), table.ki.ravel())})
    ms = [(pair, corner_margins(loop, *pair)) for pair in pairs]
    stable = all(m.stable for _, m in ms)
    worst_s = max(ms, key=lambda x: x[1].peak_sensitivity if x[1].stable else np.inf)
    phases = [m.phase_margin_deg for _, m in ms if m.stable and np.isfinite(m.phase_margin_deg)]
    return {"corners_stable": stable, "peak_sensitivity": worst_s[1].peak_sensitivity if stable else None,
            "phase_margin_deg": min(phases) if stable and phases else None, "worst_corner": worst_s[1].worst_corner,
            "worst_node_gains": list(worst_s[0])}
