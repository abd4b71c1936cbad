"""The ``robust-pi/metrics@1`` document (docs/formats.md §metrics) from a validation run.

Per manoeuvre, each figure is the worst over the runs:

* ``peak_heading_deg``, ``settling_time_s``, ``iae_deg_s``, ``lateral_drift_m``,
  ``saturated_steps``: the maximum over runs;
* ``final_heading_deg``: the signed value of largest magnitude;
* ``runs``: the number of runs; ``unstable_runs``: how many the engine flagged unstable;
  ``oscillating_runs`` (a key added to the contract's list): how many are in sustained
  oscillation (a limit cycle, ``robust_pi.model.oscillation``). A manoeuvre is robust only if
  both counts are 0.

A figure that is not finite in some run is reported as ``null``: for ``settling_time_s`` the run
has not settled (shown as "not settled" in tables, never as the manoeuvre's length); for the
others the run diverged, its worst case is unbounded, and ``unstable_runs`` > 0 says why.
Per-run definitions: ``robust_pi.model.metrics``.
"""

from __future__ import annotations

import math

from robust_pi.validation.runner import ValidationRun

SCHEMA = "robust-pi/metrics@1"
COMPARISON_SCHEMA = "robust-pi/comparison@1"
MAX_FIELDS = ("peak_heading_deg", "settling_time_s", "iae_deg_s", "lateral_drift_m", "saturated_steps")
FIELDS = ("peak_heading_deg", "final_heading_deg", "settling_time_s", "iae_deg_s", "lateral_drift_m",
          "saturated_steps")


def worst_over_runs(per_run: tuple[dict, ...]) -> dict:
    """Worst figures of one manoeuvre over its runs (module docstring)."""
    worst: dict = {}
    for key in FIELDS:
        values = [r[key] for r in per_run]
        if not all(math.isfinite(v) for v in values):
            worst[key] = None
        elif key in MAX_FIELDS:
            worst[key] = max(values)
        else:
            worst[key] = max(values, key=abs)
    worst["saturated_steps"] = None if worst["saturated_steps"] is None else int(worst["saturated_steps"])
    worst["runs"] = len(per_run)
    worst["unstable_runs"] = sum(bool(r["unstable"]) for r in per_run)
    worst["oscillating_runs"] = sum(bool(r["oscillating"]) for r in per_run)
    return worst


def cell_text(key: str, value, digits: int = 3) -> str:
    """A worst-over-runs figure as table text: null is "not settled" for the settling time and
    "unbounded" for the others."""
    if value is None:
        return "not settled" if key == "settling_time_s" else "unbounded"
    return str(value) if isinstance(value, int) else f"{value:.{digits}g}"


def metrics_document(run: ValidationRun) -> dict:
    """``{"schema": "robust-pi/metrics@1", "manoeuvres": {NAME: {fields}}, "simulated": {...}}``:
    the worst figures and what was simulated (``simulated``, so that a reader can tie the verdict
    to the gains and the scenario, e.g. ``export-c --simulation``)."""
    return {"schema": SCHEMA, "manoeuvres": manoeuvre_figures(run), "simulated": simulated(run)}


def manoeuvre_figures(run: ValidationRun) -> dict:
    """NAME -> the worst figures over the runs of that manoeuvre."""
    return {m.name: worst_over_runs(m.per_run) for m in run.manoeuvres}


def simulated(run: ValidationRun) -> dict:
    """What a validation run simulated: the scenario (name, sha256 of its file), the heading gains
    (exactly the floats used), whether the heading loop was on, the runs and the seed."""
    return {"scenario": run.scenario.name, "scenario_sha256": run.scenario.sha256, "kp": float(run.kp),
            "ki": float(run.ki), "heading_loop": bool(run.heading_enabled), "runs": run.runs, "seed": run.seed}


def comparison_document(runs: dict[str, ValidationRun]) -> dict:
    """``{"schema": "robust-pi/comparison@1", "controllers": {CONTROLLER: {"manoeuvres": {...}}}}``
    (docs/formats.md §comparison): the same per-manoeuvre figures for each named controller's run."""
    return {"schema": COMPARISON_SCHEMA,
            "controllers": {name: {"manoeuvres": manoeuvre_figures(run)} for name, run in runs.items()}}


def worst_key(run: dict) -> tuple[bool, bool, float]:
    """How bad one run is: unstable first, then oscillating, then by peak heading deviation."""
    return bool(run["unstable"]), bool(run["oscillating"]), _finite_or_inf(run["peak_heading_deg"])


def worst_run(per_run: tuple[dict, ...]) -> int:
    """Index of the worst run by ``worst_key`` (the first of equally bad ones)."""
    return max(range(len(per_run)), key=lambda i: worst_key(per_run[i]))


def _finite_or_inf(x: float) -> float:
    return x if math.isfinite(x) else math.inf
