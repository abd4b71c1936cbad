"""Optional firmware stages (robust_pi.model.lti): the heading filter F(z) and a state-space K(z)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.model.experiments import open_loop_yaw_experiment, simulate
from robust_pi.model.lti import LtiStage
from robust_pi.model.params import FirmwareParams, FloorMap, ManoeuvreSpec, PlantParams, Profile, SensorParams

from helpers_model import golden_runs

FW = dataclasses.replace(FirmwareParams.nominal(), heading_kp=12.0, heading_ki=60.0)
T = FW.t_c
# a stable second-order stage with complex poles (0.9 e^{±0.3j}) and a direct feed-through
LAG = LtiStage.from_matrices([[1.8 * np.cos(0.3), -0.81], [1.0, 0.0]], [1.0, 0.0], [0.05, -0.02], 0.7)


def _open_loop(fw, u):
    return open_loop_yaw_experiment(PlantParams.nominal(), fw, SensorParams.nominal(), FloorMap(), cruise_vx=0.3,
                                    u_sequence=u, duration=u.size * T, seed=2)


def test_filter_output_is_the_stage_applied_to_the_correction():
    """Heading loop off: the recorded correction is F(z) u_ext, as a numpy loop of the same stage computes."""
    u = np.where(np.arange(160) >= 10, 0.4, 0.0) * np.cos(0.05 * np.arange(160))
    traj = _open_loop(dataclasses.replace(FW, heading_filter=LAG), u)
    np.testing.assert_allclose(traj.heading_output[0], LAG.run(u), rtol=0, atol=1e-14)
    assert not np.allclose(traj.heading_output[0], u, atol=1e-3)


def test_static_filter_gain_equals_scaling_the_input():
    u = np.where(np.arange(120) >= 20, 0.5, 0.0)
    half = _open_loop(dataclasses.replace(FW, heading_filter=LtiStage(d=0.5)), u)
    scaled = _open_loop(FW, 0.5 * u)
    np.testing.assert_array_equal(half.psi_measured, scaled.psi_measured)


def test_stage_response_matches_the_run_on_a_sinusoid():
    """response(ω) is the steady-state gain of run() on e^{jωkT} (eigenvalues 0.9: transient ~0.9^k)."""
    w = 40.0
    k = np.arange(600)
    y = LAG.run(np.cos(w * T * k))
    g = LAG.response([w], T)[0]
    np.testing.assert_allclose(y[-50:], np.real(g * np.exp(1j * w * T * k[-50:])), atol=1e-12)
    assert LAG.spectral_radius() == pytest.approx(0.9, rel=1e-12)


def test_pi_written_as_state_space_reproduces_the_pi_run():
    """K(z) = Kp + Ki T z/(z − 1): x+ = x + e, y = Ki T x + (Kp + Ki T) e, run in the incremental form:
    the same run up to rounding (no PWM count differs: one count would change a duty sample by 1/7200)."""
    kp, ki = FW.heading_kp, FW.heading_ki
    pi = LtiStage.from_matrices([[1.0]], [1.0], [ki * T], kp + ki * T)
    plain, ss = golden_runs(FW), golden_runs(dataclasses.replace(FW, heading_controller=pi))
    for name in plain:
        np.testing.assert_allclose(ss[name], plain[name], rtol=0, atol=1e-12, err_msg=name)   # measured 1e-15


def test_state_space_controller_keeps_the_clamp_and_the_sign():
    """A static K = 50 on a 1 rad heading step: the first increment −50 is clamped to −value_max, the
    correction is +clamp (e = yaw − setpoint < 0). Afterwards the incremental form only adds 50 Δe: a K
    without integral action keeps the offset the clamp left (firmware.py states this)."""
    spec = ManoeuvreSpec(name="step", duration=0.3, heading=Profile.ramp(0.05, 0.05, 0.0, 1.0))
    fw = dataclasses.replace(FW, heading_controller=LtiStage(d=50.0))
    traj = simulate(PlantParams.nominal(), fw, SensorParams(), FloorMap(), spec, seed=0)
    k = int(np.argmax(traj.heading_setpoint > 0.5))
    assert traj.heading_saturated[0, k] and not traj.heading_saturated[0, :k].any()
    assert traj.heading_output[0, k] == pytest.approx(FW.heading_clamp, rel=1e-12)
    np.testing.assert_allclose(np.diff(traj.heading_output[0, k:k + 6]),
                               -50.0 * np.diff(traj.psi_measured[0, k:k + 6]), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("kwargs", [dict(a=((1.0,),), b=(1.0, 2.0), c=(1.0,)),
                                    dict(a=((1.0, 0.0),), b=(1.0,), c=(1.0,)),
                                    dict(d=float("nan"))])
def test_bad_stage_is_named(kwargs):
    with pytest.raises(BadInputError, match="LtiStage"):
        LtiStage(**kwargs)
