"""GKYP frequency regions (Iwasaki & Hara 2005, Table I): the sign of [lambda; 1]^* Psi [lambda; 1]
on a grid matches the interval, and the rigorous arc-cover test accepts exactly what it should."""

from __future__ import annotations

import math

import numpy as np
import pytest
from flint import fmpq

from robust_pi.certificate.check.exact import to_fmpq
from robust_pi.certificate.check.regions import arc_covers, continuous_psi, discrete_arc, discrete_psi


def quad(psi, lam):
    p11, p12r, p12i, p22 = (float(x) for x in psi)
    p12 = p12r + 1j * p12i
    value = p11 * abs(lam) ** 2 + p12 * np.conj(lam) + np.conj(p12) * lam + p22
    assert abs(value.imag) < 1e-9
    return value.real


@pytest.mark.parametrize("lo, hi", [(0.0, 2.0), (0.5, 3.0), (4.0, None)])
def test_continuous_psi_sign_is_the_interval(lo, hi):
    psi = continuous_psi(to_fmpq(lo), None if hi is None else to_fmpq(hi))
    for w in np.linspace(0.0, 10.0, 1001):
        inside = lo <= w and (hi is None or w <= hi)
        value = quad(psi, 1j * w)
        if abs(value) > 1e-9:
            assert (value > 0) == inside, (w, value)


def test_continuous_psi_rejects_every_frequency():
    with pytest.raises(ValueError, match="every frequency"):
        continuous_psi(fmpq(0), None)


@pytest.mark.parametrize("t1, t2", [(0.0, 1.0), (0.3, 2.0), (1.5, math.pi)])
def test_discrete_psi_sign_is_the_arc(t1, t2):
    arc = discrete_arc(t1, t2, widen=0.0)
    psi = discrete_psi(*(to_fmpq(x) for x in arc))
    for theta in np.linspace(-math.pi, math.pi, 2001):
        inside = t1 <= theta <= t2
        if t1 == 0.0 or t2 == math.pi:  # arcs from 0 or up to pi are mirrored (real Psi)
            inside = inside or (-t2 <= theta <= -t1)
        value = quad(psi, np.exp(1j * theta))
        if abs(value) > 1e-9:
            assert (value > 0) == inside, (theta, value)


def test_arc_cover_is_proven_only_for_contained_intervals():
    c_re, c_im, r = (to_fmpq(x) for x in discrete_arc(0.3, 2.0))
    assert arc_covers(c_re, c_im, r, to_fmpq(0.3), to_fmpq(2.0))
    assert arc_covers(c_re, c_im, r, to_fmpq(0.5), to_fmpq(1.0))
    assert not arc_covers(c_re, c_im, r, to_fmpq(0.25), to_fmpq(2.0))   # starts before the arc
    assert not arc_covers(c_re, c_im, r, to_fmpq(0.3), to_fmpq(2.05))   # ends after it
    top = [to_fmpq(x) for x in discrete_arc(1.0, math.pi)]
    assert arc_covers(*top, to_fmpq(1.0), None)                          # up to Nyquist exactly
    assert not arc_covers(*top, to_fmpq(0.9), None)


def test_arc_cover_matches_a_brute_force_grid():
    """Random arcs and intervals: whenever arc_covers says yes, a fine grid agrees."""
    rng = np.random.default_rng(5)
    proven = 0
    for _ in range(200):
        centre, half = rng.uniform(0, math.pi), rng.uniform(0.05, 1.5)
        c_re, c_im, r = math.cos(centre), math.sin(centre), math.cos(half)
        t1 = rng.uniform(0, math.pi - 0.01)
        t2 = rng.uniform(t1 + 0.001, math.pi)
        ok = arc_covers(*(to_fmpq(x) for x in (c_re, c_im, r)), to_fmpq(t1), to_fmpq(t2))
        grid = np.linspace(t1, t2, 400)
        inside = np.all(c_re * np.cos(grid) + c_im * np.sin(grid) - r >= -1e-12)
        if ok:
            proven += 1
            assert inside
        elif inside:
            ends = [c_re * np.cos(t) + c_im * np.sin(t) - r for t in (t1, t2)]
            assert min(ends) < 1e-9  # a contained interval is missed only when an end touches the arc
    assert proven > 10
