"""Uncertain real parameters and their normalisation p = p0 + s*delta, |delta| <= 1.

A parameter known only to lie in [lo, hi] is written as an affine function of a normalised real
scalar delta in [-1, 1] (Zhou, Doyle & Glover, *Robust and Optimal Control*, 1996, ch. 10):

    p(delta) = centre + scale * delta,   centre = (lo + hi)/2,   scale = (hi - lo)/2.

Asymmetric ranges (a nominal value that is not the midpoint) are handled by always centring the
normalisation at the midpoint: delta = 0 is then the *centre* of the range, not the nominal value,
and ``nominal_delta`` gives the (possibly non-zero) delta of the nominal value. This keeps
|delta| <= 1 exactly equivalent to p in [lo, hi] (a nominal-centred scaling with one scale would
either over-cover one side or need two scales, which is not an LFT with one |delta| <= 1).

``repeats`` is how many times the parameter appears in the LFT realisation: it becomes a
repeated real scalar block delta*I_repeats, mussv BLK row [-repeats, 0].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robust_pi.errors import BadInputError


@dataclass(frozen=True, kw_only=True)
class UncertainParameter:
    """A real parameter with range [lo, hi] (lo <= nominal <= hi), in ``unit``."""

    name: str
    nominal: float
    lo: float
    hi: float
    unit: str
    repeats: int = 1

    def __post_init__(self) -> None:
        values = (self.nominal, self.lo, self.hi)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise BadInputError(f"nominal, lo, hi must be finite numbers, got {values}", key=self.name)
        if not self.lo <= self.nominal <= self.hi:
            raise BadInputError(
                f"need lo <= nominal <= hi, got lo={self.lo}, nominal={self.nominal}, hi={self.hi}", key=self.name
            )
        if not isinstance(self.repeats, int) or self.repeats < 1:
            raise BadInputError(f"repeats must be a positive integer, got {self.repeats!r}", key=self.name)

    @property
    def centre(self) -> float:
        """p at delta = 0: the midpoint of the range."""
        return 0.5 * (self.lo + self.hi)

    @property
    def scale(self) -> float:
        """s in p = centre + s*delta: the half-width of the range (0 for a fixed parameter)."""
        return 0.5 * (self.hi - self.lo)

    @property
    def nominal_delta(self) -> float:
        """delta of the nominal value (0 when the range is symmetric about it)."""
        return self.to_delta(self.nominal)

    @property
    def block(self) -> list[int]:
        """mussv BLK row of this parameter: [-repeats, 0] (repeated real scalar)."""
        return [-self.repeats, 0]

    def value(self, delta: float) -> float:
        """p(delta) = centre + scale*delta; |delta| <= 1 is required."""
        if not -1.0 - 1e-12 <= delta <= 1.0 + 1e-12:
            raise BadInputError(f"normalised value must lie in [-1, 1], got {delta}", key=self.name)
        return self.centre + self.scale * delta

    def to_delta(self, p: float) -> float:
        """Inverse of ``value``: delta = (p - centre)/scale (0 for a fixed parameter)."""
        if not self.lo - 1e-12 * max(1.0, abs(self.lo)) <= p <= self.hi + 1e-12 * max(1.0, abs(self.hi)):
            raise BadInputError(f"value {p} outside the range [{self.lo}, {self.hi}] {self.unit}", key=self.name)
        return 0.0 if self.scale == 0.0 else (p - self.centre) / self.scale

    def scaled(self, factor: float) -> "UncertainParameter":
        """The same centre with the half-width multiplied by ``factor`` (margin studies)."""
        half = factor * self.scale
        nominal = min(max(self.nominal, self.centre - half), self.centre + half)
        return UncertainParameter(
            name=self.name, nominal=nominal, lo=self.centre - half, hi=self.centre + half, unit=self.unit,
            repeats=self.repeats,
        )
