"""Closed-loop and open-loop experiments on the nonlinear plant (API of experiments.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.model.experiments import metrics, open_loop_yaw_experiment, simulate
from robust_pi.model.params import (FirmwareParams, FloorMap, FloorPatch, ManoeuvreSpec,
                                    MotorWeakness, PlantParams, Profile, SensorParams)

PLANT, FW = PlantParams.nominal(), FirmwareParams.nominal()
OFF = dataclasses.replace(FW, heading_enabled=False)
SPLIT = ManoeuvreSpec(name="split-friction-launch", duration=2.0,
                      vx=Profile.ramp(0.0, 0.25, 0.0, 0.8),
                      patches=(FloorPatch(x0=-0.2, x1=0.5, y0=-1.0, y1=1.0, mu=0.05, wheels=(0,)),))


def test_split_friction_launch_yaws_and_heading_pi_reduces_it():
    """docs/scenarios.md §manoeuvres, T1: the FL wheel on mu = 0.05 yaws the robot; the heading PI cuts the peak and
    brings the final heading back (prototype: 6.0 deg -> 3.9 deg, final 4.8 -> -0.2 deg)."""
    off = metrics(simulate(PLANT, OFF, SensorParams(), FloorMap(), SPLIT, seed=0), SPLIT)[0]
    on = metrics(simulate(PLANT, FW, SensorParams(), FloorMap(), SPLIT, seed=0), SPLIT)[0]
    assert off["peak_heading_deg"] > 3.0
    assert on["peak_heading_deg"] < 0.8 * off["peak_heading_deg"]
    assert abs(on["final_heading_deg"]) < 0.25 * abs(off["final_heading_deg"])
    assert on["lateral_drift_m"] < off["lateral_drift_m"]
    assert not on["unstable"] and not off["unstable"]


def test_weak_motor_deviation_is_corrected_by_the_heading_loop():
    spec = ManoeuvreSpec(name="weak-motor", duration=2.0, vx=Profile.ramp(0.0, 0.5, 0.0, 0.6),
                         weak_motors=(MotorWeakness(wheel=0, factor=0.7),))
    off = metrics(simulate(PLANT, OFF, SensorParams(), FloorMap(), spec, seed=0), spec)[0]
    on = metrics(simulate(PLANT, FW, SensorParams(), FloorMap(), spec, seed=0), spec)[0]
    assert off["peak_heading_deg"] > 0.3
    assert on["peak_heading_deg"] < 0.5 * off["peak_heading_deg"]


def test_gyro_bias_makes_true_heading_drift_by_bias_times_time():
    """The loop holds the *measured* yaw, which integrates w_z + b, so psi_true ~ -b t (docs/math.md §sensors)."""
    bias = math.radians(0.5)
    spec = ManoeuvreSpec(name="gyro-bias", duration=4.0, vx=Profile.ramp(0.0, 0.3, 0.0, 0.3),
                         gyro_bias=bias)
    traj = simulate(PLANT, FW, SensorParams(), FloorMap(), spec, seed=0)
    assert abs(traj.psi_measured[0, -1]) < math.radians(0.05)
    np.testing.assert_allclose(traj.psi_true[0, -1], -bias * traj.t[-1], rtol=0.05)


def test_heading_step_is_tracked():
    spec = ManoeuvreSpec(name="heading-step", duration=3.0, heading=Profile.ramp(0.5, 0.5, 0, 0.3))
    traj = simulate(PLANT, FW, SensorParams(), FloorMap(), spec, seed=0)
    m = metrics(traj, spec)[0]
    assert m["peak_heading_deg"] == pytest.approx(math.degrees(0.3), rel=1e-3)
    assert abs(m["final_heading_deg"]) < 0.5 and 0.5 < m["settling_time_s"] < 3.0


def test_batch_equals_single_runs_and_seed_determinism():
    masses = np.array([3.0, 4.0, 6.0])
    spec = dataclasses.replace(SPLIT, duration=0.5)
    batch = simulate(dataclasses.replace(PLANT, mass=masses), FW, SensorParams(), FloorMap(),
                     spec, seed=1)
    assert batch.X.shape == (3, 100) and batch.wheel_speed.shape == (3, 100, 4)
    for j, m in enumerate(masses):
        one = simulate(dataclasses.replace(PLANT, mass=float(m)), FW, SensorParams(), FloorMap(),
                       spec, seed=1)
        np.testing.assert_array_equal(one.psi_true[0], batch.psi_true[j])
    noisy = SensorParams.nominal()
    a = simulate(PLANT, FW, noisy, FloorMap(), spec, seed=7, batch=2)
    b = simulate(PLANT, FW, noisy, FloorMap(), spec, seed=7, batch=2)
    c = simulate(PLANT, FW, noisy, FloorMap(), spec, seed=8, batch=2)
    np.testing.assert_array_equal(a.psi_measured, b.psi_measured)
    assert not np.array_equal(a.psi_measured, c.psi_measured)
    assert not np.array_equal(a.psi_measured[0], a.psi_measured[1])


def test_pwm_is_quantised_and_saturation_is_flagged():
    spec = ManoeuvreSpec(name="fast", duration=1.0, vx=Profile.constant(3.0))  # > v_max ~ 1.8
    traj = simulate(PLANT, FW, SensorParams(), FloorMap(), spec, seed=0)
    counts = traj.duty[0] * 7200
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.max(np.abs(traj.duty)) == 1.0
    assert np.sum(traj.pwm_saturated[0]) > 100
    assert metrics(traj, spec)[0]["saturated_steps"] >= np.sum(traj.pwm_saturated[0])


def test_heading_clamp_limits_the_correction():
    fw = dataclasses.replace(FW, heading_clamp=0.05, heading_kp=50.0)
    traj = simulate(PLANT, fw, SensorParams(), FloorMap(), SPLIT, seed=0)
    assert np.max(np.abs(traj.heading_output)) <= 0.05 + 1e-15
    assert np.any(traj.heading_saturated)


def test_open_loop_yaw_step_identifies_a_fast_unit_gain_lag():
    """u = 0.5 rad/s step with the heading PI off, cruising at 0.3 m/s: the yaw rate settles at u
    (speed loops with integral action) and reaches 63 % in 5-60 ms (docs/math.md §reference-prototype: 15 ms at
    4 kg, mu = 0.6 with the prototype speed PI)."""
    steps, k0 = 400, 100
    u = np.zeros(steps)
    u[k0:] = 0.5
    traj = open_loop_yaw_experiment(PLANT, FW, SensorParams(), FloorMap(), cruise_vx=0.3,
                                    u_sequence=u, duration=2.0, seed=0)
    np.testing.assert_array_equal(traj.heading_output[0], u)
    wz = traj.yaw_rate[0]
    assert abs(np.mean(wz[-100:]) - 0.5) < 0.02
    t63 = (np.argmax(wz[k0:] > 0.63 * 0.5)) * 0.005
    assert 0.005 <= t63 <= 0.06
    np.testing.assert_allclose(traj.psi_measured[0, -1], traj.psi_true[0, -1], atol=0.01)


def test_open_loop_batch_input_shapes():
    u = np.zeros((2, 40))
    u[1, 10:] = 0.2
    traj = open_loop_yaw_experiment(PLANT, FW, SensorParams(), FloorMap(), cruise_vx=0.0,
                                    u_sequence=u, duration=0.2, seed=0, batch=2)
    assert traj.psi_true[1, -1] > 0.01 > abs(traj.psi_true[0, -1])
    with pytest.raises(BadInputError, match="u_sequence"):
        open_loop_yaw_experiment(PLANT, FW, SensorParams(), FloorMap(), cruise_vx=0.0,
                                 u_sequence=np.zeros(39), duration=0.2, seed=0)


@pytest.mark.parametrize("kwargs, key", [
    ({"plant": dataclasses.replace(PLANT, mass=np.array([3.0, 4.0]),
                                   inertia=np.array([0.05, 0.06, 0.07]))}, "batch"),
    ({"firmware": dataclasses.replace(FW, t_c=np.array([0.005, 0.01]))}, "t_c"),
    ({"plant": dataclasses.replace(PLANT, mass=-1.0)}, "mass"),
    ({"manoeuvre": ManoeuvreSpec(name="x", duration=0.001)}, "duration"),
    ({"manoeuvre": ManoeuvreSpec(name="x", duration=1.0,
                                 weak_motors=(MotorWeakness(wheel=4, factor=0.5),))}, "weak_motors"),
    ({"manoeuvre": ManoeuvreSpec(name="x", duration=1.0,
                                 vx=Profile(times=(1.0, 0.0), values=(0.0, 1.0)))}, "vx"),
    ({"sensors": SensorParams(yaw_latency_samples=-0.5)}, "yaw_latency_samples"),
    ({"sensors": SensorParams(yaw_latency_samples=np.nan)}, "yaw_latency_samples"),
    ({"sensors": SensorParams(gyro_bandwidth=0.0)}, "gyro_bandwidth"),
])
def test_bad_engine_inputs_are_named(kwargs, key):
    args = {"plant": PLANT, "firmware": FW, "sensors": SensorParams(), "floor": FloorMap(),
            "manoeuvre": ManoeuvreSpec(name="x", duration=0.1)}
    args.update(kwargs)
    with pytest.raises(BadInputError, match=key):
        simulate(**args, seed=0)


def test_batched_patch_friction_and_parameters():
    """A (batch,) patch mu: the run with the slippery patch yaws, the one with mu = mu_nominal
    (a uniform floor, symmetric robot) does not."""
    patch = FloorPatch(x0=-0.2, x1=0.5, y0=-1.0, y1=1.0, mu=np.array([0.05, PLANT.mu_nominal]),
                       wheels=(0,))
    spec = dataclasses.replace(SPLIT, duration=1.0, patches=(patch,))
    m = metrics(simulate(PLANT, OFF, SensorParams(), FloorMap(), spec, seed=0), spec)
    assert m[0]["peak_heading_deg"] > 2.0 > 0.2 > m[1]["peak_heading_deg"]


def test_non_finite_state_stops_the_run_and_is_reported():
    """A NaN parameter (bypassing the packer's checks) makes the state non-finite: the kernel
    stops that run, fills the rest with NaN, and the metrics call it unstable."""
    from robust_pi.model.engine import layout as L
    from robust_pi.model.engine.kernel import run_one
    from robust_pi.model.engine.pack import pack
    from robust_pi.model.experiments import Trajectory

    packed = pack(PLANT, FW, SensorParams(), FloorMap(), SPLIT, None)
    par = packed.par[0].copy()
    par[L.INERTIA] = np.nan
    steps = packed.t.size
    out = np.zeros((steps, L.NOUT))
    flags = np.zeros((steps, L.NFLAG), dtype=np.bool_)
    status = run_one(par, packed.lat[0], packed.geo, packed.mask, packed.mup[0], packed.cmd,
                     np.zeros(steps), packed.weak, packed.unload, np.zeros((steps, L.NNOISE)), True, 4, out,
                     flags, packed.stages, packed.stages_on, *packed.schedule, packed.schedule_on)
    assert status == 1 and np.all(np.isnan(out[1:]))
    z = out[None, :, L.OPSI]
    traj = Trajectory(t=packed.t, X=z, Y=z, psi_true=z, psi_measured=z, yaw_rate=z, vx=z, vy=z,
                      wheel_speed=out[None, :, L.OW0:L.OW0 + 4], duty=out[None, :, L.OD0:L.OD0 + 4],
                      pwm_saturated=flags[None, :, 0], heading_saturated=flags[None, :, 1],
                      heading_output=z, heading_setpoint=packed.cmd[:, 3], command=packed.cmd[:, :3],
                      status=np.array([status]))
    assert metrics(traj, SPLIT)[0]["unstable"]


def _standstill_yaw(sensors, *, duration=2.0, u=0.0, batch=None):
    steps = int(round(duration / FW.t_c))
    return open_loop_yaw_experiment(PLANT, FW, sensors, FloorMap(), cruise_vx=0.0,
                                    u_sequence=np.full(steps, u), duration=duration, seed=3,
                                    batch=batch)


def test_gyro_noise_density_gives_the_stated_per_sample_std():
    """At standstill (w_z = 0 exactly) the yaw increments are sigma T_c = ND sqrt(T_c)."""
    nd = math.radians(0.005)
    traj = _standstill_yaw(SensorParams(gyro_noise_density=nd, yaw_latency_samples=0), batch=4)
    assert np.all(traj.yaw_rate == 0.0)
    increments = np.diff(traj.psi_measured, axis=1).ravel()
    n = increments.size  # 1596 samples: the std estimate's relative std is 1/sqrt(2n) = 1.8 %
    np.testing.assert_allclose(np.std(increments), nd * math.sqrt(FW.t_c), rtol=4 / math.sqrt(2 * n))


def test_gyro_scale_error_and_latency():
    base = _standstill_yaw(SensorParams(yaw_latency_samples=0), u=0.5)
    scaled = _standstill_yaw(SensorParams(gyro_scale_error=0.03, yaw_latency_samples=0), u=0.5)
    late = _standstill_yaw(SensorParams(yaw_latency_samples=3), u=0.5)
    np.testing.assert_array_equal(scaled.psi_true, base.psi_true)  # open loop: same motion
    np.testing.assert_allclose(scaled.psi_measured, 1.03 * base.psi_measured, rtol=1e-12)
    np.testing.assert_array_equal(late.psi_measured[0, 3:], base.psi_measured[0, :-3])
    assert np.all(late.psi_measured[0, :3] == 0.0)
    # psi_m,k = sum_{i<=k} w(t_i) T_c vs psi(t_k) = int_0^t_k w: the difference is w(t_k) T_c plus
    # a left-rectangle error bounded by T_c times the total variation of w
    wz = base.yaw_rate[0]
    bound = FW.t_c * (np.max(np.abs(wz)) + np.sum(np.abs(np.diff(wz))))
    assert np.max(np.abs(base.psi_measured[0] - base.psi_true[0])) <= bound
    assert np.max(np.abs(base.psi_true[0])) > 10 * bound  # the bound is not vacuous


def test_gyro_bias_random_walk_grows_as_sqrt_time():
    """Standstill, no white noise: b_k = b_0 + walk sqrt(T_c) sum m_i, recovered from the yaw
    increments (b_k = d psi_m / T_c); across 400 runs std(b_k) = walk sqrt(k T_c) within 4 sigma
    of the std estimate (relative std 1/sqrt(2n)), and walk = 0 leaves the bias constant."""
    walk, runs = 0.01, 400
    traj = _standstill_yaw(SensorParams(gyro_bias=0.002, gyro_bias_walk=walk,
                                        yaw_latency_samples=0), batch=runs)
    bias = np.diff(traj.psi_measured, axis=1) / FW.t_c  # b_k for k = 1..steps-1
    k = bias.shape[1]
    np.testing.assert_allclose(np.std(bias[:, -1]), walk * math.sqrt(k * FW.t_c),
                               rtol=4 / math.sqrt(2 * runs))
    assert abs(np.mean(bias[:, -1]) - 0.002) < 4 * walk * math.sqrt(k * FW.t_c / runs)
    still = _standstill_yaw(SensorParams(gyro_bias=0.002, yaw_latency_samples=0), batch=2)
    np.testing.assert_allclose(np.diff(still.psi_measured, axis=1) / FW.t_c, 0.002, rtol=1e-9)
