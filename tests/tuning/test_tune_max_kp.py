"""Robust stability as a hard constraint, largest Kp as the objective (robust_pi.tuning.migo)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.formulation.loader import load_formulation, parse_formulation
from dev_heading import dev_loop
from robust_pi.tuning.freqdata import design_grid
from robust_pi.tuning.genplant import build_generalised_plant
from robust_pi.tuning.migo import choose, max_gain_design, rs_peaks
from robust_pi.tuning.pipeline import TuneProblem, design_problem, grid_mu
from robust_pi.tuning.stability import StabilityTest

REPO = Path(__file__).resolve().parents[2]
MAXKP = REPO / "formulations" / "robust-pi-maxkp-v1.toml"


def _problem(formulation=None):
    formulation = formulation or load_formulation(MAXKP)
    loop = dev_loop()
    w = formulation.weights
    gp = build_generalised_plant(loop, w.performance, w.effort, w.uncertainty_scale)
    return TuneProblem(scenario=None, formulation=formulation, loop=loop, gp=gp,
                       stable=StabilityTest.of(loop.corners + (loop.nominal,), loop.period),
                       omega=design_grid(0.01, 600.0, 16, loop.period), baseline=(5.0, 2.0))


def test_choice_takes_the_largest_ki_near_the_largest_feasible_kp():
    pairs = [(10.0, 1.0), (10.0, 50.0), (19.0, 2.0), (19.5, 8.0), (20.0, 3.0), (40.0, 1.0)]
    peaks = np.array([0.5, 0.5, 0.9, 0.9, 0.9, 1.2])       # (40, 1) violates the bound
    stable = [True] * 6
    best, ok = choose(pairs, peaks, stable, 0.95, 0.05)
    assert ok and pairs[best] == (19.5, 8.0)               # within 5 % of Kp 20, largest Ki
    assert pairs[choose(pairs, peaks, stable, 0.95, 0.0)[0]] == (20.0, 3.0)
    unstable = [True, True, True, True, False, True]
    assert pairs[choose(pairs, peaks, unstable, 0.95, 0.0)[0]] == (19.5, 8.0)   # an unstable corner loop is out
    best, ok = choose(pairs, np.full(6, 2.0) + np.arange(6), stable, 0.95, 0.05)
    assert not ok and best == 0                            # none feasible: the least-mu pair, flagged


def test_batched_peaks_equal_one_pair_at_a_time():
    problem = _problem()
    pairs = [(3.0, 1.0), (8.0, 4.0)]
    batched = rs_peaks(problem, pairs)
    single = [float(np.max(grid_mu(problem, kp, ki, performance=False))) for kp, ki in pairs]
    assert np.allclose(batched, single, rtol=1e-9)


def test_design_meets_the_bound_and_a_larger_kp_does_not():
    """The chosen pair is feasible; 30 % more Kp at the same Ki breaks the bound (the grid optimum binds)."""
    problem = _problem()
    m = max_gain_design(problem, bound=0.9, kp_slack=0.0, points=10)
    assert m.feasible and m.mu_rs <= 0.9 and problem.stable(m.kp, m.ki)
    assert float(np.max(grid_mu(problem, m.kp, m.ki, performance=False))) <= 0.9
    above = [(1.3 * m.kp, m.ki)]
    assert rs_peaks(problem, above)[0] > 0.9 or not problem.stable(*above[0])


def test_fixed_weight_design_is_the_search_result():
    problem = _problem()
    p2, d, level = design_problem(problem, seed=0)
    m = max_gain_design(problem, bound=problem.formulation.objective.goal / 1.06, kp_slack=0.15, points=12)
    assert level is None and p2.level == 1.0 and (d.kp, d.ki) == (m.kp, m.ki)
    assert d.objective == "robust-stability-max-kp"
    assert d.value == pytest.approx(float(np.max(grid_mu(p2, d.kp, d.ki))), rel=1e-9)   # robust performance, W_p as written


def test_certified_level_is_about_the_chosen_gains():
    problem = _problem(parse_formulation(_doc(performance="maximise", level_range=[0.01, 1.0], level_steps=3),
                                         source="f.toml"))
    p2, d, level = design_problem(problem, seed=0)
    o = problem.formulation.objective
    assert level is not None and o.level_range[0] <= p2.level < o.level_range[1]
    assert d.value == pytest.approx(float(np.max(grid_mu(p2, d.kp, d.ki))), rel=1e-9)
    if level.feasible:
        assert d.value <= o.goal / 1.04
        assert all(mu > o.goal / 1.04 for alpha, mu in level.tried if alpha > p2.level)


def _doc(**objective):
    doc = tomllib.loads(MAXKP.read_text())
    doc["objective"].update(objective)
    return doc


@pytest.mark.parametrize("objective, key", [
    ({"kp_slack": 1.0}, "objective.kp_slack"),
    ({"kp_slack": -0.1}, "objective.kp_slack"),
    ({"search_points": 2}, "objective.search_points"),
    ({"kind": "maximise-kp"}, "objective.kind"),
])
def test_bad_max_kp_keys_name_the_key(objective, key):
    with pytest.raises(BadInputError) as err:
        parse_formulation(_doc(**objective), source="f.toml")
    assert err.value.key == key


def test_max_kp_formulation_is_parsed():
    f = load_formulation(MAXKP)
    assert f.objective.kind == "robust-stability-max-kp" and f.objective.performance == "fixed"
    assert 0.0 <= f.objective.kp_slack < 1.0 and f.objective.search_points >= 4
