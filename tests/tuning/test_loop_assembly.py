"""Generalised plant and closed loop: LFT vs direct model, PI vs the firmware recurrence,
frequency data vs state space, the stability test vs python-control."""

from __future__ import annotations

import control
import numpy as np
import pytest

from dev_heading import dev_loop
from robust_pi.tuning.freqdata import closed_loop_response, design_grid, frequency_data
from robust_pi.tuning.genplant import build_generalised_plant, closed_loop, pi_controller
from robust_pi.tuning.loop import close_upper
from robust_pi.tuning.stability import StabilityTest, closed_loop_matrix_reference
from robust_pi.tuning.weights import TransferWeight

T = 0.005
WP = TransferWeight(num=(1.0, 4.0), den=(1.0, 0.004))
WU = TransferWeight(num=(0.1,), den=(1.0,))


@pytest.fixture(scope="module")
def loop():
    return dev_loop(period=T)


def test_lft_corners_equal_directly_built_models(loop):
    z = np.exp(1j * np.array([0.3, 3.0, 30.0, 300.0]) * T)
    for (a, b), corner in zip([(-1, -1), (-1, 1), (1, -1), (1, 1)], loop.corners):
        closed = close_upper(loop.lft, np.diag([a, b, 0.0]))
        assert np.max(np.abs(closed(z) - corner(z))) < 1e-10 * np.max(np.abs(corner(z)))


def test_pi_realisation_is_the_firmware_incremental_recurrence():
    kp, ki = 3.0, 7.0
    e = np.random.default_rng(1).standard_normal(50)
    value, prev_e, out = 0.0, 0.0, []
    for ek in e:                      # value_k = value_{k-1} + Kp (e_k - e_{k-1}) + Ki T e_k
        value += kp * (ek - prev_e) + ki * T * ek
        prev_e = ek
        out.append(-value)            # yaw-rate correction = -value
    _, u = control.forced_response(pi_controller(kp, ki, T), T=np.arange(50) * T, U=e)
    assert np.allclose(u, out, atol=1e-12)


def test_frequency_data_matches_the_state_space_closed_loop(loop):
    gp = build_generalised_plant(loop, WP, WU)
    omega = design_grid(0.01, 600, 12, T)
    got = closed_loop_response(frequency_data(gp.system, omega, T), 5.0, 10.0)
    M = closed_loop(gp, 5.0, 10.0)
    ref = np.stack([M(np.exp(1j * w * T)) for w in omega])
    assert np.max(np.abs(got - ref)) < 1e-9 * np.max(np.abs(ref))
    assert gp.blk_robust_performance == ((-1, 0), (-1, 0), (1, 1), (1, 2))
    assert M.ninputs == 4 and M.noutputs == 5


@pytest.mark.parametrize("gains", [(5.0, 10.0), (30.0, 100.0), (60.0, 900.0)])
def test_stability_test_agrees_with_python_control(loop, gains):
    st = StabilityTest.of(loop.corners + (loop.nominal,), T)
    ref = max(closed_loop_matrix_reference(p, *gains, T) for p in loop.corners + (loop.nominal,))
    assert st.spectral_radius(*gains) == pytest.approx(ref, abs=1e-9)
    assert st(*gains) == (ref < 1.0)
