"""The sustained-oscillation rule (robust_pi.model.oscillation) on signals with known answers, and
the settling time measured on the loop error (robust_pi.model.metrics)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robust_pi.model.experiments import Trajectory, metrics
from robust_pi.model.oscillation import AMPLITUDE_FLOOR_DEG, alternations, is_oscillating
from robust_pi.model.params import ManoeuvreSpec

T_C, STEPS = 0.005, 400           # a 2 s manoeuvre at the default control period
t = np.arange(STEPS) * T_C


def test_a_sustained_oscillation_above_the_floor_is_flagged():
    assert is_oscillating(0.5 * np.sin(2 * np.pi * 10.0 * t))        # the Kp 200 limit cycle's size and rate
    assert is_oscillating(2.0 * np.sin(2 * np.pi * 2.3 * t))         # the SIMC PI at the heavy corner
    assert is_oscillating(0.3 * np.exp(t) * np.sin(2 * np.pi * 4.0 * t))   # growing


def test_decaying_small_or_monotone_signals_are_not_flagged():
    decaying = 3.0 * np.exp(-2 * np.pi * 4.0 * 0.3 * t) * np.sin(2 * np.pi * 4.0 * np.sqrt(1 - 0.09) * t)
    assert not is_oscillating(decaying)                                  # zeta = 0.3
    assert not is_oscillating(0.5 * AMPLITUDE_FLOOR_DEG * np.sin(2 * np.pi * 10.0 * t))   # under the floor
    rng = np.random.default_rng(0)
    assert not is_oscillating(0.02 * rng.standard_normal(STEPS))         # sensor-level noise
    assert not is_oscillating(-20.0 * np.exp(-t / 0.8))                  # the slow tail of a timid turn
    assert not is_oscillating(np.linspace(0.0, 5.0, STEPS))              # a ramp is removed as the trend
    assert not is_oscillating(np.full(STEPS, np.nan))


def test_one_overshoot_is_not_two_cycles():
    pulse = np.where((t > 1.2) & (t < 1.3), 1.0, 0.0) - np.where((t > 1.5) & (t < 1.6), 1.0, 0.0)
    assert alternations(pulse - pulse.mean(), AMPLITUDE_FLOOR_DEG) == 1
    assert not is_oscillating(pulse)


def _traj(psi_true_deg, psi_measured_deg):
    true, meas = (np.radians(np.asarray(x, float))[None, :] for x in (psi_true_deg, psi_measured_deg))
    z, flags = np.zeros_like(true), np.zeros(true.shape, bool)
    return Trajectory(t=t, X=z, Y=z, psi_true=true, psi_measured=meas, yaw_rate=z, vx=z, vy=z,
                      wheel_speed=np.zeros(true.shape + (4,)), duty=np.zeros(true.shape + (4,)),
                      pwm_saturated=flags, heading_saturated=flags, heading_output=z,
                      heading_setpoint=np.zeros(STEPS), command=np.zeros((STEPS, 3)), status=np.array([0]))


SPEC = ManoeuvreSpec(name="synthetic", duration=STEPS * T_C)


def test_settling_is_measured_on_the_loop_error_not_the_drifting_true_heading():
    loop = 4.0 * np.exp(-t / 0.1)                 # the error the PI sees: settles
    drift = loop + 0.5 * t + 0.4                  # true heading: gyro bias drift, never inside 0.5 deg at the end
    m = metrics(_traj(drift, loop), SPEC)[0]
    # band = max(2 % of 4, 0.5) = 0.5 deg: last sample above it at t = 0.1 ln 8 = 0.2079 -> 0.205, settled 0.21
    assert m["settling_time_s"] == pytest.approx(0.21)
    assert m["peak_heading_deg"] == pytest.approx(4.4)      # the peak stays on the true heading


def test_entering_the_band_only_at_the_end_is_not_settled():
    late = np.where(t < 1.9, 2.0, 0.0)            # inside the band for the last 0.1 s = 5 % < 10 % of the run
    assert metrics(_traj(late, late), SPEC)[0]["settling_time_s"] == math.inf
    early = np.where(t < 1.7, 2.0, 0.0)           # inside for the last 0.3 s: settled at 1.7 s
    assert metrics(_traj(early, early), SPEC)[0]["settling_time_s"] == pytest.approx(1.7)
    ringing = 1.0 * np.sin(2 * np.pi * 5.0 * t)   # never stays inside: not settled, and oscillating
    m = metrics(_traj(ringing, ringing), SPEC)[0]
    assert m["settling_time_s"] == math.inf and m["oscillating"] and not m["unstable"]
