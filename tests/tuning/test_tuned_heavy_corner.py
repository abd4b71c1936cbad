"""The tuned PIs on the nonlinear slip plant at the heavy / slow-wheel corner (issue 9 item 6).

The gains of the shipped formulations (the default robust-pi-v1 and the launch-oriented
robust-pi-maxkp-v1) must neither go unstable nor oscillate at the scenario's
heavy / slow-wheel corner, at the scenario's yaw latency and with one extra sample of it
(robust_pi.validation.outcome: every slip manoeuvre and the heading step), and must hold the
split-friction launch of robust-pi-maxkp-v1 better than robust-pi-v1's on the same draws. The
corner's plant lies outside robust-pi-v1's random-draw set, so this is validation by simulation,
not part of the certificate (slow: one tune and the outcome of two gain sets)."""

from __future__ import annotations

import pytest

from robust_pi.formulation.loader import default_formulation_path, load_formulation
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.tuning.pipeline import build_problem, design_problem
from robust_pi.validation.outcome import OutcomeOptions, run_outcome


@pytest.mark.slow
def test_tuned_pis_do_not_oscillate_at_the_heavy_corner():
    scenario = load_scenario(default_scenario_path())
    gains = {}
    for name, path in (("v1", default_formulation_path()),
                       ("maxkp", default_formulation_path().parent / "robust-pi-maxkp-v1.toml")):
        problem = build_problem(scenario, load_formulation(path), seed=0)
        _, d, _ = design_problem(problem, seed=0)
        gains[name] = (d.kp, d.ki)
    outcome = run_outcome(scenario, gains, OutcomeOptions(runs=4, seed=2))
    v1, maxkp = outcome.controllers
    for tuned in (v1, maxkp):
        corner = [f for f in tuned.failures if f.case.parameters == OutcomeOptions().corner.name]
        assert not corner, (tuned.name, corner)
        assert tuned.robust, (tuned.name, tuned.failures)
    assert maxkp.launch_peak_deg < v1.launch_peak_deg
