"""The smallest certifiable level, for the tests: bisection on beta over KYP / GKYP-cover certificates.

At each level the every-frequency KYP LMI (one piece, cheap) is tried first, then one piece with
dynamic multipliers (helpers_dynamic.py), then an adaptive GKYP cover
(robust_pi.certificate.solve.cover). A level is "certified" only when a certificate was produced
and passed the exact re-check; a level whose solves never reached status optimal counts as not certified (it produces
nothing, so this cannot make a claim unsound). Bisection is on log beta between ``beta_lo`` (need
not be certifiable, e.g. a mu lower bound) and ``beta_hi`` (must be), until the ratio is below
1 + rel_tol; the certificate of the smallest certified level is returned with the levels tried.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from helpers_dynamic import certify_dynamic
from robust_pi.certificate.model import Certificate
from robust_pi.certificate.solve.certificate import certify_all_frequencies
from robust_pi.certificate.solve.cover import CoverOptions, certify_cover
from robust_pi.errors import NegativeVerdict, NumericalFailure


class LevelOutcome(str, Enum):
    """What happened at one level of the search."""

    KYP = "kyp"                         # certified by one every-frequency KYP piece
    DYNAMIC = "dynamic"                 # certified by one piece with dynamic multipliers
    COVER = "cover"                     # certified by a GKYP cover
    NOT_CERTIFIED = "not certified"     # some method reported slack > -eps: no certificate
    SOLVER_FAILURE = "solver failure"   # every method failed numerically: no certificate


@dataclass(frozen=True, kw_only=True)
class SearchResult:
    """The best certificate and every level tried, in order, as (beta, outcome)."""

    certificate: Certificate
    levels: tuple[tuple[float, LevelOutcome], ...]


def certify_smallest_beta(A, B, C, D, blocks, *, beta_lo: float, beta_hi: float, dt: float | None = None,
                          rel_tol: float = 0.01, use_dynamic: bool = True, use_cover: bool = True,
                          cover: CoverOptions = CoverOptions(), **claim) -> SearchResult:
    """Bisection for the smallest beta in [beta_lo, beta_hi] with a certificate (see module doc).

    ``claim`` is passed on (kind, names, ranges, source, eps, bits). NegativeVerdict if beta_hi
    itself cannot be certified."""
    levels: list[tuple[float, LevelOutcome]] = []

    def attempt(beta: float) -> Certificate | None:
        cert, how = _certify_level(A, B, C, D, blocks, beta, dt, use_dynamic, use_cover, cover, claim)
        levels.append((float(beta), how))
        return cert

    best = attempt(beta_hi)
    if best is None:
        raise NegativeVerdict(f"no certificate at the upper level beta = {beta_hi:.6g} ({levels[-1][1].value})")
    lo, hi = beta_lo, beta_hi
    while hi / lo > 1 + rel_tol:
        mid = math.sqrt(lo * hi)
        cert = attempt(mid)
        if cert is None:
            lo = mid
        else:
            hi, best = mid, cert
    return SearchResult(certificate=best, levels=tuple(levels))


def _certify_level(A, B, C, D, blocks, beta, dt, use_dynamic, use_cover, cover, claim):
    """Try the methods in order of cost; the first certificate wins."""
    methods = [(LevelOutcome.KYP, lambda: certify_all_frequencies(A, B, C, D, blocks, beta, dt=dt, **claim))]
    if use_dynamic:
        methods.append((LevelOutcome.DYNAMIC, lambda: certify_dynamic(A, B, C, D, blocks, beta, dt=dt, **claim)))
    if use_cover:
        methods.append((LevelOutcome.COVER, lambda: certify_cover(A, B, C, D, blocks, beta, dt=dt, cover=cover, **claim)))
    refused = False
    for how, method in methods:
        try:
            return method(), how
        except NegativeVerdict:
            refused = True
        except NumericalFailure:
            pass
    return None, LevelOutcome.NOT_CERTIFIED if refused else LevelOutcome.SOLVER_FAILURE
