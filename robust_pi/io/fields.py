"""The one typed field reader of robust-pi's input files (TOML and JSON alike).

A file is parsed once (``tomllib`` / ``json``) into nested dicts and lists; these readers turn
values into typed ones and raise ``BadInputError(message, source=file, key=path)`` on the first
problem. One key-path convention for every format: a ``Where`` holds the file name and the
dotted path of the value, table keys joined by ``.`` and list indices as ``[i]``, so the user
sees e.g. ``formulations/x.toml: objective.level_range[1]: must be > 0, got -2.0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

from robust_pi.errors import BadInputError


@dataclass(frozen=True, kw_only=True)
class Where:
    """A position in a file: the file name and the dotted key path."""

    source: str
    path: str = ""

    def at(self, key: str | int) -> "Where":
        if isinstance(key, int):
            return Where(source=self.source, path=f"{self.path}[{key}]")
        return Where(source=self.source, path=f"{self.path}.{key}" if self.path else key)

    def error(self, message: str) -> BadInputError:
        return BadInputError(message, source=self.source, key=self.path or None)


def at(source: str, path: str = "") -> Where:
    """``Where`` of the value at ``path`` (already dotted) in the file ``source``."""
    return Where(source=source, path=path)


def table(value: Any, where: Where) -> dict:
    if not isinstance(value, dict):
        raise where.error(f"expected a table, got {kind_of(value)}")
    return value


def keys(mapping: dict, allowed: Iterable[str], required: Iterable[str], where: Where) -> None:
    """Unknown keys and missing required keys are errors naming the key path."""
    allowed = set(allowed)
    for key in mapping:
        if key not in allowed:
            raise where.at(key).error(f"unknown key; allowed here: {sorted(allowed)}")
    for key in required:
        if key not in mapping:
            raise where.at(key).error("missing required key")


def number(value: Any, where: Where) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise where.error(f"expected a number, got {kind_of(value)}")
    if not math.isfinite(value):
        raise where.error(f"expected a finite number, got {value}")
    return float(value)


def positive(value: Any, where: Where) -> float:
    x = number(value, where)
    if x <= 0.0:
        raise where.error(f"must be > 0, got {x}")
    return x


def non_negative(value: Any, where: Where) -> float:
    x = number(value, where)
    if x < 0.0:
        raise where.error(f"must be >= 0, got {x}")
    return x


def fraction(value: Any, where: Where) -> float:
    """A small positive tolerance, below 0.5."""
    x = positive(value, where)
    if x >= 0.5:
        raise where.error(f"expected a small positive tolerance (< 0.5), got {x}")
    return x


def integer(value: Any, where: Where, *, lo: int | None = None, hi: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise where.error(f"expected an integer, got {kind_of(value)}")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise where.error(f"expected an integer in [{lo}, {hi}], got {value}")
    return value


def string(value: Any, where: Where, *, empty: bool = False) -> str:
    """A string; a blank one only when ``empty``."""
    if not isinstance(value, str) or not (empty or value.strip()):
        raise where.error(f"expected a {'' if empty else 'non-empty '}string, got {kind_of(value)}")
    return value


def choice(value: Any, options: tuple[str, ...], where: Where) -> str:
    text = string(value, where)
    if text not in options:
        raise where.error(f"unknown value {text!r}; expected one of {list(options)}")
    return text


def numbers(value: Any, where: Where, *, length: int | None = None) -> list[float]:
    if not isinstance(value, list):
        raise where.error(f"expected a list of numbers, got {kind_of(value)}")
    if length is not None and len(value) != length:
        raise where.error(f"expected {length} numbers, got {len(value)}")
    return [number(item, where.at(i)) for i, item in enumerate(value)]


def interval(value: Any, where: Where) -> tuple[float, float]:
    """A pair [lo, hi] with lo <= hi."""
    lo, hi = numbers(value, where, length=2)
    if lo > hi:
        raise where.error(f"lower end {lo:g} exceeds upper end {hi:g}")
    return lo, hi


def positive_range(value: Any, where: Where) -> tuple[float, float]:
    """A pair [lo, hi] of positive numbers with lo < hi."""
    if not isinstance(value, list) or len(value) != 2:
        raise where.error("expected [lo, hi]")
    lo, hi = positive(value[0], where.at(0)), positive(value[1], where.at(1))
    if not lo < hi:
        raise where.error(f"empty range: lo = {lo} is not below hi = {hi}")
    return lo, hi


def breakpoints(value: Any, where: Where) -> tuple[float, ...]:
    """At least two non-negative, strictly increasing numbers."""
    if not isinstance(value, list) or len(value) < 2:
        raise where.error("expected at least two breakpoints")
    points = tuple(number(v, where.at(i)) for i, v in enumerate(value))
    if points[0] < 0.0 or any(b <= a for a, b in zip(points, points[1:])):
        raise where.error("breakpoints must be non-negative and strictly increasing")
    return points


def kind_of(value: Any) -> str:
    """How a wrong value is named in a message: ``a string ('x')``, ``a boolean``, ``int`` ..."""
    if isinstance(value, str):
        return f"a string ({value!r})"
    return {bool: "a boolean", dict: "a table", list: "a list"}.get(type(value), type(value).__name__)
