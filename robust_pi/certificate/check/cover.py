"""Which frequencies a certificate's pieces cover, decided in exact rational arithmetic.

A piece covers [lo, hi] rad/s (hi None: +infinity in continuous time, Nyquist pi/dt in discrete
time), or every frequency ("all"). For a real system M(-j omega) = conj M(j omega) and mu is
invariant under conjugation, so non-negative frequencies suffice. A claimed interval is covered
when the union of the pieces' closed intervals contains it (a sweep over the pieces sorted by
their lower ends).
"""

from __future__ import annotations

from flint import arb, ctx, fmpq

from robust_pi.certificate.check.exact import to_fmpq
from robust_pi.certificate.model import ALL, ALL_FREQUENCIES

#: An exact frequency range; hi None is the top of the axis.
Range = tuple[fmpq, fmpq | None]


def piece_range(interval) -> Range:
    """The exact range of a piece's interval ("all" is [0, top])."""
    if interval == ALL:
        return fmpq(0), None
    lo, hi = interval
    return to_fmpq(lo), None if hi is None else to_fmpq(hi)


def claimed_intervals(covers) -> list[Range]:
    """The claim's frequencies as exact ranges."""
    if covers == ALL_FREQUENCIES:
        return [(fmpq(0), None)]
    return [piece_range(interval) for interval in covers]


def covered(lo: fmpq, hi: fmpq | None, ranges: list[Range], discrete: bool, dt: fmpq | None) -> bool:
    """True iff [lo, hi] lies in the union of ``ranges`` (and, in discrete time, below Nyquist)."""
    if discrete and hi is not None and not _below_nyquist(hi * dt):
        return False
    reach = lo
    for r_lo, r_hi in sorted(ranges, key=lambda r: r[0]):
        if r_lo > reach:
            break
        if r_hi is None:
            return True
        reach = max(reach, r_hi)
        if hi is not None and reach >= hi:
            return True
    return hi is not None and reach >= hi


def _below_nyquist(theta: fmpq) -> bool:
    """Rigorous theta <= pi (ball arithmetic)."""
    old = ctx.prec
    ctx.prec = 256
    try:
        return bool(arb.pi() - arb(theta) >= 0)
    finally:
        ctx.prec = old
