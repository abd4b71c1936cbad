"""The shipped schedule (scheduled-pi-v1) on the nonlinear plant: robust, and it beats the traditional PI's
launch peak by 10 % while keeping its heading step within 5 % (issue 11 item 4), on the goal's 100 draws
(slow). benchmarks/bench_schedule.py measures the same on three seeds (benchmarks/README.md); on 16 draws the
launch ratio is not always below 0.9 (0.919 at seed 0)."""

from __future__ import annotations

from pathlib import Path

import pytest

from robust_pi.formulation.loader import load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.schedule_design.run import formulation_table
from robust_pi.validation.outcome import OutcomeOptions, run_outcome
from robust_pi.validation.outcome_report import failure_text

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_shipped_schedule_meets_the_goals_on_the_nonlinear_plant():
    scenario = load_scenario(default_scenario_path())
    table = formulation_table(load_formulation(REPO / "formulations" / "scheduled-pi-v1.toml"), 0.005)
    simc = (scenario.baseline.kp.value, scenario.baseline.ki.value)
    o = run_outcome(scenario, {"scheduled": table, "traditional": simc}, OutcomeOptions(runs=100, seed=2))
    s, t = o.controller("scheduled"), o.controller("traditional")
    assert s.robust, failure_text(s)
    assert not t.robust                     # the premise: the traditional PI oscillates at the heavy corner
    assert s.launch_peak_deg <= 0.9 * t.launch_peak_deg
    assert s.heading_step_iae_deg_s <= 1.05 * t.heading_step_iae_deg_s
