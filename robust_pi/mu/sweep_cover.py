"""Coverage of a sweep's frequency axis by frozen-scaling interval proofs (Ferreres' bisection).

Every interval between consecutive grid points (and from the last to the end of the axis, pi/dt
or infinity) is proven with the frozen scalings of its ends (coverage.py) at the sweep's level
gamma = (1 + margin) * peak. An unproven interval is refined where the proof stops: the
Hamiltonian crossings of its ends' scalings (the frequencies where the frozen inequality at
gamma fails) become grid points, or its midpoint when they do not split it; new grid points get
their own bounds and the peak is re-settled, which may raise gamma (an interval proven at a lower
level stays proven at it). With purely real blocks mu can jump at isolated frequencies, which no
grid reaches: when the insertion budget or the rounds are spent, or an interval is too narrow
to split, the
level of each interval still unproven is raised (doubling, then bisection on gamma: the set where
the frozen inequality holds grows with gamma) to the smallest level at which its ends' scalings
cover it. The sweep's level is the largest interval level; an interval no level proves stays
unproven (then no peak upper bound is reported).
"""

from __future__ import annotations

import numpy as np

from robust_pi.mu.coverage import Interval, midpoint_check, prove_interval, reach

METHOD = "frozen-scaling Hamiltonian test"
#: an interval narrower than this (relative to its upper end) is not split further
NARROWEST = 1e-6
#: refinement rounds before the remaining intervals get raised levels
ROUNDS = 25


def cover(state) -> list[Interval]:
    """Prove every interval between consecutive points (and to the axis end) at the current
    level; refine unproven ones until all are proven or the budget is spent; then raise the
    level of what is left (module docstring)."""
    if state.system.has_axis_poles():
        # Phi can change sign through a pole without a Hamiltonian crossing: claim nothing
        return _intervals(sorted(state.points), state.system.nyquist, {})
    cache: dict[tuple[float, float], tuple[float, float]] = {}
    inserted, proven = 0, {}
    for round_ in range(ROUNDS + 1):
        state.settle_peak()
        level, omegas = state.level(), sorted(state.points)
        pending = _prove_at(state, level, omegas, proven, cache)
        splits = [w for lo, hi, up, down in pending for w in _splits(lo, hi, up, down)]
        if not splits or inserted >= state.options.max_insertions or round_ == ROUNDS:
            break
        splits = sorted(set(splits))[: state.options.max_insertions - inserted]
        inserted += len(splits)
        state.add_many(np.array(splits))
        state.tighten()
    for low, high, _, _ in pending:
        raised = _raised_level(state, low, high, level)
        if raised is not None:
            proven[(low, high)] = Interval(low=low, high=high, proven=True, level=raised,
                                           method=METHOD + " at a raised level")
    return _intervals(sorted(state.points), state.system.nyquist, proven)


def _reach(state, cache: dict, omega: float, level: float) -> tuple[float, float]:
    if (omega, level) not in cache:
        p = state.points[omega]
        cache[(omega, level)] = reach(state.system, p.scalings, level, omega, p.upper)
    return cache[(omega, level)]


def _prove_at(state, level: float, omegas: list[float], proven: dict, cache: dict) -> list[tuple]:
    """Mark the intervals the frozen scalings prove at ``level`` (spot-checked at the midpoint);
    return the others as (low, high, left reach, right reach)."""
    edges = omegas + ([state.system.nyquist] if omegas[-1] < state.system.nyquist else [])
    if omegas[0] > 0.0:
        edges = [0.0] + edges
    claims, pending = [], []
    for low, high in zip(edges[:-1], edges[1:]):
        if (low, high) in proven:
            continue
        left_up = _reach(state, cache, low, level)[1] if low in state.points else None
        right_down = _reach(state, cache, high, level)[0] if high in state.points else None
        if prove_interval(low, high, left_up, right_down):
            left_claims = left_up is not None and (right_down is None or left_up > 0.5 * (low + high))
            claims.append((low, high, state.points[low if left_claims else high].scalings))
        else:
            pending.append((low, high, left_up, right_down))
    finite = [(lo, hi, sc) for lo, hi, sc in claims if np.isfinite(hi)]
    checks = dict(zip([(lo, hi) for lo, hi, _ in finite], midpoint_check(state.system, finite, level)))
    for low, high, _ in claims:
        if checks.get((low, high), True):
            proven[(low, high)] = Interval(low=low, high=high, proven=True, method=METHOD, level=level)
        else:
            pending.append((low, high, None, None))
    return pending


def _splits(low: float, high: float, left_up: float | None, right_down: float | None) -> list[float]:
    """New grid points in an unproven interval: where its ends' proofs stop (the crossings), or
    the midpoint (geometric when low > 0; ten times low towards infinity)."""
    if not np.isfinite(high):
        return [max(left_up, 2.0 * low) if left_up is not None and np.isfinite(left_up) and left_up > low
                else (10.0 * low if low > 0 else 1.0)]
    width = high - low
    if width <= NARROWEST * high:
        return []
    inside = [w for w in (left_up, right_down) if w is not None and low + 1e-3 * width < w < high - 1e-3 * width]
    if inside:
        return inside
    return [np.sqrt(low * high) if low > 0 else 0.5 * high]


def _raised_level(state, low: float, high: float, level: float, doublings: int = 40,
                  rtol: float = 1e-4) -> float | None:
    """Smallest level (to ``rtol``) at which the frozen scalings of the interval's ends prove it,
    midpoint spot check included; None if none up to level * 2**doublings does."""
    def proves(gamma: float) -> bool:
        left = reach(state.system, state.points[low].scalings, gamma, low, state.points[low].upper) \
            if low in state.points else None
        right = reach(state.system, state.points[high].scalings, gamma, high, state.points[high].upper) \
            if high in state.points else None
        if not prove_interval(low, high, None if left is None else left[1], None if right is None else right[0]):
            return False
        if not np.isfinite(high):
            return True
        owner = low if left is not None and (right is None or left[1] > 0.5 * (low + high)) else high
        return midpoint_check(state.system, [(low, high, state.points[owner].scalings)], gamma)[0]

    top = level
    for _ in range(doublings):
        top *= 2.0
        if proves(top):
            break
    else:
        return None
    bottom = top / 2.0
    while top - bottom > rtol * top:
        mid = 0.5 * (bottom + top)
        bottom, top = (bottom, mid) if proves(mid) else (mid, top)
    return top


def _intervals(omegas: list[float], nyquist: float, proven: dict) -> list[Interval]:
    edges = [0.0] + omegas + [nyquist]
    out = []
    for low, high in zip(edges[:-1], edges[1:]):
        if low < high:
            out.append(proven.get((low, high), Interval(low=low, high=high, proven=False, method="none")))
    return out
