"""Metrics definitions on hand-made trajectories with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robust_pi.model.experiments import Trajectory, metrics
from robust_pi.model.params import ManoeuvreSpec

T_C, STEPS = 0.01, 200


def _traj(dev_deg, *, x=None, y=None, vx=0.0, status=0, sat=None):
    dev = np.radians(np.asarray(dev_deg, float))[None, :]
    z = np.zeros_like(dev)
    flags = np.zeros(dev.shape, bool)
    if sat is not None:
        flags[0, sat] = True
    command = np.zeros((dev.shape[1], 3))
    command[:, 0] = vx
    return Trajectory(t=np.arange(dev.shape[1]) * T_C, X=z if x is None else x, Y=z if y is None else y,
                      psi_true=dev, psi_measured=dev, yaw_rate=z, vx=z, vy=z,
                      wheel_speed=np.zeros(dev.shape + (4,)), duty=np.zeros(dev.shape + (4,)),
                      pwm_saturated=flags, heading_saturated=np.zeros(dev.shape, bool),
                      heading_output=z, heading_setpoint=np.zeros(dev.shape[1]), command=command,
                      status=np.array([status]))


SPEC = ManoeuvreSpec(name="synthetic", duration=STEPS * T_C)


def test_peak_final_iae_and_settling_of_a_decaying_deviation():
    t = np.arange(STEPS) * T_C
    dev = 4.0 * np.exp(-t / 0.2)  # 4 deg decaying with tau = 0.2 s
    m = metrics(_traj(dev, sat=[3, 4, 5]), SPEC)[0]
    assert m["peak_heading_deg"] == pytest.approx(4.0)
    assert m["final_heading_deg"] == pytest.approx(dev[-1])
    assert m["iae_deg_s"] == pytest.approx(np.sum(dev) * T_C)
    # band = max(0.02*4, 0.5) = 0.5 deg: last sample above it is at t = 0.2 ln 8 = 0.4159 -> 0.41
    assert m["settling_time_s"] == pytest.approx(0.42)
    assert m["saturated_steps"] == 3 and m["unstable"] is False


def test_unsettled_and_diverging_runs():
    growing = np.linspace(0.0, 30.0, STEPS)
    m = metrics(_traj(growing), SPEC)[0]
    assert m["settling_time_s"] == math.inf and m["unstable"]
    stopped = np.zeros(STEPS)
    stopped[150:] = np.nan
    assert metrics(_traj(stopped, status=1), SPEC)[0]["unstable"]
    drift = np.linspace(0.0, 5.0, STEPS)  # slow bias drift: large, but under 10 deg -> not unstable
    assert not metrics(_traj(drift), SPEC)[0]["unstable"]


def test_lateral_drift_is_cross_track_error_against_commanded_path():
    vx = 0.5
    x = np.full((1, STEPS), vx * STEPS * T_C + 0.3)  # 0.3 m ahead (along-track: ignored)
    y = np.full((1, STEPS), -0.04)                   # 4 cm to the right
    m = metrics(_traj(np.zeros(STEPS), x=x, y=y, vx=vx), SPEC)[0]
    assert m["lateral_drift_m"] == pytest.approx(0.04)
    still = metrics(_traj(np.zeros(STEPS), x=x * 0 + 0.03, y=y), SPEC)[0]
    assert still["lateral_drift_m"] == pytest.approx(math.hypot(0.03, 0.04))


def test_a_large_but_still_decreasing_deviation_is_a_slow_recovery_not_instability():
    t = np.arange(STEPS) * T_C
    slow_turn = 90.0 * np.exp(-t / 5.0)        # Kp/Ki = 5 s: 60 deg still to go at the end, decreasing
    m = metrics(_traj(slow_turn), SPEC)[0]
    assert not m["unstable"] and m["settling_time_s"] == math.inf
    stuck = np.full(STEPS, 89.0)               # does not recover at all
    assert metrics(_traj(stuck), SPEC)[0]["unstable"]
