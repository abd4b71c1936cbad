"""The cover proof: designed weights are proven, 5 % smaller ones are rejected, the envelope is sound."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robust_pi.uncertain.proofs.bisection import continuous_response, prove_on_interval
from robust_pi.uncertain.weighting.cover import CoverStatus, Envelope, prove_continuous_cover
from robust_pi.uncertain.weighting.design import design_continuous_weight, prove_discrete_cover, sampled_errors
from robust_pi.uncertain.weighting.weights import ContinuousWeight
from robust_pi.uncertain.plant.discrete import discretise

#: Delay deviation and neglected lag of docs/math.md §reference-prototype (T in [5, 15] ms, contact pole <= 8 ms).
ENVELOPE = Envelope(delay_deviation=0.015, neglected_lag=0.008)


@given(w=st.floats(1e-3, 1e5), dT=st.floats(-0.015, 0.015), tau_x=st.floats(0.0, 0.008))
@settings(max_examples=300, deadline=None)
def test_envelope_bounds_every_admissible_error(w, dT, tau_x):
    error = abs(np.exp(-1j * w * dT) / (1 + 1j * w * tau_x) - 1)
    assert error <= ENVELOPE.value(w) * (1 + 1e-12) + 1e-15


def test_designed_weight_is_proven_and_smaller_one_rejected():
    weight, proof = design_continuous_weight(ENVELOPE)
    assert proof.status is CoverStatus.PROVEN and proof.method == "sturm-fmpq"
    assert all(p.proven for p in proof.pieces) and proof.pieces[-1].hi is None  # up to w = inf
    assert 0.0 < proof.margin < 0.05
    smaller = prove_continuous_cover(weight.scaled(0.95), ENVELOPE)
    assert smaller.status is CoverStatus.REFUTED
    w = smaller.witness
    assert abs(weight.scaled(0.95).response(w)) < ENVELOPE.value(w)


def test_sturm_proof_agrees_with_independent_interval_bisection():
    weight, _ = design_continuous_weight(ENVELOPE)
    for factor, expected in ((1.0, True), (0.95, False)):
        result = prove_on_interval(continuous_response(weight.scaled(factor)), 0.0, 1e4, ENVELOPE)
        assert result.proven is expected


def test_reference_grid_weight_is_not_proven_against_the_envelope():
    """The prototype's grid-fitted W_m (docs/math.md §reference-prototype) = (0.0155 s + 0.01)/(0.0062 s + 1), dT in [-2.5, 7.5] ms, tau_x <= 8 ms."""
    proof = prove_continuous_cover(ContinuousWeight(b1=0.0155, b0=0.01, a1=0.0062),
                                   Envelope(delay_deviation=0.0075, neglected_lag=0.008))
    assert proof.status is CoverStatus.REFUTED


def test_delay_weight_trap():
    """theta s/(theta s/2 + 1) under-bounds |e^{-jw theta} - 1| by ~18 % near w theta = 2.57."""
    theta = 0.01
    w = np.linspace(1.0, 2000.0, 20001)
    true = np.abs(np.exp(-1j * w * theta) - 1)
    naive = np.abs(theta * 1j * w / (theta * 1j * w / 2 + 1))
    worst = np.argmin(naive / true)
    assert naive[worst] / true[worst] == pytest.approx(1 / 1.216, abs=0.01)
    assert w[worst] * theta == pytest.approx(2.57, abs=0.05)
    weight, proof = design_continuous_weight(Envelope(delay_deviation=theta, neglected_lag=0.0))
    assert proof.proven and np.all(np.abs(weight.response(w)) >= true)


def test_discrete_cover(plant):
    d = discretise(plant, 0.005, prove_sampled=False)
    proof = d.cover
    assert proof.proven and proof.method == "arb-bisection"
    assert proof.sampled_data_status is None and not proof.fully_proven  # not attempted: not claimed
    assert proof.envelope.delay_deviation == pytest.approx(0.005)
    assert proof.sampled_data_ratio <= 1 / 1.05
    sampled = sampled_errors(d)
    # 5 % below the smallest scale the envelope allows (proof.margin: measured slack): refuted
    smaller = prove_discrete_cover(d.weight.scaled(0.95 / (1 + proof.margin)), proof.envelope, sampled)
    assert smaller.status is CoverStatus.REFUTED
    assert smaller.sampled_data_ratio > 1.0
    assert abs(d.weight.response(math.pi / 0.005)[()]) > 2.0


@given(w=st.floats(1e-3, 1e5), dT=st.floats(-0.005, 0.005), tau_x=st.floats(0.0, 0.004),
       eps_re=st.floats(-1, 1), eps_im=st.floats(-1, 1))
@settings(max_examples=300, deadline=None)
def test_envelope_with_creep_bounds_every_admissible_error(w, dT, tau_x, eps_re, eps_im):
    envelope = Envelope(delay_deviation=0.005, neglected_lag=0.004, creep=0.2)
    eps = complex(eps_re, eps_im)
    eps = eps / max(1.0, abs(eps)) * 0.2
    x = np.exp(-1j * w * dT) / (1 + 1j * w * tau_x)
    assert abs(x * (1 + eps) - 1) <= envelope.value(w) * (1 + 1e-12) + 1e-15


def test_creep_weight_proven_and_smaller_one_rejected():
    envelope = Envelope(delay_deviation=0.005, neglected_lag=0.004, creep=0.2)
    weight, proof = design_continuous_weight(envelope)
    assert proof.proven and weight.b0 > 0.2
    assert prove_continuous_cover(weight.scaled(0.95), envelope).status is CoverStatus.REFUTED
    assert prove_on_interval(continuous_response(weight), 0.0, 1e4, envelope).proven


def test_discrete_weight_covers_sampled_error_off_the_design_grid(plant):
    """Random (tau, T, tau_x, w), independent of the design grid: the rate error |G_d - G_a|/|G_ref|
    (discrete.py's rate-additive form, G_ref = Tc z^-n/(z - 1)) is below |W_d| (evidence, not proof)."""
    from robust_pi.uncertain.proofs.sampled import sampled_responses

    d = discretise(plant, 0.005, prove_sampled=False)
    rng = np.random.default_rng(7)
    cases = [(rng.uniform(0.01, 0.05), rng.uniform(0.0, 0.008), rng.uniform(0.005, 0.015)) for _ in range(200)]
    omega = np.sort(rng.uniform(1e-2, np.pi / 0.005, 300))
    z = np.exp(1j * omega * 0.005)
    true = sampled_responses(cases, 0.005, omega)
    weight = np.abs(d.weight.response(omega))
    for (tau, _, _), response in zip(cases, true):
        a, c = d.curve(d.delta_for_tau(tau))
        model = 0.005 * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-d.delay_samples)
        reference = 0.005 * z ** (-d.delay_samples) / (z - 1)
        assert np.all(np.abs(response - model) / np.abs(reference) < weight)
