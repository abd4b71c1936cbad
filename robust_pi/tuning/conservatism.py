r"""How conservative the identified set is: the loop-gain margin μ proves against the one simulated.

For a gain set (Kp, Ki) three loop-gain margins (the multiplier g on (Kp, Ki) at which the loop first
fails; robust_pi.validation.gain_margin), from the most to the least assumed:

* **proven by μ** (``mu_gain_margins``): the largest g at which the grid upper bound of robust-stability
  μ over the uncertainty blocks only (``migo.rs_peaks``, the design grid) is still below 1 for the PI
  (g Kp, g Ki) with every corner loop stable: the same multiplier applied to the identified set as to the
  nonlinear plant. 1/μ_RS at g = 1 is the margin in *set size* instead (every normalised range may grow
  by that factor); the k range alone is about ±10 % of its centre, so growing the set says little about
  loop gain. The μ values are grid upper bounds (design-grid frequencies), not every-frequency proofs.
* **linear corners**: the exact loop-gain margin of the identified box's corner plants and its
  nominal (exact ZOH, nominal delay, Δ_c = 0; ``problem.stable``), by bisection on the spectral radius.
* **nonlinear**: bisection on the nonlinear slip plant over the parameter sets the set was identified
  from (the nominal and the seeded random draws of ``identification.runs``; on the manoeuvres' own
  floors), by the outcome's rules (unstable or in sustained oscillation), and separately at the
  heavy / slow-wheel corner (robust_pi.validation.corner), which the random-draw set need not contain.

The ratio nonlinear / proven says how much loop gain the set's conservatism leaves unused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.validation.gain_margin import GainBracket, bisect_gain, nonlinear_failure_test


@dataclass(frozen=True, kw_only=True)
class Conservatism:
    name: str
    kp: float
    ki: float
    mu_rs: float                      # grid peak of the μ_RS upper bound at g = 1
    proven: GainBracket               # loop-gain margin with μ_RS < 1 (grid)
    linear: GainBracket               # the box's corners and nominal, exact
    nonlinear: GainBracket            # the identification's parameter sets, slip plant
    corner: GainBracket | None        # the heavy / slow-wheel corner, slip plant (None: not run)

    @property
    def set_margin(self) -> float:
        return 1.0 / self.mu_rs

    @property
    def ratio(self) -> float | None:
        """nonlinear / proven loop-gain margin (bracket midpoints); None when μ proves nothing at g = lo."""
        return None if self.proven.passes == 0.0 else self.nonlinear.margin / self.proven.margin


def mu_gain_margins(problem, gains, *, lo: float, hi: float, steps: int) -> tuple[GainBracket, ...]:
    """Loop-gain margins of the identified set: fails at g when a corner loop is unstable or grid μ_RS >= 1."""
    from robust_pi.tuning.migo import rs_peaks

    def fails(g):
        out = np.zeros(len(gains), dtype=bool)
        todo = [j for j, gj in enumerate(g) if np.isfinite(gj)]
        scaled = {j: (g[j] * gains[j][0], g[j] * gains[j][1]) for j in todo}
        stable = [j for j in todo if problem.stable(*scaled[j])]
        out[[j for j in todo if j not in stable]] = True
        if stable:
            out[stable] = rs_peaks(problem, [scaled[j] for j in stable]) >= 1.0
        return out

    return bisect_gain(fails, len(gains), lo=lo, hi=hi, steps=steps)


def set_parameter_sets(scenario, *, runs: int, seed: int):
    """The nominal and the ``runs`` seeded draws of the identification (its experiment set, uniform floor)."""
    from robust_pi.uncertain.identification.experiments import experiment_set
    from robust_pi.scenario import ParameterDraw

    full = experiment_set(scenario, runs=runs, seed=seed)
    keep = ~full.low_mu
    return ParameterDraw(n=int(keep.sum()), values={k: np.asarray(v)[keep] for k, v in full.draw.values.items()})


def linear_margins(problem, gains, *, lo: float, hi: float, steps: int) -> tuple[GainBracket, ...]:
    """Exact loop-gain margins on the box's corners and nominal (``problem.stable``)."""
    def fails(g):
        return np.array([np.isfinite(gj) and not problem.stable(gj * kp, gj * ki) for gj, (kp, ki) in zip(g, gains)])

    return bisect_gain(fails, len(gains), lo=lo, hi=hi, steps=steps)


def conservatism(problem, gains: dict[str, tuple[float, float]], *, seed: int, manoeuvres, lo: float = 1.0,
                 hi: float = 16.0, steps: int = 7, corner: bool = True, log=None) -> tuple[Conservatism, ...]:
    """The three margins of the module docstring for each named gain set, each bisected on [lo, hi]: upward
    only, since scaling a PI down is not monotone either (with Ki/Kp fixed, a low enough crossover loses
    the phase the PI's zero gives: grid μ_RS of the SIMC PI is above 1 at 1/32 of its gains), and
    the outcome's rules flag a slow loop that does not recover from the launch as unstable."""
    from robust_pi.tuning.migo import rs_peaks

    say = log or (lambda text: None)
    scenario, names = problem.scenario, list(gains)
    pairs = [tuple(map(float, gains[n])) for n in names]
    mus = [float(m) for m in rs_peaks(problem, pairs)]
    proven = mu_gain_margins(problem, pairs, lo=lo, hi=hi, steps=steps)
    linear = linear_margins(problem, pairs, lo=lo, hi=hi, steps=steps)
    plants = set_parameter_sets(scenario, runs=problem.formulation.identification.runs, seed=seed)
    say(f"  nonlinear bisection over {plants.n} parameter sets x {len(manoeuvres)} manoeuvres ...")
    nonlinear = bisect_gain(nonlinear_failure_test(scenario, pairs, plants, manoeuvres=manoeuvres, seed=seed),
                            len(pairs), lo=lo, hi=hi, steps=steps)
    corners = (None,) * len(pairs)
    if corner:
        from robust_pi.validation.corner import HEAVY_SLOW_WHEEL

        say("  nonlinear bisection at the heavy / slow-wheel corner ...")
        corners = bisect_gain(nonlinear_failure_test(scenario, pairs, HEAVY_SLOW_WHEEL.draw(scenario, 1),
                                                     manoeuvres=manoeuvres, seed=seed), len(pairs), lo=lo, hi=hi,
                              steps=steps)
    return tuple(Conservatism(name=n, kp=p[0], ki=p[1], mu_rs=mu, proven=pr, linear=lin, nonlinear=nl, corner=c)
                 for n, p, mu, pr, lin, nl, c in zip(names, pairs, mus, proven, linear, nonlinear, corners))
