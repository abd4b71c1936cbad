"""Rigorous proof that W_d covers the exact sampled-data error, by branch and bound in arb.

Claim, for every theta = w Tc in [0, pi], tau in [tau_lo, tau_hi], T in [T_lo, T_hi] and
tau_x in [0, tau_x_max] (and any class misfit |eps| <= c, cover.py): the rate-additive need of
rate_error.py is below |W_d|. Written without a quotient, with the numerators of sampled_terms.py,

    (1 + c) |q^{m-n} N_t - N_m| + c |N_m|  <  |W_d(e^{j theta})| |N_ref|,   N_ref = Tc (1 - a q).   (*)

On a box X of (theta, tau, g[, tau_x]) the moduli of the three numerators and of W_d are bounded in
centred form (dual.modulus_bounds). If upper(lhs) < lower(rhs), (*) holds on all of X; if at the
box centre the point enclosures give lower(lhs) > upper(rhs), (*) fails there (a rigorous
witness); otherwise X is halved along the variable with the largest gradient x radius
contribution. Boxes left after ``max_boxes`` are reported, not hidden: their theta-ranges are
the frequencies where the cover is only sampled (CoverProof.sampled_data_pieces).

With a relative weight W_r as well (the class misfit as its own block, G_true = k G_ref (R_a (1 + W_r
Delta_r) + W_d Delta_c), robust_pi.tuning.split_misfit; docs/math.md §relative-misfit), a true plant
with rate error E lies in the set where |E| <= |W_r| |R_a| + |W_d| (R_a = N_m/N_ref), and the claim is

    (1 + c) |q^{m-n} N_t - N_m| + c |N_m|  <  |W_d| |N_ref| + |W_r| |N_m|        (**)

decided by the same branch and bound (``weight_r``; W_r = None is (*)), with the lower bound of |N_m|
now on the right side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from flint import arb

from robust_pi.io.fork_map import ordered_map

from robust_pi.uncertain.proofs.dual import Dual, modulus_bounds
from robust_pi.uncertain.proofs.sampled_terms import (ModelConstants, lag_part_bound, model_numerator, reference_numerator,
                                               shifted, true_numerator, unit_q)

THETA_MAX = math.nextafter(math.pi, 4.0)  # a float just above pi


@dataclass(frozen=True, kw_only=True)
class SampledProofResult:
    proven: bool
    boxes: int
    open_theta: tuple[tuple[float, float], ...]  # theta-ranges of boxes neither proven nor refuted
    witness: tuple[float, float, float, float] | None  # (omega rad/s, tau, tau_x, T) where (*) fails


def centre_radius(lo: float, hi: float) -> tuple[float, arb]:
    """A float centre x0 in [lo, hi] and an arb radius r with [lo, hi] inside [x0 - r, x0 + r]."""
    x0 = 0.5 * (lo + hi)
    x0 = min(max(x0, lo), hi)
    return x0, max((arb(hi) - x0).upper(), (x0 - arb(lo)).upper())


def _outward(value: Fraction, up: bool) -> float:
    x = float(value)
    if (Fraction(x) < value) if up else (Fraction(x) > value):
        x = math.nextafter(x, math.inf if up else -math.inf)
    return x


def delay_pieces(lo: float, hi: float, Tc: float) -> list[tuple[int, float, float]]:
    """(m, g_lo, g_hi): T = (m + 1) Tc - g covers [lo, hi] with 0 <= g <= Tc (exact rationals)."""
    L, H, P = Fraction(lo), Fraction(hi), Fraction(Tc)
    out = []
    for m in range(math.floor(L / P), math.floor(H / P) + 1):
        g_lo = max((m + 1) * P - H, Fraction(0))
        g_hi = min((m + 1) * P - L, P)
        if g_lo <= g_hi:
            out.append((m, _outward(g_lo, False), _outward(g_hi, True)))
    return out


def error_numerators(m: int, k: ModelConstants, variables):
    """(q^{m-n} N_t - N_m, N_m, N_ref) at plain balls or Duals; variables (theta, tau, g[, tau_x])."""
    theta, tau, g = variables[:3]
    tau_x = variables[3] if len(variables) > 3 else None
    q = unit_q(theta)
    nm = model_numerator(q, tau, k)
    return shifted(true_numerator(q, tau, g, tau_x, k), q, m - k.n) - nm, nm, reference_numerator(q, tau, k)


def weight_value(weight, q):
    """W_d as a function of q = z^-1 (q a ball or a Dual)."""
    num = arb(weight.num[-1])
    for v in reversed(weight.num[:-1]):
        num = num * q + arb(v)
    if not weight.den:
        return num
    den = arb(weight.den[-1])
    for v in reversed(weight.den[:-1]):
        den = den * q + arb(v)
    return num / (den * q + 1)


def _weight_bounds(weight, theta_duals, theta_mid, radii):
    """(lower bound of |W| on the theta range, W at the centre) of a DiscreteWeight."""
    w_box = weight_value(weight, unit_q(theta_duals))
    if not isinstance(w_box, Dual):  # a constant weight
        w_box = Dual(w_box, tuple(arb(0) for _ in radii))
    w_mid = weight_value(weight, unit_q(theta_mid))
    return modulus_bounds(w_mid, w_box, radii[:1])[0], w_mid


def check_box(box, m: int, k: ModelConstants, weight, creep: float, weight_r=None):
    """'proven', 'refuted' or the index of the variable to split, for (*) or, with ``weight_r``, (**)
    (module docstring).

    box = ((theta), (tau), (g)[, (tau_x)]); a tau_x range starting at 0 is not a variable of the
    centred form: its part is bounded by ``lag_part_bound`` (the tau_x -> 0 limit is removable).
    |diff|, |N_m|, |N_ref| and |W_d| are bounded over the box by dual.modulus_bounds (centred form, the
    gradient split into the parts along and across f(x0)).
    """
    lag_from_zero = box[3][1] if len(box) > 3 and box[3][0] == 0.0 else None
    parts = [centre_radius(lo, hi) for lo, hi in (box[:3] if lag_from_zero is not None else box)]
    mids, radii = [arb(x0) for x0, _ in parts], [r for _, r in parts]
    duals = [Dual.variable(arb(x0, r), i, len(parts)) for i, (x0, r) in enumerate(parts)]
    d_box, n_box, r_box = error_numerators(m, k, duals)
    d_mid, n_mid, r_mid = error_numerators(m, k, mids)
    w_lo, w_mid = _weight_bounds(weight, duals[0], mids[0], radii)
    extra = arb(0)
    if lag_from_zero is not None and lag_from_zero > 0.0:
        extra = lag_part_bound(unit_q(arb(*parts[0])), arb(*parts[1]), arb(*parts[2]), lag_from_zero, k)
    c = arb(creep)
    _, d_hi, d_share = modulus_bounds(d_mid, d_box, radii)
    n_lo, n_hi, n_share = modulus_bounds(n_mid, n_box, radii)
    r_lo, _, r_share = modulus_bounds(r_mid, r_box, radii)
    relative_lo, relative_mid, relative_scale = arb(0), arb(0), 0.0   # the W_r |N_m| term of (**)
    if weight_r is not None:
        wr_lo, wr_mid = _weight_bounds(weight_r, duals[0], mids[0], radii)
        relative_lo, relative_mid = wr_lo * n_lo, abs(wr_mid) * abs(n_mid)
        relative_scale = float(abs(wr_mid).upper())
    if (w_lo * r_lo + relative_lo - (1 + c) * (d_hi + extra) - c * n_hi) > 0:
        return "proven"
    if ((1 + c) * abs(d_mid) + c * abs(n_mid) - abs(w_mid) * abs(r_mid) - relative_mid) > 0:
        return "refuted"
    scale = float(abs(w_mid).upper())
    wide = [(1 + creep) * sd + (creep + relative_scale) * sn + scale * sr
            for sd, sn, sr in zip(d_share, n_share, r_share)]
    if extra > 0:
        wide.append(float(extra.upper()))
    return max(range(len(wide)), key=wide.__getitem__)


def prove_sampled_cover(weight, constants: ModelConstants, *, tau: tuple[float, float],
                        delay: tuple[float, float], tau_x_max: float, creep: float, bands: int = 64,
                        band_boxes: int = 20_000, max_boxes: int = 200_000, weight_r=None,
                        only: tuple[int, ...] | None = None) -> SampledProofResult:
    """Decide (*) on [0, pi] x tau x delay x [0, tau_x_max] (module docstring), or (**) with ``weight_r``.

    [0, pi] is cut into ``bands`` equal theta-bands, each decided by depth-first bisection with at
    most ``band_boxes`` boxes; a band that runs out is reported open as a whole, and so is every
    band not started once ``max_boxes`` have been used in total (bands taken in order of theta).
    A band's outcome depends on that band alone, so the bands are decided on the machine's cores
    (robust_pi.io.fork_map, in order) and their box counts summed in order afterwards: the result,
    box count included, is the one the bands decided one after the other give.

    ``only``: decide just these band indices (0 = lowest theta); the result (proven, open_theta, boxes)
    then speaks of them alone. For a caller that proved the other bands for weights pointwise no larger
    in modulus: the right side of (*) / (**) grows with |W_d| and |W_r|, so those bands stay proven.
    """
    pieces = delay_pieces(delay[0], delay[1], constants.Tc)
    edges = band_edges(bands)
    chosen = range(bands) if only is None else sorted(set(only))
    jobs = [_Band(lo=edges[i], hi=edges[i + 1], pieces=tuple(pieces), tau=tuple(tau), tau_x_max=tau_x_max,
                  constants=constants, weight=weight, weight_r=weight_r, creep=creep, band_boxes=band_boxes)
            for i in chosen]
    count, open_bands = 0, []
    outcomes = ordered_map(_decide_band, jobs)
    try:
        for i, job in enumerate(jobs):
            if count >= max_boxes:   # the budget is spent: this band (and every later one) is open
                open_bands += [(j.lo, j.hi) for j in jobs[i:]]
                break
            outcome = next(outcomes)
            if outcome.witness is not None:
                return SampledProofResult(proven=False, boxes=count + outcome.used, open_theta=(),
                                          witness=outcome.witness)
            if not outcome.proven:
                open_bands.append((job.lo, job.hi))
            count += outcome.used
    finally:
        outcomes.close()
    return SampledProofResult(proven=not open_bands, boxes=count, open_theta=merge_intervals(open_bands), witness=None)


def band_edges(bands: int) -> list[float]:
    """The theta edges of prove_sampled_cover's ``bands`` equal bands of [0, pi] (the last just above pi)."""
    return [THETA_MAX * i / bands for i in range(bands)] + [THETA_MAX]


@dataclass(frozen=True, kw_only=True)
class _Band:
    """One theta-band of prove_sampled_cover with everything its bisection needs."""

    lo: float
    hi: float
    pieces: tuple[tuple[int, float, float], ...]
    tau: tuple[float, float]
    tau_x_max: float
    constants: ModelConstants
    weight: object
    weight_r: object                            # None: claim (*); a DiscreteWeight: (**)
    creep: float
    band_boxes: int


@dataclass(frozen=True, kw_only=True)
class _BandOutcome:
    used: int                                   # boxes checked, the refuted one included
    proven: bool                                # every box of the band proven
    witness: tuple[float, float, float, float] | None


def _decide_band(band: _Band) -> _BandOutcome:
    """Depth-first bisection of one band: proven, open (``band_boxes`` reached) or refuted (a witness)."""
    lag = [(0.0, band.tau_x_max)] if band.tau_x_max > 0.0 else []
    stack = [(m, tuple([(band.lo, band.hi), band.tau, (g_lo, g_hi)] + lag)) for m, g_lo, g_hi in band.pieces]
    used = 0
    while stack:
        m, box = stack.pop()
        used += 1
        verdict = check_box(box, m, band.constants, band.weight, band.creep, band.weight_r)
        if verdict == "proven":
            continue
        if verdict == "refuted":
            return _BandOutcome(used=used, proven=False, witness=_witness(box, m, band.constants.Tc))
        a, b = box[verdict]
        mid = 0.5 * (a + b)
        if used + len(stack) >= band.band_boxes or not a < mid < b:
            return _BandOutcome(used=used, proven=False, witness=None)
        stack += [(m, box[:verdict] + (half,) + box[verdict + 1:]) for half in ((mid, b), (a, mid))]
    return _BandOutcome(used=used, proven=True, witness=None)


def _witness(box, m: int, Tc: float) -> tuple[float, float, float, float]:
    """(omega, tau, tau_x, T) of the box centre where (*) was refuted (tau_x = 0 for [0, t] boxes)."""
    theta, tau, g = (centre_radius(lo, hi)[0] for lo, hi in box[:3])
    tau_x = 0.0 if len(box) < 4 or box[3][0] == 0.0 else centre_radius(*box[3])[0]
    return theta / Tc, tau, tau_x, (m + 1) * Tc - g


def merge_intervals(intervals) -> tuple[tuple[float, float], ...]:
    """The union of closed intervals (lo, hi) as sorted disjoint intervals."""
    out: list[list[float]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1]:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return tuple((lo, hi) for lo, hi in out)
