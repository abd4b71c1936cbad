"""The scenario's wheel speed loops: on the floor stable on every shipped scenario, refused (exit 2,
naming the parameters) when the ranges make them unstable; off the floor reported as it is."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.model.wheel_loop import free_wheel_speed_loop
from robust_pi.scenario import load_scenario
from robust_pi.scenario.mapping import engine_inputs
from robust_pi.scenario.wheel_loops import plant_at, require_stable_wheel_loops, wheel_loop_verdict

SCENARIOS = sorted((Path(__file__).parents[2] / "scenarios").glob("*.toml"))
DEFAULT = Path(__file__).parents[2] / "scenarios" / "mecanum-heading-v1.toml"


def _stiff_speed_loop(tmp_path: Path) -> Path:
    """The default scenario with a 20x speed-loop proportional gain (counts per rad/s)."""
    text = DEFAULT.read_text().replace('speed_kp = { value = 1140.0,', 'speed_kp = { value = 22800.0,')
    assert "22800.0" in text
    path = tmp_path / "stiff.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_shipped_scenarios_have_stable_loaded_wheel_loops(path):
    verdict = require_stable_wheel_loops(load_scenario(path))
    assert verdict.stable and verdict.loaded and verdict.points == 2 ** 7 + 1


def test_verdict_is_the_worst_of_its_points():
    """The reported radius is the loop's own at the reported point, and no vertex is worse."""
    scenario = load_scenario(DEFAULT)
    verdict = wheel_loop_verdict(scenario, loaded=False)
    firmware = engine_inputs(scenario, kp=0.0, ki=0.0).firmware
    plant = plant_at(scenario, verdict.worst, loaded=False)
    assert plant.jw == verdict.worst["robot.wheel_inertia"] and plant.ke == verdict.worst["motor.back_emf"]
    assert np.isclose(free_wheel_speed_loop(plant, firmware).spectral_radius, verdict.spectral_radius,
                      rtol=0, atol=1e-12)
    light = replace(plant, jw=scenario.parameters()["robot.wheel_inertia"].lo)
    assert free_wheel_speed_loop(light, firmware).spectral_radius <= verdict.spectral_radius


def test_loaded_plant_carries_the_reflected_mass():
    scenario = load_scenario(DEFAULT)
    point = {"robot.wheel_inertia": 2e-4, "robot.mass": 5.0}
    free, loaded = plant_at(scenario, point, loaded=False), plant_at(scenario, point, loaded=True)
    assert free.jw == 2e-4 and free.mass == 5.0
    assert np.isclose(loaded.jw, 2e-4 + 5.0 * free.r ** 2 / 4.0, rtol=1e-15, atol=0)


def test_free_wheel_loop_of_the_default_scenario_is_unstable_at_the_light_end():
    """A property of the study's speed-loop gains (model/wheel_loop.py): reported, not refused."""
    verdict = wheel_loop_verdict(load_scenario(DEFAULT), loaded=False)
    assert not verdict.stable and verdict.worst["robot.wheel_inertia"] == 1e-4


def test_unstable_loaded_loop_is_bad_input_naming_the_parameters(tmp_path):
    with pytest.raises(BadInputError) as info:
        require_stable_wheel_loops(load_scenario(_stiff_speed_loop(tmp_path)))
    message = str(info.value)
    assert "firmware.speed_kp" in message and "robot.wheel_inertia" in message and "stiff.toml" in message


def test_tune_refuses_it_with_exit_2_and_no_output(tmp_path):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "robust_pi.cli.main", "tune", str(_stiff_speed_loop(tmp_path)),
                          "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 2, run.stderr
    assert "wheel speed loop" in run.stderr and "Traceback" not in run.stderr
    assert not out.exists() or not any(out.iterdir())
