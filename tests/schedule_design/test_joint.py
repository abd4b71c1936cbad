"""The joint design of a schedule's cells (robust_pi.schedule_design.joint, gain_curve.curve_from_gains) on a
synthetic robust-stability map whose level sets are known in closed form, so that each claim can fail:
equal cells without per-cell uncertainty, more gain where the cell's effective-gain factor is below one,
smoothness pulling neighbours together, and the exact re-check lowering the map's level when the map errs."""

from __future__ import annotations

import numpy as np
import pytest

from robust_pi.errors import NumericalFailure
from robust_pi.schedule_design.gain_curve import GainCurve, curve_from_gains
from robust_pi.schedule_design.joint import JointSpec, joint_design, neighbour_edges
from robust_pi.schedule_design.rs_map import RsMap

KP0, KI0 = 20.0, 50.0          # μ(Kp, Ki) = 0.9 ((Kp/KP0)^2 + (Ki/KI0)^2)^(1/2): the level 0.9 is an ellipse


def synthetic_mu(kp, ki):
    return 0.9 * np.sqrt((np.asarray(kp) / KP0) ** 2 + (np.asarray(ki) / KI0) ** 2)


def exact_mu(pairs):
    return synthetic_mu(*np.array(pairs).T)


def synthetic_map(points=40) -> RsMap:
    lp, li = np.log(np.geomspace(1.0, 200.0, points)), np.log(np.geomspace(0.5, 2000.0, points))
    P, I = np.meshgrid(np.exp(lp), np.exp(li), indexing="ij")
    return RsMap(log_kp=lp, log_ki=li, mu=synthetic_mu(P, I))


def flat_curve(kappa_at_large=1.0) -> GainCurve:
    """κ = 1 up to U = 1 rad/s, then falling linearly in log U to ``kappa_at_large`` at U = 10 and beyond."""
    log_u = np.log([0.05, 1.0, 10.0, 100.0])
    log_k = np.log([1.0, 1.0, kappa_at_large, kappa_at_large])
    return GainCurve(log_u=log_u, log_lo=log_k, log_hi=log_k, limit=3.0, frequency=15.0, plants=("test",))


def spec(shape, smoothness=0.0, ki_weight=0.5):
    return JointSpec(smoothness=smoothness, kp_weight=np.ones(shape), ki_weight=np.full(shape, ki_weight), bound=0.9)


def design(curve, e_bp, s, exact=None):
    return joint_design(synthetic_map(), curve, e_bp, s, kp_range=(1.0, 200.0), ki_range=(0.5, 2000.0), exact=exact)


def test_neighbour_edges_of_a_2_by_3_grid():
    assert sorted(neighbour_edges((2, 3))) == sorted([(0, 3), (1, 4), (2, 5), (0, 1), (1, 2), (3, 4), (4, 5)])


def test_without_per_cell_uncertainty_every_cell_lands_on_the_same_boundary_point():
    # maximise log Kp + w log Ki on the ellipse μ = 0.9: Kp^2/KP0^2 = 1/(1+w), Ki^2/KI0^2 = w/(1+w); the design
    # sees the map through a cubic spline on a grid of spacing 0.14 (log Kp) and 0.21 (log Ki): 0.5 % allowed
    r = design(flat_curve(1.0), [0.0, 0.01, 0.02], spec((3, 2), ki_weight=0.5), exact=exact_mu)
    assert np.allclose(r.kp, KP0 / np.sqrt(1.5), rtol=5e-3) and np.allclose(r.ki, KI0 * np.sqrt(0.5 / 1.5), rtol=5e-3)
    assert np.ptp(r.kp) < 1e-6 * r.kp.max() and np.ptp(r.ki) < 1e-6 * r.ki.max()
    assert np.max(r.mu_exact) <= 0.9 * (1 + 2e-3)


def test_a_cell_whose_loop_gain_is_halved_gets_twice_the_gains():
    r = design(flat_curve(0.5), [0.0, 10.0], spec((2, 1)), exact=exact_mu)
    # at |e_y| = 10 the amplitude Kp |e_y| is far above 10 rad/s: κ = 0.5 there, so (κ Kp, κ Ki) is on the ellipse
    assert r.kappa_lo[1, 0] == pytest.approx(0.5)
    assert r.kp[1, 0] == pytest.approx(2 * r.kp[0, 0], rel=5e-3) and r.ki[1, 0] == pytest.approx(2 * r.ki[0, 0], rel=5e-3)


def test_smoothness_pulls_neighbouring_cells_together():
    loose = design(flat_curve(0.5), [0.0, 10.0], spec((2, 1), smoothness=0.0))
    tight = design(flat_curve(0.5), [0.0, 10.0], spec((2, 1), smoothness=10.0))
    ratio = lambda r: r.kp[1, 0] / r.kp[0, 0]  # noqa: E731
    assert 1.0 <= ratio(tight) < 1.2 < ratio(loose)
    assert np.all(synthetic_mu(tight.kappa_lo * tight.kp, tight.kappa_lo * tight.ki) <= 0.9 * (1 + 2e-3))


def test_a_cell_allowed_a_higher_level_gets_more_gain_by_that_factor():
    s = JointSpec(smoothness=0.0, kp_weight=np.ones((2, 1)), ki_weight=np.full((2, 1), 0.5), bound=0.9,
                  level=np.array([[1.0], [1.5]]))
    r = design(flat_curve(1.0), [0.0, 0.01], s, exact=exact_mu)     # μ is homogeneous of degree 1 in the gains
    assert r.kp[1, 0] == pytest.approx(1.5 * r.kp[0, 0], rel=5e-3) and np.max(r.mu_exact / r.level) <= 0.9 * (1 + 2e-3)


def test_a_map_that_overstates_the_margin_is_corrected_by_the_exact_check():
    pessimist = lambda pairs: exact_mu(pairs) * 1.05  # noqa: E731 - the true μ is 5 % higher
    r = design(flat_curve(1.0), [0.0], spec((1, 1)), exact=pessimist)
    assert r.target < 0.9 and np.max(r.mu_exact) <= 0.9 * (1 + 2e-3)


def test_no_feasible_start_is_a_numerical_failure():
    s = JointSpec(smoothness=0.0, kp_weight=np.ones((1, 1)), ki_weight=np.ones((1, 1)), bound=0.01)
    with pytest.raises(NumericalFailure, match="joint schedule design"):
        design(flat_curve(1.0), [0.0], s)


def test_curve_from_gains_combines_the_path_gain_and_the_clamp():
    u = np.array([0.05, 1.0, 3.0, 30.0])
    lo, hi = curve_from_gains(u, [np.array([2.0, 2.0, 1.0]), np.array([2.0, 2.2, 2.0])], limit=3.0)
    assert lo[0] == hi[0] == 1.0
    assert lo[2] == pytest.approx(0.5) and hi[1] == pytest.approx(1.1)
    # beyond the clamp: the path gain at u_max times the saturation's describing function (about 4/π · 3/30)
    assert lo[3] == pytest.approx(0.5 * 0.1271, rel=2e-2) and hi[3] == pytest.approx(1.0 * 0.1271, rel=2e-2)
