"""The μ worst case of a non-robust hand-tuned PI, replayed in the nonlinear slip plant."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from robust_pi.errors import BadInputError
from robust_pi.scenario import default_scenario_path, load_scenario
from robust_pi.validation.replay import ReplayTarget, replay_worst_case
from robust_pi.validation.replay_linear import physical_values
from robust_pi.validation.replay_realise import GYRO_SCALE, step_fits, with_values
from robust_pi.uncertain.plant.parameters import UncertainParameter

T = 0.005
KP, KI = 28.57, 1200.0          # hand-tuned: the SIMC Kp with ~6x its integral gain (fast offset removal)
REFERENCE = (10.0, 20.0)        # a gentle PI, mu ~ 0.92 on the identified set


def _plant():
    return SimpleNamespace(k=UncertainParameter(name="k", nominal=0.94, lo=0.79, hi=1.05, unit="1"),
                           tau=UncertainParameter(name="tau", nominal=0.015, lo=0.004, hi=0.086, unit="s"))


def test_normalised_deltas_map_to_the_range_ends_and_the_discrete_pole():
    p = _plant()
    assert physical_values(p, T, -1.0, -1.0) == pytest.approx((0.79, 0.004), rel=1e-12)
    assert physical_values(p, T, 1.0, 1.0) == pytest.approx((1.05, 0.086), rel=1e-12)
    k, tau = physical_values(p, T, 0.3, 0.2)
    a_lo, a_hi = math.exp(-T / 0.004), math.exp(-T / 0.086)
    assert math.exp(-T / tau) == pytest.approx(0.5 * (a_lo + a_hi) + 0.1 * (a_hi - a_lo), rel=1e-12)
    assert k == pytest.approx(0.92 + 0.13 * 0.3, rel=1e-12)
    with pytest.raises(BadInputError):
        physical_values(p, T, 0.0, 1.5)


def test_gyro_scale_error_scales_the_identified_gain_only():
    scenario = load_scenario(default_scenario_path())
    draw = with_values(scenario, 2, {GYRO_SCALE: [0.0, 0.02]})
    nominal, scaled = step_fits(scenario, draw, seed=0)
    # same seed: noise and bias cancel in the step-minus-reference difference, so y scales by 1 + e
    assert scaled.k / nominal.k == pytest.approx(1.02, rel=1e-6)
    assert scaled.tau == pytest.approx(nominal.tau, rel=1e-6)


def _loop_response(scenario, omega):
    """M(e^{jωT}) of the robust-stability loop, closed here (independently of replay.py)."""
    from robust_pi.tuning.genplant import lower_lft, pi_controller
    from robust_pi.tuning.loop import adapt_uncertain_plant
    from robust_pi.uncertain import identified_plant

    loop = adapt_uncertain_plant(identified_plant(scenario, runs=16, seed=0, corners=False), T)
    M = lower_lft(loop.lft, pi_controller(KP, KI, T), n_meas=1, n_ctrl=1)
    z = np.exp(1j * omega * T)
    return np.asarray(M.C) @ np.linalg.solve(z * np.eye(M.nstates) - np.asarray(M.A), np.asarray(M.B)) + M.D


def _check_witness(scenario, w):
    """det(I − M(e^{jωT}) Δ*) = 0 re-checked on a loop closed here, σ̄(Δ*) = 1/μ_lower < 1."""
    Mw = _loop_response(scenario, w.frequency)
    assert abs(np.linalg.det(np.eye(Mw.shape[0]) - Mw @ w.perturbation)) < 1e-8
    assert np.linalg.norm(w.perturbation, 2) == pytest.approx(1.0 / w.mu_lower, rel=1e-6)


@pytest.mark.slow
def test_non_robust_pi_worst_case_degrades_the_nonlinear_split_friction_launch():
    scenario = load_scenario(default_scenario_path())
    run = dict(manoeuvre="split-friction-launch", seed=0, reference=REFERENCE)
    full = replay_worst_case(scenario, KP, KI, target=ReplayTarget.WITNESS, **run)
    w = full.witness
    half = replay_worst_case(scenario, KP, KI, target=ReplayTarget.WITNESS, scale=0.5 * w.mu_lower, **run)
    real_only = replay_worst_case(scenario, KP, KI, target=ReplayTarget.WITNESS_REAL, **run)
    box = replay_worst_case(scenario, KP, KI, target=ReplayTarget.REAL_BOX, **run)
    assert w.mu_lower > 2.0                    # certified as failing: a destabilising Δ well inside the set
    _check_witness(scenario, w)
    with pytest.raises(BadInputError):        # the reference is robust: nothing inside the set to replay
        replay_worst_case(scenario, *REFERENCE, **run)
    with pytest.raises(BadInputError, match="scale"):   # beyond the identified set
        replay_worst_case(scenario, KP, KI, scale=1.01 * w.mu_lower, **run)
    for r in (full, half, real_only, box):
        assert not r.nominal.unstable and not r.reference_nominal.unstable
    for r in (real_only, box):
        assert not r.complex_replayed and r.heading_filter is None and "NOT replayed" in r.summary
    # the full witness: Δ_c(z) interpolates δ_c* with its own norm, and with the witness's real part the
    # LFT loop closed by the PI has a pole on the unit circle at ω* (to rounding)
    period = float(scenario.firmware.control_period.value)
    i = full.interpolant
    assert full.complex_replayed and "Complex block replayed" in full.summary
    assert abs(i.response([w.frequency])[0] - w.delta_c) < 1e-12 and i.hinf_norm == pytest.approx(abs(w.delta_c))
    assert full.model_pole_distance < 1e-9 and full.model_radius == pytest.approx(1.0, abs=1e-9)
    f_star = full.heading_filter.response([w.frequency], period)[0]
    assert abs(f_star - (1.0 + w.weight_gain)) < 1e-12        # F(e^{jω*T}) = 1 + W_d δ_c*/R_a, as reported
    # the real part is realised closely (k by the gyro-scale trim, tau by the search) ...
    real = full.realisation
    assert abs(real.achieved_k / real.target_k - 1.0) < 0.01
    assert abs(math.log(real.achieved_tau / real.target_tau)) < 0.15
    # ... so the replayed linear loop is as marginal as the witness (rho = 1 at the targets), while the
    # real part alone leaves it stable
    assert abs(full.linear_radius_replayed - 1.0) < 0.01
    assert real_only.linear_radius_replayed < 1.0
    # nonlinear launch, the witness itself (marginal by construction, so its nonlinear outcome depends on
    # the realisation's small misfit; measured 2026-12-15: IAE x1.71 vs x1.13 for the reference at a80efb6,
    # x14.6 vs x0.36 at 8234371): worse than nominal and than what the same perturbation does to the
    # reference, with a sustained oscillation at the witness's mode
    assert full.iae_ratio > full.reference_iae_ratio and full.iae_ratio > 1.2
    assert full.worst.tail_rms_deg > 2.0 * full.nominal.tail_rms_deg
    assert 0.5 < full.worst.tail_frequency / w.frequency < 1.5   # not the reference's slow mode (~5 rad/s)
    # half-way to the set's boundary along the witness's ray (|t Δ*| = 0.5, still a member of the identified
    # set): linearly unstable, and the launch oscillates beyond the 0.5 deg settling band for the whole run,
    # far beyond what the same perturbation does to the reference (measured: IAE x15.6 vs x0.35, RMS 2.8 deg)
    assert half.model_radius > 1.0 and half.linear_radius_replayed > 1.0
    assert half.worst.settling_time_s >= 0.95 * scenario.manoeuvre("split-friction-launch").duration
    assert half.iae_ratio > 5.0 * half.reference_iae_ratio and half.iae_ratio > 5.0
    assert half.worst.peak_heading_deg > 3.0 * half.nominal.peak_heading_deg
    assert half.worst.tail_rms_deg > 10.0 * max(half.nominal.tail_rms_deg, half.reference_worst.tail_rms_deg)
    # the real part alone does not degrade the launch (measured IAE x1.02)
    assert real_only.iae_ratio < 2.0 and real_only.worst.tail_rms_deg < 3.0 * real_only.nominal.tail_rms_deg
    # the real-parameter worst plant of the box: linearly unstable even as (approximately) realised,
    # and a degradation far beyond what the same parameter change does to the robust reference PI
    assert box.linear_radius_nominal < 1.0 < box.linear_radius_replayed
    assert box.iae_ratio > 5.0 * box.reference_iae_ratio
    assert box.worst.peak_heading_deg > 3.0 * box.nominal.peak_heading_deg
    assert box.realisation.achieved_tau > 2.0 * real_only.realisation.achieved_tau
    # ... and on its ray a real Δ inside the set (t < 1, Δ_c = 0) puts a loop pole on the unit circle
    v = box.real_witness
    assert v is not None and 0.0 < v.scale < 1.0
    d = v.scale * np.array([v.delta_k, v.delta_pole, v.delta_pole, 0.0])
    Mv = _loop_response(scenario, v.frequency)
    assert abs(np.linalg.det(np.eye(4) - Mv @ np.diag(d))) < 1e-8
