"""Upper bounds of mu for many matrices with one structure (e.g. a frequency grid): ``mixed_bounds_batch``.

For structures of 1x1 scalars and full blocks the whole per-matrix pipeline (Osborne balancing,
normalisation, BFGS on the smoothed D-G objective, mapping back; jit/bfgs.py) runs in one
compiled loop; other structures (repeated scalars) go through the Python path matrix by matrix.
Either way every returned value is ``certified_upper`` of the returned scalings on the original
matrix, and never worse than the certified Osborne-balanced complex D bound (G = 0), which is
kept instead when it is better or when the optimised D_R is numerically singular.
"""

from __future__ import annotations

import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import complex_upper_bound
from robust_pi.mu.fast_dg import fast_mixed_bound
from robust_pi.mu.jit.bound import COMPLEX_TEMPERATURES, MIXED_TEMPERATURES, compiled_batch, diagonal_layout
from robust_pi.mu.scalings import Scalings, certified_upper


def mixed_bounds_batch(ms: np.ndarray, structure: BlockStructure, *,
                       temperatures: tuple[float, ...] | None = None) -> list[tuple[float, Scalings]]:
    """(certified upper bound, scalings) for each ms[k] (shape (K,) + structure.matrix_shape).

    Mixed structures get the D-G bound, complex ones the D bound. ``temperatures``: the smoothing
    schedule of the compiled path (default MIXED_TEMPERATURES with real blocks, COMPLEX_TEMPERATURES
    without; fewer / larger values are faster and looser, and the result stays certified)."""
    ms = np.asarray(ms, dtype=complex)
    if ms.ndim != 3:
        raise BadInputError(f"expected a stack of matrices (K x rows x cols), got shape {ms.shape}", key="matrices")
    if len(ms) == 0:
        return []
    ms = np.stack([structure.check_matrix(m, key=f"matrices[{k}]") for k, m in enumerate(ms)])
    layout = diagonal_layout(structure)
    if layout is None:
        return [_python_bound(m, structure) for m in ms]
    if temperatures is None:
        temperatures = MIXED_TEMPERATURES if structure.has_real else COMPLEX_TEMPERATURES
    ds, gs, scales = compiled_batch(ms, structure, layout, tuple(temperatures))
    return [_certified(m, structure, layout.scalings(d, g, structure.matrix_shape), s)
            for m, d, g, s in zip(ms, ds, gs, scales)]


def _certified(m: np.ndarray, structure: BlockStructure, scalings: Scalings, osborne: float) -> tuple[float, Scalings]:
    """The optimised scalings certified on M, or the certified Osborne D bound if that is better
    (``osborne`` is the kernel's floating estimate of it, used only to skip the comparison)."""
    try:
        value = certified_upper(m, scalings)
    except NumericalFailure:  # D_R numerically singular: these scalings prove nothing
        value = np.inf
    if value <= osborne:
        return value, scalings
    fallback = complex_upper_bound(m, structure, optimise=False)
    return (value, scalings) if value <= fallback.upper else (fallback.upper, fallback.scalings)


def _python_bound(m: np.ndarray, structure: BlockStructure) -> tuple[float, Scalings]:
    """Reference path (repeated scalars): complex D bound, then the D-G bound with real blocks."""
    if not structure.has_real:
        bound = complex_upper_bound(m, structure)
        return bound.upper, bound.scalings
    mixed = fast_mixed_bound(m, structure, complex_upper_bound(m, structure, optimise=False))
    return mixed.upper, mixed.scalings

