"""The rigorous sampled-data cover: closed form, box verdicts against independent numerics, reporting."""

import math

import numpy as np
import pytest
from flint import arb

from robust_pi.io.fork_map import limit_workers

from robust_pi.uncertain.weighting.cover import CoverStatus
from robust_pi.uncertain.proofs.sampled import sampled_response
from robust_pi.uncertain.proofs.sampled_claim import constants_of, with_sampled_claim
from robust_pi.uncertain.proofs.sampled_proof import check_box, delay_pieces, prove_sampled_cover
from robust_pi.uncertain.proofs.sampled_terms import shifted, true_numerator, unit_q
from robust_pi.uncertain.plant.discrete import discretise

TC = 0.005


def _complex(ball) -> complex:
    return complex(float(ball.real.mid()), float(ball.imag.mid()))


def test_closed_form_equals_the_matrix_exponential_model(plant):
    """N_t of sampled_terms.py reproduces sampled.py (expm) to 1e-9, with and without extra lag."""
    d = discretise(plant, TC, prove_sampled=False)
    k = constants_of(d)
    rng = np.random.default_rng(3)
    for _ in range(40):
        tau, tau_x, T = rng.uniform(0.01, 0.05), rng.choice([0.0, rng.uniform(1e-4, 0.008)]), rng.uniform(0, 0.02)
        w = rng.uniform(0.1, math.pi / TC)
        m = math.floor(T / TC)
        q = unit_q(arb(w * TC))
        nt = true_numerator(q, arb(tau), arb((m + 1) * TC - T), None if tau_x == 0.0 else arb(tau_x), k)
        qc = _complex(q)
        closed = qc ** (m + 1) * _complex(nt) / ((1 - qc) * (1 - math.exp(-TC / tau) * qc))
        assert abs(closed / sampled_response(tau, tau_x, T, TC, np.array([w]))[0] - 1) < 1e-9


def test_delay_pieces_cover_the_range_exactly():
    pieces = delay_pieces(0.0037, 0.0151, TC)
    assert [m for m, _, _ in pieces] == [0, 1, 2, 3]
    for m, g_lo, g_hi in pieces:
        assert 0.0 <= g_lo <= g_hi <= TC
    assert (1 * TC - pieces[0][2]) <= 0.0037 and 4 * TC - pieces[-1][1] >= 0.0151


def _need_and_weight(d, weight, w, tau, tau_x, T):
    true = sampled_response(tau, tau_x, T, TC, np.array([w]))[0]
    a, c = d.curve(d.delta_for_tau(tau))
    z = np.exp(1j * w * TC)
    model = TC * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-d.delay_samples)
    reference = TC * z ** (-d.delay_samples) / (z - 1)   # rate-additive form (rate_error.py), written out here
    creep = d.continuous.creep
    need = ((1 + creep) * abs(true - model) + creep * abs(model)) / abs(reference)
    return need, abs(weight.response(np.array([w]))[0])


def test_box_verdicts_agree_with_independent_numerics(plant):
    """Small random boxes (some with tau_x from 0): 'proven' boxes hold at random inner points,
    'refuted' boxes fail at their centre (sampled.py, matrix exponentials)."""
    d = discretise(plant, TC, prove_sampled=False)
    k, rng = constants_of(d), np.random.default_rng(11)
    verdicts = set()
    for i in range(60):
        weight = d.weight.scaled(rng.choice([0.02, 0.1, 1.0]))  # the rate form leaves wide slack near Nyquist
        theta, tau, g = rng.uniform(0.05, 3.1), rng.uniform(0.011, 0.049), rng.uniform(0.0002, 0.0048)
        m = int(rng.integers(1, 3))
        box = [(theta, theta + 1e-3), (tau, tau + 1e-4), (g, g + 1e-5)]
        box.append((0.0, 1e-5) if i % 3 == 0 else (0.004, 0.004 + 1e-5))
        verdict = check_box(tuple(box), m, k, weight, d.continuous.creep)
        verdicts.add(verdict if isinstance(verdict, str) else "split")
        points = [[lo + rng.uniform() * (hi - lo) for lo, hi in box] for _ in range(5)]
        if verdict == "refuted":
            points = [[0.5 * (lo + hi) for lo, hi in box]]
            points[0][3] = 0.0 if box[3][0] == 0.0 else points[0][3]
        for th, ta, gg, tx in points:
            need, have = _need_and_weight(d, weight, th / TC, ta, tx, (m + 1) * TC - gg)
            if verdict == "proven":
                assert need < have
            elif verdict == "refuted":
                assert need > have
    assert {"proven", "refuted"} <= verdicts


def test_shift_by_negative_powers_is_the_inverse():
    q = unit_q(arb(0.7))
    assert abs(_complex(shifted(shifted(arb(1) + 0j * q, q, 3), q, -3)) - 1) < 1e-12


def test_budget_exhaustion_is_reported_as_undecided_pieces(plant):
    """With a tiny box budget nothing is claimed: every frequency piece is marked only sampled."""
    d = discretise(plant, TC, prove_sampled=False)
    proof = with_sampled_claim(d.cover, d, d.weight, bands=4, band_boxes=20, max_boxes=200)
    assert proof.sampled_data_status is CoverStatus.UNDECIDED and not proof.fully_proven
    assert proof.proven  # the envelope part is unaffected
    assert proof.sampled_data_pieces and not any(p.proven for p in proof.sampled_data_pieces)
    assert proof.sampled_data_pieces[0].lo == 0.0 and proof.sampled_data_pieces[-1].hi >= math.pi / TC
    assert "tau_x in [0, 0.008]" in proof.sampled_data_region


@pytest.mark.parametrize("scale, budget", [(1.0, dict(bands=8, band_boxes=400, max_boxes=1500)),
                                           (0.02, dict(bands=8, band_boxes=400, max_boxes=20_000))])
def test_bands_on_two_workers_give_the_serial_result(plant, scale, budget):
    """The bands decided in worker processes give the result, box count, open bands and witness
    included, of the bands decided one after the other (a budget-limited and a refuted case)."""
    d = discretise(plant, TC, prove_sampled=False)
    weight = d.weight.scaled(scale)
    args = dict(tau=(plant.tau.lo, plant.tau.hi), delay=(plant.delay_lo, plant.delay_hi),
                tau_x_max=plant.neglected_lag, creep=plant.creep, **budget)
    with limit_workers(1):
        serial = prove_sampled_cover(weight, constants_of(d), **args)
    parallel = prove_sampled_cover(weight, constants_of(d), **args)
    assert parallel == serial
    assert (serial.witness is not None) == (scale < 1.0)
    assert serial.witness is not None or serial.open_theta


def test_the_screened_plant_with_its_claim_is_the_proven_discretisation():
    """identify.with_sampled_proof (the grid-only plant plus the rigorous claim) gives what
    discretise with the proof gives, weight and cover proof included (a narrow plant: a short proof)."""
    from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
    from robust_pi.uncertain.identification.identify import with_sampled_proof
    from robust_pi.uncertain.plant.parameters import UncertainParameter
    from robust_pi.uncertain.weighting.weights import ContinuousWeight

    narrow = UncertainHeadingPlant(
        k=UncertainParameter(name="k", nominal=0.95, lo=0.9, hi=1.0, unit="1"),
        tau=UncertainParameter(name="tau", nominal=0.0205, lo=0.02, hi=0.021, unit="s"),
        delay_lo=0.005, delay_hi=0.0055, neglected_lag=0.001, weight=ContinuousWeight(b1=0.03, b0=0.01, a1=0.012))
    proven = discretise(narrow, TC)
    assert proven.cover.sampled_data_status is not None
    assert with_sampled_proof(narrow, discretise(narrow, TC, prove_sampled=False)) == proven
