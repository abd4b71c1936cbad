"""Physics sanity of scenario + engine + baseline PI (docs/scenarios.md §manoeuvres)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robust_pi.scenario import load_scenario, sample
from robust_pi.scenario.mapping import engine_inputs
from robust_pi.validation.runner import run_validation

from scenario_files import DEFAULT, SCENARIOS


def _peak(scenario, enabled: bool, manoeuvre: str = "split-friction-launch") -> dict:
    run = run_validation(scenario, kp=scenario.baseline.kp.value, ki=scenario.baseline.ki.value,
                         manoeuvres=(manoeuvre,), runs=1, seed=0, heading_enabled=enabled)
    return run.manoeuvres[0].per_run[0]


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.toml")), ids=lambda p: p.stem)
def test_baseline_pi_reduces_split_friction_peak(path):
    """The heading loop must cut the split-mu launch yaw: with the loop off the FL wheel's lost
    traction yaws the body by degrees (docs/math.md §reference-prototype: 6.0 deg), and the loop holds it."""
    scenario = load_scenario(path)
    closed, open_ = _peak(scenario, True), _peak(scenario, False)
    assert open_["peak_heading_deg"] > 2.0
    assert closed["peak_heading_deg"] < 0.5 * open_["peak_heading_deg"]
    assert abs(closed["final_heading_deg"]) < abs(open_["final_heading_deg"])


def test_gyro_bias_shows_as_true_heading_drift():
    """The loop regulates the measured yaw, so the true heading drifts by -bias*t (docs/math.md §sensors): after 4 s
    at 0.5 deg/s the true heading is off by about 2 deg (10 % for the loop's transient)."""
    run = _peak(load_scenario(DEFAULT), True, "gyro-bias")
    assert run["final_heading_deg"] == pytest.approx(-0.5 * 4.0, rel=0.1)


def test_sample_is_seeded_uniform_and_inside_ranges():
    scenario = load_scenario(DEFAULT)
    a = sample(scenario, np.random.default_rng(7), 400)
    b = scenario.sample(np.random.default_rng(7), 400)
    assert a.n == 400
    for path, q in scenario.parameters().items():
        column = a.values[path]
        assert np.array_equal(column, b.values[path])
        assert column.shape == (400,) and np.all((q.lo <= column) & (column <= q.hi))
        if q.hi > q.lo:   # mean of U(lo, hi) within 4 standard errors: (hi-lo)/sqrt(12 n)
            assert abs(column.mean() - (q.lo + q.hi) / 2) < 4 * (q.hi - q.lo) / math.sqrt(12 * 400), path


def test_batched_engine_inputs_carry_the_draw():
    scenario = load_scenario(DEFAULT)
    draw = sample(scenario, np.random.default_rng(1), 5)
    inputs = engine_inputs(scenario, kp=1.0, ki=2.0, draw=draw)
    assert inputs.batch == 5
    assert np.array_equal(inputs.plant.mass, draw.values["robot.mass"])
    assert np.allclose(inputs.plant.warp, draw.values["robot.warp"] * draw.values["robot.mass"] * 9.81 / 4)
    assert inputs.firmware.heading_kp == 1.0 and inputs.firmware.t_c == pytest.approx(0.005)
