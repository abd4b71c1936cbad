"""Result of a frequency sweep (robust-pi/mu-result@1, kind "system", docs/formats.md §mu-result).

Per frequency: upper, lower, perturbation (witness of lower), scalings (proof of upper); each
upper bound holds for every M within the response's error bound (sweep_response.py), each lower
bound is verified on a response of bounded error. ``peak``: ``upper`` is present only when it
holds at every frequency: the coverage level, when the frozen-scaling test proved mu <= level on
every interval from 0 to the end of the axis (pi/dt, or infinity); ``grid_upper`` is the largest
upper bound on the grid (valid at the grid points) and ``frequency`` its frequency; ``lower`` the
largest verified lower bound on the grid (a lower bound of the peak of mu). ``coverage``:
"every-frequency-in-intervals" (then ``all_frequencies`` is true) or "grid-points-only" plus the
proven intervals (each with its level) and the unproven ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.io.jsonio import complex_to_json
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import ComplexBound
from robust_pi.mu.coverage import Interval
from robust_pi.mu.lower import LowerBound
from robust_pi.mu.scalings import Scalings

SCHEMA = "robust-pi/mu-result@1"


@dataclass(frozen=True, kw_only=True)
class SweepPoint:
    """Bounds at one frequency; ``refined`` if the full (LMI / restarted) bounds were computed."""

    frequency: float
    upper: float
    lower: float
    perturbation: np.ndarray | None
    scalings: Scalings
    upper_method: str
    refined: bool
    complex_bound: ComplexBound
    lower_bound: LowerBound

    def to_json(self) -> dict:
        return {"frequency": self.frequency, "upper": self.upper, "lower": self.lower,
                "perturbation": None if self.perturbation is None else complex_to_json(self.perturbation),
                "scalings": self.scalings.to_json(), "upper_method": self.upper_method, "refined": self.refined}


@dataclass(frozen=True, kw_only=True)
class MuSweep:
    points: tuple[SweepPoint, ...]
    peak: SweepPoint
    intervals: tuple[Interval, ...]
    level: float | None
    structure: BlockStructure
    dt: float | None
    nominally_stable: bool

    @property
    def frequencies(self) -> np.ndarray:
        return np.array([p.frequency for p in self.points])

    @property
    def upper(self) -> np.ndarray:
        return np.array([p.upper for p in self.points])

    @property
    def lower(self) -> np.ndarray:
        return np.array([p.lower for p in self.points])

    @property
    def covers_every_frequency(self) -> bool:
        return bool(self.intervals) and all(i.proven for i in self.intervals)

    @property
    def peak_upper(self) -> float | None:
        """An upper bound of mu at every frequency (the coverage level), or None if some interval
        is unproven."""
        return self.level if self.covers_every_frequency else None

    @property
    def peak_lower(self) -> float:
        """The largest verified lower bound on the grid: a lower bound of the peak of mu."""
        return float(max(p.lower for p in self.points))

    @property
    def unproven(self) -> tuple[Interval, ...]:
        return tuple(i for i in self.intervals if not i.proven)

    def coverage_json(self) -> dict:
        kind = "every-frequency-in-intervals" if self.covers_every_frequency else "grid-points-only"
        proven = [i.to_json() for i in self.intervals if i.proven]
        statement = (f"mu <= {self.level!r} at every frequency in the listed intervals" if proven else
                     "upper bounds hold at the grid points only")
        return {"kind": kind, "all_frequencies": self.covers_every_frequency, "level": self.level,
                "statement": statement, "intervals": proven,
                "unproven_intervals": [i.to_json() for i in self.intervals if not i.proven],
                "method": "frozen D-G scalings per grid point, Hamiltonian imaginary-axis eigenvalue test "
                          "(Cayley transform in discrete time), floating point; balanced realisation, "
                          "response error bounded per frequency"}

    def to_json(self) -> dict:
        return {"schema": SCHEMA, "kind": "system", "blocks": self.structure.to_blk(), "dt": self.dt,
                "nominally_stable": self.nominally_stable,
                "peak": {**({"upper": self.peak_upper} if self.peak_upper is not None else {}),
                         "grid_upper": self.peak.upper, "lower": self.peak_lower, "frequency": self.peak.frequency},
                "points": [p.to_json() for p in self.points], "coverage": self.coverage_json()}
