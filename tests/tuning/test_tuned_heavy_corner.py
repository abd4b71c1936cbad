"""The default tune's PI on the nonlinear slip plant at the heavy / slow-wheel corner (issue 9 item 6).

The shipped default formulation's gains must neither go unstable nor oscillate at the scenario's
heavy / slow-wheel corner, at the scenario's yaw latency and with one extra sample of it
(robust_pi.validation.outcome: every slip manoeuvre and the heading step), and must hold the
split-friction launch better than robust-pi-v1's fixed-weight design on the same draws. The
corner's plant lies outside robust-pi-v1's random-draw set, so this is validation by simulation,
not part of the certificate (slow: one tune and the outcome of two gain sets)."""

from __future__ import annotations

import pytest

from robust_pi.formulation.loader import default_formulation_path, load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.tuning.pipeline import build_problem, design_problem
from robust_pi.validation.outcome import OutcomeOptions, run_outcome

V1_GAINS = (15.48, 19.11)     # robust-pi-v1's tuned gains on mecanum-heading-v1 (benchmarks/README.md)


@pytest.mark.slow
def test_default_tuned_pi_does_not_oscillate_at_the_heavy_corner():
    scenario = load_scenario(default_scenario_path())
    problem = build_problem(scenario, load_formulation(default_formulation_path()), seed=0)
    _, d, _ = design_problem(problem, seed=0)
    outcome = run_outcome(scenario, {"tuned": (d.kp, d.ki), "v1": V1_GAINS}, OutcomeOptions(runs=4, seed=2))
    tuned, v1 = outcome.controllers
    corner = [f for f in tuned.failures if f.case.parameters == OutcomeOptions().corner.name]
    assert not corner, corner
    assert tuned.robust, tuned.failures
    assert tuned.launch_peak_deg < v1.launch_peak_deg
