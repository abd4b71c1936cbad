"""Full-order D-K, D step: the magnitude fit is stable, minimum phase and as accurate as it says;
the per-frequency D and the scaled plant are what their formulas say (independent evaluation)."""

from __future__ import annotations

import control
import numpy as np
import pytest

from dev_heading import dev_loop
from robust_pi.fullorder.fit import fit_magnitude
from robust_pi.fullorder.iteration import w_frequency, w_plane
from robust_pi.fullorder.scale import _objective, channels_of, d_data, fit_scalings, fitted_bound, scaled_plant
from robust_pi.tuning.freqdata import closed_loop_response, design_grid, frequency_data
from robust_pi.tuning.genplant import build_generalised_plant
from robust_pi.tuning.weights import TransferWeight

NU = np.logspace(-2, 4, 40)


def _stable_min_phase(fit) -> bool:
    return bool(np.all(np.roots(fit.den).real < 0) and np.all(np.roots(fit.num).real < 0))


def _dev_pi_loop(points: int = 16):
    gp = build_generalised_plant(dev_loop(), TransferWeight(num=(1.0, 4.0), den=(1.0, 0.004)),
                                 TransferWeight(num=(0.1,), den=(1.0,)))
    omega = design_grid(0.001, 628, points, gp.period)
    Ms = closed_loop_response(frequency_data(gp.system, omega, gp.period), 20.0, 10.0)
    return gp, omega, Ms


@pytest.mark.parametrize("num, den", [((1.0, 2.0), (1.0, 50.0)), ((1.0, 30.0, 400.0), (1.0, 3.0, 4.0))])
def test_fit_recovers_a_rational_magnitude(num, den):
    target = 3.0 * np.abs(np.polyval(num, 1j * NU) / np.polyval(den, 1j * NU))
    fit = fit_magnitude(NU, target, tolerance=1e-6)
    assert fit.order == len(den) - 1
    assert fit.max_error < 1e-4                     # exact family: the optimum has zero residual
    assert _stable_min_phase(fit)


def test_fit_reports_its_own_error_and_realisations_match():
    rng = np.random.default_rng(3)
    target = np.exp(np.sin(np.log(NU)) + 0.05 * rng.standard_normal(NU.size))   # not rational
    fit = fit_magnitude(NU, target, tolerance=0.0)   # forces the best of orders 0..2
    err = np.log(np.abs(fit.response(NU))) - np.log(target)
    assert fit.max_error == pytest.approx(np.max(np.abs(err)), rel=1e-12)
    assert fit.rms_error == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-12)
    assert _stable_min_phase(fit)
    F, Fi = fit.system(), fit.inverse()
    assert np.all(np.linalg.eigvals(F.A).real < 0) and np.all(np.linalg.eigvals(Fi.A).real < 0)
    for v in (0.1, 10.0, 1e3):
        f, fi = complex(np.squeeze(F(1j * v))), complex(np.squeeze(Fi(1j * v)))
        assert f == pytest.approx(fit.response(np.array([v]))[0], rel=1e-9)
        assert f * fi == pytest.approx(1.0, rel=1e-9)


def test_d_data_gradient_and_bound_on_the_dev_loop():
    gp, omega, Ms = _dev_pi_loop()
    ch = channels_of(gp.blocks(performance=True))
    x = np.array([0.3, -0.7, 1.1])
    f, g = _objective(Ms[5], ch, x, 1e-4)
    num = [(_objective(Ms[5], ch, x + h, 1e-4)[0] - _objective(Ms[5], ch, x - h, 1e-4)[0]) / 2e-6
           for h in 1e-6 * np.eye(3)]
    assert np.allclose(g, num, atol=1e-6)
    data = d_data(Ms, ch)
    plain = np.linalg.svd(Ms, compute_uv=False)[:, 0]
    assert np.all(data.mu <= plain * (1 + 1e-9))     # the optimised D is no worse than D = I
    for k in (0, 7, 15):                             # the reported bound is σ̄ of the scaled matrix
        s = np.concatenate([np.sqrt(data.d[k]), [1.0]])
        left = np.array([s[i] for i, r in enumerate(ch.rows) for _ in range(r.stop - r.start)])
        right = np.array([s[i] for i, c in enumerate(ch.cols) for _ in range(c.stop - c.start)])
        scaled = left[:, None] * Ms[k] / right[None, :]
        assert data.mu[k] == pytest.approx(np.linalg.svd(scaled, compute_uv=False)[0], rel=1e-10)


def test_fitted_scalings_are_stable_min_phase_within_stated_error_and_absorbed_exactly():
    gp, omega, Ms = _dev_pi_loop()
    ch = channels_of(gp.blocks(performance=True))
    nu = w_frequency(omega, gp.period)
    data = d_data(Ms, ch)
    fits = fit_scalings(nu, data, Ms, ch)
    for i, fit in enumerate(fits):
        assert _stable_min_phase(fit)
        err = np.abs(np.log(np.abs(fit.response(nu))) - 0.5 * np.log(data.d[:, i]))
        assert np.max(err) <= fit.max_error * (1 + 1e-12)
    # the scaled plant is diag(F) P diag(F)^-1 at every frequency (checked against the fits directly)
    P = control.ss(*w_plane(gp.system, gp.period))
    Pd = scaled_plant(P, fits, ch)
    for v in (0.05, 3.0, 200.0, 5e4):
        f = np.array([fit.response(np.array([v]))[0] for fit in fits] + [1.0])
        left = np.concatenate([np.full(r.stop - r.start, f[i]) for i, r in enumerate(ch.rows)] + [[1.0]])
        right = np.concatenate([np.full(c.stop - c.start, f[i]) for i, c in enumerate(ch.cols)] + [[1.0]])
        expected = left[:, None] * P(1j * v) / right[None, :]
        assert np.max(np.abs(Pd(1j * v) - expected)) <= 1e-7 * np.max(np.abs(expected))
    # and the fitted scalings keep the scaled closed loop near the per-frequency optimum
    assert np.max(fitted_bound(nu, fits, Ms, ch)) <= 1.1 * np.max(data.mu)
