"""The largest performance level for which robust performance is achieved (``performance = "maximise"``).

With a fixed performance weight W_p, min over (Kp, Ki) of the peak robust-performance μ can end
well below the goal: μ-synthesis then spends the slack on robustness margin, not on rejecting the
slip disturbance (measured on mecanum-heading-v1 with W_p = (s + 4)/(s + 0.004): μ 0.91, Kp 15,
Ki 5, while the scenario's traditional PI is far more aggressive). The classical remedy (Skogestad &
Postlethwaite 2005, §8.10.3, "scale the performance weight until μ = 1") is to ask for the largest
level α such that

    min over (Kp, Ki) of peak_ω μ_Δ_RP(M(α W_p; Kp, Ki))  <=  target,

the loop built with α·W_p in place of W_p. Robust performance with α W_p implies it with any
α' < α (|α' W_p P S_Δ| <= |α W_p P S_Δ|), so the feasible levels form an interval [0, α*] and α*
is found by bisection on log α between the formulation's ``level_range`` (a D-K run per level,
warm-started from the best gains so far). ``target`` = goal / ``LEVEL_HEADROOM`` leaves room for
the certificate, which bounds μ over every frequency and is a few per cent above the grid peak.
D-K is a local method, so "feasible" is what D-K found: α* is a lower bound of the true optimum
level, and the result says so. The final loop (with α* W_p) is what the certificate is about.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

LEVEL_HEADROOM = 1.04    # grid peak target = goal / 1.04 (measured grid-to-certificate gap: 1-3 %)


@dataclass(frozen=True, kw_only=True)
class LevelResult:
    level: float                       # α*: the largest level found feasible (lo if none was)
    feasible: bool                     # False: even α = lo missed the target
    tried: tuple[tuple[float, float], ...]   # (α, grid μ peak) in the order tried
    target: float


def scaled_weight(weight, level: float):
    """α·W(s): the numerator scaled (a TransferWeight)."""
    return dataclasses.replace(weight, num=tuple(level * c for c in weight.num))


def maximise_level(design_at, *, lo: float, hi: float, steps: int, target: float, log=None) -> tuple[LevelResult, object]:
    """Bisection on log α over [lo, hi] (module docstring); ``hi`` is taken as infeasible and not run.

    ``design_at(α, starts)`` returns a design with ``.value`` (grid μ peak), ``.kp``, ``.ki``;
    ``starts`` are the gains of every design so far, the best feasible one first (D-K is local: a
    design found at another level is often a better start than the baseline). Returns
    (LevelResult, the design at α*); if even ``lo`` misses the target, its design.
    """
    say = log or (lambda text: None)
    tried, designs = [], []

    def run(alpha, best):
        starts = [(d.kp, d.ki) for d in ([best] if best is not None else []) + designs]
        d = design_at(alpha, list(dict.fromkeys(starts)))
        tried.append((alpha, float(d.value)))
        designs.append(d)
        say(f"  performance level {alpha:.3g}: grid mu peak {d.value:.4f} (target {target:.4f})")
        return d

    best = run(lo, None)
    if best.value > target:
        return LevelResult(level=lo, feasible=False, tried=tuple(tried), target=target), best
    a, b, best_alpha = math.log(lo), math.log(hi), lo
    for _ in range(steps):
        mid = 0.5 * (a + b)
        d = run(math.exp(mid), best)
        if d.value <= target:
            a, best, best_alpha = mid, d, math.exp(mid)
        else:
            b = mid
    return LevelResult(level=best_alpha, feasible=True, tried=tuple(tried), target=target), best
