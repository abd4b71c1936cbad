"""The claim of a certificate in plain words (what ``robust-pi check`` prints)."""

from __future__ import annotations

from robust_pi.certificate.check.subject import subject_in_words
from robust_pi.certificate.model import ALL_FREQUENCIES, Certificate, ClaimKind, TimeDomain


def claim_in_words(cert: Certificate) -> tuple[str, ...]:
    """Sentences stating exactly what a valid certificate proves (and what it does not)."""
    c, s = cert.claim, cert.system
    discrete = c.domain is TimeDomain.DISCRETE
    n, (p, q) = s.A.shape[0], s.D.shape
    loop = (f"the discrete-time closed loop M(z) = C (zI - A)^-1 B + D with sample time {c.dt:g} s"
            if discrete else "the continuous-time closed loop M(s) = C (sI - A)^-1 B + D")
    where = ("at every frequency (0 to pi/dt)" if discrete else "at every frequency (0 to infinity)") \
        if c.covers == ALL_FREQUENCIES else "on the frequencies " + ", ".join(_interval(i, discrete) for i in c.covers)
    lines = [
        f"Claim ({c.kind.value}) about {loop} given in system.A..D ({n} states, M is {p}x{q}).",
        f"Uncertainty: Delta = diag(blocks {[list(b) for b in c.blocks]}) in MATLAB mussv BLK form"
        + _described(c) + ".",
        f"If every check below passes, this is proven: A is {'Schur' if discrete else 'Hurwitz'} stable and mu_Delta(M) < beta = {c.beta:.6g} {where}, "
        f"i.e. det(I - M Delta) != 0 there for every structured Delta with sigma_max(Delta) <= 1/beta = {1 / c.beta:.6g}.",
    ]
    lines.append(_consequence(cert))
    if c.goal is not None:
        lines.append(f"Goal of the claim: margin >= {c.goal:g} at every frequency (claim.goal); "
                     + ("reached." if c.covers == ALL_FREQUENCIES and c.margin >= c.goal else
                        "NOT reached: the proof, if valid, establishes a weaker claim than its goal."))
    lines += subject_in_words(s.controller, s.source)
    pr = cert.proof
    lines.append(f"Proof: {pr.method}, {len(pr.pieces)} piece(s); multipliers stored as exact dyadic rationals "
                 f"(rounded to {pr.rounding_bits} significant bits after a solve with margin eps = {pr.eps:g}); "
                 "validity depends only on the exact checks below, not on eps or the rounding.")
    if s.source is not None:
        lines.append("The closed loop is taken from system.A..D as written; system.source "
                     f"({', '.join(sorted(s.source))}) is provenance, checked only by hash when --scenario is given.")
    return tuple(lines)


def _consequence(cert: Certificate) -> str:
    c = cert.claim
    if c.covers != ALL_FREQUENCIES:
        return ("Only the listed frequencies are covered, so this alone does NOT prove robust stability; "
                f"claimed margin {c.margin:.6g} refers to those frequencies.")
    robust = "robust: margin >= 1" if c.margin >= 1 else "NOT robust for the full unit set: margin < 1"
    if c.kind is ClaimKind.ROBUST_PERFORMANCE:
        return (f"Robust performance with margin {c.margin:.6g} ({robust}): for every Delta of the other blocks with "
                f"sigma_max < {c.margin:.6g} (real parameters constant, complex blocks stable LTI) the loop is stable "
                f"and the gain of the performance channel (last block) is < beta = {c.beta:.6g} at every frequency.")
    return (f"Robust stability with margin {c.margin:.6g} ({robust}): the loop stays stable for every structured Delta "
            f"with sigma_max(Delta) < {c.margin:.6g} (real parameters constant, complex blocks stable LTI).")


def _described(c) -> str:
    parts = []
    for i in range(len(c.blocks)):
        name = c.names[i] if c.names else f"block {i}"
        rng = c.ranges[i] if c.ranges else None
        parts.append(name + (f" in [{rng[0]:g}, {rng[1]:g}]" if rng else ""))
    return " (" + "; ".join(parts) + "; names and ranges are descriptive, not checked)" if (c.names or c.ranges) else ""


def _interval(interval, discrete: bool) -> str:
    lo, hi = interval
    top = ("pi/dt" if discrete else "infinity") if hi is None else f"{hi:g}"
    return f"[{lo:g}, {top}] rad/s"
