"""Rigorous |W| > env on a bounded frequency interval by interval arithmetic and bisection (arb).

On a sub-interval I = [lo, hi], arb evaluates W over the whole ball of frequencies, giving an
enclosure of |W(I)|^2 whose lower end is a rigorous lower bound. env is nondecreasing in w (each
term of min(min(wD, 2) + w tau/sqrt(1 + w^2 tau^2) + c, 2 + c) is), so env(hi) bounds it on I; env(hi)
is itself enclosed in arb and its upper end used. If lower(|W(I)|^2 - env(hi)^2) > 0, I is
proven; otherwise I is halved. Stops after ``max_intervals`` (then undecided on what is left).
Reference: the standard branch-and-bound use of ball arithmetic (Johansson, "Arb", IEEE TC 2017).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from flint import acb, arb

from robust_pi.uncertain.weighting.weights import ContinuousWeight, DiscreteWeight


@dataclass(frozen=True, kw_only=True)
class BisectionResult:
    proven: bool
    intervals: int
    failed_at: float | None  # midpoint of an interval that could not be proven


def discrete_response(weight: DiscreteWeight) -> Callable[[arb], acb]:
    """w -> W(e^{j w dt}) in ball arithmetic."""
    num = [arb(v) for v in weight.num]
    den = [arb(1), *(arb(v) for v in weight.den)]
    dt = arb(weight.dt)

    def response(w: arb) -> acb:
        zinv = acb(0, -(w * dt)).exp()
        return _horner(num, zinv) / _horner(den, zinv)

    return response


def _horner(coeffs: list[arb], x: acb) -> acb:
    """sum_i coeffs[i] x^i."""
    total = acb(0)
    for c in reversed(coeffs):
        total = total * x + c
    return total


def continuous_response(weight: ContinuousWeight) -> Callable[[arb], acb]:
    """w -> W(j w) in ball arithmetic."""
    b1, b0, a1 = (arb(v) for v in (weight.b1, weight.b0, weight.a1))

    def response(w: arb) -> acb:
        s = acb(0, w)
        return (b1 * s + b0) / (a1 * s + 1)

    return response


def envelope_upper(hi: float, envelope) -> arb:
    """An arb upper bound of env(hi) = min(min(hi D, 2) + lag(hi) + c, 2 + c) (cover.py)."""
    w, D, tau, c = arb(hi), arb(envelope.delay_deviation), arb(envelope.neglected_lag), arb(envelope.creep)
    delay_term = (w * D).upper()
    delay_term = arb(2) if delay_term > 2 else delay_term
    lag_term = (w * tau / (1 + (w * tau) ** 2).sqrt()).upper()
    total = (delay_term + lag_term + c).upper()
    cap = (2 + c).upper()
    return cap if total > cap else total


def prove_on_interval(response: Callable[[arb], acb], lo: float, hi: float, envelope, *,
                      max_intervals: int = 200_000) -> BisectionResult:
    """Decide lower(|W|^2 - env^2) > 0 on every piece of [lo, hi] (depth-first bisection)."""
    stack, count = [(lo, hi)], 0
    while stack:
        a, b = stack.pop()
        count += 1
        ball = arb((a + b) / 2, (b - a) / 2)
        env = envelope_upper(b, envelope)
        if abs(response(ball)) ** 2 - env**2 > 0:
            continue
        if count >= max_intervals or b - a <= 1e-12 * max(1.0, b):
            return BisectionResult(proven=False, intervals=count, failed_at=(a + b) / 2)
        mid = (a + b) / 2
        stack.extend([(mid, b), (a, mid)])
    return BisectionResult(proven=True, intervals=count, failed_at=None)
