"""Proof that a weight W_m covers a delay range and neglected lags: |error(jw)| <= |W_m| for all w.

The unmodelled factor of the heading plant is x(w)(1 + eps(w)) with x = e^{-jw dT}/(1 + jw tau_x),
|dT| <= D, 0 <= tau_x <= tau_max, and eps a relative misfit of the model class of size
|eps| <= c ("creep": the wheel-speed PI's slow settling that a first-order lag cannot follow,
identified in identify.py; c = 0 for pure delay and lag). The multiplicative error is
e = x(1 + eps) - 1. By the triangle inequality, |x| <= 1 and |e^{-j phi}| = 1 (docs/math.md §delay-cover):

    |x - 1| = |(e^{-jw dT} - 1)/(1 + jw tau_x) - jw tau_x/(1 + jw tau_x)|
            <= min(w D, 2) + w tau_max/sqrt(1 + w^2 tau_max^2)    (both terms monotone in D, tau)
    |x - 1| <= |x| + 1 <= 2,       |e| <= |x - 1| + |x| |eps| <= |x - 1| + c,

so env(w) = min(min(w D, 2) + w tau_max/sqrt(1 + w^2 tau_max^2) + c, 2 + c) bounds |e(w)| for
every admissible dT, tau_x and eps, and |W_m(jw)| > env(w) for all w proves the cover.

Continuous proof (exact, ``prove_continuous_cover``): with R = |W_m(jw)|^2 = N/Q (N, Q
polynomials in w^2), A = w D + c, B^2 = tau^2 w^2/L, L = 1 + tau^2 w^2, the inequality
sqrt(R) >= A + B holds iff P1 = N L - A^2 Q L - tau^2 w^2 Q >= 0 and
P2 = P1^2 - 4 A^2 tau^2 w^2 Q^2 L >= 0 (square twice; Q, L > 0; A >= 0), and
sqrt(R) >= 2 + c iff N - (2 + c)^2 Q >= 0. Pieces, as polynomials in w: "sum" on [0, w_b]
(P1 > 0, P2 > 0) and "cap" on [w_b, inf) (N - (2 + c)^2 Q > 0), w_b just above the exact root of
|W| = 2 + c; each is decided exactly with Sturm sequences over fmpq (sturm.py); w_b is rational
(a rational upper bound of the square root). Discrete proof: interval arithmetic on [0, pi/Tc]
(bisection.py). A frequency grid is used only to report the margin and a refuting witness.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from flint import fmpq, fmpq_poly

from robust_pi.uncertain.proofs.sturm import positive_on, to_fmpq
from robust_pi.uncertain.weighting.weights import ContinuousWeight


class CoverStatus(enum.Enum):
    PROVEN = "proven"
    REFUTED = "refuted"  # a frequency where |W| < envelope was found
    UNDECIDED = "undecided"  # no proof, no witness (e.g. tangency within rounding)


@dataclass(frozen=True, kw_only=True)
class Envelope:
    """env(w) for |dT| <= delay_deviation (s), neglected lags <= neglected_lag (s), misfit <= creep."""

    delay_deviation: float
    neglected_lag: float
    creep: float = 0.0

    @property
    def cap(self) -> float:
        return 2.0 + self.creep

    def value(self, omega) -> np.ndarray:
        w = np.asarray(omega, dtype=float)
        lag = w * self.neglected_lag / np.sqrt(1.0 + (w * self.neglected_lag) ** 2)
        return np.minimum(np.minimum(w * self.delay_deviation, 2.0) + lag + self.creep, self.cap)

    def grid(self, w_max: float | None = None, points: int = 4000) -> np.ndarray:
        """Frequencies spanning the envelope's corners (for margins and designs, not proofs)."""
        scale = self.delay_deviation + self.neglected_lag
        grid = np.logspace(-4.0, 6.0, points) / scale
        return grid if w_max is None else np.append(grid[grid < w_max], w_max)


@dataclass(frozen=True, kw_only=True)
class CoverPiece:
    """One piece of the proof: frequencies [lo, hi] (rad/s; hi None = inf) and what holds there."""

    lo: float
    hi: float | None
    condition: str
    proven: bool


@dataclass(frozen=True, kw_only=True)
class CoverProof:
    """What proves |W_m| >= env (the envelope bounds every admissible error, module docstring).

    ``status``/``pieces``: the envelope cover (continuous: all w; discrete: w in [0, pi/Tc]).
    ``margin`` = min over a dense grid of |W|/env - 1 (a float estimate of the slack; the proof is
    the pieces). ``sampled_data_ratio``: for discrete weights, max over a parameter x frequency
    grid of |exact sampled-data error|/|W_d| (grid evidence only; None if not run).

    Discrete weights also carry the rigorous sampled-data cover (sampled_proof.py): that
    |E| + (1 + |E|) c <= |W_d| for every parameter in ``sampled_data_region`` (tau, residual
    delay T, tau_x ranges, pole-interpolation error included exactly) at the frequencies of the
    ``sampled_data_pieces`` with proven=True; pieces with proven=False are only gridded.
    ``sampled_data_status``: PROVEN (all of [0, pi/Tc]), REFUTED (``sampled_data_witness`` =
    (w, tau, tau_x, T) where it fails), UNDECIDED (some pieces open), None (not attempted).
    """

    status: CoverStatus
    method: str
    domain: str
    envelope: Envelope
    pieces: tuple[CoverPiece, ...]
    margin: float
    witness: float | None
    sampled_data_ratio: float | None = None
    sampled_data_status: CoverStatus | None = None
    sampled_data_pieces: tuple[CoverPiece, ...] = ()
    sampled_data_witness: tuple[float, float, float, float] | None = None
    sampled_data_region: str | None = None

    @property
    def proven(self) -> bool:
        """The envelope cover is proven (for discrete weights see also ``fully_proven``)."""
        return self.status is CoverStatus.PROVEN

    @property
    def sampled_data_proven(self) -> bool:
        return self.sampled_data_status is CoverStatus.PROVEN

    @property
    def fully_proven(self) -> bool:
        """Envelope proven and, for a discrete weight, the sampled-data cover on all of [0, pi/Tc]."""
        return self.proven and (self.sampled_data_status is None and self.sampled_data_ratio is None
                                or self.sampled_data_proven)


def grid_margin(magnitude, envelope: Envelope, omega: np.ndarray) -> tuple[float, float | None]:
    """(min |W|/env - 1 over omega where env > 0, a frequency with |W| < env or None)."""
    env = envelope.value(omega)
    mask = env > 0.0
    ratio = np.abs(magnitude(omega[mask])) / env[mask]
    worst = int(np.argmin(ratio))
    return float(ratio[worst] - 1.0), (float(omega[mask][worst]) if ratio[worst] < 1.0 - 1e-12 else None)


def cover_polynomials(weight: ContinuousWeight, envelope: Envelope) -> dict[str, fmpq_poly]:
    """Exact P1, P2 (sum piece) and N - (2 + c)^2 Q (cap piece) in w (module docstring)."""
    b1, b0, a1 = (to_fmpq(v) for v in (weight.b1, weight.b0, weight.a1))
    D, tau, c = (to_fmpq(v) for v in (envelope.delay_deviation, envelope.neglected_lag, envelope.creep))
    w = fmpq_poly([0, 1])
    N, Q, L = b1**2 * w**2 + b0**2, a1**2 * w**2 + 1, tau**2 * w**2 + 1
    A = D * w + c
    P1 = N * L - A**2 * Q * L - tau**2 * w**2 * Q
    P2 = P1**2 - 4 * A**2 * tau**2 * w**2 * Q**2 * L
    return {"P1": P1, "P2": P2, "cap": N - (2 + c) ** 2 * Q}


def cap_breakpoint(weight: ContinuousWeight, envelope: Envelope) -> fmpq | None:
    """Rational w_b a little above the root of |W(jw)| = 2 + c (None if |W| never exceeds it)."""
    b1, b0, a1 = (to_fmpq(v) for v in (weight.b1, weight.b0, weight.a1))
    cap = 2 + to_fmpq(envelope.creep)
    if b1**2 <= cap**2 * a1**2:
        return None
    root_sq = max((cap**2 - b0**2) / (b1**2 - cap**2 * a1**2), fmpq(0))
    estimate = math.sqrt(float(root_sq.p) / float(root_sq.q)) * (1 + 2**-30) + 2**-40
    w_b = to_fmpq(estimate)
    while w_b**2 <= root_sq:  # make sure w_b is above the root, exactly
        w_b = w_b * (1 + fmpq(1, 2**20))
    return w_b


def prove_continuous_cover(weight: ContinuousWeight, envelope: Envelope) -> CoverProof:
    """Exact proof of |W(jw)| > env(w) for every w >= 0 (Sturm on the pieces), or a refutation."""
    polys = cover_polynomials(weight, envelope)
    w_b = cap_breakpoint(weight, envelope)
    zero = fmpq(0)
    sum_ok = positive_on(polys["P1"], zero, w_b) and positive_on(polys["P2"], zero, w_b)
    hi = None if w_b is None else float(w_b.p) / float(w_b.q)
    pieces = [CoverPiece(lo=0.0, hi=hi, condition="sqrt(R) > wD + c + B (P1 > 0, P2 > 0)", proven=sum_ok)]
    if w_b is not None:
        pieces.append(CoverPiece(lo=hi, hi=None, condition="|W| > 2 + c (N - (2 + c)^2 Q > 0)",
                                 proven=positive_on(polys["cap"], w_b, None)))
    margin, witness = grid_margin(weight.response, envelope, envelope.grid())
    return cover_proof(pieces, margin, witness, envelope, method="sturm-fmpq", domain="continuous, w in [0, inf)")


def cover_proof(pieces, margin, witness, envelope, *, method, domain, sampled=None) -> CoverProof:
    """The proof record of a frequency cover: PROVEN when every piece is proven, REFUTED when a witness
    frequency violates the bound, UNDECIDED otherwise."""
    if all(p.proven for p in pieces):
        status = CoverStatus.PROVEN
    else:
        status = CoverStatus.REFUTED if witness is not None else CoverStatus.UNDECIDED
    return CoverProof(status=status, method=method, domain=domain, envelope=envelope, pieces=tuple(pieces),
                      margin=margin, witness=witness, sampled_data_ratio=sampled)
