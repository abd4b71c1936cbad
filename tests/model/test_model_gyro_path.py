"""The gyro's measurement path: the DLPF low-pass state and the fractional yaw latency (sensors.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from robust_pi.model.engine import layout as L
from robust_pi.model.engine.pack import pack
from robust_pi.model.engine.reference import run_reference
from robust_pi.model.experiments import _run, open_loop_yaw_experiment
from robust_pi.model.params import (FirmwareParams, FloorMap, FloorPatch, IntegratorOptions, ManoeuvreSpec,
                                    PlantParams, Profile, SensorParams)
from robust_pi.model.sensors import delayed_yaw, dlpf_step

PLANT, FW = PlantParams.nominal(), FirmwareParams.nominal()
TAU_98 = 1.0 / (2.0 * math.pi * 98.0)  # DLPF_CFG = 2 (docs/scenarios.md §dlpf)


def test_dlpf_step_is_exact_for_a_piecewise_linear_rate():
    """tau w_f' = w - w_f with w linear over each step: closed form w_f(t) = w(t) - slope tau
    + (w_f0 - w0 + slope tau) e^{-t/tau}; the steps reproduce it to rounding, from any step length."""
    tau, w_f0, w0, slope = TAU_98, 0.3, -0.2, 40.0
    for h in (1.25e-4, 1.25e-3, 5e-3):
        w_f, t = w_f0, 0.0
        for _ in range(8):
            w_f = dlpf_step(w_f, w0 + slope * t, w0 + slope * (t + h), h, tau)
            t += h
        exact = w0 + slope * t - slope * tau + (w_f0 - w0 + slope * tau) * math.exp(-t / tau)
        assert abs(w_f - exact) < 1e-12 * (1 + abs(exact)), (h, w_f, exact)
    assert dlpf_step(0.7, 0.1, 0.4, 1e-3, 0.0) == 0.4  # no filter: the rate itself


def test_delayed_yaw_interpolates_between_samples():
    hist = np.array([1.0, 2.0, 4.0, 8.0])
    assert delayed_yaw(hist, 3, 0.0) == 8.0 and delayed_yaw(hist, 3, 2.0) == 2.0
    assert delayed_yaw(hist, 3, 1.25) == 0.75 * 4.0 + 0.25 * 2.0
    assert delayed_yaw(hist, 1, 1.5) == 0.5 * 1.0  # the older sample does not exist yet: 0
    assert delayed_yaw(hist, 0, 1.0) == 0.0


def _standstill(sensors, u=0.5, duration=1.0):
    steps = int(round(duration / FW.t_c))
    return open_loop_yaw_experiment(PLANT, FW, sensors, FloorMap(), cruise_vx=0.0, u_sequence=np.full(steps, u),
                                    duration=duration, seed=3)


def test_fractional_latency_is_the_interpolation_of_the_integer_ones():
    """Open loop the motion does not depend on the sensor: L = 1.25 reads exactly
    0.75 (L = 1) + 0.25 (L = 2) of the same gyro samples."""
    one, two, frac = (_standstill(SensorParams(yaw_latency_samples=lat, gyro_noise_density=1e-3))
                      for lat in (1, 2, 1.25))
    np.testing.assert_array_equal(frac.psi_true, one.psi_true)
    np.testing.assert_allclose(frac.psi_measured, 0.75 * one.psi_measured + 0.25 * two.psi_measured,
                               rtol=0, atol=1e-15)


def test_dlpf_delays_the_measured_yaw_by_its_time_constant():
    """tau w_f' = w_z - w_f integrates to int (w_z - w_f) dt = tau (w_f(t) - w_f(0)): the measured
    yaw falls behind the unfiltered one by tau_f w_f ~ tau_f w_z (the filter's low-frequency group
    delay). Checked as a mean over the last half second of an open-loop turn at 0.5 rad/s (the
    wheel loops' quantisation ripple averages out; the rectangle sums make the rest, a few %)."""
    raw = _standstill(SensorParams(yaw_latency_samples=0))
    filt = _standstill(SensorParams(yaw_latency_samples=0, gyro_bandwidth=98.0))
    np.testing.assert_array_equal(filt.psi_true, raw.psi_true)
    wz = raw.yaw_rate[0, -100:]
    assert np.mean(wz) > 0.3
    lag = (raw.psi_measured[0] - filt.psi_measured[0])[-100:]
    np.testing.assert_allclose(np.mean(lag), np.mean(wz) * TAU_98, rtol=0.05)


def test_dlpf_state_agrees_with_the_radau_reference():
    """The kernel's exact-FOH filter update against the reference's filter ODE, integrated by Radau
    with the plant, in the closed-loop split-friction launch (quantisation made negligibly fine as in
    test_model_integrator): the measured yaw agrees within that test's heading bound, 1e-4 rad, at
    the default substeps, and closer at twice as many (the update converges with the plant's step)."""
    plant = dataclasses.replace(PLANT, cpr=1e9, pwm_levels=7.2e9)
    fw = dataclasses.replace(FW, pwm_clamp=7.2e9, kp_w=1140e6, ki_w=5640e6)
    spec = ManoeuvreSpec(name="split", duration=0.4, vx=Profile.ramp(0.0, 0.25, 0.0, 0.8),
                         patches=(FloorPatch(x0=-0.2, x1=0.5, y0=-1, y1=1, mu=0.05, wheels=(0,)),))
    packed = pack(plant, fw, SensorParams(gyro_bandwidth=42.0, yaw_latency_samples=1.5), FloorMap(), spec, None)
    steps = packed.t.size
    zeros, quiet = np.zeros((1, steps)), np.zeros((1, steps, L.NNOISE))
    ref, _ = run_reference(packed, 0, quiet[0], zeros[0], True, rtol=1e-10, atol=1e-12)
    assert np.degrees(np.max(np.abs(ref[:, L.OPSIM]))) > 1.0
    default = IntegratorOptions().substeps
    errs = [np.max(np.abs(_run(packed, quiet, zeros, True, IntegratorOptions(substeps=sub)).psi_measured[0]
                          - ref[:, L.OPSIM])) for sub in (default, 2 * default)]
    assert errs[0] < 1e-4 and errs[1] < errs[0], errs
