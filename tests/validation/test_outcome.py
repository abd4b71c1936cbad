"""Limit cycles on the slip plant, the heavy / slow-wheel corner and the outcome of gain sets
(robust_pi.validation.outcome, outcome_report)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.scenario import default_scenario_path, load_scenario, sample
from robust_pi.validation.corner import HEAVY_SLOW_WHEEL, Corner, End
from robust_pi.validation.outcome import (DRAWS, LAUNCH, OutcomeOptions, outcome_manoeuvres, run_outcome,
                                          simulate_cases)
from robust_pi.validation.outcome_report import outcome_markdown

SCENARIO = load_scenario(default_scenario_path())
SIMC = (SCENARIO.baseline.kp.value, SCENARIO.baseline.ki.value)
#: a timid, well-damped PI: `robust-pi tune` on the default scenario and formulation. (The issue's
#: tuned gains (15.48, 19.11), from the model without the gyro low-pass and with an exact 1-sample
#: latency, oscillate on the launch at the heavy corner one sample beyond the latency range's top.)
DAMPED = (15.06, 19.03)
LIMIT_CYCLE = (200.0, 3000.0)


def _launch(kp, ki, runs=8, seed=2):
    options = OutcomeOptions(runs=runs, seed=seed)
    draws = sample(SCENARIO, np.random.default_rng(seed), runs)
    return simulate_cases(SCENARIO, kp, ki, LAUNCH, draws, options)


def test_a_limit_cycle_on_the_launch_is_flagged_and_a_well_damped_pi_is_not():
    cycle = _launch(*LIMIT_CYCLE)
    at_latency = cycle[next(c for c in cycle if c.parameters == DRAWS and c.extra_latency == 0)]
    flagged = sum(r["oscillating"] for r in at_latency)
    assert flagged >= 6, f"{flagged} of 8 draws flagged"        # oscillates on most draws
    assert not any(r["unstable"] for r in at_latency)            # small: the old divergence rule misses it
    damped = _launch(*DAMPED)
    assert not any(r["oscillating"] or r["unstable"] for runs in damped.values() for r in runs)


def test_settling_on_the_loop_error_under_gyro_bias_is_shorter_than_the_run():
    """The 0.5 deg/s bias makes the true heading drift by 2 deg over the 4 s cruise; the loop error the
    PI sees stays inside the 0.5 deg band (settled at 0 s), where the true heading would never settle.
    The launch leaves the band and comes back into it."""
    from robust_pi.validation.runner import run_validation

    run = run_validation(SCENARIO, kp=SIMC[0], ki=SIMC[1], manoeuvres=("gyro-bias", LAUNCH), runs=1, seed=0)
    bias, launch = (m.per_run[0] for m in run.manoeuvres)
    assert bias["settling_time_s"] == 0.0 and not bias["oscillating"]
    assert 0.0 < launch["settling_time_s"] < 0.5 * SCENARIO.manoeuvre(LAUNCH).duration and not launch["oscillating"]
    assert abs(bias["final_heading_deg"]) > 1.0    # the true heading has drifted: settling on it would never end


def test_heavy_corner_is_read_from_the_scenario_ranges():
    v = HEAVY_SLOW_WHEEL.values(SCENARIO)
    expected = {"robot.mass": 6.0, "robot.inertia": 0.10, "robot.wheel_inertia": 5e-4, "motor.back_emf": 0.25,
                "motor.resistance": 10.0, "motor.efficiency": 0.6, "motor.battery_voltage": 10.5, "floor.mu": 0.3,
                "floor.slip_velocity": 0.05, "sensors.gyro_scale_error": 0.03, "sensors.yaw_latency": 2.0}
    assert {p: v[p] for p in expected} == pytest.approx(expected)
    assert v["robot.com_height"] == SCENARIO.robot.com_height.nominal
    heavier = dataclasses.replace(SCENARIO, robot=dataclasses.replace(
        SCENARIO.robot, mass=dataclasses.replace(SCENARIO.robot.mass, hi=7.5)))
    assert HEAVY_SLOW_WHEEL.values(heavier)["robot.mass"] == 7.5
    odd = Corner(name="odd", description="", ends={"robot.colour": End.HI})
    with pytest.raises(BadInputError, match="robot.colour"):
        odd.values(SCENARIO)


def test_extra_latency_cases_lie_beyond_the_top_of_the_latency_range():
    """+0: each draw's own latency from [1, 2] samples, the heavy corner at the top (2); +1: top + 1 = 3."""
    from robust_pi.validation.outcome import _case_draw, case_latencies, cases

    options = OutcomeOptions(runs=5, seed=1)
    draws = sample(SCENARIO, np.random.default_rng(1), 5)
    chosen = cases(LAUNCH, options)
    latency = case_latencies(SCENARIO, chosen, [_case_draw(SCENARIO, c, draws, options) for c in chosen])
    drawn = draws.values["sensors.yaw_latency"]
    assert np.all((drawn >= 1.0) & (drawn <= 2.0)) and np.ptp(drawn) > 0
    expected = {(HEAVY_SLOW_WHEEL.name, 0): [2.0], (HEAVY_SLOW_WHEEL.name, 1): [3.0], (DRAWS, 0): list(drawn),
                (DRAWS, 1): [3.0] * 5}
    np.testing.assert_array_equal(latency, np.concatenate([expected[(c.parameters, c.extra_latency)] for c in chosen]))


def test_outcome_needs_the_launch_and_the_heading_step():
    assert outcome_manoeuvres(SCENARIO) == ("split-friction-launch", "strafe-step", "wheel-unloaded", "weak-motor",
                                            "heading-step")
    without = dataclasses.replace(SCENARIO, manoeuvres=tuple(m for m in SCENARIO.manoeuvres if m.name != "heading-step"))
    with pytest.raises(BadInputError, match="heading-step"):
        outcome_manoeuvres(without)
    with pytest.raises(BadInputError, match="extra_latency"):
        run_outcome(SCENARIO, {"x": DAMPED}, OutcomeOptions(extra_latency=0))


def test_simc_is_not_robust_at_the_heavy_corner_with_one_more_sample():
    o = run_outcome(SCENARIO, {"traditional": SIMC, "damped": DAMPED}, OutcomeOptions(runs=2, seed=2))
    simc, damped = o.controller("traditional"), o.controller("damped")
    assert not simc.robust and damped.robust
    corner_late = {f.manoeuvre for f in simc.failures if f.case.parameters == HEAVY_SLOW_WHEEL.name
                   and f.case.extra_latency == 1}
    assert LAUNCH in corner_late
    assert simc.launch_peak_deg < damped.launch_peak_deg          # the textbook PI holds the launch better ...
    text = outcome_markdown(o)
    assert "traditional has the smallest" in text and "**not robust**" in text   # ... but does not win it
    assert "the best robust one is damped" in text
    assert "traditional is not robust:" in text and "heavy / slow-wheel +1" in text


@pytest.mark.slow
def test_outcome_of_two_gain_sets_at_the_default_size():
    o = run_outcome(SCENARIO, {"traditional": SIMC, "damped": DAMPED}, OutcomeOptions(runs=16, seed=2))
    assert not o.controller("traditional").robust and o.controller("damped").robust


def test_a_schedule_is_a_controller_of_the_outcome():
    """Equal nodes: the fixed PI's figures and verdict exactly; the report marks the gains as scheduled."""
    from robust_pi.export.schedule import ScheduleTable

    kp, ki = DAMPED
    flat = ScheduleTable(e_breakpoints=np.array([0.0, 0.1]), de_breakpoints=np.array([0.0, 0.01]),
                         kp=np.full((2, 2), kp), ki=np.full((2, 2), ki), control_period=0.005)
    o = run_outcome(SCENARIO, {"fixed": DAMPED, "scheduled": flat}, OutcomeOptions(runs=2, seed=2))
    fixed, scheduled = o.controller("fixed"), o.controller("scheduled")
    assert (scheduled.launch_peak_deg, scheduled.heading_step_iae_deg_s, scheduled.failures) == \
        (fixed.launch_peak_deg, fixed.heading_step_iae_deg_s, fixed.failures)
    assert scheduled.schedule is flat and np.isnan(scheduled.kp)
    assert "| scheduled | scheduled | scheduled |" in outcome_markdown(o)
