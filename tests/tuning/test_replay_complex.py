"""Δ_c(z) interpolating a μ witness's complex block, and the firmware stage F = 1 + W_d Δ_c (replay_complex.py)."""

from __future__ import annotations

import cmath
import math

import control
import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.tuning.genplant import pi_controller
from robust_pi.tuning.replay_complex import (all_pass_interpolant, perturbed_loop_poles, unit_circle_distance,
                                             witness_filter)
from robust_pi.uncertain.discrete import discrete_heading_model, zoh_coefficients
from robust_pi.uncertain.weights import DiscreteWeight

T = 0.005
GRID = np.linspace(1e-3, math.pi / T * (1 - 1e-9), 4001)
W_D = DiscreteWeight(num=(1.8, -1.4, 0.0), den=(0.3, -0.05), dt=T)   # stable, 2nd order, like U's W_d


@pytest.mark.parametrize("phase", [-3.1, -2.34, -1.0, -0.05, 0.05, 1.2, 2.9, 3.1])
@pytest.mark.parametrize("omega", [3.0, 37.3, 400.0])
def test_all_pass_interpolates_the_witness_with_its_own_norm(phase, omega):
    delta = 0.336 * cmath.exp(1j * phase)
    i = all_pass_interpolant(delta, omega, T)
    assert i.pole is not None and abs(i.pole) < 1.0                        # stable: pole inside the unit circle
    assert abs(i.response([omega])[0] - delta) < 1e-12                      # Δ_c(e^{jω*T}) = δ*
    np.testing.assert_allclose(np.abs(i.response(GRID)), abs(delta), rtol=1e-12)   # all-pass: |Δ_c| = |δ*|
    assert i.hinf_norm == pytest.approx(abs(delta), rel=1e-15)
    assert i.stage().spectral_radius() == pytest.approx(abs(i.pole), rel=1e-15)


def test_real_witness_is_a_constant_and_nyquist_is_refused():
    for d in (0.4, -0.4):
        i = all_pass_interpolant(d, 37.3, T)
        assert i.pole is None and i.stage().order == 0 and i.response([37.3])[0] == d
    assert all_pass_interpolant(-0.3, math.pi / T, T).response([math.pi / T])[0] == pytest.approx(-0.3, abs=1e-15)
    with pytest.raises(BadInputError, match="frequency: a real-rational"):   # Δ_c(−1) is real
        all_pass_interpolant(0.3j, math.pi / T, T)
    with pytest.raises(BadInputError, match="must lie in"):
        all_pass_interpolant(0.3j, 2.0 * math.pi / T, T)


def test_filter_is_one_plus_weight_times_delta_everywhere():
    i = all_pass_interpolant(0.3 * cmath.exp(-2.0j), 37.3, T)
    f = witness_filter(W_D, i)
    assert f.order == W_D.order + 1 and f.spectral_radius() < 1.0
    np.testing.assert_allclose(f.response(GRID, T), 1.0 + W_D.response(GRID) * i.response(GRID), rtol=0, atol=1e-12)


def test_interpolated_perturbation_puts_a_loop_pole_on_the_unit_circle():
    """Independent of μ: for the loop 1 + P(z) F(z) C(z) = 0 with F = 1 + W_d δ at one frequency, δ* =
    (−1/(P C) − 1)/W_d there; the rational Δ_c through δ* must give a closed-loop pole at e^{jωT}."""
    kp, ki, omega = 28.57, 1200.0, 37.3
    a, c = zoh_coefficients(0.016, T)
    plant = control.ss(discrete_heading_model(0.96, a, c, T, 1))
    z = np.exp(1j * omega * T)
    loop = complex(control.evalfr(plant, z)) * -complex(control.evalfr(pi_controller(kp, ki, T), z))
    delta = (-1.0 / loop - 1.0) / W_D.response([omega])[0]
    i = all_pass_interpolant(delta, omega, T)
    poles = perturbed_loop_poles(plant, witness_filter(W_D, i), kp, ki, T)
    assert unit_circle_distance(poles, omega, T) < 1e-9
    nominal = perturbed_loop_poles(plant, witness_filter(W_D, all_pass_interpolant(0.0, omega, T)), kp, ki, T)
    assert unit_circle_distance(nominal, omega, T) > 1e-3                   # without Δ_c no pole there
