"""Worst-over-runs aggregation of the metrics@1 document."""

from __future__ import annotations

import math

from robust_pi.io.atomic import dumps_json
from robust_pi.validation.metrics_doc import cell_text, worst_over_runs, worst_run


def _run(peak, final, unstable=False, sat=0, oscillating=False, settling=None):
    return {"peak_heading_deg": peak, "final_heading_deg": final,
            "settling_time_s": 0.1 * peak if settling is None else settling,
            "iae_deg_s": 2 * peak, "lateral_drift_m": 0.01 * peak, "saturated_steps": sat, "unstable": unstable,
            "oscillating": oscillating}


def test_worst_is_max_and_signed_final_of_largest_magnitude():
    worst = worst_over_runs((_run(1.0, 0.5, sat=3), _run(2.0, -0.7, sat=1), _run(1.5, 0.6)))
    assert worst["peak_heading_deg"] == 2.0 and worst["final_heading_deg"] == -0.7
    assert worst["saturated_steps"] == 3 and worst["iae_deg_s"] == 4.0
    assert worst["runs"] == 3 and worst["unstable_runs"] == 0 and worst["oscillating_runs"] == 0


def test_unsettled_run_is_null_and_not_settled_in_tables_and_oscillations_are_counted():
    per_run = (_run(1.0, 0.5), _run(2.0, 0.1, oscillating=True, settling=math.inf), _run(1.5, 0.2))
    worst = worst_over_runs(per_run)
    assert worst["settling_time_s"] is None and worst["peak_heading_deg"] == 2.0
    assert worst["oscillating_runs"] == 1 and worst["unstable_runs"] == 0
    assert cell_text("settling_time_s", worst["settling_time_s"]) == "not settled"
    assert cell_text("peak_heading_deg", None) == "unbounded"
    assert worst_run(per_run) == 1   # the oscillating run before larger peaks of healthy ones
    dumps_json(worst)


def test_diverged_run_makes_the_worst_unbounded_null():
    per_run = (_run(1.0, 0.5), _run(math.inf, math.nan, unstable=True))
    worst = worst_over_runs(per_run)
    assert worst["peak_heading_deg"] is None and worst["final_heading_deg"] is None
    assert worst["unstable_runs"] == 1
    dumps_json(worst)   # valid JSON (no NaN/Infinity)
    assert worst_run(per_run) == 1


def test_comparison_document_wraps_each_controller_s_metrics():
    from robust_pi.scenario import load_scenario
    from robust_pi.validation.metrics_doc import comparison_document, metrics_document
    from robust_pi.validation.runner import run_validation

    from scenario_files import DEFAULT

    scenario = load_scenario(DEFAULT)
    runs = {name: run_validation(scenario, kp=kp, ki=ki, manoeuvres=("strafe-step",), runs=1, seed=0)
            for name, kp, ki in (("traditional", scenario.baseline.kp.value, scenario.baseline.ki.value),
                                 ("soft", 5.0, 5.0))}
    doc = comparison_document(runs)
    assert doc["schema"] == "robust-pi/comparison@1" and set(doc["controllers"]) == {"traditional", "soft"}
    for name, run in runs.items():
        assert doc["controllers"][name]["manoeuvres"] == metrics_document(run)["manoeuvres"]
    soft, tight = (doc["controllers"][n]["manoeuvres"]["strafe-step"]["peak_heading_deg"] for n in ("soft", "traditional"))
    assert soft > tight
    dumps_json(doc)
