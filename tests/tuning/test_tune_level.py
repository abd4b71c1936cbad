"""Performance-level search (robust_pi.tuning.level) and the formulation keys that ask for it."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from dev_heading import dev_loop
from robust_pi.formulation.loader import load_formulation, parse_formulation
from robust_pi.tuning.freqdata import closed_loop_response, design_grid, frequency_data
from robust_pi.tuning.genplant import build_generalised_plant
from robust_pi.tuning.level import maximise_level, scaled_weight
from robust_pi.tuning.pipeline import TuneProblem, with_performance_level
from robust_pi.tuning.stability import StabilityTest
from robust_pi.formulation.loader import default_formulation_path


def _monotone_design(critical: float, calls: list):
    """A stand-in for D-K: grid mu grows linearly with the level (mu = level/critical)."""
    def design_at(level, starts):
        calls.append((level, list(starts)))
        return SimpleNamespace(value=level / critical, kp=10.0 + level, ki=1.0)
    return design_at


def test_bisection_brackets_the_critical_level():
    calls = []
    result, d = maximise_level(_monotone_design(5.0, calls), lo=1.0, hi=64.0, steps=6, target=1.0)
    assert result.feasible and d.value <= 1.0
    resolution = math.exp(math.log(64.0) / 2 ** 6)
    assert 5.0 / resolution <= result.level <= 5.0           # largest feasible level, to the stated resolution
    assert [a for a, _ in result.tried] == [c[0] for c in calls] and len(calls) == 7
    assert all(alpha < 64.0 for alpha, _ in result.tried)     # hi is not run: it bounds the search
    # every later design starts from the best feasible gains and all earlier designs' gains
    assert calls[1][1][0] == (11.0, 1.0) and len(calls[-1][1]) == len(set(calls[-1][1]))


def test_infeasible_lowest_level_is_reported_not_hidden():
    result, d = maximise_level(_monotone_design(0.5, []), lo=1.0, hi=8.0, steps=3, target=1.0)
    assert not result.feasible and result.level == 1.0 and d.value == pytest.approx(2.0)
    assert len(result.tried) == 1


def test_scaled_performance_weight_scales_the_performance_channel():
    """alpha W_p multiplies the z_p row of the closed loop by alpha and leaves the rest unchanged."""
    formulation = load_formulation(default_formulation_path())
    loop = dev_loop()
    w = formulation.weights
    gp = build_generalised_plant(loop, w.performance, w.effort, w.uncertainty_scale)
    problem = TuneProblem(scenario=None, formulation=formulation, loop=loop, gp=gp,
                          stable=StabilityTest.of(loop.corners + (loop.nominal,), loop.period),
                          omega=design_grid(0.01, 600.0, 12, loop.period), baseline=(5.0, 2.0))
    scaled = with_performance_level(problem, 2.5)
    assert scaled.level == 2.5 and scaled_weight(w.performance, 2.5).num == tuple(2.5 * c for c in w.performance.num)
    M1 = closed_loop_response(frequency_data(gp.system, problem.omega, gp.period), 5.0, 2.0)
    M2 = closed_loop_response(frequency_data(scaled.gp.system, problem.omega, gp.period), 5.0, 2.0)
    zp = gp.plant.z_names.index("zp")
    assert np.allclose(M2[:, zp, :], 2.5 * M1[:, zp, :], rtol=1e-9, atol=1e-12)
    others = [i for i in range(M1.shape[1]) if i != zp]
    assert np.allclose(M2[:, others, :], M1[:, others, :], rtol=1e-9, atol=1e-12)


def _doc(**objective):
    import tomllib

    doc = tomllib.loads(default_formulation_path().read_text())
    doc["objective"].update(objective)
    return doc


@pytest.mark.parametrize("objective, key", [
    ({"performance": "best"}, "objective.performance"),
    ({"performance": "maximise", "kind": "multi-model-hinf"}, "objective.performance"),
    ({"performance": "maximise", "level_range": [4.0, 2.0]}, "objective.level_range"),
    ({"performance": "maximise", "level_steps": 0}, "objective.level_steps"),
    ({"levels": 3}, "objective.levels"),
])
def test_bad_performance_keys_name_the_key(objective, key):
    with pytest.raises(BadInputError) as err:
        parse_formulation(_doc(**objective), source="f.toml")
    assert err.value.key == key


def test_maximise_is_parsed_with_its_defaults():
    f = parse_formulation(_doc(performance="maximise"), source="f.toml")
    assert f.objective.performance == "maximise" and f.objective.level_range == (1.0, 64.0)
    assert f.objective.level_steps == 5
    assert parse_formulation(_doc(), source="f.toml").objective.performance == "fixed"
