"""Typed readers for TOML values; every error names the file and the key path."""

from __future__ import annotations

import math
from typing import Iterable

from robust_pi.errors import BadInputError
from robust_pi.io.jsonio import check_keys


def keys(table: dict, allowed: Iterable[str], required: Iterable[str], source: str, path: str) -> None:
    """Unknown keys and missing required keys are errors (the shared gatekeeper of robust_pi.io)."""
    check_keys(table, allowed, required, source, path)


def table(value: object, source: str, key: str) -> dict:
    if not isinstance(value, dict):
        raise BadInputError(f"expected a table, got {type(value).__name__}", source=source, key=key)
    return value


def string(value: object, source: str, key: str) -> str:
    if not isinstance(value, str):
        raise BadInputError(f"expected a string, got {type(value).__name__}", source=source, key=key)
    return value


def choice(value: object, options: tuple[str, ...], source: str, key: str) -> str:
    text = string(value, source, key)
    if text not in options:
        raise BadInputError(f"unknown value {text!r}; expected one of {list(options)}", source=source, key=key)
    return text


def number(value: object, source: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BadInputError(f"expected a finite number, got {value!r}", source=source, key=key)
    return float(value)


def positive(value: object, source: str, key: str) -> float:
    x = number(value, source, key)
    if x <= 0.0:
        raise BadInputError(f"expected a positive number, got {x}", source=source, key=key)
    return x


def fraction(value: object, source: str, key: str) -> float:
    x = positive(value, source, key)
    if x >= 0.5:
        raise BadInputError(f"expected a small positive tolerance (< 0.5), got {x}", source=source, key=key)
    return x


def integer(value: object, source: str, key: str, *, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise BadInputError(f"expected an integer, got {value!r}", source=source, key=key)
    if not lo <= value <= hi:
        raise BadInputError(f"expected an integer in [{lo}, {hi}], got {value}", source=source, key=key)
    return value


def positive_range(value: object, source: str, key: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise BadInputError("expected [lo, hi]", source=source, key=key)
    lo, hi = positive(value[0], source, f"{key}[0]"), positive(value[1], source, f"{key}[1]")
    if not lo < hi:
        raise BadInputError(f"empty range: lo = {lo} is not below hi = {hi}", source=source, key=key)
    return lo, hi


def breakpoints(value: object, source: str, key: str) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) < 2:
        raise BadInputError("expected at least two breakpoints", source=source, key=key)
    points = tuple(number(v, source, f"{key}[{i}]") for i, v in enumerate(value))
    if points[0] < 0.0 or any(b <= a for a, b in zip(points, points[1:])):
        raise BadInputError("breakpoints must be non-negative and strictly increasing", source=source, key=key)
    return points
