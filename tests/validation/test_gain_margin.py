"""Bisection of the loop-gain margin (robust_pi.validation.gain_margin) on loops whose margin is exact."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.model.metrics import not_decaying
from robust_pi.model.oscillation import is_oscillating
from robust_pi.scenario import default_scenario_path, load_scenario, nominal_draw
from robust_pi.validation.gain_margin import GainBracket, bisect_gain, nonlinear_failure_test

T = 0.005
# y_{k+1} = y_k + T u_{k-1} (an integrator with one sample of delay), u_k = -g K y_k: characteristic
# polynomial z^2 - z + g K T, poles of modulus sqrt(g K T) once complex, so the loop-gain margin is
# exactly g* = 1/(K T) for every K with K T < 1 (the poles leave the unit circle at e^{+-j pi/3}).
GAINS = np.array([20.0, 47.0, 120.0])
EXACT = 1.0 / (GAINS * T)


def _radius(g: np.ndarray) -> np.ndarray:
    return np.array([max(abs(np.roots([1.0, -1.0, gi * K * T]))) if np.isfinite(gi) else 0.0
                     for gi, K in zip(g, GAINS)])


def test_bisection_brackets_the_exact_margin_to_its_resolution():
    calls = []

    def fails(g):
        calls.append(np.isfinite(g).sum())
        return _radius(g) >= 1.0

    lo, hi, steps = 0.5, 32.0, 10
    brackets = bisect_gain(fails, len(GAINS), lo=lo, hi=hi, steps=steps)
    resolution = (hi / lo) ** (2.0 ** -steps)          # the bracket's ratio after `steps` halvings in log g
    for b, exact in zip(brackets, EXACT):
        assert b.passes < exact <= b.fails
        assert b.fails / b.passes == pytest.approx(resolution, rel=1e-9)
        assert abs(math.log(b.margin / exact)) <= 0.5 * math.log(resolution) + 1e-12
    assert len(calls) == steps + 2


def test_open_brackets_when_the_margin_is_outside_lo_hi():
    def fails(g):
        return _radius(g) >= 1.0

    # K = 20: margin 10. Above hi = 8 it passes everywhere; K = 120 (margin 1.67) fails already at lo = 2.
    brackets = bisect_gain(fails, len(GAINS), lo=2.0, hi=8.0, steps=4)
    assert brackets[0] == GainBracket(passes=8.0, fails=math.inf) and brackets[0].words() == "> 8"
    assert brackets[2] == GainBracket(passes=0.0, fails=2.0) and brackets[2].words() == "<= 2"
    assert brackets[1].passes < EXACT[1] <= brackets[1].fails


def test_bad_bracket_is_refused():
    with pytest.raises(BadInputError):
        bisect_gain(lambda g: g > 1, 1, lo=2.0, hi=1.0)


def _simulated_failure(g: np.ndarray, samples: int = 400) -> np.ndarray:
    """The slip plant's rules (oscillating, or a large deviation not decaying) on the linear loop's
    response to a 30 deg initial heading error."""
    out = np.zeros(len(g), dtype=bool)
    for j, (gj, K) in enumerate(zip(g, GAINS)):
        if not np.isfinite(gj):
            continue
        y, u_prev, trace = math.radians(30.0), 0.0, []
        for _ in range(samples):
            trace.append(y)
            y, u_prev = y + T * u_prev, -gj * K * y
        e = np.degrees(np.array(trace))
        out[j] = is_oscillating(e) or not_decaying(np.abs(e), float(np.max(np.abs(e))))
    return out


def test_margin_through_the_oscillation_rule_lies_between_theory_bounds():
    """The rule flags every g >= g* (a mode of modulus >= 1 does not decay) and no g at which the mode's
    envelope falls below 0.3 x over a quarter of the run less one period (6 samples at e^{+-j pi/3}):
    a_2/a_1 <= rho^(N/4 - 6)/cos(30 deg) < 1/2 there (robust_pi.model.oscillation's rule), i.e. below
    g_low = g* rho_low^2 with rho_low = 0.3^(1/(N/4 - 6))."""
    n = 400
    brackets = bisect_gain(lambda g: _simulated_failure(g, n), len(GAINS), lo=0.5, hi=32.0, steps=12)
    rho_low = 0.3 ** (1.0 / (n / 4 - 6))
    for b, exact in zip(brackets, EXACT):
        assert b.passes < exact
        assert b.fails >= exact * rho_low ** 2


def test_nonlinear_predicate_fails_above_and_passes_below_the_bracket():
    scenario = load_scenario(default_scenario_path())
    fails = nonlinear_failure_test(scenario, [(15.48, 19.11)], nominal_draw(scenario), manoeuvres=("heading-step",),
                                   seed=0)
    (b,) = bisect_gain(fails, 1, lo=1.0, hi=16.0, steps=3)
    assert 1.0 <= b.passes < b.fails < math.inf
    assert fails(np.array([b.fails]))[0] and not fails(np.array([b.passes]))[0]
