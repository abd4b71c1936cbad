"""mu bounds of one matrix (the public entry point ``mu_bounds`` and its result ``MuBounds``) and
upper bounds of many (``mixed_bounds_batch``).

Upper: the complex D-scaling bound (complex_bound.py) always; for structures with real blocks
the mixed D-G bound, by default from the solver-free quasi-Newton path (fast_dg.py; within 1e-4
of the LMI optimum on random cases, tests/mu/test_mu_fast_dg.py), or with ``mixed="lmi"`` (and
always with ``upper="lmi"``) the D-G LMI optimum (mixed_bound.py), bracketed between the lower
and the complex bound. Every upper value is sqrt(lambda_max) of the LMI pencil for the returned
scalings (scalings.py), recomputed from the scalings, never the solver's objective.
Lower: power iteration / mixed search with a destabilising perturbation (lower.py,
mixed_lower.py), verified: det(I - M Delta) = 0 to rounding and sigma_max(Delta) = 1/lower.

Many matrices with one structure (e.g. a frequency grid): ``mixed_bounds_batch``, upper bounds only.

The whole stack goes through one batched call: the grid D/G step (grid_dstep.fast_dg_step: Osborne
start, balancing, optim/batched_bfgs.py on the smoothed D-G objective of smoothed_dg.py for every matrix
at once, mapping back). Every returned value is ``certified_upper`` of the returned scalings on the
original matrix, and never worse than the certified Osborne-balanced complex D bound (G = 0), which
is kept instead when it is better or when the optimised D_R is numerically singular.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal

import numpy as np

from robust_pi.errors import BadInputError, NumericalFailure
from robust_pi.io.jsonio import complex_to_json
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.complex_bound import ComplexBound, complex_upper_bound
from robust_pi.mu.lmi import DGProblem, LmiOptions
from robust_pi.mu.lower import LowerBound
from robust_pi.mu.fast_dg import TEMPERATURES, fast_mixed_bound
from robust_pi.mu.grid_dstep import fast_dg_step
from robust_pi.mu.mixed_bound import MixedBound, mixed_upper_bound
from robust_pi.mu.mixed_lower import mixed_lower_bound
from robust_pi.mu.scalings import Scalings, certified_upper

SCHEMA = "robust-pi/mu-result@1"
#: BFGS iterations per temperature of ``mixed_bounds_batch``
MAX_ITER = 100


@dataclass(frozen=True, kw_only=True)
class MuOptions:
    """``upper``: "auto" (LMI only when there are real blocks), "lmi" (always) or "complex";
    ``mixed``: optimiser of the D-G bound under "auto": "fast" (BFGS on the smoothed generalised
    eigenvalue, no conic solver) or "lmi" (cvxpy + Clarabel bracketed search);
    ``rtol``: relative width at which the LMI search stops; ``seed`` for the lower-bound restarts."""

    upper: Literal["auto", "lmi", "complex"] = "auto"
    mixed: Literal["fast", "lmi"] = "fast"
    rtol: float = 2e-5
    seed: int = 0
    lmi: LmiOptions = LmiOptions()


@dataclass(frozen=True, kw_only=True)
class MuBounds:
    """lower <= mu(M) <= upper; ``scalings`` prove ``upper``; ``perturbation`` proves ``lower``."""

    upper: float
    lower: float
    perturbation: np.ndarray | None
    scalings: Scalings
    upper_method: Literal["complex-D", "mixed-DG"]
    structure: BlockStructure

    @property
    def gap(self) -> float:
        """Relative gap (upper - lower) / upper (0 when both are 0)."""
        return 0.0 if self.upper == 0 else (self.upper - self.lower) / self.upper

    def to_json(self) -> dict:
        return {"schema": SCHEMA, "kind": "matrix", **self.point_json()}

    def point_json(self) -> dict:
        return {"blocks": self.structure.to_blk(), "upper": self.upper, "lower": self.lower,
                "perturbation": None if self.perturbation is None else complex_to_json(self.perturbation),
                "scalings": self.scalings.to_json(), "upper_method": self.upper_method,
                "upper_certified_by": "largest generalised eigenvalue of the D-G LMI pencil for these scalings (floating point)"}


def mu_bounds(m: np.ndarray, structure: BlockStructure, options: MuOptions = MuOptions(), *,
              complex_start: ComplexBound | None = None, lower: LowerBound | None = None,
              target: float | None = None, initial: Scalings | None = None) -> MuBounds:
    """Upper and lower bounds of mu_Delta(M) for M of shape ``structure.matrix_shape``.
    ``target``: stop the LMI search once the upper bound is certified below it (sweeps; the fast
    path ignores it); ``initial``: D-G scalings (e.g. a neighbouring frequency's), re-certified on
    M: they start the LMI search, or, on the fast path, are kept if better than its result."""
    m = structure.check_matrix(m)
    wants_lmi = options.upper == "lmi" or (options.upper == "auto" and structure.has_real)
    fast = options.upper == "auto" and options.mixed == "fast"
    # the fast D-G path optimises D itself: Osborne balancing is enough as its starting point
    complex_bound = complex_start or complex_upper_bound(m, structure, optimise=not (wants_lmi and fast))
    lower = lower or mixed_lower_bound(m, structure, rng=np.random.default_rng(options.seed))
    upper, scalings, method = complex_bound.upper, complex_bound.scalings, "complex-D"
    if wants_lmi and upper - lower.lower > options.rtol * upper:
        if fast:
            mixed = _fast_mixed(m, structure, complex_bound, initial)
        else:
            mixed = mixed_upper_bound(m, structure, dg_problem(structure, options.lmi), complex_bound, lower.lower,
                                      rtol=options.rtol, target=target, initial=initial)
        if mixed.upper < upper:
            upper, scalings, method = mixed.upper, mixed.scalings, "mixed-DG"
    return MuBounds(upper=upper, lower=min(lower.lower, upper), perturbation=lower.perturbation, scalings=scalings,
                    upper_method=method, structure=structure)


def _fast_mixed(m: np.ndarray, structure: BlockStructure, complex_bound: ComplexBound,
                initial: Scalings | None) -> MixedBound:
    """The fast D-G path; ``initial`` scalings (re-certified on M) are kept if they are better.
    If it does not improve on a merely balanced complex bound (rare: D-G optima at singular D),
    the optimised complex D bound is computed and kept when better."""
    mixed = fast_mixed_bound(m, structure, complex_bound)
    if mixed.upper >= complex_bound.upper and not complex_bound.optimised:
        optimised = complex_upper_bound(m, structure)
        if optimised.upper < mixed.upper:
            mixed = MixedBound(upper=optimised.upper, scalings=optimised.scalings, bracket_low=0.0, solves=0)
    if initial is not None:
        value = certified_upper(m, initial)
        if value < mixed.upper:
            return MixedBound(upper=value, scalings=initial, bracket_low=0.0, solves=0)
    return mixed


@functools.lru_cache(maxsize=32)
def _cached_problem(blk: tuple[tuple[int, int], ...], options: LmiOptions) -> DGProblem:
    return DGProblem(BlockStructure.from_blk([list(r) for r in blk]), options)


def dg_problem(structure: BlockStructure, options: LmiOptions = LmiOptions()) -> DGProblem:
    """The DPP D-G problem for this structure, built once per (structure, options) and reused."""
    return _cached_problem(tuple(tuple(r) for r in structure.to_blk()), options)


def mixed_bounds_batch(ms: np.ndarray, structure: BlockStructure, *,
                       temperatures: tuple[float, ...] = TEMPERATURES) -> list[tuple[float, Scalings]]:
    """(certified upper bound, scalings) for each ms[k] (shape (K,) + structure.matrix_shape).

    Mixed structures get the D-G bound, complex ones the D bound (no G parameters). ``temperatures``:
    the smoothing schedule (fast_dg.TEMPERATURES by default; t = 0 is lambda_max itself; fewer /
    larger values are faster and looser, and the result stays certified)."""
    ms = np.asarray(ms, dtype=complex)
    if ms.ndim != 3:
        raise BadInputError(f"expected a stack of matrices (K x rows x cols), got shape {ms.shape}", key="matrices")
    if len(ms) == 0:
        return []
    ms = np.stack([structure.check_matrix(m, key=f"matrices[{k}]") for k, m in enumerate(ms)])
    found = fast_dg_step(ms, structure, temperatures=tuple(temperatures), max_iter=MAX_ITER)
    return [_certified(m, structure, Scalings(d_left=dl, d_right=dr, g=g))
            for m, dl, dr, g in zip(ms, found.d_left, found.d_right, found.g)]


def _certified(m: np.ndarray, structure: BlockStructure, scalings: Scalings) -> tuple[float, Scalings]:
    """The optimised scalings certified on M, or the certified Osborne D bound if that is better."""
    try:
        value = certified_upper(m, scalings)
    except NumericalFailure:  # D_R numerically singular: these scalings prove nothing
        value = np.inf
    fallback = complex_upper_bound(m, structure, optimise=False)
    return (value, scalings) if value <= fallback.upper else (fallback.upper, fallback.scalings)
