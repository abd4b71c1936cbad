"""A rate-additive weight W_d shaped by the slowest cells' own lag: W_d = gamma F_c(z) B_q(z) l_p(z).

Why (measured on mecanum-heading-v1, benchmarks/README.md "outcome: cells"): the rate-additive error
of discrete.py is in units of the integrator's per-period rate response, G_true = k G_ref (R_a + W_d
Delta), so a class misfit c (relative) enters it as c |R_a|, and discrete.py's envelope proof, which
needs |W_d| >= env >= c everywhere, sizes W_d for |R_a| = 1. For a wheel loop with tau >= 0.1 s,
|R_a| is about 1/(w tau) ~ 0.5 where the heading loop crosses over (10-25 rad/s): there W_d is twice
the relative error it stands for, and robust stability of a slow cell fails on that alone.

The shape: l_p(z) = (1 - p)/(1 - p z^-1), p = e^{-Tc/tau_s} (the ZOH-matched lag of time constant
tau_s, |l_p(1)| = 1, |l_p(-1)| = (1 - p)/(1 + p) > 0), times a Tustin-mapped first-order continuous
fit F_c of the envelope (design.py) and the Nyquist boost B_q (weights.nyquist_boost). gamma is the
smallest scale with |W_d| >= SAMPLED_HEADROOM x the exact sampled-data need ((1 + c)|G_d - G_a| +
c|G_a|)/|G_ref| on design.py's parameter x frequency grid (the need includes the misfit c as c|R_a|,
rate_error.py). Such a weight does not exceed the unscaled envelope, so design.py's envelope proof
does not apply; the claim rests on the rigorous sampled-data cover alone (sampled_proof.py: for every
tau, T, tau_x in the ranges, |eps| <= c and every w in [0, pi/Tc]), which is the whole claim of the
rate-additive form, and a shaped weight is accepted only when that proof is PROVEN on all of
[0, pi/Tc] (status and pieces of its CoverProof are those of the sampled-data proof).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.uncertain.weighting.cover import CoverProof, CoverStatus, grid_margin
from robust_pi.uncertain.weighting.design import (Q_BOOSTS, SAMPLED_HEADROOM, continuous_fits,
                                        discrete_envelope, sampled_errors, sampled_need)
from robust_pi.uncertain.proofs.sampled_claim import with_sampled_claim
from robust_pi.uncertain.weighting.weights import DiscreteWeight, nyquist_boost

#: tau_s of the lag shape as multiples of the cell's smallest tau (1: |l_p| follows the fastest
#: member's |R_a|; below 1: a gentler roll-off that leaves room for the fractional delay)
SHAPE_FACTORS = (0.5, 0.75, 1.0)
#: raise of a shaped weight whose proof failed, and how many raises per shape (1.1^5 = 1.61)
RAISE_STEP = 1.1
SHAPED_RAISES = 5


def lag_shape(tau_s: float, Tc: float) -> DiscreteWeight:
    """l_p(z) = (1 - p)/(1 - p z^-1), p = e^{-Tc/tau_s} (module docstring)."""
    p = math.exp(-Tc / tau_s)
    return DiscreteWeight(num=(1.0 - p, 0.0), den=(-p,), dt=Tc)


def shaped_fits(draft, margin: float = 0.01) -> list[DiscreteWeight]:
    """Candidate shaped weights scaled to the sampled need, least conservative first.

    Ranking: the largest over-cover max_w |W_d(w)|/need(w) (need: the largest over the parameter grid)
    on the crossover band [pi/(100 Tc), pi/(10 Tc)] (6.3-63 rad/s at 5 ms), where the robust-stability
    test |W_d| |C k G_ref/(1 + L)| < 1 binds for a heading PI at this period; smaller is better. (The
    unshaped design ranks by where |W| reaches 0.5, design.crossover, which a weight shaped to fall off
    again can satisfy while being large at crossover.)
    """
    envelope, Tc = discrete_envelope(draft), draft.Tc
    sampled = sampled_errors(draft)
    need = sampled_need(sampled, envelope.creep)
    band = (sampled[0] >= math.pi / (100 * Tc)) & (sampled[0] <= math.pi / (10 * Tc))
    need_max = np.max(need, axis=0)[band]

    def over_cover(w: DiscreteWeight) -> float:
        return float(np.max(np.abs(w.response(sampled[0][band])) / need_max))

    fits = []
    for continuous, q, f in itertools.product(continuous_fits(envelope, margin), Q_BOOSTS, SHAPE_FACTORS):
        shape = continuous.tustin(Tc).times(nyquist_boost(q, Tc)).times(lag_shape(f * draft.continuous.tau.lo, Tc))
        gamma = SAMPLED_HEADROOM * float(np.max(need / np.abs(shape.response(sampled[0]))))
        fits.append(shape.scaled(gamma * (1 + margin)))
    return sorted(fits, key=over_cover)


def design_shaped_weight(draft, *, margin: float = 0.01, candidates: int = 3) -> tuple[DiscreteWeight, CoverProof]:
    """The least conservative shaped W_d whose sampled-data cover is PROVEN (module docstring).

    The best ``candidates`` shapes are tried in order; a shape whose proof is refuted or left open is
    raised by ``RAISE_STEP`` up to ``SHAPED_RAISES`` times before the next shape is tried (a weight that
    hugs the need within 5 % can leave the branch and bound open after its box budget, about 40 s each:
    coarse steps bound the cost).
    """
    envelope = discrete_envelope(draft)
    sampled = sampled_errors(draft)
    for weight in shaped_fits(draft, margin)[:candidates]:
        for _ in range(SHAPED_RAISES):
            proof = _proof(weight, envelope, sampled, draft)
            if proof.sampled_data_status is CoverStatus.PROVEN:
                return weight, proof
            weight = weight.scaled(RAISE_STEP)
    raise NumericalFailure("shaped weight design", "no shaped weight's sampled-data cover could be proven",
                           "use the unshaped weight (design.design_discrete_weight)")


def _proof(weight: DiscreteWeight, envelope, sampled, draft) -> CoverProof:
    need = sampled_need(sampled, envelope.creep)
    ratio = float(np.max(need / np.abs(weight.response(sampled[0]))))
    margin, witness = grid_margin(weight.response, envelope, envelope.grid(math.pi / weight.dt))
    draft_proof = CoverProof(status=CoverStatus.UNDECIDED, method="sampled-data only (shaped weight, shaped.py)",
                             domain=f"discrete, w in [0, pi/Tc], Tc = {weight.dt}", envelope=envelope, pieces=(),
                             margin=margin, witness=witness, sampled_data_ratio=ratio)
    proof = with_sampled_claim(draft_proof, draft, weight)
    from dataclasses import replace

    return replace(proof, status=proof.sampled_data_status, pieces=proof.sampled_data_pieces)
