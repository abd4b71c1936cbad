"""Crossing candidates of the frozen-scaling Hamiltonian test (coverage.py): a numerically real
eigenvalue of H stands for frequency 0, whatever the sign of its rounding-noise imaginary part."""

import numpy as np

from robust_pi.mu.complex_bound import complex_upper_bound
from robust_pi.mu.coverage import candidate_frequencies, crossings, reach
from robust_pi.mu.problem import load_mu_problem
from robust_pi.mu.sweep_response import response_with_error

from pathlib import Path

DATA = Path(__file__).parent.parent / "data"


def test_numerically_real_eigenvalues_give_frequency_zero():
    eps = 2.0**-53
    near = np.array([-2.8e-2 + 1.3e-18j, -1e-6 + 6e-20j, 1e-6 - 6e-20j, -1e-6 - 3e-21j,
                     3e-14 + 0.0178j, -2e-14 + 95.7j, 1e-3 + 1e-3 * np.sqrt(eps) * 2.0j])
    nu = candidate_frequencies(near)
    assert np.all(nu[:4] == 0.0)
    assert nu[4] == near[4].imag and nu[5] == near[5].imag  # genuine axis crossings are kept
    assert nu[6] == near[6].imag  # above sqrt(u) |lambda|: not treated as real


def test_reach_from_zero_is_not_stopped_by_rounding_noise():
    """The distillation loop at w = 0 with its own scalings and a level above its mu: H has real
    eigenvalues near -2.8e-2 and -1e-6 (the slow W_P pole) inside the axis tolerance; their
    imaginary parts are rounding noise. The reach of the point w = 0 must extend to the first
    genuine crossing, not to a frequency of 1e-18 rad/s."""
    for name in ("mu_distillation_dk.json", "mu_distillation_dk_badly_scaled.json"):
        problem = load_mu_problem(DATA / name)
        system = problem.system.balanced()
        m, _ = response_with_error(system, np.array([0.0]))
        bound = complex_upper_bound(m[0], problem.structure)
        level = 1.01 * bound.upper
        cross = crossings(system, bound.scalings, level)
        assert not np.any((cross > 0.0) & (cross < 1e-9)), cross[:8]
        assert reach(system, bound.scalings, level, 0.0, bound.upper)[1] > 1e-6
