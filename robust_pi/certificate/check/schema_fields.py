"""Typed field readers for the certificate@1 reader: each error names the file and key path."""

from __future__ import annotations

import numpy as np

from robust_pi.certificate.model import ALL_FREQUENCIES
from robust_pi.errors import BadInputError


def intervals(value, src: str, key: str) -> tuple:
    if not isinstance(value, list) or not value:
        raise BadInputError(f"expected '{ALL_FREQUENCIES}' or a non-empty list of [lo, hi|null]", source=src, key=key)
    out = []
    for i, item in enumerate(value):
        if not isinstance(item, list) or len(item) != 2:
            raise BadInputError("expected [lo, hi|null]", source=src, key=f"{key}[{i}]")
        lo = number(item[0], src, f"{key}[{i}][0]")
        hi = None if item[1] is None else number(item[1], src, f"{key}[{i}][1]")
        if lo < 0 or (hi is not None and hi <= lo):
            raise BadInputError(f"need 0 <= lo < hi, got {item}", source=src, key=f"{key}[{i}]")
        out.append((lo, hi))
    return tuple(out)


def names(value, count: int, src: str):
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != count or not all(isinstance(v, str) for v in value):
        raise BadInputError(f"expected {count} strings, one per block", source=src, key="claim.uncertainty.names")
    return tuple(value)


def ranges(value, count: int, src: str):
    if value is None:
        return None
    key = "claim.uncertainty.ranges"
    if not isinstance(value, list) or len(value) != count:
        raise BadInputError(f"expected {count} entries ([lo, hi] or null), one per block", source=src, key=key)
    return tuple(None if r is None else tuple(number(x, src, f"{key}[{i}]") for x in pair(r, src, f"{key}[{i}]"))
                 for i, r in enumerate(value))


def pair(r, src: str, key: str):
    if not isinstance(r, list) or len(r) != 2:
        raise BadInputError("expected [lo, hi]", source=src, key=key)
    return r


def obj(value, src: str, key: str) -> dict:
    if not isinstance(value, dict):
        raise BadInputError("expected an object", source=src, key=key)
    return value


def square(mat: np.ndarray, size: int, src: str, key: str) -> np.ndarray:
    if mat.shape != (size, size):
        raise BadInputError(f"expected a {size}x{size} matrix, got {mat.shape}", source=src, key=key)
    return mat


def enum_value(enum, value, src: str, key: str):
    try:
        return enum(value)
    except ValueError:
        raise BadInputError(f"expected one of {[e.value for e in enum]}, got {value!r}", source=src, key=key) from None


def number(value, src: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise BadInputError(f"expected a finite number, got {value!r}", source=src, key=key)
    return float(value)


def positive(value, src: str, key: str) -> float:
    result = number(value, src, key)
    if result <= 0:
        raise BadInputError(f"expected a positive number, got {value!r}", source=src, key=key)
    return result


def integer(value, src: str, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise BadInputError(f"expected an integer, got {value!r}", source=src, key=key)
    return value
