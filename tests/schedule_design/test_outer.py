"""The outer loop's coordinate search over per-row levels (robust_pi.schedule_design.outer) on a score with a
known minimum, and its goal score on outcome summaries."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from robust_pi.schedule_design.outer import STEP, Trial, coordinate_search, score


def quadratic_trial(target):
    def evaluate(levels):
        value = sum((math.log(x) - math.log(t)) ** 2 for x, t in zip(levels, target))
        return Trial(levels=tuple(levels), score=value, launch_ratio=0.0, iae_ratio=0.0, robust=True)
    return evaluate


def test_coordinate_search_walks_each_row_to_the_grid_point_nearest_the_minimum():
    best, trials = coordinate_search(quadratic_trial((STEP ** 2, 1.0, STEP ** -1)), 3, passes=3)
    assert best.levels == pytest.approx((STEP ** 2, 1.0, STEP ** -1), rel=1e-6)
    assert best.score == pytest.approx(0.0, abs=1e-9)
    assert len({t.levels for t in trials}) == len(trials)          # no level vector evaluated twice


def test_the_budget_bounds_the_evaluations():
    _, trials = coordinate_search(quadratic_trial((2.0, 2.0)), 2, passes=5, budget=4)
    assert len(trials) == 4


def test_score_is_one_at_the_goals_and_counts_failures_above_any_robust_score():
    simc = SimpleNamespace(launch_peak_deg=5.0, heading_step_iae_deg_s=40.0, robust=False, failures=(1, 2))
    at_goals = SimpleNamespace(launch_peak_deg=4.5, heading_step_iae_deg_s=42.0, robust=True, failures=())
    assert score(at_goals, simc)[0] == pytest.approx(1.0)
    two = SimpleNamespace(**{**vars(at_goals), "robust": False, "failures": (1, 2)})
    one = SimpleNamespace(**{**vars(at_goals), "robust": False, "failures": (1,)})
    assert score(two, simc)[0] > score(one, simc)[0] > score(SimpleNamespace(**{**vars(at_goals), "launch_peak_deg": 50.0}), simc)[0]
