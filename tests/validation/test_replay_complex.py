"""Δ_c(z) interpolating a μ witness's complex block, and the firmware stage F = 1 + W_d Δ_c (replay_complex.py)."""

from __future__ import annotations

import cmath
import math

import control
import numpy as np
import pytest

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.tuning.genplant import pi_controller
from robust_pi.validation.replay_complex import (all_pass_interpolant, perturbed_loop_poles, tail_oscillation,
                                             unit_circle_distance, witness_filter)
from robust_pi.uncertain.plant.discrete import discrete_heading_model, zoh_coefficients
from robust_pi.uncertain.weighting.weights import DiscreteWeight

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


A, C = zoh_coefficients(0.016, T)


def _rate(omega):
    """R_a(e^{jωT}) = ((1 − c) z + (c − a))/(z − a), computed here from its definition."""
    z = np.exp(1j * np.asarray(omega) * T)
    return ((1.0 - C) * z + (C - A)) / (z - A)


def test_filter_is_one_plus_weight_times_delta_over_the_rate_shape_everywhere():
    i = all_pass_interpolant(0.3 * cmath.exp(-2.0j), 37.3, T)
    f = witness_filter(W_D, i, (A, C))
    assert f.order == W_D.order + 2 and f.spectral_radius() < 1.0
    expected = 1.0 + W_D.response(GRID) * i.response(GRID) / _rate(GRID)
    np.testing.assert_allclose(f.response(GRID, T), expected, rtol=1e-10, atol=1e-12)


def test_interpolated_perturbation_puts_a_loop_pole_on_the_unit_circle():
    """Independent of μ: with G = k G_ref (R_a + W_d δ), G_ref = T z⁻¹/(z − 1), the loop 1 + C(z) G(z) = 0
    at one frequency gives δ* = (−1/(C k G_ref) − R_a)/W_d; the rational Δ_c through δ*, as the stage F on the
    model G_a = k G_ref R_a, must give a closed-loop pole at e^{jωT}."""
    kp, ki, omega, k = 28.57, 1200.0, 37.3, 0.96
    plant = control.ss(discrete_heading_model(k, A, C, T, 1))
    z = np.exp(1j * omega * T)
    controller = -complex(control.evalfr(pi_controller(kp, ki, T), z))        # C(z) = Kp + Ki T z/(z − 1)
    g_ref = T / z / (z - 1.0)
    delta = (-1.0 / (controller * k * g_ref) - _rate(omega)) / W_D.response([omega])[0]
    i = all_pass_interpolant(delta, omega, T)
    poles = perturbed_loop_poles(plant, witness_filter(W_D, i, (A, C)), kp, ki, T)
    assert unit_circle_distance(poles, omega, T) < 1e-9
    nominal = perturbed_loop_poles(plant, witness_filter(W_D, all_pass_interpolant(0.0, omega, T), (A, C)), kp, ki, T)
    assert unit_circle_distance(nominal, omega, T) > 1e-3                   # without Δ_c no pole there


def test_rate_shape_outside_the_zoh_region_is_refused():
    i = all_pass_interpolant(0.3j, 37.3, T)
    with pytest.raises(NumericalFailure, match="a <= c < 1"):
        witness_filter(W_D, i, (0.5, 0.4))


def test_tail_oscillation_finds_the_rms_and_frequency_of_a_sustained_sinusoid():
    t = np.arange(400) * T
    e = 0.4 + np.where(t >= 0.5, 0.6 * np.sin(37.3 * t + 0.3), 3.0 * np.exp(-t))   # transient, then a tone
    rms, omega = tail_oscillation(t, e, T, 1.0)
    assert rms == pytest.approx(0.6 / math.sqrt(2.0), rel=0.02)   # 1 s = 5.9 periods: not a whole number
    assert omega == pytest.approx(37.3, rel=0.01)
