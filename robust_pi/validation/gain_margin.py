r"""Loop-gain margin of heading-PI gain sets, found by bisection on a loop-gain multiplier.

For a gain set (Kp, Ki) the loop is run with (g Kp, g Ki): the same as scaling the plant input by g,
since the PI is linear in its gains and the correction u enters the yaw-rate command additively
(robust_pi.model.firmware; the output clamp and the wheel loops' saturation act on the scaled signal,
as they would on a robot with more loop gain). The *loop-gain margin* is the smallest g >= 1 at
which the loop fails.

``bisect_gain`` is the bisection itself, on any batched predicate ``fails(g)``, in log g (the
multiplier is a ratio): starting from [lo, hi], it keeps a bracket (largest g seen passing, smallest
g seen failing) and halves it ``steps`` times, so the bracket's ratio is (hi/lo)^(2^-steps). It
assumes one crossing between lo and hi (failure for every g above the margin); if the failing
multipliers do not form one interval the bracket is around one crossing, not necessarily the first.

``nonlinear_failure_test`` is the predicate on the nonlinear slip plant: a gain set fails at g when any
run of any given manoeuvre, on any of the given parameter sets, is unstable or in sustained oscillation
(robust_pi.model.metrics, robust_pi.model.oscillation: the rules of robust_pi.validation.outcome).
The oscillation rule also flags modes so lightly damped that they have not halved over half its
window, so the margin found is where the loop is *nearly* unstable in that sense, a little below the
multiplier of a true loss of stability (tests/validation/test_gain_margin.py measures how much on a
linear loop whose margin is exact). Every gain set sees the same parameter sets and the same gyro
noise (the rows of a batch of the parameter sets alone). A simulation verdict on finitely many runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Sequence

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.model.experiments import simulate
from robust_pi.model.metrics import heading_metrics
from robust_pi.scenario import ParameterDraw
from robust_pi.scenario.mapping import engine_inputs, manoeuvre_spec


@dataclass(frozen=True, kw_only=True)
class GainBracket:
    """The margin lies in (passes, fails]: ``passes`` the largest multiplier seen passing (0: even ``lo``
    failed), ``fails`` the smallest seen failing (``math.inf``: even ``hi`` passed)."""

    passes: float
    fails: float

    @property
    def margin(self) -> float:
        """Geometric midpoint of the bracket; ``passes`` or ``fails`` when the other end is open."""
        if self.passes == 0.0:
            return 0.0
        if math.isinf(self.fails):
            return math.inf
        return math.sqrt(self.passes * self.fails)

    def words(self) -> str:
        if self.passes == 0.0:
            return f"<= {self.fails:.3g}"
        if math.isinf(self.fails):
            return f"> {self.passes:.3g}"
        return f"{self.margin:.3g}"


def bisect_gain(fails: Callable[[np.ndarray], np.ndarray], n: int, *, lo: float = 1.0, hi: float = 8.0,
                steps: int = 8) -> tuple[GainBracket, ...]:
    """Brackets of the loop-gain margin of ``n`` cases (module docstring).

    ``fails(g)``: g of shape (n,) with ``nan`` for the cases not to be evaluated; returns (n,) bools
    (True: the case fails at its g; entries for ``nan`` are ignored).
    """
    if not (0.0 < lo < hi) or steps < 0 or n < 1:
        raise BadInputError(f"need 0 < lo < hi, steps >= 0, n >= 1; got lo={lo}, hi={hi}, steps={steps}, n={n}",
                            key="bisect_gain")
    at_lo = np.asarray(fails(np.full(n, lo)), dtype=bool)
    g_hi = np.where(at_lo, np.nan, hi)
    at_hi = np.asarray(fails(g_hi), dtype=bool) & ~at_lo
    passes = np.where(at_lo, 0.0, np.where(at_hi, lo, hi))
    failing = np.where(at_lo, lo, np.where(at_hi, hi, np.inf))
    active = at_hi.copy()
    for _ in range(steps):
        if not active.any():
            break
        mid = np.where(active, np.sqrt(passes * np.where(active, failing, 1.0)), np.nan)
        bad = np.asarray(fails(mid), dtype=bool)
        failing = np.where(active & bad, mid, failing)
        passes = np.where(active & ~bad, mid, passes)
    return tuple(GainBracket(passes=float(p), fails=float(f)) for p, f in zip(passes, failing))


def _repeated(draw: ParameterDraw, times: int) -> ParameterDraw:
    return ParameterDraw(n=draw.n * times, values={k: np.tile(v, times) for k, v in draw.values.items()})


def nonlinear_failure_test(scenario, gains: Sequence[tuple[float, float]], plants: ParameterDraw, *,
                           manoeuvres: Sequence[str], seed: int,
                           extra_latency: int = 0) -> Callable[[np.ndarray], np.ndarray]:
    """The predicate ``fails(g)`` of ``bisect_gain`` for the gain sets ``gains`` on the nonlinear plant.

    Gain set j at multiplier g_j runs every manoeuvre on every parameter set of ``plants`` (at the
    scenario's yaw latency + ``extra_latency`` samples); it fails when any run is unstable or
    oscillating. One engine batch per manoeuvre holds every gain set still to be decided.
    """
    gains = [(float(kp), float(ki)) for kp, ki in gains]
    specs = [manoeuvre_spec(scenario.manoeuvre(m)) for m in manoeuvres]

    def fails(g: np.ndarray) -> np.ndarray:
        g = np.asarray(g, dtype=float)
        out = np.zeros(len(gains), dtype=bool)
        for spec in specs:
            todo = [j for j in range(len(gains)) if np.isfinite(g[j]) and not out[j]]
            if not todo:
                break
            inputs = engine_inputs(scenario, kp=1.0, ki=1.0, draw=_repeated(plants, len(todo)))
            firmware = replace(inputs.firmware, heading_kp=np.repeat([g[j] * gains[j][0] for j in todo], plants.n),
                               heading_ki=np.repeat([g[j] * gains[j][1] for j in todo], plants.n))
            sensors = replace(inputs.sensors,
                              yaw_latency_samples=np.full(inputs.batch, inputs.sensors.yaw_latency_samples + extra_latency))
            trajectory = simulate(inputs.plant, firmware, sensors, inputs.floor, spec, seed=seed, batch=inputs.batch,
                                  noise_rows=(plants.n, np.tile(np.arange(plants.n), len(todo))))
            bad = np.array([r["unstable"] or r["oscillating"] for r in heading_metrics(trajectory, spec)])
            out[todo] |= bad.reshape(len(todo), plants.n).any(axis=1)
        return out

    return fails
