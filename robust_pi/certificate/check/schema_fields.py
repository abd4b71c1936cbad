"""The certificate@1 reader's own field shapes, on the project's one typed field reader.

Generic values (numbers, integers, tables, choices) are read by ``robust_pi.io.fields`` with its
key-path convention (``Where``); this module adds only what is particular to certificate@1:
frequency intervals ``[lo, hi|null]``, the per-block names and ranges of the uncertainty, square
matrices of a given size and the enumerations of the certificate model.
"""

from __future__ import annotations

import numpy as np

from robust_pi.certificate.model import ALL_FREQUENCIES
from robust_pi.io.fields import Where, choice, number, numbers


def intervals(value, where: Where) -> tuple:
    """A non-empty list of [lo, hi] (hi null: to the end of the axis) with 0 <= lo < hi."""
    if not isinstance(value, list) or not value:
        raise where.error(f"expected '{ALL_FREQUENCIES}' or a non-empty list of [lo, hi|null]")
    out = []
    for i, item in enumerate(value):
        here = where.at(i)
        if not isinstance(item, list) or len(item) != 2:
            raise here.error("expected [lo, hi|null]")
        lo = number(item[0], here.at(0))
        hi = None if item[1] is None else number(item[1], here.at(1))
        if lo < 0 or (hi is not None and hi <= lo):
            raise here.error(f"need 0 <= lo < hi, got {item}")
        out.append((lo, hi))
    return tuple(out)


def names(value, count: int, where: Where):
    """None, or one string per uncertainty block."""
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != count or not all(isinstance(v, str) for v in value):
        raise where.error(f"expected {count} strings, one per block")
    return tuple(value)


def ranges(value, count: int, where: Where):
    """None, or per uncertainty block a pair [lo, hi] or null."""
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != count:
        raise where.error(f"expected {count} entries ([lo, hi] or null), one per block")
    return tuple(None if r is None else tuple(numbers(r, where.at(i), length=2)) for i, r in enumerate(value))


def square(mat: np.ndarray, size: int, where: Where) -> np.ndarray:
    if mat.shape != (size, size):
        raise where.error(f"expected a {size}x{size} matrix, got {mat.shape}")
    return mat


def enum_value(enum, value, where: Where):
    """The member of ``enum`` whose value is the string ``value``."""
    return enum(choice(value, tuple(e.value for e in enum), where))
