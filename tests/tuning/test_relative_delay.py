"""The delay's error carried relative too (robust_pi.tuning.relative_delay): design, raise loop, cache, refutation.

Fast: the designed (W_r, W_d) covers the sampled-data need with the design's headroom on its grid and, at
fresh random parameter points off that grid, covers it at all; the claim (**) refutes a pair scaled below
the need (a rigorous witness, checked with independent numerics) and proves the designed pair on a low band;
the raise loop raises the weight that dominates an open band and re-decides only the open bands; a proven
pair round-trips through the disk cache, and an entry whose weights are not the designed ones is refused.
"""

import dataclasses

import numpy as np
import pytest

from robust_pi.tuning import relative_delay as rd
from robust_pi.uncertain.plant.discrete import discretise
from robust_pi.uncertain.plant.heading import UncertainHeadingPlant
from robust_pi.uncertain.plant.parameters import UncertainParameter
from robust_pi.uncertain.proofs.sampled_proof import SampledProofResult, band_edges
from robust_pi.uncertain.weighting.weights import ContinuousWeight, DiscreteWeight
from sampled_need import need_and_cover

TC = 0.005


@pytest.fixture(scope="module")
def disc():
    """k in [0.7, 1.06], tau in [10, 50] ms, T in [5, 15] ms, lag 8 ms, class misfit 0.1 (docs/math.md §relative-delay)."""
    plant = UncertainHeadingPlant(
        k=UncertainParameter(name="k", nominal=0.95, lo=0.70, hi=1.06, unit="1"),
        tau=UncertainParameter(name="tau", nominal=0.02, lo=0.01, hi=0.05, unit="s"),
        delay_lo=0.005, delay_hi=0.015, neglected_lag=0.008, creep=0.1,
        weight=ContinuousWeight(b1=0.03, b0=0.11, a1=0.012))
    return discretise(plant, TC, weight=DiscreteWeight(num=(0.2, -0.1), den=(-0.3,), dt=TC))


@pytest.fixture(scope="module")
def pair(disc):
    return rd.design_pair(disc)


def test_high_pass_is_gamma_at_nyquist_and_small_at_crossover():
    w = rd.high_pass(0.3, 3, TC)
    assert abs(abs(w.response(np.array([np.pi / TC]))[0]) - 0.3) < 1e-12
    assert abs(w.response(np.array([0.0]))[0]) < 1e-15
    omega = np.array([15.0])
    assert abs(abs(w.response(omega)[0]) - 0.3 * np.sin(0.5 * 15.0 * TC) ** 3) < 1e-15


def test_designed_pair_covers_the_need_on_its_grid_and_off_it(disc, pair):
    w_r, w_d, chosen = pair
    grid = rd.design_grid(disc)
    assert rd.grid_ratio(disc, grid, w_r, w_d) <= 1.0 / rd.HEADROOM + 1e-9
    assert abs(w_r.response(np.array([0.0]))[0]) > disc.continuous.creep      # the DC need is c
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(300):
        w = float(np.exp(rng.uniform(np.log(0.5), np.log(np.pi / TC))))
        tau, tau_x, T = rng.uniform(0.01, 0.05), rng.uniform(0.0, 0.008), rng.uniform(0.005, 0.015)
        need, cover = need_and_cover(disc, w_r, w_d, w, tau, tau_x, T)
        worst = max(worst, need / cover)
    assert worst < 1.0
    assert chosen["order"] in rd.ORDERS and chosen["gamma"] > 0.0


def test_the_high_pass_is_needed_near_nyquist(disc, pair):
    """W_r alone (W_d -> 0) leaves the need uncovered on the grid: the relative weight cannot cover at Nyquist."""
    w_r, w_d, _ = pair
    grid = rd.design_grid(disc)
    assert rd.grid_ratio(disc, grid, w_r, w_d.scaled(1e-6)) > 1.0


def test_a_pair_below_the_need_is_refuted_with_a_true_witness(disc, pair):
    w_r, w_d, _ = pair
    grid = rd.design_grid(disc)
    need, rel, add = rd.need_and_terms(disc, grid, w_r, w_d)
    j = int(np.argmax((need / (rel + add)).max(axis=0)))          # the grid's tightest frequency
    band = min(int(grid[0][j] * TC / np.pi * rd.BANDS), rd.BANDS - 1)
    small_r, small_d = w_r.scaled(0.6), w_d.scaled(0.6)
    result = rd._prove(disc, small_r, small_d, only=(band,))
    assert result.witness is not None and not result.proven
    w, tau, tau_x, T = result.witness
    need_w, cover_w = need_and_cover(disc, small_r, small_d, w, tau, tau_x, T)
    assert need_w > cover_w


def test_the_designed_pair_is_proven_on_a_low_band(disc, pair):
    w_r, w_d, _ = pair
    result = rd._prove(disc, w_r, w_d, only=(1,))
    assert result.proven and result.witness is None and result.boxes > 0


def test_raise_loop_raises_the_dominant_weight_and_redecides_open_bands(disc, pair, monkeypatch, tmp_path):
    monkeypatch.setenv("ROBUST_PI_CACHE", str(tmp_path))
    w_r0, w_d0, _ = pair
    edges = band_edges(rd.BANDS)
    calls = []

    def fake(disc_, w_r, w_d, only=None):
        calls.append((w_r, w_d, only))
        if len(calls) == 1:      # round 1: the last band (near Nyquist) and a crossover band left open
            return SampledProofResult(proven=False, boxes=100, witness=None,
                                      open_theta=((edges[1], edges[2]), (edges[-2], edges[-1])))
        return SampledProofResult(proven=True, boxes=10, witness=None, open_theta=())

    monkeypatch.setattr(rd, "_prove", fake)
    cover = rd.prove_pair(disc)
    assert cover.proven and cover.boxes == 110 and len(calls) == 2
    assert calls[0][2] is None and calls[1][2] == (1, rd.BANDS - 1)
    assert cover.raises == (1, 1)          # W_r dominates at low frequency, W_d at Nyquist
    assert np.allclose(cover.weight_r.num, w_r0.scaled(rd.RAISE_STEP).num)
    assert np.allclose(cover.weight_d.num, w_d0.scaled(rd.RAISE_STEP).num)
    # the proven pair comes back from disk without a proof
    monkeypatch.setattr(rd, "_prove", lambda *a, **k: pytest.fail("the cache was not used"))
    hit = rd.prove_pair(disc)
    assert hit.cached and hit.weight_r == cover.weight_r and hit.weight_d == cover.weight_d and hit.raises == (1, 1)
    # an entry whose weights are not the designed pair raised by its counts is refused
    key = rd._key(disc, w_r0, w_d0)
    rd._store(key, dataclasses.replace(cover, weight_d=w_d0.scaled(0.5)))
    assert rd._load(key, disc, rd.design_grid(disc), w_r0, w_d0) is None


def test_an_unproven_pair_is_not_cached(disc, monkeypatch, tmp_path):
    monkeypatch.setenv("ROBUST_PI_CACHE", str(tmp_path))
    edges = band_edges(rd.BANDS)
    monkeypatch.setattr(rd, "_prove", lambda *a, **k: SampledProofResult(
        proven=False, boxes=1, witness=None, open_theta=((edges[-2], edges[-1]),)))
    cover = rd.prove_pair(disc)
    assert not cover.proven and cover.raises == (0, rd.RAISES) and not list(tmp_path.iterdir())


def test_only_decides_just_the_chosen_bands(disc, pair):
    """prove_sampled_cover(only=...): the bands' outcomes are independent, so two bands together use the boxes
    of each alone; open_bands maps merged theta-ranges back to band indices."""
    w_r, w_d = (w.scaled(3.0) for w in pair[:2])          # a loose pair: few boxes per band
    both, first, second = (rd._prove(disc, w_r, w_d, only=o) for o in ((0, 1), (0,), (1,)))
    assert both.proven and both.boxes == first.boxes + second.boxes
    edges = band_edges(rd.BANDS)
    assert rd.open_bands(((edges[3], edges[5]),)) == [3, 4]


def test_class_misfit_is_raised_until_the_set_holds_every_run(disc, pair):
    """A run 25 % off a member's model in phase is not in the set with c = 0.1 (rho > 1/1.1), so
    calibrated_creep raises c (the proven pair lifted), and with the lifted pair the run is a member."""
    from robust_pi.tuning.split_misfit import SplitMisfitPlant, membership_ratios, pair_membership

    omega = np.array([1.5, 3.0, 6.3, 12.6, 25.1])
    z = np.exp(1j * omega * TC)
    a, c = disc.curve(0.3)
    model = disc.k.nominal * TC * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-disc.delay_samples)
    G = np.vstack([model, model * (1 + 0.25j)])          # a phase error: the k range cannot absorb it
    w_r, w_d, _ = pair
    at_c = SplitMisfitPlant(base=dataclasses.replace(disc, weight=w_d), relative=w_r, misfit=0.1, form="relative-delay")
    assert membership_ratios(at_c, omega, G)[1] > 1.0 / rd.MEMBERSHIP_HEADROOM
    calibration = rd.calibrated_creep(disc, w_r, w_d, omega, G, pair_membership)
    assert calibration.creep > 0.1 and calibration.identified == 0.1 and calibration.tried[0][0] == 0.1
    assert np.all(calibration.ratios <= 1.0 / rd.MEMBERSHIP_HEADROOM)
    assert rd.calibrated_creep(disc, w_r, w_d, omega, G[:1], pair_membership).creep == 0.1          # the model itself needs no raise


def test_lifted_pair_covers_the_larger_misfit(disc, pair):
    """lift: the pair for c = 0.1 scaled for c' = 0.25 covers the c' need at random points (independent numerics)
    although the unlifted pair does not; the modulus bound is below |W_r| on a dense grid."""
    w_r, w_d, _ = pair
    theta = np.linspace(0.0, np.pi, 20001)
    m = rd.modulus_lower_bound(w_r)
    assert m <= np.abs(w_r.response(theta / TC)).min() <= m * (1 + 1e-9)
    big = rd.with_creep(disc, 0.25)
    l_r, l_d = rd.lift(w_r, w_d, 0.1, 0.25)
    rng = np.random.default_rng(9)
    worst_lifted, worst_plain = 0.0, 0.0
    for _ in range(300):
        w = float(np.exp(rng.uniform(np.log(0.5), np.log(np.pi / TC))))
        tau, tau_x, T = rng.uniform(0.01, 0.05), rng.uniform(0.0, 0.008), rng.uniform(0.005, 0.015)
        need, cover = need_and_cover(big, l_r, l_d, w, tau, tau_x, T)
        worst_lifted = max(worst_lifted, need / cover)
        need, cover = need_and_cover(big, w_r, w_d, w, tau, tau_x, T)
        worst_plain = max(worst_plain, need / cover)
    assert worst_lifted < 1.0 < worst_plain


def test_relative_form_is_lifted_exactly_and_calibrated_too(disc, pair):
    """misfit = "relative" (W_r = c, W_d = (1 + c) W_0): the lift of c to c' gives W_r = c' and W_d = (1 + c') W_0
    to rounding (the split G_true - G_a = (G_d - G_a)(1 + eps) + G_a eps with |eps| <= c'), and the same
    calibration raises c until the phase-shifted run of the test above is a member of that set."""
    from robust_pi.tuning.split_misfit import pair_membership

    _, w0, _ = pair                                    # any proven misfit-free weight stands for W_0 here
    w_r, w_d = DiscreteWeight(num=(0.1,), den=(), dt=TC), w0.scaled(1.1)
    assert rd.modulus_lower_bound(w_r) == pytest.approx(0.1, rel=1e-15) and rd.modulus_lower_bound(w_r) <= 0.1
    l_r, l_d = rd.lift(w_r, w_d, 0.1, 0.3)
    omega = np.linspace(0.5, np.pi / TC, 400)
    assert np.allclose(np.abs(l_r.response(omega)), 0.3, rtol=1e-11) and np.all(np.abs(l_r.response(omega)) >= 0.3)
    assert np.allclose(np.abs(l_d.response(omega)), 1.3 * np.abs(w0.response(omega)), rtol=1e-11)
    factor = np.array(l_d.num) / np.array(w0.num)            # the coefficients scaled by one factor, rounded up
    assert np.allclose(factor, factor[0], rtol=1e-15) and factor[0] >= 1.3
    omega = np.array([1.5, 3.0, 6.3, 12.6, 25.1])
    z = np.exp(1j * omega * TC)
    a, c = disc.curve(0.3)
    model = disc.k.nominal * TC * ((1 - c) * z + (c - a)) / ((z - 1) * (z - a)) * z ** (-disc.delay_samples)
    G = np.vstack([model, model * (1 + 0.25j)])
    calibration = rd.calibrated_creep(disc, w_r, w_d, omega, G, pair_membership)
    assert calibration.creep > 0.1 and np.all(calibration.ratios <= 1.0 / rd.MEMBERSHIP_HEADROOM)
    assert calibration.weight_r.order == 0 and calibration.weight_r.num[0] >= calibration.creep
