"""The scenario's physical readers, on top of robust_pi.io.fields (the one typed field reader and
its key-path convention): errors name the file and key path, e.g.
``scenarios/x.toml: robot.mass.nominal: must be > 0 kg, got -4.0``.

Two shapes carry physical numbers:

* a *quantity* (uncertain physical parameter) ``{nominal = 4.0, range = [3.0, 6.0], unit = "kg"}``;
* a *setting* (exact design value, e.g. a firmware rate) ``{value = 0.005, unit = "s"}``.

Both are converted to SI (``units.py``) and checked against the physical limits of their key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from robust_pi.io.fields import Where, integer, keys, number, numbers, string, table
from robust_pi.scenario.units import si_factor, spellings_of


@dataclass(frozen=True, kw_only=True)
class Limits:
    """Physical limits of one key, in its SI unit: lo <(=) x <(=) hi."""

    unit: str
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False

    def violation(self, x: float) -> str | None:
        """A message when ``x`` is physically impossible for this key, else None."""
        low_bad = x <= self.lo if self.lo_open else x < self.lo
        high_bad = x >= self.hi if self.hi_open else x > self.hi
        if not (low_bad or high_bad):
            return None
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        return f"physically impossible value {x:g} {self.unit}: must lie in {left}{self.lo:g}, {self.hi:g}{right}"


@dataclass(frozen=True, kw_only=True)
class Quantity:
    """An uncertain physical parameter in SI: nominal value and the range [lo, hi] it may take."""

    nominal: float
    lo: float
    hi: float
    unit: str


@dataclass(frozen=True, kw_only=True)
class Setting:
    """An exact design value in SI (firmware rate, gain, limit)."""

    value: float
    unit: str


def unit_factor(value: Any, where: Where, si_unit: str) -> float:
    unit = string(value, where)
    factor = si_factor(unit, si_unit)
    if factor is None:
        raise where.error(f"unit {unit!r} does not measure {si_unit!r}; accepted: {spellings_of(si_unit)}")
    return factor


def quantity(value: Any, where: Where, limits: Limits) -> Quantity:
    """``{nominal, range = [lo, hi], unit}`` -> Quantity in SI, physically possible, nominal in range."""
    spec = table(value, where)
    keys(spec, ("nominal", "range", "unit"), ("nominal", "range", "unit"), where)
    factor = unit_factor(spec["unit"], where.at("unit"), limits.unit)
    nominal = number(spec["nominal"], where.at("nominal")) * factor
    _physical(nominal, limits, where.at("nominal"))
    ends = numbers(spec["range"], where.at("range"), length=2)
    lo, hi = (end * factor for end in ends)
    _physical(lo, limits, where.at("range").at(0))
    _physical(hi, limits, where.at("range").at(1))
    if lo > hi:
        raise where.at("range").error(f"lower end {ends[0]:g} exceeds upper end {ends[1]:g}")
    if not lo <= nominal <= hi:
        raise where.at("nominal").error(f"nominal {spec['nominal']:g} lies outside its range {ends}")
    return Quantity(nominal=nominal, lo=lo, hi=hi, unit=limits.unit)


def setting(value: Any, where: Where, limits: Limits, *, whole: bool = False) -> Setting:
    """``{value, unit}`` -> Setting in SI, physically possible (an integer when ``whole``)."""
    spec = table(value, where)
    keys(spec, ("value", "unit"), ("value", "unit"), where)
    factor = unit_factor(spec["unit"], where.at("unit"), limits.unit)
    read = integer if whole else number
    converted = read(spec["value"], where.at("value")) * factor
    _physical(converted, limits, where.at("value"))
    return Setting(value=converted, unit=limits.unit)


def exact_quantity(value: Any, where: Where, limits: Limits) -> Quantity:
    """``{value, unit}`` -> a Quantity with the range [value, value] (an exactly known parameter)."""
    exact = setting(value, where, limits)
    return Quantity(nominal=exact.value, lo=exact.value, hi=exact.value, unit=limits.unit)


def _physical(x: float, limits: Limits, where: Where) -> None:
    problem = limits.violation(x)
    if problem:
        raise where.error(problem)
