"""The launch-vs-margin front of the tune report (robust_pi.tuning.front, robust_pi.report.front)."""

from __future__ import annotations

import numpy as np
import pytest

from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.tuning.front import (REQUIRED_MARGINS, FrontPoint, MarginFront, _validated, family, from_validation,
                                   simulate_points)
from robust_pi.report.front import front_markdown, front_plot
from robust_pi.validation.outcome import OutcomeOptions, run_outcome

SCENARIO = load_scenario(default_scenario_path())


def test_family_takes_the_largest_kp_per_required_margin_then_the_largest_ki_near_it():
    # μ_RS grows with Kp: 0.84 at Kp 5, 0.9 at 15, 0.95 at 22, 1.02 at 35; Ki 30 adds 0.004
    pool = [((kp, ki), mu + (0.004 if ki == 30.0 else 0.0))
            for kp, mu in ((5.0, 0.84), (15.0, 0.90), (22.0, 0.95), (35.0, 1.02)) for ki in (10.0, 30.0)]
    points = {p.required: p for p in family(pool, goal=1.0, kp_slack=0.05)}
    # margin >= x  <=>  μ_RS <= 1/x
    assert (points[1.15].kp, points[1.15].ki) == (5.0, 30.0)          # 0.844 <= 0.870
    assert (points[1.10].kp, points[1.10].ki) == (15.0, 30.0)         # 0.904 <= 0.909
    assert (points[1.06].kp, points[1.06].ki) == (15.0, 30.0)         # 0.95 > 0.943: Kp 22 is out
    assert (points[1.03].kp, points[1.03].ki) == (22.0, 30.0)         # 0.954 <= 0.971
    assert (points[1.00].kp, points[1.00].ki) == (22.0, 30.0)         # Kp 35: 1.02 > 1
    assert 1.20 not in points                                          # 0.84 > 0.833: nothing meets 1.2
    for p in points.values():
        assert p.margin >= p.required


def test_front_figures_of_the_tuned_and_traditional_pi_equal_the_validation():
    options = OutcomeOptions(runs=3, seed=1)
    gains = {"tuned": (15.06, 19.03), "simc": (SCENARIO.baseline.kp.value, SCENARIO.baseline.ki.value)}
    points = simulate_points(SCENARIO, [FrontPoint(label=n, kp=kp, ki=ki, mu_rs=1.0) for n, (kp, ki) in gains.items()],
                             options)
    validation = run_outcome(SCENARIO, gains, options)
    for p in points:
        v = validation.controller(p.label)
        assert p.launch_peak_deg == v.launch_peak_deg and p.heading_step_iae_deg_s == v.heading_step_iae_deg_s
        corner = sorted(f"{f.manoeuvre} ({f.case.label}): {f.verdict}" for f in v.failures
                        if f.case.parameters == options.corner.name)
        assert sorted(p.corner_failures) == corner
    assert points[1].corner_failures and not points[0].corner_failures   # SIMC oscillates at the heavy corner
    for p in points:   # what margin_front reads from the validation instead of simulating: the same point
        unsimulated = FrontPoint(label=p.label, kp=p.kp, ki=p.ki, mu_rs=1.0)
        assert from_validation(unsimulated, validation.controller(p.label), options) == p
        assert _validated(unsimulated, validation, options) == p
    other = FrontPoint(label="other", kp=20.0, ki=30.0, mu_rs=1.0)
    assert _validated(other, validation, options) is None                              # gains it did not run
    assert _validated(points[0], validation, OutcomeOptions(runs=4, seed=1)) is None   # other options


def test_front_section_and_plot():
    options = OutcomeOptions(runs=4, seed=0)
    fam = (FrontPoint(label="max-Kp family", kp=9.5, ki=4.8, mu_rs=0.861, required=1.15, launch_peak_deg=8.3,
                      heading_step_iae_deg_s=116.0),
           FrontPoint(label="max-Kp family", kp=31.4, ki=12.2, mu_rs=0.99, required=1.0, launch_peak_deg=3.9,
                      heading_step_iae_deg_s=149.0))
    front = MarginFront(family=fam, chosen=FrontPoint(label="chosen (tuned)", kp=15.5, ki=19.1, mu_rs=0.9,
                                                      launch_peak_deg=6.0, heading_step_iae_deg_s=70.0),
                        baseline=FrontPoint(label="traditional (scenario baseline)", kp=28.6, ki=204.0, mu_rs=1.13,
                                            launch_peak_deg=3.0, heading_step_iae_deg_s=42.0,
                                            corner_failures=("strafe-step (heavy / slow-wheel +1): oscillating",)),
                        pool_size=44, pool_source="grid", goal=1.0, kp_slack=0.05, options=options)
    text = front_markdown(front)
    assert "| **chosen (tuned)** | — | 15.5 | 19.1 | 0.900 | 1.111 | 6.00° | 70.0 | ok |" in text
    assert "| max-Kp family | 1.15 | 9.5 | 4.8 | 0.861 | 1.161 | 8.30° | 116.0 | ok |" in text
    assert "**1 failing** (strafe-step (heavy / slow-wheel +1): oscillating)" in text
    assert "over 4 parameter draws (seed 0)" in text
    missing = [x for x in REQUIRED_MARGINS if x not in (1.15, 1.0)]
    assert "No pair of the pool meets a required margin of " + ", ".join(f"{x:g}" for x in missing) in text
    assert "(below 1: robust stability over the identified set is not shown)" in text
    png = front_plot(front)["plots/front.png"]
    assert png.startswith(b"\x89PNG")
