"""The class misfit as a relative block (robust_pi.tuning.split_misfit) and the joint cover test (claim (**) of robust_pi.uncertain.proofs.sampled_proof).

Fast: the LFT with the relative channel is R_a (1 + W_r Delta_r) + W_d Delta_c (checked against the
closed-form ZOH model, linear and rational pole maps), and the joint box test agrees with
sampled_proof.check_box for W_r = 0 and with independent numerics (matrix exponentials) otherwise.
"""

import dataclasses

import numpy as np
import pytest

from robust_pi.tuning.split_misfit import SplitMisfitPlant, add_relative_channel
from robust_pi.uncertain.plant.discrete import discretise
from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.plant.pole_map import RationalPoleMap
from robust_pi.uncertain.proofs.sampled_claim import constants_of
from robust_pi.uncertain.proofs.sampled_proof import check_box
from robust_pi.uncertain.weighting.weights import ContinuousWeight, DiscreteWeight
from sampled_need import need_and_cover

TC = 0.005


@pytest.fixture
def disc():
    """k in [0.7, 1.06], tau in [10, 50] ms, T in [5, 15] ms, class misfit 0.1 (docs/math.md §reference-prototype)."""
    plant = UncertainHeadingPlant(
        k=UncertainParameter(name="k", nominal=0.95, lo=0.70, hi=1.06, unit="1"),
        tau=UncertainParameter(name="tau", nominal=0.02, lo=0.01, hi=0.05, unit="s"),
        delay_lo=0.005, delay_hi=0.015, neglected_lag=0.008, creep=0.1,
        weight=ContinuousWeight(b1=0.03, b0=0.11, a1=0.012))
    return discretise(plant, TC, weight=DiscreteWeight(num=(0.2, -0.1), den=(-0.3,), dt=TC))


def _upper_lft(lft, delta, z):
    """F_u(M(z), Delta) from the state-space data at one point z (complex Delta allowed)."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (lft.A, lft.B, lft.C, lft.D))
    M = C @ np.linalg.solve(z * np.eye(A.shape[0]) - A, B) + D
    m = delta.shape[0]
    M11, M12, M21, M22 = M[:m, :m], M[:m, m:], M[m:, :m], M[m:, m:]
    return (M22 + M21 @ delta @ np.linalg.solve(np.eye(m) - M11 @ delta, M12))[0, 0]


def _model(disc, dk, da, z):
    """k G_ref R_a from discrete.py's closed form (the model at delta_k, delta_a)."""
    a, c = disc.curve(da)
    return disc.k.value(dk) * TC * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-disc.delay_samples)


def _ref(disc, dk, z):
    return disc.k.value(dk) * TC * z ** (-disc.delay_samples) / (z - 1)


@pytest.mark.parametrize("w_r", [DiscreteWeight(num=(0.1,), den=(), dt=TC),
                                 DiscreteWeight(num=(0.3, -0.2), den=(-0.5,), dt=TC)])
@pytest.mark.parametrize("dk, da, dc, dr", [(0.3, 0.5, 0.0, 0.7), (-1.0, -1.0, 0.4 - 0.3j, -0.5j),
                                            (1.0, 1.0, -0.9, 0.9 + 0.1j), (0.0, 0.2, 0.6j, 0.0)])
def test_relative_channel_is_the_model_times_one_plus_w_r_delta(disc, w_r, dk, da, dc, dr):
    lft = add_relative_channel(disc.lft(), w_r, TC)
    assert lft.ninputs == disc.lft().ninputs + 1 and lft.noutputs == disc.lft().noutputs + 1
    for w in (0.01, 1.0, 15.0, 200.0, 620.0):
        z = np.exp(1j * w * TC)
        got = _upper_lft(lft, np.diag(np.array([dk, da, da, dc, dr], dtype=complex)), z)
        r = w_r.response(np.array([w]))[0]
        d = disc.weight.response(np.array([w]))[0]
        want = _model(disc, dk, da, z) * (1 + r * dr) + _ref(disc, dk, z) * d * dc
        assert abs(got - want) <= 1e-9 * abs(want)


def test_rational_map_substitutes_the_pole_after_the_relative_channel(disc):
    c = 0.1
    split = SplitMisfitPlant(base=disc, relative=DiscreteWeight(num=(c,), den=(), dt=TC), misfit=c, form="relative",
                             pole_map=RationalPoleMap.of(disc.pole))
    assert split.blocks == [[-1, 0], [-4, 0], [1, 1], [1, 1]]
    assert split.delta_names == ("k", "pole", "pole", "pole", "pole", "unmodelled", "misfit")
    for dk, d, dc, dr in [(0.2, -0.6, 0.3j, 0.8), (-1.0, 1.0, -0.5, -1.0)]:
        phi = split.pole_map.phi(d)
        for w in (0.1, 12.0, 400.0):
            z = np.exp(1j * w * TC)
            got = _upper_lft(split.lft(), np.diag(np.array([dk, d, d, d, d, dc, dr], dtype=complex)), z)
            want = (_model(disc, dk, phi, z) * (1 + c * dr)
                    + _ref(disc, dk, z) * disc.weight.response(np.array([w]))[0] * dc)
            assert abs(got - want) <= 1e-9 * abs(want)
    assert split.summary()["blocks"] == split.blocks and split.summary()["relative"]["creep"] == c


def test_joint_box_test_without_relative_weight_is_the_rate_additive_one(disc):
    k, rng = constants_of(disc), np.random.default_rng(3)
    zero = DiscreteWeight(num=(0.0,), den=(), dt=TC)
    for _ in range(30):
        theta, tau, g = rng.uniform(0.05, 3.1), rng.uniform(0.011, 0.049), rng.uniform(0.0002, 0.0048)
        box = ((theta, theta + 1e-3), (tau, tau + 1e-4), (g, g + 1e-5), (0.004, 0.004 + 1e-5))
        weight = disc.weight.scaled(float(rng.choice([0.05, 0.3, 2.0])))
        m = int(rng.integers(1, 3))
        assert check_box(box, m, k, weight, disc.continuous.creep, weight_r=zero) == check_box(
            box, m, k, weight, disc.continuous.creep)


def test_joint_box_verdicts_agree_with_independent_numerics(disc):
    """'proven' boxes hold at random inner points and 'refuted' ones fail at their centre, with W_r != 0."""
    k, rng = constants_of(disc), np.random.default_rng(5)
    verdicts = set()
    for i in range(60):
        w_d = disc.weight.scaled(float(rng.choice([0.01, 0.1, 1.0])))
        w_r = DiscreteWeight(num=(float(rng.choice([0.05, 0.2, 0.6])), -0.02), den=(-0.1,), dt=TC)
        theta, tau, g = rng.uniform(0.05, 3.1), rng.uniform(0.011, 0.049), rng.uniform(0.0002, 0.0048)
        m = int(rng.integers(1, 3))
        box = [(theta, theta + 1e-3), (tau, tau + 1e-4), (g, g + 1e-5)]
        box.append((0.0, 1e-5) if i % 3 == 0 else (0.004, 0.004 + 1e-5))
        verdict = check_box(tuple(box), m, k, w_d, disc.continuous.creep, weight_r=w_r)
        verdicts.add(verdict if isinstance(verdict, str) else "split")
        points = [[lo + rng.uniform() * (hi - lo) for lo, hi in box] for _ in range(5)]
        if verdict == "refuted":
            points = [[0.5 * (lo + hi) for lo, hi in box]]
            points[0][3] = 0.0 if box[3][0] == 0.0 else points[0][3]
        for th, ta, gg, tx in points:
            need, cover = need_and_cover(disc, w_r, w_d, th / TC, ta, tx, (m + 1) * TC - gg)
            if verdict == "proven":
                assert need < cover
            elif verdict == "refuted":
                assert need > cover
    assert {"proven", "refuted"} <= verdicts


def test_membership_charges_a_relative_misfit_to_the_relative_block(disc):
    """A response equal to the model times (1 + 0.9 c) is in the split set with a tiny W_d, and not
    in the rate-additive family with the same W_d alone (robust_pi.uncertain.identification.membership)."""
    from robust_pi.tuning.split_misfit import membership_ratios
    from robust_pi.uncertain.identification.membership import membership_ratios as rate_additive_ratios

    c = 0.1
    tiny = disc.weight.scaled(0.01)
    base = dataclasses.replace(disc, weight=tiny)
    split = SplitMisfitPlant(base=base, relative=DiscreteWeight(num=(c,), den=(), dt=TC), misfit=c, form="relative")
    omega = np.array([2.0, 12.6, 25.1, 60.0])
    z = np.exp(1j * omega * TC)
    G = (_model(disc, 0.2, -0.3, z) * (1 + 0.9 * c * np.exp(1j * omega / 10)))[None, :]
    assert membership_ratios(split, omega, G)[0] <= 1.0
    assert rate_additive_ratios(base, omega, G)[0] > 1.0
    outside = (_model(disc, 0.2, -0.3, z) * (1 + 3 * c * np.exp(1j * omega / 10)))[None, :]
    assert membership_ratios(split, omega, outside)[0] > 1.0
