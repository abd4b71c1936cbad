"""The extreme plants of a scenario's box: one-at-a-time screening, then directional corners.

Random draws rarely reach the corners of a many-dimensional box (with 20 ranges, the chance that
16 uniform draws come within 10 % of the slow end of mass, inertia, wheel inertia, motor and
battery at once is negligible), yet the corners are where the heading plant is slowest or has
the most gain. So identification also fits the plants at the box's extreme points in the space
of the fitted (k, tau, T):

1. *Screening* (``screen``): for each scenario parameter p with a range, the nominal set with p at
   its low end and at its high end (all others nominal) is run through the same step experiment
   as identification (experiments.py) and fitted (fits.fit_run). ``effect[p] = fit(hi) - fit(lo)``
   for (k, tau, T), a central-difference sensitivity over the whole range (Saltelli et al.,
   *Global Sensitivity Analysis*, 2008, ch. 2: one-at-a-time screening).
2. *Corners* (``directional_corners``): for each sign pattern s in {-1, +1}^3 over (k, tau, T),
   the corner of the box that maximises the linearised score sum_i s_i fit_i / spread_i
   (spread_i = sum_p |effect[p]_i|, the linearised span of coordinate i): every parameter goes
   to the end whose effect has the sign of sum_i s_i effect[p]_i / spread_i. A parameter whose
   effect on every coordinate is below ``NEGLIGIBLE`` of the largest effect on it stays nominal
   (so fit noise does not pick its end). These 8 points are the vertices of the linearised image
   of the box in (k, tau, T); the nonlinear plant's own fits at them are what identification uses.

The screening is linear, the plant is not: the corners are candidates, their fits are evidence,
and the calibration (identify.py) and the held-out membership tests decide whether the set holds.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from robust_pi.scenario import nominal_draw
from robust_pi.scenario.sampling import ParameterDraw

#: an effect below this fraction of the largest effect on every coordinate counts as none
NEGLIGIBLE = 0.05
COORDINATES = ("k", "tau", "delay")


@dataclass(frozen=True, kw_only=True)
class Sensitivity:
    """Fitted (k, tau, T) with parameter ``path`` at the low and at the high end of its range."""

    path: str
    lo: float
    hi: float
    at_lo: tuple[float, float, float]
    at_hi: tuple[float, float, float]

    @property
    def effect(self) -> np.ndarray:
        return np.subtract(self.at_hi, self.at_lo)


@dataclass(frozen=True, kw_only=True)
class Corner:
    """One extreme parameter set: ``direction`` the sign pattern over (k, tau, T), ``values`` SI."""

    direction: tuple[int, int, int]
    values: MappingProxyType

    @property
    def name(self) -> str:
        return " ".join(f"{c}{'+' if s > 0 else '-'}" for c, s in zip(COORDINATES, self.direction))

    def draw(self, scenario) -> ParameterDraw:
        """This corner as a one-run draw: nominal values, overridden by ``values``."""
        base = nominal_draw(scenario)
        return ParameterDraw(n=1, values=MappingProxyType(
            {p: np.array([self.values.get(p, float(v[0]))]) for p, v in base.values.items()}))

    def summary(self) -> dict:
        return {"name": self.name, "direction": list(self.direction), "values": dict(self.values)}


def screening_draw(scenario) -> tuple[ParameterDraw, tuple[str, ...], tuple[str, ...]]:
    """(draw, labels, paths): 2 runs per parameter with a non-empty range (its low end, its high end)."""
    base = nominal_draw(scenario)
    paths = tuple(p for p, q in scenario.parameters().items() if q.hi > q.lo)
    columns = {p: np.repeat(v, 2 * len(paths)) for p, v in base.values.items()}
    labels = []
    for i, path in enumerate(paths):
        q = scenario.parameters()[path]
        columns[path][2 * i], columns[path][2 * i + 1] = q.lo, q.hi
        labels += [f"screen {path} low", f"screen {path} high"]
    return ParameterDraw(n=2 * len(paths), values=MappingProxyType(columns)), tuple(labels), paths


def sensitivities(scenario, paths, fits) -> tuple[Sensitivity, ...]:
    """Pair the screening runs' fits (2 per path, low then high) into ``Sensitivity`` records."""
    out = []
    for i, path in enumerate(paths):
        q = scenario.parameters()[path]
        lo, hi = fits[2 * i], fits[2 * i + 1]
        out.append(Sensitivity(path=path, lo=q.lo, hi=q.hi, at_lo=(lo.k, lo.tau, lo.delay),
                               at_hi=(hi.k, hi.tau, hi.delay)))
    return tuple(out)


def influential(table: tuple[Sensitivity, ...]) -> np.ndarray:
    """(parameters, 3) mask: the effect on a coordinate is at least NEGLIGIBLE of its largest."""
    effects = np.abs(np.array([s.effect for s in table]))
    largest = np.max(effects, axis=0)
    return effects >= NEGLIGIBLE * np.where(largest > 0, largest, np.inf)


def directional_corners(table: tuple[Sensitivity, ...]) -> tuple[Corner, ...]:
    """The 8 sign-pattern corners of the module docstring (duplicates removed, order kept)."""
    if not table:
        return ()
    effects = np.array([s.effect for s in table])
    mask = influential(table)
    spread = np.sum(np.abs(effects) * mask, axis=0)
    scaled = np.where(mask, effects, 0.0) / np.where(spread > 0, spread, 1.0)
    corners, seen = [], set()
    for direction in itertools.product((1, -1), repeat=3):
        score = scaled @ np.asarray(direction, dtype=float)
        values = {s.path: (s.hi if v > 0 else s.lo) for s, v in zip(table, score) if v != 0.0}
        key = tuple(sorted(values.items()))
        if key not in seen:
            seen.add(key)
            corners.append(Corner(direction=direction, values=MappingProxyType(values)))
    return tuple(corners)
