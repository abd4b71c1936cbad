"""An adaptive cover of every frequency by GKYP pieces with their own constant scalings.

Constant D, G for every frequency at once (one KYP LMI) is conservative: for a real scalar block
the every-frequency G of a real system is forced to (near) zero, and one D must serve every
frequency. Piecewise-constant scalings on a cover of intervals approach the frequency-wise mixed-mu
bound as the cover is refined (docs/math.md §gkyp; Ferreres' split-and-verify algorithm,
described there). Here: start from a coarse cover (continuous: [0, w_lo], log-spaced intervals to
w_hi, [w_hi, inf); discrete: equal intervals of theta up to Nyquist), and bisect every interval
that cannot be certified (geometric midpoint in continuous time when lo > 0, and in discrete time
in the low band below LOW_BAND x Nyquist, where the piece containing 0 shrinks by 8 per split:
with integral action the scalings vary with log frequency there) until it is certified or
narrower than ``min_width`` relative (``_too_narrow``). Before each split the frequency-wise LMI is tried at the
split point (pointwise.py): if no D, G work there, the level is hopeless and the search stops with
NegativeVerdict (the LMI is skipped when a solver-free D-G bound at that point is already below
the level). Otherwise, at the limits, the last piece's error is raised (NegativeVerdict
for a slack > -eps, NumericalFailure if the solver never reached status optimal there). A piece
whose solve was not optimal is split like an uncertified one: it is never used. Each piece (and the
pointwise test) works on M with its own power-of-two block scaling (io_scaling.py, piece.py;
a problem compiled for a nearby scaling is reused first). None of this changes what a piece
proves: every piece is re-proven by the exact checker.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.certificate.solve.certificate import check_kind, validated_system, assemble_certificate, piece_solver
from robust_pi.certificate.solve.io_scaling import osborne_scaling
from robust_pi.certificate.solve.kyp import KypOptions
from robust_pi.certificate.model import Certificate
from robust_pi.certificate.solve.pointwise import frequency_response, pointwise_slack
from robust_pi.errors import NegativeVerdict, NumericalFailure


#: Fraction of the Nyquist frequency below which discrete-time pieces are refined in log frequency.
LOW_BAND = 0.05


@dataclass(frozen=True, kw_only=True)
class CoverOptions:
    """Initial pieces per decade (continuous) or in total (discrete), and the refinement limits."""

    per_decade: int = 1
    discrete_pieces: int = 4
    max_pieces: int = 64
    min_width: float = 1e-3
    low_band_splits: int = 0     # discrete: the first piece [0, w1] starts pre-split into octaves (initial_cover)


def certify_cover(A, B, C, D, blocks, beta: float, *, dt: float | None = None, eps: float = 1e-6,
                  bits: int = 48, kind: str = "robust-stability", names=None, ranges=None,
                  source: dict | None = None, cover: CoverOptions = CoverOptions(),
                  options: KypOptions = KypOptions(), goal_beta: float | None = None,
                  controller=None) -> Certificate:
    """Certify mu(M) < beta at every frequency with a refined cover of GKYP pieces (``goal_beta``,
    ``controller``: what the certificate is about, stated before its exact check, as assemble_certificate)."""
    system, structure = validated_system(A, B, C, D, blocks, source)
    check_kind(kind, structure)
    solver = piece_solver(system, structure, dt=dt, eps=eps, bits=bits, options=options)
    todo = list(initial_cover(system.A, dt, cover))
    pieces = []
    while todo:
        interval = todo.pop(0)
        last = len(pieces) + len(todo) + 2 > cover.max_pieces or _too_narrow(interval, dt, cover.min_width)
        try:
            pieces.append(solver.solve(interval, beta, retry_own=last))
        except (NegativeVerdict, NumericalFailure) as exc:
            if last:
                raise _final(exc, beta, interval, len(pieces)) from None
            halves = split(interval, dt)
            _stop_if_pointwise_infeasible(system, structure, beta, halves[0][1], dt)
            todo[:0] = halves
    pieces.sort(key=lambda p: p.interval[0])
    return assemble_certificate(system, structure, beta, pieces, dt=dt, eps=eps, bits=bits, kind=kind,
                                names=names, ranges=ranges, method="gkyp-piecewise-constant-dg",
                                goal_beta=goal_beta, controller=controller)


def _stop_if_pointwise_infeasible(system, structure, beta: float, omega: float, dt: float | None) -> None:
    """NegativeVerdict if no constant D, G satisfy the mixed-mu inequality at omega (pointwise.py).

    First a solver-free D-G bound (robust_pi.tuning.fast_dstep: BFGS on the smoothed bound, the value
    recomputed by the generalised-eigenvalue check): if it is below beta, such D, G exist and the
    LMI need not be solved. (Imported here, not at module level: tuning builds on certificate.)"""
    from robust_pi.mu.grid_dstep import fast_dg_step

    M = frequency_response(system.A, system.B, system.C, system.D, omega, dt)
    if fast_dg_step(M[None], structure).upper[0] < beta:
        return
    slack = pointwise_slack(osborne_scaling([M], structure).matrix(M, structure), structure, beta)  # same verdict, better conditioned
    if slack is not None and slack > 0:
        raise NegativeVerdict(f"cannot certify mu < {beta:.6g}: at omega = {omega:.6g} rad/s no D, G satisfy the "
                              f"frequency-wise mixed-mu inequality (best slack {slack:.3g} > 0, solver verdict), "
                              "so no cover piece containing it can be certified")


def _final(exc: Exception, beta: float, interval, certified: int) -> Exception:
    """The error of the last failed piece: a negative verdict stays one; a solver failure stays one."""
    text = f"on {list(interval)} rad/s even after refining the cover ({certified} pieces certified): {exc}"
    if isinstance(exc, NumericalFailure):
        return NumericalFailure("GKYP cover", text, "raise beta or eps")
    return NegativeVerdict(f"cannot certify mu < {beta:.6g} " + text)


def initial_cover(A: np.ndarray, dt: float | None, cover: CoverOptions) -> list[tuple[float, float | None]]:
    """Coarse intervals covering [0, inf) (continuous) or [0, pi/dt] (discrete; hi None = Nyquist)."""
    if dt is not None:
        edges = np.linspace(0.0, np.pi / dt, cover.discrete_pieces + 1)
        pieces = [(float(lo), float(hi)) for lo, hi in zip(edges[:-2], edges[1:-1])] + [(float(edges[-2]), None)]
        return _low_band(pieces[0][1], cover.low_band_splits) + pieces[1:] if cover.low_band_splits else pieces
    mags = np.abs(np.linalg.eigvals(A))
    mags = mags[mags > 0]
    lo_exp = int(np.floor(np.log10(mags.min() if mags.size else 1.0))) - 1
    hi_exp = int(np.ceil(np.log10(mags.max() if mags.size else 1.0))) + 1
    edges = np.logspace(lo_exp, hi_exp, (hi_exp - lo_exp) * cover.per_decade + 1)
    return ([(0.0, float(edges[0]))] + [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])]
            + [(float(edges[-1]), None)])


def _low_band(top: float, octaves: int) -> list[tuple[float, float]]:
    """[0, top] as [0, w/8], [w/8, w], [w, 2w], ..., [top/2, top] with w = top / 2^octaves: the pieces
    the low-band splits (``split``) would reach after ``octaves`` + 1 failures at 0, given at once."""
    w = top / 2.0**octaves
    edges = [w * 2.0**k for k in range(octaves + 1)]
    return [(0.0, w / 8.0), (w / 8.0, edges[0])] + [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])]


def split(interval, dt: float | None) -> list[tuple[float, float | None]]:
    """Two halves: geometric midpoint for continuous [lo > 0, hi], arithmetic otherwise; an
    unbounded continuous [lo, inf) splits at 10 lo; [lo, Nyquist] at the middle of [lo, pi/dt].
    Discrete time at low frequency (where the loop's integral action makes the scalings vary with
    log frequency): [lo > 0, hi] with hi > 4 lo splits at the geometric midpoint, and [0, hi] with
    hi <= LOW_BAND * pi/dt at hi / 8 (so the piece containing 0 shrinks geometrically)."""
    lo, hi = interval
    if hi is None:
        top = 10.0 * lo if dt is None else np.pi / dt
        mid = top if dt is None else 0.5 * (lo + top)
        return [(lo, float(mid)), (float(mid), None)]
    if dt is not None and lo == 0 and hi <= LOW_BAND * np.pi / dt:
        mid = hi / 8.0
    elif lo > 0 and (dt is None or hi > 4.0 * lo):
        mid = np.sqrt(lo * hi)
    else:
        mid = 0.5 * (lo + hi)
    return [(lo, float(mid)), (float(mid), hi)]


def _too_narrow(interval, dt: float | None, min_width: float) -> bool:
    """Continuous: width <= min_width * hi. Discrete: width <= min_width * pi/dt, except in the low
    band (hi <= LOW_BAND * pi/dt) where it is relative to the frequency itself, width <= min_width * hi,
    and the piece containing 0 stops at hi <= min_width * 1e-3 * pi/dt."""
    lo, hi = interval
    if hi is None:
        return False
    if dt is None:
        return (hi - lo) <= min_width * hi
    nyquist = np.pi / dt
    if lo == 0:
        return hi <= min_width * 1e-3 * nyquist
    return (hi - lo) <= min_width * (hi if hi <= LOW_BAND * nyquist else nyquist)
