"""Produce a certificate: solve the (G)KYP LMIs, round to short rationals, re-prove exactly.

Pipeline (docs/math.md §exact-check): (1) prove nominal stability with a Lyapunov matrix from
scipy (A^T P0 + P0 A = -I, or A^T P0 A - P0 = -I), rounded; (2) per piece, solve the slack form of
the KYP (every frequency) or GKYP (interval) LMI with Clarabel, accepting only status optimal and
slack t <= -eps (piece.py); (3) round every multiplier entry to a dyadic rational;
(4) re-prove the rounded certificate with the exact checker. A certificate is returned only if
step (4) passes; a level that cannot be certified raises NegativeVerdict, a solver failure
NumericalFailure.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Sequence

import numpy as np
import scipy.linalg

from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.certificate.check.cover import covered, piece_range
from robust_pi.certificate.check.exact import round_significant, to_fmpq
from robust_pi.certificate.solve.kyp import KypOptions
from robust_pi.certificate.model import (ALL, ALL_FREQUENCIES, Certificate, Claim, ClaimKind, FixedGains, Interval,
                                         Piece, Proof, System, TimeDomain)
from robust_pi.certificate.solve.piece import PieceSolver
from robust_pi.certificate.check.schema import certificate_to_json
from robust_pi.errors import BadInputError, NegativeVerdict, NumericalFailure
from robust_pi.mu.blocks import BlockStructure


def certify_all_frequencies(A, B, C, D, blocks, beta: float, *, dt: float | None = None, eps: float = 1e-6,
                            intervals: Sequence[Interval] | None = None, kind: str = "robust-stability",
                            names: Sequence[str] | None = None, ranges=None, source: dict | None = None,
                            bits: int = 48, options: KypOptions = KypOptions()) -> Certificate:
    """Certify mu(M) < beta with constant D, G: one KYP LMI for every frequency (intervals None) or
    one GKYP LMI per interval [lo, hi] rad/s (hi None: infinity / Nyquist) with its own scalings.

    The claim covers "all-frequencies" when the intervals cover [0, top], else the listed intervals.
    Raises NegativeVerdict if A is unstable or a piece cannot be certified at this beta."""
    system, structure = validated_system(A, B, C, D, blocks, source)
    check_kind(kind, structure)
    solver = piece_solver(system, structure, dt=dt, eps=eps, bits=bits, options=options)
    pieces = tuple(solver.solve(iv, beta) for iv in (intervals or [ALL]))
    method = "kyp-constant-dg" if intervals is None else "gkyp-piecewise-constant-dg"
    return assemble_certificate(system, structure, beta, pieces, dt=dt, eps=eps, bits=bits, kind=kind,
                                names=names, ranges=ranges, method=method)


def piece_solver(system: System, structure: BlockStructure, *, dt: float | None, eps: float, bits: int,
                 options: KypOptions = KypOptions()) -> PieceSolver:
    """A solver that builds the problem per block scaling (piece.py) and re-solves it over pieces
    and levels. NegativeVerdict if A is not stable (no certificate exists, and the Gramians would not)."""
    _lyapunov(system.A, dt is not None, bits)
    return PieceSolver(system=system, structure=structure, dt=dt, eps=eps, bits=bits, options=options)


def assemble_certificate(system: System, structure: BlockStructure, beta: float, pieces: Sequence[Piece], *,
                         dt: float | None, eps: float, bits: int, kind: str = "robust-stability",
                         names=None, ranges=None, method: str = "gkyp-piecewise-constant-dg",
                         goal_beta: float | None = None, controller: FixedGains | None = None) -> Certificate:
    """Claim + system + proof, then the exact re-check; NumericalFailure if rounding broke it. ``goal_beta`` and
    ``controller`` state, as ``describe`` does, what the proof is about, here before its one exact check."""
    discrete = dt is not None
    intervals = None if [p.interval for p in pieces] == [ALL] else [p.interval for p in pieces]
    claim = Claim(kind=ClaimKind(kind), beta=float(beta), margin=_margin(beta), covers=_covers(intervals, discrete, dt),
                  blocks=tuple(tuple(b) for b in structure.to_blk()),
                  names=None if names is None else tuple(names),
                  ranges=None if ranges is None else tuple(None if r is None else tuple(r) for r in ranges),
                  domain=TimeDomain.DISCRETE if discrete else TimeDomain.CONTINUOUS, dt=dt,
                  goal=None if goal_beta is None else _margin(goal_beta))
    proof = Proof(method=method, lyapunov=_lyapunov(system.A, discrete, bits), pieces=tuple(pieces),
                  eps=eps, rounding_bits=bits)
    system = system if controller is None else replace(system, controller=controller)
    cert = Certificate(claim=claim, system=system, proof=proof)
    report = check_certificate(certificate_to_json(cert))
    if not report.valid:
        raise NumericalFailure("exact re-check of the rounded certificate", report.failures[0], "increase bits or eps")
    return cert


def validated_system(A, B, C, D, blocks, source) -> tuple[System, BlockStructure]:
    A, B, C, D = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (A, B, C, D))
    structure = blocks if isinstance(blocks, BlockStructure) else BlockStructure.from_blk(blocks)
    p, q = structure.matrix_shape
    n = A.shape[0]
    for key, mat, shape in (("A", A, (n, n)), ("B", B, (n, q)), ("C", C, (p, n)), ("D", D, (p, q))):
        if mat.shape != shape:
            raise BadInputError(f"expected shape {shape} for blocks {structure.to_blk()}, got {mat.shape}", key=key)
        if not np.all(np.isfinite(mat)):
            raise BadInputError("matrix has NaN or Inf entries", key=key)
    return System(A=A, B=B, C=C, D=D, source=source), structure


def check_kind(kind: str, structure: BlockStructure) -> None:
    """robust-performance needs the fictitious performance block last, as a full complex block."""
    if kind not in {k.value for k in ClaimKind}:
        raise BadInputError(f"unknown claim kind {kind!r}; expected one of {[k.value for k in ClaimKind]}", key="kind")
    if kind == ClaimKind.ROBUST_PERFORMANCE.value and structure.blocks[-1].kind != "full":
        raise BadInputError("robust-performance needs the performance block last, as a full complex block [m, n]",
                            key="blocks")


def _lyapunov(A: np.ndarray, discrete: bool, bits: int) -> np.ndarray:
    eigs = np.linalg.eigvals(A)
    value = float(np.max(np.abs(eigs))) if discrete else float(np.max(eigs.real))
    if value >= (1.0 if discrete else 0.0):
        what = "spectral radius" if discrete else "spectral abscissa"
        raise NegativeVerdict(f"the nominal closed loop is not stable ({what} {value:.6g}): no certificate exists")
    eye = np.eye(A.shape[0])
    P0 = scipy.linalg.solve_discrete_lyapunov(A.T, eye) if discrete else scipy.linalg.solve_continuous_lyapunov(A.T, -eye)
    return round_significant(0.5 * (P0 + P0.T), bits)


def describe(cert: Certificate, *, goal_beta: float | None = None, controller: FixedGains | None = None,
             source: dict | None = None) -> Certificate:
    """The same proof, with what it is about stated: the goal (as the margin 1/goal_beta that
    mu < goal_beta means), the controller the loop is closed with, the provenance (replaces
    system.source when given). These fields are descriptive and enter no inequality, so the proof
    stays valid; the result is re-checked exactly all the same (NumericalFailure if it were not)."""
    claim = cert.claim if goal_beta is None else replace(cert.claim, goal=_margin(goal_beta))
    system = replace(cert.system, controller=cert.system.controller if controller is None else controller,
                     source=cert.system.source if source is None else source)
    out = Certificate(claim=claim, system=system, proof=cert.proof)
    report = check_certificate(certificate_to_json(out))
    if not report.valid:
        raise NumericalFailure("exact re-check of the described certificate", report.failures[0], "report this")
    return out


def _margin(beta: float) -> float:
    """The largest float m <= 1/beta (exactly: m * beta <= 1)."""
    margin = 1.0 / float(beta)
    while to_fmpq(margin) * to_fmpq(beta) > 1:
        margin = float(np.nextafter(margin, 0.0))
    return margin


def _covers(intervals, discrete: bool, dt):
    if intervals is None:
        return ALL_FREQUENCIES
    ranges = [piece_range(iv) for iv in intervals]
    if covered(to_fmpq(0), None, ranges, discrete, None if dt is None else to_fmpq(dt)):
        return ALL_FREQUENCIES
    return tuple((float(lo), None if hi is None else float(hi)) for lo, hi in intervals)
