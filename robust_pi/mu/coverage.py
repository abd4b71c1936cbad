"""Frozen-scaling interval test (where do fixed D, G prove mu(M(jw)) <= gamma?) and the sweep's
cover of its whole frequency axis by it.

With D_L, D_R, G frozen, mu(M(jw)) <= gamma wherever the frequency-domain inequality
Phi(w) = [M; I]^* Pi [M; I] < 0 holds, Pi = [[D_L, -j G^*], [j G, -gamma^2 D_R]] (scalings.py).
Writing [M; I] = [[C, D], [0, I]] [(jwI - A)^{-1} B; I] and [[C, D], [0, I]]^* Pi [[C, D], [0, I]]
= [[Q, S], [S^*, R]], det Phi(jw) = 0 exactly when jw (not an eigenvalue of A) is an eigenvalue of

    H = [[A - B R^{-1} S^*,        -B R^{-1} B^*        ],
         [-Q + S R^{-1} S^*,       -A^* + S R^{-1} B^*  ]]

(the zeros of the para-Hermitian Phi(s); Ferreres, "A practical approach to robustness analysis",
a-posteriori check of D, G on an interval; Zhou, Doyle & Glover ch. 4 for the Hamiltonian). Phi is
continuous between such crossings, so Phi(w0) < 0 and no crossing in [w0, w1] proves Phi < 0 on
[w0, w1]. Discrete systems use the Cayley transform (system.py); axis frequency nu = tan(w dt/2).

This is a floating-point eigenvalue test: eigenvalues with |Re| <= ``axis_tol`` * max(1, |H|) are
counted as crossings (a generous tolerance: a crossing pushed off the axis by rounding, e.g. a
tangential pair splitting like sqrt(eps), is still counted, and a spurious candidate only
shrinks what is claimed), and each proven interval
is spot-checked at its midpoint. It is not interval arithmetic.

The sweep's cover (``cover``, Ferreres' bisection): every interval between consecutive grid points
(and from the last to the end of the axis, pi/dt or infinity) is proven with the frozen scalings of
its ends (above) at the sweep's level gamma = (1 + margin) * peak. An unproven interval is refined
where the proof stops: the Hamiltonian crossings of its ends' scalings (the frequencies where the
frozen inequality at gamma fails) become grid points, or its midpoint when they do not split it; new
grid points get their own bounds and the peak is re-settled, which may raise gamma (an interval
proven at a lower level stays proven at it). With purely real blocks mu can jump at isolated
frequencies, which no grid reaches: when the insertion budget or the rounds are spent, or an
interval is too narrow to split, the level of each interval still unproven is raised (doubling, then
bisection on gamma: the set where the frozen inequality holds grows with gamma) to the smallest
level at which its ends' scalings cover it. The sweep's level is the largest interval level; an
interval no level proves stays unproven (then no peak upper bound is reported).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.mu.scalings import Scalings, lmi_matrix
from robust_pi.mu.system import StateSpace

METHOD = "frozen-scaling Hamiltonian test"
#: an interval narrower than this (relative to its upper end) is not split further
NARROWEST = 1e-6
#: refinement rounds before the remaining intervals get raised levels
ROUNDS = 25


@dataclass(frozen=True, kw_only=True)
class Interval:
    """[low, high] (rad/s): ``proven`` if mu <= ``level`` on all of it, by ``method``."""

    low: float
    high: float
    proven: bool
    method: str
    level: float | None = None

    def to_json(self) -> dict:
        return {"low": self.low, "high": None if np.isinf(self.high) else self.high, "proven": self.proven,
                "method": self.method, "level": self.level}


def crossings(system: StateSpace, scalings: Scalings, level: float, axis_tol: float = 1e-5) -> np.ndarray | None:
    """Physical frequencies >= 0 where the frozen-scaling inequality at ``level`` can change sign;
    None if the test does not apply (R singular: Phi not invertible at infinity)."""
    cont = system.to_continuous()
    q, s, r = _weights(cont, scalings, level)
    if np.linalg.cond(r) > 1e12:
        return None
    r_inv_sh, r_inv_bh = np.linalg.solve(r, s.conj().T), np.linalg.solve(r, cont.b.conj().T)
    h = np.block([[cont.a - cont.b @ r_inv_sh, -cont.b @ r_inv_bh],
                  [-q + s @ r_inv_sh, -cont.a.conj().T + s @ r_inv_bh]])
    eig = np.linalg.eigvals(h)
    tol = axis_tol * max(1.0, float(np.linalg.norm(h, 2)))
    near = eig[(np.abs(eig.real) <= tol) & (eig.imag >= -tol)]
    return system.physical_frequency(np.sort(candidate_frequencies(near)))


def candidate_frequencies(near: np.ndarray) -> np.ndarray:
    """Axis frequencies nu >= 0 of the near-axis eigenvalues of H: Im(lambda), clipped at 0,
    and exactly 0 for a numerically real eigenvalue (|Im lambda| <= sqrt(u) |lambda|, u = 2^-53).
    A real eigenvalue -a of H lies on the real axis, so the only frequency it can stand for
    under the generous axis tolerance is nu = 0 (checked directly where 0 is a grid point);
    the rounding noise of its imaginary part (1e-21..1e-17 seen, of either sign) must not
    become a crossing at some nu > 0, which would stop every reach at that tiny frequency
    and leave [0, w1] unprovable (the interval would be bisected towards 0 without end)."""
    real = np.abs(near.imag) <= np.sqrt(2.0**-53) * np.abs(near)
    return np.where(real, 0.0, near.imag).clip(min=0.0)


def reach(system: StateSpace, scalings: Scalings, level: float, omega: float, upper: float) -> tuple[float, float]:
    """(down, up): the frozen scalings of the grid point omega (certified ``upper`` < level there)
    prove the level on (down, up) around omega, bounded by the nearest crossings; (omega, omega)
    when they prove nothing beyond the point."""
    if not upper < level:
        return omega, omega
    cross = crossings(system, scalings, level)
    if cross is None:
        return omega, omega
    above, below = cross[cross > omega], cross[cross < omega]
    return (float(below[-1]) if below.size else 0.0), (float(above[0]) if above.size else np.inf)


def prove_interval(low: float, high: float, left_up: float | None, right_down: float | None) -> bool:
    """[low, high] is covered by the left point's reach [low, left_up) and the right point's
    (right_down, high] (None: no point at that end)."""
    up = low if left_up is None else left_up
    down = high if right_down is None else right_down
    return bool(up >= high or down <= low or up > down)


def midpoint_check(system: StateSpace, intervals: list[tuple[float, float, Scalings]], level: float) -> list[bool]:
    """Spot check: Phi(midpoint) < 0 with the scalings that claim the midpoint (batched)."""
    if not intervals:
        return []
    mids = np.array([0.5 * (lo + hi) for lo, hi, _ in intervals])
    return [float(np.linalg.eigvalsh(lmi_matrix(m, s, level))[-1]) < 0
            for m, (_, _, s) in zip(system.response(mids), intervals)]


def _weights(cont: StateSpace, s: Scalings, level: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n_out, n_in = cont.d.shape
    pi = np.block([[s.d_left, -1j * s.g.conj().T], [1j * s.g, -level**2 * s.d_right]])
    outer = np.block([[cont.c, cont.d], [np.zeros((n_in, cont.a.shape[0])), np.eye(n_in)]])
    w = outer.conj().T @ pi @ outer
    w = 0.5 * (w + w.conj().T)
    nx = cont.a.shape[0]
    return w[:nx, :nx], w[:nx, nx:], w[nx:, nx:]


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
