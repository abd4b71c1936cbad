"""The shipped schedule (scheduled-pi-v1) on the nonlinear plant, on the goal's 100 draws (slow), at the held-out
seeds 100-111: issue 11's item-4 goals -- robust where the traditional PI is not, worst split-friction-launch peak
<= 0.9x the traditional PI's and below the best fixed robust PI's (robust-pi-maxkp-v1's design), worst heading-step
IAE within 5 % of the traditional PI's. The table was chosen on design seeds 0-3 only and these seeds were run once,
after the choice (benchmarks/README.md, "gain schedule: held-out seeds and a margin"): a simulation verdict on these
runs, independent of the choice, not a proof."""

from __future__ import annotations

from pathlib import Path

import pytest

from robust_pi.formulation.loader import load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.schedule_design.run import formulation_table
from robust_pi.validation.outcome import OutcomeOptions, run_outcome
from robust_pi.validation.outcome_report import failure_text

REPO = Path(__file__).resolve().parents[2]
HELD_OUT = range(100, 112)


@pytest.mark.slow
@pytest.mark.parametrize("seed", HELD_OUT)
def test_shipped_schedule_meets_the_goals_on_held_out_seeds(seed):
    scenario = load_scenario(default_scenario_path())
    table = formulation_table(load_formulation(REPO / "formulations" / "scheduled-pi-v1.toml"), 0.005)
    simc = (scenario.baseline.kp.value, scenario.baseline.ki.value)
    o = run_outcome(scenario, {"scheduled": table, "traditional": simc, "fixed": (22.64, 10.0)},
                    OutcomeOptions(runs=100, seed=seed))
    s, t, f = o.controller("scheduled"), o.controller("traditional"), o.controller("fixed")
    assert s.robust, failure_text(s)
    assert not t.robust                     # the premise: the traditional PI oscillates at the heavy corner
    assert f.robust and s.launch_peak_deg <= f.launch_peak_deg
    assert s.launch_peak_deg <= 0.9 * t.launch_peak_deg
    assert s.heading_step_iae_deg_s <= 1.05 * t.heading_step_iae_deg_s
