"""Design of the multiplicative weight W_m and its proof, continuous and discrete.

Continuous shape: W(s) = (b1 s + b0)/((b1/h) s + 1) with DC gain b0 = max(1e-3, c) d, d in
DC_FACTORS (the envelope is c at DC, cover.py; the proof needs W(0) > 0; and since |W| is even in
w while env = c + w D + ... has a kink at 0, b0 must exceed c by enough for the quadratic rise of
|W| to catch up) and high-frequency gain h, a multiple of the envelope's cap 2 + c. For b0 < h, |W(jw)|^2 = (X + b0^2)/(X/h^2 + 1) with
X = b1^2 w^2 increases with b1, so the smallest b1 covering the envelope on a grid (times
1 + margin) is found by bisection. Each candidate h gives one weight ("fit", grid only); the
candidates are ranked by the frequency where |W| reaches 0.5 (higher = less conservative) and
the best one is then *proven* (cover.py), b1 raised by (1 + margin) until it is.

Discrete: the Tustin map of a continuous shape at Tc, times a Nyquist boost (1 + q)/(1 + q z^-1)
(weights.nyquist_boost, q in Q_BOOSTS, q = 0 included), scaled by gamma to cover both the envelope on
[0, pi/Tc] (proven by bisection.py) and the exact sampled-data *rate* error of the discrete model
(rate_error.py, discrete.py: ((1 + c)|G_d - G_a| + c|G_a|)/|G_ref|) on a grid over tau, T, tau_x and
frequency with 5 % to spare (grid evidence, recorded in the proof as ``sampled_data_ratio``); the chosen
weight's sampled-data cover is then proven rigorously for all parameters and frequencies
(sampled_claim.py, sampled_proof.py), or the open frequency pieces are reported. (With the earlier
input-multiplicative form the relative error reached ~31-145 at pi/Tc, because the ZOH model's
numerator (1 - c) z + (c - a) nearly vanishes at z = -1 and a fractional delay moves that zero; the
rate error has no such cancellation.)
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.uncertain.proofs.bisection import discrete_response, prove_on_interval
from robust_pi.uncertain.weighting.cover import (CoverPiece, CoverProof, CoverStatus, Envelope, cover_proof, grid_margin,
                                      prove_continuous_cover)
from robust_pi.uncertain.proofs.sampled_claim import with_sampled_claim
from robust_pi.uncertain.plant.rate_error import reference_response
from robust_pi.uncertain.proofs.sampled import sampled_responses
from robust_pi.uncertain.weighting.weights import ContinuousWeight, DiscreteWeight, nyquist_boost

HF_FACTORS = (1.1, 1.25, 1.5, 2.0)
DC_FACTORS = (1.01, 1.1, 1.25, 1.5, 2.0)
Q_BOOSTS = (0.0, 0.5, 0.7, 0.8, 0.9, 0.95)
EPS = 1e-3
RAISES = 30
SAMPLED_HEADROOM = 1.05  # the sampled-data error is only gridded: cover it with 5 % to spare
FIT_POINTS = 600  # grid of the fits (the proof decides; the margin is re-measured on 4000 points)


def crossover(magnitude, omega: np.ndarray, level: float = 0.5) -> float:
    """First grid frequency where |W| >= level (larger = less conservative).

    The ranking criterion: a well-damped loop's |T| peaks at about 1.3-2 near crossover, so the
    robust-stability test |W T| < 1 binds where |W| is about 0.5-0.8; the weight that reaches 0.5
    latest leaves the most room there (a heuristic choice among proven weights, not an optimum).
    """
    above = np.nonzero(np.abs(magnitude(omega)) >= level)[0]
    return float(omega[above[0]]) if above.size else math.inf


def _weight(b1: float, b0: float, h: float) -> ContinuousWeight:
    return ContinuousWeight(b1=b1, b0=b0, a1=b1 / h)


def fit_continuous_weight(envelope: Envelope, h: float, *, dc: float = 1.01,
                          margin: float = 0.01) -> ContinuousWeight:
    """Smallest b1 (bisection, grid) with |W| >= (1 + margin) env, DC gain b0 and HF gain h."""
    omega = envelope.grid(points=FIT_POINTS)
    target = envelope.value(omega) * (1 + margin)
    b0 = max(EPS, envelope.creep) * dc
    lo, hi = 0.0, 1.0
    while np.any(np.abs(_weight(hi, b0, h).response(omega)) < target):
        lo, hi = hi, 10.0 * hi
        if hi > 1e6:
            raise NumericalFailure("weight design", f"no weight with HF gain {h} covers the envelope", "raise h")
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if np.all(np.abs(_weight(mid, b0, h).response(omega)) >= target) else (mid, hi)
    return _weight(hi, b0, h)


def best_continuous_fit(envelope: Envelope, *, margin: float = 0.01) -> ContinuousWeight:
    """The least conservative fitted (not yet proven) weight: for ranking candidates cheaply."""
    omega = envelope.grid()
    return max(continuous_fits(envelope, margin), key=lambda w: crossover(w.response, omega))


def design_continuous_weight(envelope: Envelope, *, margin: float = 0.01) -> tuple[ContinuousWeight, CoverProof]:
    """The least conservative fitted weight over HF_FACTORS, then proven (module docstring)."""
    omega = envelope.grid()
    fits = sorted(continuous_fits(envelope, margin), key=lambda w: -crossover(w.response, omega))
    for weight in fits:
        for _ in range(RAISES):
            proof = prove_continuous_cover(weight, envelope)
            if proof.proven:
                return weight, proof
            weight = _weight(weight.b1 * (1 + margin), weight.b0, weight.b1 / weight.a1)
    raise NumericalFailure("weight design", "no first-order weight could be proven", "check the envelope")


def continuous_fits(envelope: Envelope, margin: float) -> list[ContinuousWeight]:
    """The candidate continuous weights over the envelope: one fit per DC factor (only 1 without creep)."""
    dcs = DC_FACTORS if envelope.creep > 0.0 else (1.0,)
    return [fit_continuous_weight(envelope, f * envelope.cap * (1 + margin), dc=d, margin=margin)
            for f, d in itertools.product(HF_FACTORS, dcs)]


def sampled_errors(draft, taus: int = 5, delays: int = 9, lags: int = 3, points: int = 300):
    """(omega, D rows, N rows): D = |G_d - G_a|/|G_ref|, N = |G_a|/|G_ref| over a parameter grid.

    The weight must exceed ``sampled_need(sampled, c)`` = (1 + c) D + c N (rate_error.py).
    """
    plant, Tc = draft.continuous, draft.Tc
    key = (plant.tau.lo, plant.tau.hi, plant.delay_lo, plant.delay_hi, plant.neglected_lag, Tc,
           draft.delay_samples, draft.pole, draft.c_coeffs, taus, delays, lags, points)
    if key not in _SAMPLED_CACHE:
        _SAMPLED_CACHE[key] = _sampled_errors(draft, taus, delays, lags, points)
    return _SAMPLED_CACHE[key]


_SAMPLED_CACHE: dict = {}


def sampled_need(sampled, creep: float) -> np.ndarray:
    """(1 + c) D + c N of ``sampled_errors`` (rows x frequencies)."""
    return (1.0 + creep) * sampled[1] + creep * sampled[2]


def _sampled_errors(draft, taus: int, delays: int, lags: int, points: int):
    plant, Tc = draft.continuous, draft.Tc
    omega = np.pi / Tc * np.logspace(-4.0, 0.0, points)
    z = np.exp(1j * omega * Tc)
    reference = np.abs(reference_response(omega, Tc, draft.delay_samples))
    cases, models = [], []
    for tau in np.linspace(plant.tau.lo, plant.tau.hi, taus):
        a, c = draft.curve(draft.delta_for_tau(float(tau)))
        model = Tc * ((1.0 - c) * z + (c - a)) / ((z - 1.0) * (z - a)) * z ** (-draft.delay_samples)
        for delay in np.linspace(plant.delay_lo, plant.delay_hi, delays):
            for tau_x in np.linspace(0.0, plant.neglected_lag, lags):
                cases.append((float(tau), float(tau_x), float(delay)))
                models.append(model)
    true, models = sampled_responses(cases, Tc, omega), np.array(models)
    return omega, np.abs(true - models) / reference, np.abs(models) / reference


def discrete_envelope(draft) -> Envelope:
    lo, hi = draft.residual_delay
    return Envelope(delay_deviation=max(abs(lo), abs(hi)), neglected_lag=draft.continuous.neglected_lag,
                    creep=draft.continuous.creep)


def prove_discrete_cover(weight: DiscreteWeight, envelope: Envelope, sampled=None) -> CoverProof:
    """Envelope cover on [0, pi/Tc] by arb bisection; ``sampled`` = (omega, |E| rows) grid ratio."""
    w_max = math.pi / weight.dt
    result = prove_on_interval(discrete_response(weight), 0.0, w_max, envelope)
    piece = CoverPiece(lo=0.0, hi=w_max, condition=f"|W_d| > env ({result.intervals} arb intervals)",
                       proven=result.proven)
    margin, witness = grid_margin(weight.response, envelope, envelope.grid(w_max))
    ratio = None
    if sampled is not None:
        need = sampled_need(sampled, envelope.creep)   # the class misfit c included (rate_error.py)
        ratio = float(np.max(need / np.abs(weight.response(sampled[0]))))
    return cover_proof([piece], margin, witness, envelope, method="arb-bisection",
                  domain=f"discrete, w in [0, pi/Tc], Tc = {weight.dt}", sampled=ratio)


def _discrete_fits(envelope: Envelope, sampled, Tc: float, margin: float) -> list[DiscreteWeight]:
    omega = envelope.grid(math.pi / Tc)
    need_sd = sampled_need(sampled, envelope.creep)
    fits = []
    for continuous, q in itertools.product(continuous_fits(envelope, margin), Q_BOOSTS):
        shape = continuous.tustin(Tc).times(nyquist_boost(q, Tc))
        gamma = max(float(np.max(envelope.value(omega) / np.abs(shape.response(omega)))),
                    SAMPLED_HEADROOM * float(np.max(need_sd / np.abs(shape.response(sampled[0])))))
        fits.append(shape.scaled(gamma * (1 + margin)))
    return sorted(fits, key=lambda w: -crossover(w.response, omega))


def design_discrete_weight(draft, *, margin: float = 0.01,
                           prove_sampled: bool = True) -> tuple[DiscreteWeight, CoverProof]:
    """The least conservative fitted W_d that is proven on the envelope and covers the sampled grid.

    With ``prove_sampled`` the sampled-data cover is then proven rigorously (sampled_claim.py);
    a weight refuted there (a witness off the design grid) is raised like one failing the grid.
    """
    envelope, Tc = discrete_envelope(draft), draft.Tc
    sampled = sampled_errors(draft)
    for weight in _discrete_fits(envelope, sampled, Tc, margin):
        for _ in range(RAISES):
            proof = prove_discrete_cover(weight, envelope, sampled)
            if proof.proven and proof.sampled_data_ratio <= 1.0 / SAMPLED_HEADROOM:
                if not prove_sampled:
                    return weight, proof
                proof = with_sampled_claim(proof, draft, weight)
                if proof.sampled_data_status is not CoverStatus.REFUTED:
                    return weight, proof
            weight = weight.scaled(1 + margin)
    raise NumericalFailure("discrete weight design", "no weight could be proven", "check the ranges")
