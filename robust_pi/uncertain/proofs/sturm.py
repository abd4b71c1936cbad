"""Exact positivity of a rational polynomial on an interval (Sturm's theorem, python-flint fmpq).

Sturm's theorem (e.g. Basu, Pollack & Roy, *Algorithms in Real Algebraic Geometry*, thm 2.50):
for the sequence p_0 = p, p_1 = p', p_{i+1} = -rem(p_{i-1}, p_i), the number of distinct real
roots of p in (a, b] is V(a) - V(b), V the number of sign changes of the sequence at a point
(zeros skipped). Hence p > 0 on [a, b] iff p(a) > 0 and V(a) = V(b). For b = +inf the signs at
infinity are the signs of the leading coefficients. Everything is exact rational arithmetic.
"""

from __future__ import annotations

from fractions import Fraction

from flint import fmpq, fmpq_poly


def to_fmpq(x: float | int | Fraction) -> fmpq:
    """The exact rational value of a float (floats are dyadic rationals)."""
    if isinstance(x, Fraction):
        return fmpq(x.numerator, x.denominator)
    num, den = float(x).as_integer_ratio() if isinstance(x, float) else (int(x), 1)
    return fmpq(num, den)


def sturm_sequence(p: fmpq_poly) -> list[fmpq_poly]:
    """p, p', -rem(p, p'), ... until the remainder is zero."""
    seq = [p, p.derivative()]
    while seq[-1].degree() > 0:
        _, r = divmod(seq[-2], seq[-1])
        if r == 0:
            break
        seq.append(-r)
    return [q for q in seq if q != 0]


def _sign_changes(values: list) -> int:
    signs = [v > 0 for v in values if v != 0]
    return sum(1 for s, t in zip(signs, signs[1:]) if s != t)


def _changes_at(seq: list[fmpq_poly], x: fmpq | None) -> int:
    if x is None:  # +infinity: the sign of each leading coefficient
        return _sign_changes([q.coeffs()[-1] for q in seq])
    return _sign_changes([q(x) for q in seq])


def positive_on(p: fmpq_poly, a: fmpq, b: fmpq | None) -> bool:
    """True iff p(x) > 0 for every x in [a, b] (b None: [a, +inf)), decided exactly."""
    if p == 0 or p(a) <= 0:
        return False
    if b is not None and p(b) <= 0:
        return False
    if p.degree() == 0:
        return True
    seq = sturm_sequence(p)
    return _changes_at(seq, a) == _changes_at(seq, b)
