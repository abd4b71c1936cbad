"""A partition of the identified set into cells along tau, each with its own box and weight.

One (k, tau) box over every identified plant of the covering set is far too large for a heading loop
that crosses over at 10-25 rad/s (benchmarks/README.md "outcome: cells"): the slow wheel loops (tau >
0.1 s, all with k >= 1.10) and the fast ones share one k range and one weight. Here the tau axis is
cut at ``cuts`` (s); cell j covers tau in [t_j, t_{j+1}] (t_0 = the smallest identified tau, the last
edge the largest) with

  * k and the delay T over the envelope of its members (plants with tau in the cell) and of the
    values at its two edges on the straight segments between the tau-consecutive identified plants
    that straddle each edge (``neighbours``: the nearest plant outside on either side), so that the
    union of the cells contains, at every tau in [t_0, t_m], those segments -- the set is one
    connected region through the cloud, not islands around its points;
  * its own class misfit c and neglected lag (the least conservative candidate of identify.CREEPS x
    identify.LAGS whose discrete plant holds every member's measured response with ``headroom``,
    membership.py), and its own lag-shaped weight whose sampled-data cover is proven (shaped.py).

A plant (held out or identified) belongs to the union iff its membership ratio rho <= 1 for at
least one cell (``union_ratios``: the smallest rho over the cells). Robust stability of the union is
that of every cell: a certificate for each cell, the claim being their conjunction.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.uncertain.weighting.cover import Envelope
from robust_pi.uncertain.weighting.design import best_continuous_fit, crossover
from robust_pi.uncertain.identification.identify import CREEPS, LAGS, IdentifiedRanges, inlier_rows, plant_with
from robust_pi.uncertain.identification.membership import membership_ratios
from robust_pi.uncertain.plant.discrete import discretise

@dataclass(frozen=True, kw_only=True)
class Cell:
    """One cell: tau in ``tau``, k in ``k``, delay in ``delay``; ``members`` are run indices."""

    tau: tuple[float, float]
    k: tuple[float, float]
    delay: tuple[float, float]
    members: tuple[int, ...]
    neighbours: tuple[int, ...]
    creep: float
    lag: float
    discrete: object
    ratios: np.ndarray                 # members' membership ratios rho, in ``members`` order


def _at_edge(fits, t: float, name: str) -> list[float]:
    """``name`` (k or delay) at tau = t on the straight segment between the tau-consecutive plants straddling t."""
    below = [f for f in fits if f.tau <= t]
    above = [f for f in fits if f.tau >= t]
    if not below or not above:
        return []
    a, b = max(below, key=lambda f: f.tau), min(above, key=lambda f: f.tau)
    if b.tau == a.tau:
        return [getattr(a, name)]
    s = (t - a.tau) / (b.tau - a.tau)
    return [(1.0 - s) * getattr(a, name) + s * getattr(b, name)]


def cell_ranges(ranges: IdentifiedRanges, lo: float, hi: float) -> tuple[IdentifiedRanges, tuple, tuple]:
    """(ranges restricted to tau in [lo, hi], members, neighbours) of the module docstring."""
    rows = inlier_rows(ranges)
    fits = [ranges.fits[i] for i in rows]
    members = tuple(int(i) for i in rows if lo <= ranges.fits[i].tau <= hi)
    if not members:
        raise BadInputError(f"no identified plant has tau in [{lo}, {hi}] s", key="cells.cuts")
    tau = {int(i): ranges.fits[i].tau for i in rows}
    below = [i for i in tau if tau[i] < lo]
    above = [i for i in tau if tau[i] > hi]
    neighbours = tuple(([max(below, key=tau.get)] if below else []) + ([min(above, key=tau.get)] if above else []))

    def span(name):
        values = [getattr(ranges.fits[i], name) for i in members] + _at_edge(fits, lo, name) + _at_edge(fits, hi, name)
        return min(values), max(values)

    nominal = sorted((ranges.fits[i] for i in members), key=lambda f: f.tau)[len(members) // 2]
    outliers = tuple(i for i in range(len(ranges.fits)) if i not in members)
    restricted = dataclasses.replace(ranges, k=span("k"), tau=(lo, hi), delay=span("delay"), nominal=nominal,
                                     outliers=outliers)
    return restricted, members, neighbours


def build_cell(ranges: IdentifiedRanges, lo: float, hi: float, *, headroom: float = 1.1) -> Cell:
    """The calibrated, proven cell for tau in [lo, hi] (module docstring)."""
    restricted, members, neighbours = cell_ranges(ranges, lo, hi)
    freq = restricted.frequency
    G = freq.G[list(members)]

    def score(candidate):
        envelope = Envelope(delay_deviation=restricted.delay[1], neglected_lag=candidate[1], creep=candidate[0])
        return crossover(best_continuous_fit(envelope).response, envelope.grid())

    for creep, lag in sorted(((c, lag) for c in CREEPS for lag in LAGS), key=lambda cand: -score(cand)):
        plant = plant_with(restricted, creep, lag)
        screen = _screening(plant, freq.Tc)
        if np.all(membership_ratios(screen, freq.omega, G) <= 1.0 / headroom):
            discrete = discretise(plant, freq.Tc, shaped=True)
            ratios = membership_ratios(discrete, freq.omega, G)
            if np.all(ratios <= 1.0 / headroom):
                return Cell(tau=(lo, hi), k=restricted.k, delay=restricted.delay, members=members,
                            neighbours=neighbours, creep=creep, lag=lag, discrete=discrete, ratios=ratios)
    raise NumericalFailure("cell calibration", f"no candidate weight holds every plant with tau in [{lo}, {hi}] s",
                           "cut the tau axis finer")


def _screening(plant, Tc: float):
    """The discrete plant with the best grid-fitted (unproven) shaped weight: for choosing (c, tau_x) cheaply."""
    from robust_pi.uncertain.plant.discrete import DiscreteUncertainHeadingPlant
    from robust_pi.uncertain.weighting.shaped import shaped_fits

    draft = discretise(plant, Tc, prove_sampled=False)
    fields = {f.name: getattr(draft, f.name) for f in dataclasses.fields(draft) if f.name not in ("weight", "cover")}
    return DiscreteUncertainHeadingPlant(weight=shaped_fits(draft)[0], **fields)


def partition(ranges: IdentifiedRanges, cuts: tuple[float, ...], *, headroom: float = 1.1) -> tuple[Cell, ...]:
    """Cells for tau cut at ``cuts`` (s, increasing, strictly inside the identified tau range)."""
    lo, hi = ranges.tau
    edges = (lo, *cuts, hi)
    if any(b <= a for a, b in zip(edges[:-1], edges[1:])):
        raise BadInputError(f"cuts must increase strictly inside the identified tau range [{lo}, {hi}] s, got {cuts}",
                            key="cells.cuts")
    return tuple(build_cell(ranges, a, b, headroom=headroom) for a, b in zip(edges[:-1], edges[1:]))


def union_ratios(cells: tuple[Cell, ...], omega: np.ndarray, G: np.ndarray) -> np.ndarray:
    """Per run (rows of G), the smallest membership ratio over the cells (<= 1: in the union)."""
    return np.min([membership_ratios(c.discrete, omega, G) for c in cells], axis=0)
