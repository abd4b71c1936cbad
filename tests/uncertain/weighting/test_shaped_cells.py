"""Lag-shaped rate-additive weights (shaped.py) and the tau partition of the identified set (cells.py)."""

import math

import numpy as np
import pytest

from robust_pi.uncertain.weighting.cells import _at_edge
from robust_pi.uncertain.identification.fits import RunFit
from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.weighting.shaped import lag_shape
from robust_pi.uncertain.weighting.weights import ContinuousWeight
from robust_pi.uncertain.plant.discrete import discretise

TC = 0.005


def slow_plant(creep: float = 0.12) -> UncertainHeadingPlant:
    """A slow wheel-loop cell like the heavy corner's: k 1.10-1.17, tau 120-160 ms, T 4-7 ms."""
    return UncertainHeadingPlant(
        k=UncertainParameter(name="k", nominal=1.13, lo=1.10, hi=1.17, unit="1"),
        tau=UncertainParameter(name="tau", nominal=0.14, lo=0.12, hi=0.16, unit="s"),
        delay_lo=0.004, delay_hi=0.007, neglected_lag=0.0, creep=creep,
        weight=ContinuousWeight(b1=0.03, b0=0.2, a1=0.012))


def test_lag_shape_unit_dc_and_nyquist_gain():
    tau_s = 0.1
    p = math.exp(-TC / tau_s)
    w = lag_shape(tau_s, TC)
    assert abs(w.response(np.array([0.0]))[0] - 1.0) < 1e-12
    assert abs(abs(w.response(np.array([math.pi / TC]))[0]) - (1 - p) / (1 + p)) < 1e-12


def test_edge_value_interpolates_between_tau_consecutive_plants():
    fits = [RunFit(k=0.9, tau=0.05, delay=0.002, residual=0.0), RunFit(k=1.1, tau=0.15, delay=0.006, residual=0.0),
            RunFit(k=1.0, tau=0.01, delay=0.003, residual=0.0)]
    assert _at_edge(fits, 0.10, "k") == [pytest.approx(1.0)]
    assert _at_edge(fits, 0.10, "delay") == [pytest.approx(0.004)]
    assert _at_edge(fits, 0.05, "k") == [pytest.approx(0.9)]
    assert _at_edge(fits, 0.2, "k") == []


@pytest.mark.slow
def test_shaped_weight_is_proven_and_covers_the_sampled_need_off_grid():
    """The shaped W_d of a slow cell: sampled-data cover PROVEN; on random (tau, T, w) off the design
    grid the rate need ((1 + c)|G_d - G_a| + c|G_a|)/|G_ref| is below |W_d|; and near crossover it is
    smaller than the unshaped weight (what the shape is for)."""
    from robust_pi.uncertain.weighting.cover import CoverStatus
    from robust_pi.uncertain.plant.rate_error import rate_need, reference_response
    from robust_pi.uncertain.proofs.sampled import sampled_responses

    plant = slow_plant()
    d = discretise(plant, TC, shaped=True)
    assert d.cover.sampled_data_status is CoverStatus.PROVEN and d.cover.fully_proven
    rng = np.random.default_rng(11)
    cases = [(rng.uniform(0.12, 0.16), 0.0, rng.uniform(0.004, 0.007)) for _ in range(120)]
    omega = np.sort(rng.uniform(1e-2, np.pi / TC, 300))
    z = np.exp(1j * omega * TC)
    weight = np.abs(d.weight.response(omega))
    reference = reference_response(omega, TC, d.delay_samples)
    for (tau, _, _), response in zip(cases, sampled_responses(cases, TC, omega)):
        a, c = d.curve(d.delta_for_tau(tau))
        model = TC * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-d.delay_samples)
        assert np.all(rate_need(response, model, reference, plant.creep) < weight)
    unshaped = discretise(plant, TC, prove_sampled=False)
    crossover = np.array([10.0, 15.0, 25.0])
    assert np.all(np.abs(d.weight.response(crossover)) < 0.8 * np.abs(unshaped.weight.response(crossover)))
