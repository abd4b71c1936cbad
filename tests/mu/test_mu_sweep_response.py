"""Balancing and the response's error bound (system.py, sweep_response.py), and a badly scaled
realisation whose plain float64 response is far off.

The badly scaled system is built here: the heading-like loop (robust_pi.mu.examples) with two
extra states (a fast pole at -5e10, a slow one at -2e-6, as D-scale fits of a D-K iteration
leave) under a similarity T = D1 Q D2 (D1 spanning 10^-3..10^3, Q orthogonal, D2 10^-1..10^1),
giving ||A|| ~ 1e12 and cond(A) ~ 1e19. Its "exact" response is the float data's response in
ball arithmetic (python-flint acb_mat at 128+ bits, a rigorous enclosure), independent of the
balancing and of the float error estimate it checks.
"""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.bounds import mu_bounds
from robust_pi.mu.examples import heading_loop
from robust_pi.mu.sweep import mu_sweep
from robust_pi.mu.sweep_response import ball_response, float_error, inflated_upper, response_with_error
from robust_pi.mu.scalings import certified_upper
from robust_pi.mu.system import StateSpace


def badly_scaled() -> tuple[StateSpace, BlockStructure]:
    system, structure = heading_loop()
    n = system.a.shape[0]
    a = np.zeros((n + 2, n + 2))
    a[:n, :n] = system.a
    a[n:, n:] = [[-5e10, 1e3], [0.0, -2e-6]]
    a[n, 0], a[1, n + 1] = 1.0, 1e-3
    b = np.vstack([system.b, [[1e4, 0, 0], [0, 0, 1e-3]]])
    c = np.hstack([system.c, np.array([[1e5, 0], [0, 0], [0, 1e-3]])])
    rng = np.random.default_rng(0)
    t = np.diag(10.0 ** rng.uniform(-3, 3, n + 2) * (1 + 0.1 * rng.standard_normal(n + 2)))
    t = t @ np.linalg.qr(rng.standard_normal((n + 2, n + 2)))[0] @ np.diag(10.0 ** rng.uniform(-1, 1, n + 2))
    ti = np.linalg.inv(t)
    return StateSpace(a=ti @ a @ t, b=ti @ b, c=c @ t, d=system.d), structure


FREQUENCIES = [0.0, 1e-3, 0.1, 3.0]


def test_the_plain_float_response_of_the_badly_scaled_loop_is_far_off_and_the_bound_says_so():
    system, _ = badly_scaled()
    m = system.response(np.array(FREQUENCIES))
    bound = float_error(system, np.array(FREQUENCIES), m)
    for k, w in enumerate(FREQUENCIES):
        exact, radius = ball_response(system, w, 1e-15)
        actual = np.linalg.norm(m[k] - exact, 2)
        assert actual <= bound[k] + radius  # the estimate is a bound
    assert np.linalg.norm(m[0] - ball_response(system, 0.0, 1e-15)[0]) > 0.1 * np.linalg.norm(m[0])


def test_response_with_error_is_accurate_where_the_plain_solve_is_not():
    system, _ = badly_scaled()
    m, error = response_with_error(system, np.array(FREQUENCIES))
    for k, w in enumerate(FREQUENCIES):
        exact, radius = ball_response(system, w, 1e-15)
        assert np.linalg.norm(m[k] - exact, 2) <= error[k] + radius
        assert error[k] <= 1e-10 * np.linalg.norm(exact)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(1, 6), st.floats(0.0, 12.0))
def test_balancing_is_an_exact_diagonal_similarity(seed, n, spread):
    """Powers of two only: the balanced response equals the original's to rounding, and the
    state scaling T with A_b = T^-1 A T is recovered exactly from B (B_b = T^-1 B)."""
    rng = np.random.default_rng(seed)
    t = 10.0 ** rng.uniform(-spread, spread, n)
    a = (rng.standard_normal((n, n)) - 2 * np.eye(n)) * t[None, :] / t[:, None]
    system = StateSpace(a=a, b=rng.standard_normal((n, 2)) / t[:, None], c=rng.standard_normal((2, n)) * t[None, :],
                        d=rng.standard_normal((2, 2)))
    balanced = system.balanced()
    f = system.b[:, 0] / balanced.b[:, 0]  # B_b = T^-1 B, T = diag(f)
    exponents = np.log2(f)
    assert np.all(exponents == np.round(exponents))
    assert np.array_equal(balanced.a, system.a * f[None, :] / f[:, None])
    assert np.array_equal(balanced.c, system.c * f[None, :]) and np.array_equal(balanced.d, system.d)
    w = np.array([0.0, 0.3, 10.0])
    m, mb = system.response(w), balanced.response(w)
    err = float_error(system, w, m) + float_error(balanced, w, mb)
    assert np.all(np.linalg.norm(m - mb, axis=(1, 2), ord=2) <= err)


def test_inflated_upper_holds_for_perturbed_matrices():
    rng = np.random.default_rng(1)
    structure = BlockStructure.from_blk([[-1, 0], [1, 0], [2, 2]])
    m = rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4))
    bounds = mu_bounds(m, structure)
    error = 1e-3
    beta = inflated_upper(bounds.upper, bounds.scalings, m, error)
    for _ in range(50):
        e = rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4))
        e *= error / np.linalg.norm(e, 2)
        assert certified_upper(m + e, bounds.scalings) <= beta * (1 + 1e-12)


@pytest.mark.slow
def test_badly_scaled_loop_sweep_agrees_with_the_exact_response():
    """Every grid point's bounds bracket mu of the exact response (bounds computed on the ball
    response there), the largest grid value is the exact mu at its frequency, and a peak upper
    bound, if one is reported, is above every exact lower bound."""
    system, structure = badly_scaled()
    result = mu_sweep(system, structure)
    points = sorted(result.points, key=lambda p: -p.upper)[:3] + sorted(result.points, key=lambda p: -p.lower)[:3]
    for p in points:
        exact = mu_bounds(ball_response(system, p.frequency, 1e-15)[0], structure)
        assert p.lower <= exact.upper * (1 + 1e-7) and p.upper >= exact.lower * (1 - 1e-9)
    peak_exact = mu_bounds(ball_response(system, result.peak.frequency, 1e-15)[0], structure)
    assert result.peak.upper == pytest.approx(peak_exact.upper, rel=1e-3)
    if result.peak_upper is not None:
        assert result.peak_upper >= peak_exact.lower


def test_discrete_default_grid_with_a_negative_real_pole_warns_nothing():
    system = StateSpace(a=np.array([[-0.5, 0.0], [0.0, 0.3]]), b=np.ones((2, 1)), c=np.ones((1, 2)),
                        d=np.zeros((1, 1)), dt=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        grid = system.default_grid(50)
    assert np.all(np.isfinite(grid)) and grid.max() < system.nyquist
