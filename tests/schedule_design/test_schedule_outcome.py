"""The shipped schedule (scheduled-pi-v1) on the nonlinear plant, on the goal's 100 draws (slow), at the held-out
seeds 100-111: issue 11's item-4 goals -- robust (where the traditional PI is not), worst split-friction-launch
peak <= 0.9x the traditional PI's and below the best fixed robust PI's (robust-pi-maxkp-v1's design), worst
heading-step IAE within 5 % of the traditional PI's -- one test per goal and seed.

The table was chosen on design seeds 0-11 only and these seeds were run once, after the choice
(benchmarks/README.md, "Gain schedule: held-out seeds and a margin"): a simulation verdict on these runs,
independent of the choice, not a proof. Two goals are missed there and are marked as such (strict: a change that
meets them shows up): at seed 101 the IAE is 1.068 x SIMC's (a light, grippy draw whose turn overshoots by
7.8 deg), at seed 111 the heavy corner's heading step at one extra sample of latency rings too slowly to pass the
oscillation rule."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import pytest

from robust_pi.formulation.loader import load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.schedule_design.run import formulation_table
from robust_pi.validation.outcome import OutcomeOptions, run_outcome
from robust_pi.validation.outcome_report import failure_text

REPO = Path(__file__).resolve().parents[2]
HELD_OUT = range(100, 112)
MISSED = {("robust", 111): "the heavy corner's heading step at +1 latency oscillates (benchmarks/README.md)",
          ("iae", 101): "worst heading-step IAE 1.068 x SIMC's (benchmarks/README.md)"}


def seeds(goal: str):
    return [pytest.param(s, marks=pytest.mark.xfail(strict=True, reason=MISSED[goal, s])) if (goal, s) in MISSED
            else s for s in HELD_OUT]


@lru_cache(maxsize=None)
def outcome(seed: int):
    scenario = load_scenario(default_scenario_path())
    table = formulation_table(load_formulation(REPO / "formulations" / "scheduled-pi-v1.toml"), 0.005)
    simc = (scenario.baseline.kp.value, scenario.baseline.ki.value)
    o = run_outcome(scenario, {"scheduled": table, "traditional": simc, "fixed": (22.64, 10.0)},
                    OutcomeOptions(runs=100, seed=seed))
    return o.controller("scheduled"), o.controller("traditional"), o.controller("fixed")


@pytest.mark.slow
@pytest.mark.parametrize("seed", seeds("robust"))
def test_shipped_schedule_is_robust_where_the_traditional_pi_is_not(seed):
    s, t, _ = outcome(seed)
    assert not t.robust                     # the premise: the traditional PI oscillates at the heavy corner
    assert s.robust, failure_text(s)


@pytest.mark.slow
@pytest.mark.parametrize("seed", seeds("launch"))
def test_shipped_schedule_meets_the_launch_goals(seed):
    s, t, f = outcome(seed)
    assert s.launch_peak_deg <= 0.9 * t.launch_peak_deg
    assert s.launch_peak_deg <= f.launch_peak_deg


@pytest.mark.slow
@pytest.mark.parametrize("seed", seeds("iae"))
def test_shipped_schedule_meets_the_heading_step_iae_goal(seed):
    s, t, _ = outcome(seed)
    assert s.heading_step_iae_deg_s <= 1.05 * t.heading_step_iae_deg_s
