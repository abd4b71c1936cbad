"""Frequency regions of the generalised KYP lemma (Iwasaki & Hara, IEEE TAC 50(1), 2005).

A region is Lambda(Phi, Psi) = {lambda : [lambda; 1]^* Phi [lambda; 1] = 0,
[lambda; 1]^* Psi [lambda; 1] >= 0}. Phi picks the curve: Phi = [[0, 1], [1, 0]] gives
lambda = j omega (continuous time), Phi = [[1, 0], [0, -1]] gives |z| = 1 (discrete time). Psi picks
the part of the curve (Iwasaki-Hara, Table I):

* continuous, |omega| <= w_h:        Psi = [[-1, 0], [0, w_h^2]]
* continuous, w_1 <= omega <= w_2:   Psi = [[-1, j w_c], [-j w_c, -w_1 w_2]], w_c = (w_1 + w_2)/2,
  since [jw; 1]^* Psi [jw; 1] = -(omega - w_1)(omega - w_2)
* continuous, |omega| >= w_l:        Psi = [[1, 0], [0, -w_l^2]]
* discrete, arc |theta - theta_c| <= theta_w of z = e^{j theta}: Psi = [[0, c], [conj c, -2 r]] with
  c = e^{j theta_c}, r = cos theta_w, since [z; 1]^* Psi [z; 1] = 2 Re(c conj z) - 2 r.

Continuous-time Psi is polynomial in the (rational) endpoints, hence exact. A discrete arc's c and
r are irrational; the certificate stores rational c, r (a slightly widened arc) and
``arc_covers`` proves with ball arithmetic (python-flint ``arb``, rigorous enclosures of sin/cos)
that the stored arc contains the claimed interval of theta = omega * dt.
"""

from __future__ import annotations

import math

from flint import arb, ctx, fmpq

#: Psi as exact rationals (psi11, psi12_re, psi12_im, psi22); psi21 = conj(psi12).
PsiExact = tuple[fmpq, fmpq, fmpq, fmpq]


def phi_matrix(discrete: bool) -> tuple[int, int, int, int]:
    """Phi entries (phi11, phi12, phi21, phi22) for the imaginary axis or the unit circle."""
    return (1, 0, 0, -1) if discrete else (0, 1, 1, 0)


def continuous_psi(lo: fmpq, hi: fmpq | None) -> PsiExact:
    """Exact Psi for omega in [lo, hi] (hi None = infinity); lo = 0 uses the symmetric low band."""
    if hi is None:
        if lo <= 0:
            raise ValueError("[0, inf) is every frequency: use the KYP piece 'all', not an interval")
        return fmpq(1), fmpq(0), fmpq(0), -lo * lo
    if not 0 <= lo < hi:
        raise ValueError(f"need 0 <= lo < hi, got [{lo}, {hi}]")
    if lo == 0:
        return fmpq(-1), fmpq(0), fmpq(0), hi * hi
    return fmpq(-1), fmpq(0), (lo + hi) / 2, -lo * hi


def discrete_arc(theta_lo: float, theta_hi: float, widen: float = 1e-9) -> tuple[float, float, float]:
    """(c_re, c_im, r) of an arc containing [theta_lo, theta_hi], widened by lowering r by ``widen``.

    An interval from 0 uses the arc [-theta_hi, theta_hi] (c = 1) and one up to pi the arc
    [theta_lo, 2 pi - theta_lo] (c = -1): both have a real Psi, so the real form of the LMI applies
    (solve/kyp.py), and for a real system the mirrored frequencies come for free. Otherwise the arc is
    centred on the interval. Values are floats (exact dyadic rationals); that the arc contains the
    interval is proven by ``arc_covers`` in the checker, not assumed."""
    if theta_lo == 0.0:
        return 1.0, 0.0, math.cos(theta_hi) - widen
    if theta_hi == math.pi:
        return -1.0, 0.0, -math.cos(theta_lo) - widen
    centre = 0.5 * (theta_lo + theta_hi)
    half = 0.5 * (theta_hi - theta_lo)
    return math.cos(centre), math.sin(centre), math.cos(half) - widen


def discrete_psi(c_re: fmpq, c_im: fmpq, r: fmpq) -> PsiExact:
    """Exact Psi = [[0, c], [conj c, -2 r]] of a stored arc."""
    return fmpq(0), c_re, c_im, -2 * r


def arc_covers(c_re: fmpq, c_im: fmpq, r: fmpq, theta_lo: fmpq, theta_hi: fmpq | None) -> bool:
    """Rigorous proof that {theta : Re(c e^{-j theta}) >= r} contains [theta_lo, theta_hi].

    theta_hi None means pi (Nyquist). f(theta) = Re(c e^{-j theta}) - r = |c| cos(theta - phi) - r
    (phi = arg c) is >= 0 on one closed arc centred at phi; its complement is an open arc centred at
    the antipode phi + pi. If 0 <= theta_hi - theta_lo <= pi, f >= 0 at both ends, and the antipode is
    not in [theta_lo, theta_hi] (sin(phi - theta_lo) > 0 or sin(theta_hi - phi) > 0), the interval
    cannot meet the complement: being connected with both ends outside it, it would have to contain
    the whole complement and so its centre. Every test is on an arb enclosure, so True is a proof;
    False means "not proven"."""
    old = ctx.prec
    ctx.prec = 256
    try:
        pi = arb.pi()
        lo = arb(theta_lo)
        hi = pi if theta_hi is None else arb(theta_hi)
        # theta_hi None is exactly pi: then hi - lo <= pi and hi <= pi hold exactly (theta_lo >= 0).
        bounded = theta_hi is None or (_nonneg(hi - lo) and _nonneg(pi - hi) and _nonneg(pi - (hi - lo)))
        if theta_lo < 0 or not bounded:
            return False
        cr, ci, rr = arb(c_re), arb(c_im), arb(r)
        f_lo = cr * lo.cos() + ci * lo.sin() - rr
        f_hi = cr * hi.cos() + ci * hi.sin() - rr
        sin_phi_minus_lo = ci * lo.cos() - cr * lo.sin()   # |c| sin(phi - theta_lo)
        sin_hi_minus_phi = cr * hi.sin() - ci * hi.cos()   # |c| sin(theta_hi - phi)
        antipode_outside = bool(sin_phi_minus_lo > 0) or bool(sin_hi_minus_phi > 0)
        return _nonneg(f_lo) and _nonneg(f_hi) and antipode_outside
    finally:
        ctx.prec = old


def _nonneg(value: arb) -> bool:
    """True only if the whole enclosure is >= 0."""
    return bool(value >= 0)
