"""The delay's error carried relative too: a frequency-dependent W_r and a small high-pass W_d, proven jointly.

split_misfit.py's "relative" form charges the class misfit c to a relative block and everything else
(fractional delay, ZOH, lag) to the rate-additive W_d = (1 + c) W_0. The fractional-delay error of the
ranged latency is relative as well (|e^{-jw dT} - 1| ~ w |dT| of the plant's own response), yet a
rate-additive weight must carry it at the fastest member's |R_a| (~1), about twice the slow members'.
Here the whole need is split by frequency instead: the true plant is in the set

    G_true = k G_ref (R_a (1 + W_r Delta_r) + W_d Delta_c),   |Delta_r|, |Delta_c| <= 1,

wherever its rate error E = (G_true - G_a)/(k G_ref) satisfies |E| <= |W_r| |R_a| + |W_d| (two complex
blocks: choose Delta_r, Delta_c with the phase of E and the moduli in proportion). The exact sampled-data
bound of E for the plants the identification claims (rate_error.py, cover.py) is (1 + c)|G_d - G_a|/|k G_ref|
+ c |R_a|, so the claim, without quotients (numerators of robust_pi.uncertain.proofs.sampled_terms), is

    (1 + c) |q^{m-n} N_t - N_m| + c |N_m|  <  |W_d| |N_ref| + |W_r| |N_m|                          (**)

for every tau, T (and tau_x) of the ranges and every theta = w Tc in [0, pi]: sampled_proof.py's claim (**),
decided there by branch and bound in arb (docs/math.md §relative-delay).

Design (grid evidence, then the proof decides). On a (tau, T, tau_x, w) grid the relative need
rho = ((1 + c) D + c N)/N (D = |G_d - G_a|/|G_ref|, N = |R_a|, design.sampled_errors) is c at DC and grows like
the delay error; near Nyquist N nearly vanishes for slow lags (the ZOH model's numerator zero near z = -1),
so no relative weight alone can cover there. W_r is the Tustin map of (b1 s + b0)/((b1/h) s + 1) with DC gain
b0 = d H rho(0) (d in DC_FACTORS: the need has a kink at DC that |W_r|, even in w, catches only by rising
above it) and the smallest b1 (bisection) with |W_r| >= H rho on w <= w_cut (H = HEADROOM); W_d =
gamma ((1 - z^-1)/2)^p, a high-pass that is 1 x gamma at Nyquist and (w Tc/2)^p gamma below, with the smallest
gamma that makes |W_d| + |W_r| N >= H ((1 + c) D + c N) on the whole grid. Among the candidates
(w_cut, h, d, p) the one with the smallest crossover cost max over CROSSOVER of |W_r| + |W_d|/min N (the
relative size a slow member sees) is taken.

Raise loop. A band left open after its box budget (or a refuting witness) raises, by RAISE_STEP, the weight
whose term dominates the cover there on the grid (W_d near Nyquist, W_r elsewhere), and only the open bands are
decided again: scaling a weight by a factor >= 1 raises the right side of (**) pointwise, so the bands
already proven stay proven (sampled_proof.prove_sampled_cover, ``only``). A witness re-decides every band.
The proven pair is cached on disk (key: the ranges, the designed pair, the raise rule and the code of
robust_pi.uncertain, which holds the proof).

The class misfit c is calibrated for this set. The identification's c (identify.calibrate) is the smallest
candidate for which the *rate-additive* set holds every identified run, and that set charges a slow wheel loop
about twice its misfit; here each run is allowed only |W_d| + |W_r| |R_a| of its own response, so c may have to
grow until every run's membership ratio (split_misfit.membership_ratios) is <= 1/MEMBERSHIP_HEADROOM, the
identification's headroom. No new proof is needed for a larger c' >= c: with lambda = (1 + c')/(1 + c),

    (1 + c') |diff| + c' |N_m| = lambda ((1 + c) |diff| + c |N_m|) + (c' - lambda c) |N_m|,   c' - lambda c >= 0,

so (**) proven for (W_r, W_d, c) gives (**) for c' with W_d' = lambda W_d and W_r' = (lambda + (c' - lambda c)/m) W_r,
m a lower bound of |W_r| on the unit circle (``lift``; ``calibrated_creep`` bisects the smallest such c').
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np

from robust_pi.errors import NumericalFailure
from robust_pi.uncertain.weighting.weights import ContinuousWeight, DiscreteWeight

#: cache schema of the proven (W_r, W_d) pair (disk entries under robust_pi.uncertain.cache.cache_dir())
SCHEMA = "robust-pi/relative-delay-cover@1"
#: grid headroom of the design (the proof then decides every parameter and frequency)
HEADROOM = 1.05
#: the design grid over tau, T, tau_x and frequency (design.sampled_errors)
GRID = {"taus": 17, "delays": 13, "lags": 3, "points": 500}
DC_FACTORS = (1.01, 1.05, 1.1, 1.2, 1.3, 1.5, 2.0)
HF_GAINS = (1.5, 2.0, 3.0, 5.0)
CUTS = (50.0, 100.0, 200.0)
ORDERS = (2, 3)
#: frequencies (rad/s) where the pair's cost is scored: the loop's crossover region
CROSSOVER = (5.0, 10.0, 15.0, 20.0, 30.0)
#: the joint proof's theta-bands and box budget per band
BANDS = 64
BAND_BOXES = 20_000
#: membership headroom of the identified runs (identify.calibrate's): rho <= 1/1.1
MEMBERSHIP_HEADROOM = 1.1
#: raise of the dominant weight of a band left open (or refuted), and how many raises
RAISE_STEP = 1.1
RAISES = 6


@dataclass(frozen=True, kw_only=True)
class JointCover:
    """The proven pair: W_r (relative), W_d (rate-additive), with what the proof used and found.

    ``raises``: (raises of W_r, raises of W_d) by RAISE_STEP after the design; ``boxes``: boxes checked in
    all rounds; ``rounds``: one entry per proof round ((bands decided, boxes, open bands, refuted?));
    ``grid_ratio``: max over the design grid of need/(|W_d| + |W_r| N) (evidence; < 1 for a cover).
    """

    weight_r: DiscreteWeight
    weight_d: DiscreteWeight
    proven: bool
    boxes: int
    raises: tuple[int, int]
    rounds: tuple = ()
    grid_ratio: float = math.nan
    seconds: float = math.nan
    cached: bool = False
    design: dict = field(default_factory=dict)


def design_grid(disc):
    """(omega, D, N) of design.sampled_errors on GRID (tau_x at one point when the plant has no lag)."""
    from robust_pi.uncertain.weighting.design import sampled_errors

    lags = GRID["lags"] if disc.continuous.neglected_lag > 0.0 else 1
    return sampled_errors(disc, taus=GRID["taus"], delays=GRID["delays"], lags=lags, points=GRID["points"])


def high_pass(gamma: float, order: int, Tc: float) -> DiscreteWeight:
    """gamma ((1 - z^-1)/2)^order: |.| = gamma sin(w Tc/2)^order, gamma at Nyquist, 0 at DC."""
    num = np.array([1.0])
    for _ in range(order):
        num = np.convolve(num, [0.5, -0.5])
    return DiscreteWeight(num=tuple(float(gamma * v) for v in num), den=(0.0,) * order, dt=Tc)


def fit_relative(omega, rho, Tc: float, *, cut: float, hf: float, dc: float) -> DiscreteWeight | None:
    """Tustin map of (b1 s + b0)/((b1/hf) s + 1), b0 = dc H rho(0), smallest b1 with |W_r| >= H rho on w <= cut.

    ``rho``: the worst relative need per frequency (row maximum). None if no b1 <= 1e3 covers.
    """
    sel = omega <= cut
    target, b0 = HEADROOM * rho[sel], dc * HEADROOM * float(rho[0])

    def weight(b1):
        return ContinuousWeight(b1=b1, b0=b0, a1=b1 / hf).tustin(Tc)

    def covers(b1):
        return bool(np.all(np.abs(weight(b1).response(omega[sel])) >= target))

    lo, hi = 0.0, 1e-3
    while not covers(hi):
        lo, hi = hi, 10.0 * hi
        if hi > 1e3:
            return None
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if covers(mid) else (mid, hi)
    return weight(hi)


def need_and_terms(disc, grid, weight_r, weight_d):
    """(need, |W_r| N, |W_d|) on the design grid (rows: parameter points; |N_ref| is the unit here)."""
    omega, D, N = grid
    c = float(disc.continuous.creep)
    need = (1.0 + c) * D + c * N
    return (need, np.abs(weight_r.response(omega))[None, :] * N,
            np.broadcast_to(np.abs(weight_d.response(omega))[None, :], need.shape))


def grid_ratio(disc, grid, weight_r, weight_d) -> float:
    """max over the grid of need/(|W_d| + |W_r| N): below 1 where the pair covers the grid."""
    need, rel, add = need_and_terms(disc, grid, weight_r, weight_d)
    return float(np.max(need / (rel + add)))


def crossover_cost(grid, weight_r, weight_d) -> float:
    """max over CROSSOVER of |W_r| + |W_d|/min N: the relative uncertainty a slow member sees there."""
    omega, _, N = grid
    w = np.asarray(CROSSOVER)
    n_min = np.array([N[:, int(np.argmin(np.abs(omega - x)))].min() for x in w])
    return float(np.max(np.abs(weight_r.response(w)) + np.abs(weight_d.response(w)) / n_min))


def design_pair(disc, grid=None) -> tuple[DiscreteWeight, DiscreteWeight, dict]:
    """(W_r, W_d, what was chosen): the least crossover cost over the candidates (module docstring)."""
    grid = design_grid(disc) if grid is None else grid
    omega, D, N = grid
    Tc, c = disc.Tc, float(disc.continuous.creep)
    need = (1.0 + c) * D + c * N
    rho = (need / N).max(axis=0)
    best = None
    for cut, hf, dc in itertools.product(CUTS, HF_GAINS, DC_FACTORS):
        w_r = fit_relative(omega, rho, Tc, cut=cut, hf=hf, dc=dc)
        if w_r is None:
            continue
        rel = np.abs(w_r.response(omega))[None, :] * N
        for p in ORDERS:
            shape = np.abs(np.sin(0.5 * omega * Tc)) ** p
            gamma = max(float(np.max(np.maximum(HEADROOM * need - rel, 0.0) / shape[None, :])), 1e-9)
            w_d = high_pass(gamma, p, Tc)
            cost = crossover_cost(grid, w_r, w_d)
            if best is None or cost < best[0]:
                best = (cost, w_r, w_d, {"cut": cut, "hf": hf, "dc": dc, "order": p, "gamma": gamma, "cost": cost})
    if best is None:
        raise NumericalFailure("relative-delay weight design", "no first-order W_r covers the relative need",
                               "use misfit = \"relative\"")
    return best[1], best[2], best[3]


def dominant(disc, grid, weight_r, weight_d, lo: float, hi: float) -> str:
    """"r" or "d": the weight whose term is the larger at the grid point of [lo, hi] rad/s (or the nearest
    one) where the cover is tightest."""
    omega = grid[0]
    need, rel, add = need_and_terms(disc, grid, weight_r, weight_d)
    cols = np.nonzero((omega >= lo) & (omega <= hi))[0]
    if cols.size == 0:
        cols = np.array([int(np.argmin(np.abs(omega - 0.5 * (lo + hi))))])
    ratio = need[:, cols] / (rel[:, cols] + add[:, cols])
    i, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    return "d" if add[i, cols[j]] >= rel[i, cols[j]] else "r"


def _prove(disc, weight_r, weight_d, only=None):
    from robust_pi.uncertain.proofs.sampled_claim import constants_of
    from robust_pi.uncertain.proofs.sampled_proof import prove_sampled_cover

    p = disc.continuous
    return prove_sampled_cover(weight_d, constants_of(disc), tau=(p.tau.lo, p.tau.hi), delay=(p.delay_lo, p.delay_hi),
                               tau_x_max=p.neglected_lag, creep=p.creep, bands=BANDS, band_boxes=BAND_BOXES,
                               max_boxes=BANDS * BAND_BOXES, weight_r=weight_r, only=only)


def open_bands(open_theta) -> list[int]:
    """Band indices (of prove_sampled_cover's BANDS) inside the merged open theta-ranges."""
    from robust_pi.uncertain.proofs.sampled_proof import band_edges

    edges = band_edges(BANDS)
    return [i for i in range(BANDS)
            if any(lo <= 0.5 * (edges[i] + edges[i + 1]) <= hi for lo, hi in open_theta)]


def prove_pair(disc, *, use_cache: bool = True, log=None) -> JointCover:
    """The designed pair, raised until claim (**) is proven on every band (module docstring), or not proven
    after RAISES raises (then ``proven`` is False and nothing is cached)."""
    grid = design_grid(disc)
    w_r0, w_d0, chosen = design_pair(disc, grid)
    key = _key(disc, w_r0, w_d0)
    if use_cache:
        hit = _load(key, disc, grid, w_r0, w_d0)
        if hit is not None:
            return hit
    start = time.perf_counter()
    raises, rounds, boxes = [0, 0], [], 0
    pending = None                                   # None: every band
    for _ in range(RAISES + 1):
        tried = tuple(raises)
        w_r, w_d = w_r0.scaled(RAISE_STEP ** tried[0]), w_d0.scaled(RAISE_STEP ** tried[1])
        result = _prove(disc, w_r, w_d, pending)
        boxes += result.boxes
        decided = BANDS if pending is None else len(pending)
        rounds.append({"bands": decided, "boxes": result.boxes, "open": [list(t) for t in result.open_theta],
                       "witness": None if result.witness is None else list(result.witness),
                       "raises": list(tried)})
        if log is not None:
            log(f"joint cover round {len(rounds)}: {decided} bands, {result.boxes} boxes, "
                f"open {result.open_theta}, witness {result.witness}")
        if result.witness is not None:
            w = result.witness[0]
            raises[0 if dominant(disc, grid, w_r, w_d, w, w) == "r" else 1] += 1
            pending = None
            continue
        if result.proven:
            cover = JointCover(weight_r=w_r, weight_d=w_d, proven=True, boxes=boxes, raises=tried,
                               rounds=tuple(rounds), grid_ratio=grid_ratio(disc, grid, w_r, w_d),
                               seconds=time.perf_counter() - start, design=chosen)
            if use_cache:
                _store(key, cover)
            return cover
        bands = open_bands(result.open_theta)
        Tc = disc.Tc
        for side in {dominant(disc, grid, w_r, w_d, lo / Tc, hi / Tc) for lo, hi in result.open_theta}:
            raises[0 if side == "r" else 1] += 1
        pending = tuple(bands)
    return JointCover(weight_r=w_r, weight_d=w_d, proven=False, boxes=boxes, raises=tried,
                      rounds=tuple(rounds), grid_ratio=grid_ratio(disc, grid, w_r, w_d),
                      seconds=time.perf_counter() - start, design=chosen)


def with_creep(disc, creep: float):
    """The same discrete plant with the class misfit ``creep`` (its ranges, pole curve and model unchanged)."""
    return dataclasses.replace(disc, continuous=dataclasses.replace(disc.continuous, creep=float(creep)))


def modulus_lower_bound(weight: DiscreteWeight) -> float:
    """A rigorous lower bound of |W| on the unit circle for a constant W or a first-order W = (n0 + n1 q)/(1 + d1 q).

    |W(e^{j theta})|^2 = (n0^2 + n1^2 + 2 n0 n1 x)/(1 + d1^2 + 2 d1 x), x = cos theta: a Moebius function of x on
    [-1, 1] (denominator > 0 for |d1| < 1), hence monotone, so its minimum is at theta = 0 or pi (ball arithmetic).
    """
    from flint import arb

    if weight.order == 0:                       # a constant W_r = c (misfit = "relative")
        return float(abs(arb(weight.num[0])).lower())
    if weight.order != 1:
        raise NumericalFailure("relative-delay lift", f"a first-order W_r is needed, got order {weight.order}",
                               "use misfit = \"relative\"")
    n0, n1, d1 = (arb(v) for v in (weight.num[0], weight.num[1], weight.den[0]))
    ends = [abs((n0 + n1 * x) / (1 + d1 * x)) for x in (arb(1), arb(-1))]
    return float(min(e.lower() for e in ends))


def lift(weight_r: DiscreteWeight, weight_d: DiscreteWeight, creep: float, to: float):
    """(W_r', W_d') proven for the class misfit ``to`` >= ``creep`` from a pair proven for ``creep`` (module
    docstring); the factors are rounded up (a larger pair is still a cover)."""
    if to <= creep:
        return weight_r, weight_d
    lam = (1.0 + to) / (1.0 + creep)
    lam_up = math.nextafter(lam, math.inf) * (1.0 + 1e-12)
    factor_r = (lam_up + (to - creep * lam) / modulus_lower_bound(weight_r)) * (1.0 + 1e-12)
    return weight_r.scaled(factor_r), weight_d.scaled(lam_up)


@dataclass(frozen=True, kw_only=True)
class Calibration:
    """The class misfit for the relative-delay set: ``creep`` (>= the identified ``identified``), the lifted pair,
    the runs' membership ratios with it, and the candidates tried (c', max rho)."""

    creep: float
    identified: float
    weight_r: DiscreteWeight
    weight_d: DiscreteWeight
    ratios: np.ndarray
    tried: tuple


#: bisection steps of calibrated_creep, and the largest class misfit it tries (identify.CREEPS' largest)
CREEP_STEPS = 20
CREEP_MAX = 0.5


def calibrated_creep(disc, weight_r, weight_d, omega, G, membership, *,
                     headroom: float = MEMBERSHIP_HEADROOM) -> Calibration:
    """The smallest c' in [c, CREEP_MAX] (bisection) whose lifted pair holds every run of G (rows: measured
    responses at omega) with rho <= 1/headroom; (W_r, W_d) is the pair proven for the identified c.

    ``membership(disc, W_r, W_d, omega, G)``: the runs' ratios rho for the set of ``disc`` with that pair
    (split_misfit.pair_membership, passed in so that this module does not import split_misfit).
    """
    c = float(disc.continuous.creep)
    tried = []

    def ratios_at(to):
        w_r, w_d = lift(weight_r, weight_d, c, to)
        rho = membership(with_creep(disc, to), w_r, w_d, omega, G)
        tried.append((to, float(rho.max())))
        return rho, w_r, w_d

    def holds(rho):
        return bool(np.all(rho <= 1.0 / headroom))

    rho, w_r, w_d = ratios_at(c)
    if holds(rho):
        return Calibration(creep=c, identified=c, weight_r=w_r, weight_d=w_d, ratios=rho, tried=tuple(tried))
    lo, hi = c, CREEP_MAX
    best = ratios_at(hi)
    if not holds(best[0]):
        raise NumericalFailure("relative-delay class misfit", f"no class misfit up to {CREEP_MAX} holds every run "
                               f"(largest membership ratio {tried[-1][1]:.3g})", "use misfit = \"rate-additive\"")
    for _ in range(CREEP_STEPS):
        mid = 0.5 * (lo + hi)
        got = ratios_at(mid)
        if holds(got[0]):
            hi, best = mid, got
        else:
            lo = mid
    return Calibration(creep=hi, identified=c, weight_r=best[1], weight_d=best[2], ratios=best[0], tried=tuple(tried))


def _weight_doc(w: DiscreteWeight) -> dict:
    return {"num": list(w.num), "den": list(w.den)}


def _key(disc, w_r0, w_d0) -> dict:
    from robust_pi.io.digest import sources_sha256

    p = disc.continuous
    return {"schema": SCHEMA, "Tc": disc.Tc, "delay_samples": disc.delay_samples,
            "tau": [p.tau.lo, p.tau.hi], "delay": [p.delay_lo, p.delay_hi], "neglected_lag": p.neglected_lag,
            "creep": p.creep, "pole": [disc.pole.lo, disc.pole.hi, disc.pole.nominal],
            "c_coeffs": list(disc.c_coeffs), "designed": {"r": _weight_doc(w_r0), "d": _weight_doc(w_d0)},
            "raise": [RAISE_STEP, RAISES], "bands": [BANDS, BAND_BOXES], "code": sources_sha256(("uncertain",))}


#: the proven pairs' file-name prefix in the plant cache's folder (robust_pi.io.keyed_cache)
PREFIX = "relative-delay-cover"


def _store(key: dict, cover: JointCover) -> None:
    from robust_pi.io import keyed_cache
    from robust_pi.uncertain.cache import cache_dir

    keyed_cache.store(cache_dir(), PREFIX, key, {
        "weight_r": _weight_doc(cover.weight_r), "weight_d": _weight_doc(cover.weight_d), "proven": cover.proven,
        "boxes": cover.boxes, "raises": list(cover.raises), "rounds": list(cover.rounds), "seconds": cover.seconds,
        "design": cover.design})


def _load(key: dict, disc, grid, w_r0, w_d0) -> JointCover | None:
    """The stored pair if its key matches, it was proven, each weight is the designed one raised by the stored
    counts, and it covers the design grid (a cheap re-check; the proof is the stored one, deterministic)."""
    from robust_pi.io import keyed_cache
    from robust_pi.uncertain.cache import cache_dir

    doc = keyed_cache.load(cache_dir(), PREFIX, key)
    if doc is None or doc.get("proven") is not True:
        return None
    Tc = disc.Tc
    w_r = DiscreteWeight(num=tuple(doc["weight_r"]["num"]), den=tuple(doc["weight_r"]["den"]), dt=Tc)
    w_d = DiscreteWeight(num=tuple(doc["weight_d"]["num"]), den=tuple(doc["weight_d"]["den"]), dt=Tc)
    raised = (w_r0.scaled(RAISE_STEP ** doc["raises"][0]), w_d0.scaled(RAISE_STEP ** doc["raises"][1]))
    if not all(np.allclose(a.num, b.num, rtol=1e-12, atol=0.0) and a.den == b.den for a, b in zip((w_r, w_d), raised)):
        return None
    ratio = grid_ratio(disc, grid, w_r, w_d)
    if not ratio < 1.0:
        return None
    return JointCover(weight_r=w_r, weight_d=w_d, proven=True, boxes=int(doc["boxes"]),
                      raises=tuple(doc["raises"]), rounds=tuple(doc["rounds"]), grid_ratio=ratio,
                      seconds=float(doc["seconds"]), cached=True, design=doc["design"])
