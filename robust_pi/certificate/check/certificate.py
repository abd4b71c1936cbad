"""Solver-free checker of robust-pi/certificate@1: every inequality re-proven in exact arithmetic.

From the data the file carries it rebuilds, as exact rationals (floats are dyadic rationals):
(1) margin * beta <= 1; (2) nominal stability, P0 > 0 and the Lyapunov inequality; (3) for each
piece (piece.py): D_i > 0, Q >= 0, Hermitian P, G, and the (G)KYP matrix L < 0 (kyp.py), plus,
for a continuous-time piece reaching omega = infinity through the high band, the inequality at
infinity; (3') for a piece with dynamic multipliers, the checks of dynamic.py; (4) for
discrete-time arcs, that each stored arc contains its interval (ball arithmetic, regions.py);
(5) that the pieces' frequencies contain every claimed frequency (cover.py). Definiteness is an
exact LDL^T (definite.py); the report names the failing piece, inequality and pivot. Nothing in
this package imports a solver (tests/certificate/test_layers.py).
"""

from __future__ import annotations

from dataclasses import dataclass

from robust_pi.certificate.check.cover import claimed_intervals, covered, piece_range
from robust_pi.certificate.check.exact import to_fmpq
from robust_pi.certificate.check.kyp import real_cmat
from robust_pi.certificate.check.piece import check_piece, check_stability, interval_text
from robust_pi.certificate.check.schema import certificate_from_json
from robust_pi.certificate.check.structure import parse_blk
from robust_pi.certificate.check.words import claim_in_words
from robust_pi.certificate.model import ALL_FREQUENCIES, Certificate, Claim, ClaimKind, TimeDomain


@dataclass(frozen=True, kw_only=True)
class CheckReport:
    """``valid`` iff every inequality was proven; ``lines`` says what was checked, in order.

    ``goal_met``: the claim reaches its stated goal (claim.goal, a margin): it covers every
    frequency and margin >= goal, decided exactly; True when no goal is stated. ``summary`` is the
    claim in one phrase ("robust for 0.81× the set"). ``passed`` (valid and goal met) is what
    ``robust-pi check`` exits 0 on."""

    valid: bool
    claim: tuple[str, ...]
    lines: tuple[str, ...]
    failures: tuple[str, ...]
    goal: float | None = None
    goal_met: bool = True
    summary: str = ""

    @property
    def passed(self) -> bool:
        return self.valid and self.goal_met

    def verdict(self, lines: tuple[str, ...] | None = None, failures: tuple[str, ...] | None = None) -> str:
        """The first line of ``robust-pi check``: validity, the claim in one phrase, and its goal.
        ``lines``/``failures`` default to the report's (a caller may add checks of its own)."""
        lines, failures = self.lines if lines is None else lines, self.failures if failures is None else failures
        if failures:
            return f"INVALID: {len(failures)} of {len(lines)} checks not proven; first: {failures[0]}"
        goal = "" if self.goal is None else f", goal {self.goal:g}" + (" met" if self.goal_met else " NOT met")
        head = f"VALID: every inequality proven ({len(lines)} checks)" if self.goal_met else "proof valid"
        return f"{head}; claim: {self.summary}{goal}"


def check_certificate(doc: dict, source: str = "<certificate>") -> CheckReport:
    """Parse strictly (BadInputError if malformed) and prove every inequality exactly."""
    cert = certificate_from_json(doc, source)
    return _report(cert, _check(cert))


def check_certificate_on(doc: dict, matrices, source: str = "<certificate>") -> CheckReport:
    """The certificate's proof (scalings, KYP and Lyapunov matrices, pieces) checked exactly against
    another closed loop (A, B, C, D) of the same shapes, e.g. the loop with the gains the firmware
    really runs (quantised). Valid means the same inequalities hold, exactly, for that loop."""
    cert = certificate_from_json(doc, source)
    shapes = [getattr(cert.system, k).shape for k in "ABCD"]
    given = [tuple(getattr(m, "shape", ())) for m in matrices]
    if given != [tuple(x) for x in shapes]:
        raise ValueError(f"{source}: closed loop of shapes {given}, the certificate's are {shapes}")
    return _report(cert, _check(cert, matrices))


def _report(cert: Certificate, results) -> CheckReport:
    """The CheckReport of the (proven?, what) pairs ``results`` about ``cert``."""
    results = list(results)
    lines = tuple(("proven: " if ok else "NOT PROVEN: ") + text for ok, text in results)
    failures = tuple(text for ok, text in results if not ok)
    c = cert.claim
    return CheckReport(valid=not failures, claim=claim_in_words(cert), lines=lines, failures=failures,
                       goal=c.goal, goal_met=goal_met(c), summary=claim_summary(c))


def goal_met(claim: Claim) -> bool:
    """True iff no goal is stated, or the claim covers every frequency with margin >= goal (exact)."""
    if claim.goal is None:
        return True
    return claim.covers == ALL_FREQUENCIES and to_fmpq(claim.margin) >= to_fmpq(claim.goal)


def claim_summary(claim: Claim) -> str:
    """The claim in one phrase: robust for margin x the set, or mu < beta on listed frequencies."""
    if claim.covers != ALL_FREQUENCIES:
        return f"mu < {claim.beta:.6g} on the listed frequencies only (no robustness claim)"
    return f"robust for {_ratio(claim.margin, claim.goal)}× the set"


def _ratio(margin: float, goal: float | None) -> str:
    """margin with 3 significant digits, more when needed to tell it apart from the goal."""
    for digits in range(3, 18):
        text = f"{margin:.{digits}g}"
        if goal is None or (margin >= goal) == (float(text) >= goal):
            return text
    return repr(margin)


def _check(cert: Certificate, matrices=None):
    claim, system = cert.claim, cert.system
    discrete = claim.domain is TimeDomain.DISCRETE
    blocks = parse_blk([list(b) for b in claim.blocks], "<certificate>", "claim.uncertainty.blocks")
    beta = to_fmpq(claim.beta)
    yield to_fmpq(claim.margin) * beta <= 1, f"margin * beta = {claim.margin!r} * {claim.beta!r} <= 1"
    if claim.kind is ClaimKind.ROBUST_PERFORMANCE:
        yield blocks[-1].kind == "full", "the last block (performance block) is a full complex block"
    stored = [getattr(system, k) for k in "ABCD"] if matrices is None else list(matrices)
    A, B, C, Dm = (real_cmat(m) for m in stored)
    yield from check_stability(A, cert.proof.lyapunov, discrete)
    dt = None if claim.dt is None else to_fmpq(claim.dt)
    for index, piece in enumerate(cert.proof.pieces):
        yield from check_piece(index, piece, blocks, (A, B, C, Dm), beta * beta, discrete, dt)
    ranges = [piece_range(p.interval) for p in cert.proof.pieces]
    for lo, hi in claimed_intervals(claim.covers):
        yield covered(lo, hi, ranges, discrete, dt), f"the pieces cover the claimed interval {interval_text(lo, hi, discrete)}"
