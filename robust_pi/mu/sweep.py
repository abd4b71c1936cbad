"""mu of a state-space system over frequency: grid, adaptive peak refinement, interval coverage.

At each frequency: the Osborne-balanced complex D bound and a cheap verified lower bound; BFGS on
D where the bound is within ``tighten_ratio`` of the peak. The expensive steps run only where
they can change the answer: the mixed D-G LMI at the current arg-max until the arg-max is a
refined point (or within ``peak_rtol`` of the best refined value), so the reported peak is what
refining every point would give, to that tolerance. Each new D-G solution is also tried
(re-certified by scalings.py) at every grid point still above the best, which settles flat peaks
with a handful of LMIs. Grid points are added around the peak (adaptive refinement) and inside
intervals the frozen-scaling test cannot prove (Ferreres' bisection); the full lower-bound
search runs at the peak (and at w = 0 when there are real blocks). Coverage (coverage.py) is
proven at level gamma = (1 + coverage_margin) * peak upper, refined at the Hamiltonian crossings
and raised where mu jumps; the result says which intervals are proven, and its all-frequency peak
bound exists only when all are.

The system is balanced first (exact powers-of-two similarity, system.py). Every response carries
a bound on its rounding error (sweep_response.py); every upper bound stored is raised to hold for
all matrices within that error, and where the raise exceeds ``MATERIAL`` the response is
re-evaluated in ball arithmetic. Lower bounds are verified on the final (bounded-error) response.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.mu.blocks import BlockStructure
from robust_pi.mu.bounds import MuBounds, MuOptions, mu_bounds
from robust_pi.mu.complex_bound import ComplexBound, complex_upper_bound
from robust_pi.mu.coverage import Interval, cover
from robust_pi.mu.lower import LowerBound, verify_witness
from robust_pi.mu.mixed_lower import cheap_lower_bound, mixed_lower_bound
from robust_pi.mu.scalings import Scalings, certified_upper
from robust_pi.mu.sweep_response import ball_response, inflated_upper, response_with_error
from robust_pi.mu.sweep_result import MuSweep, SweepPoint
from robust_pi.mu.system import StateSpace


#: relative raise of an upper bound by the response's error above which the response is
#: re-evaluated in ball arithmetic and better-conditioned scalings are tried (far below peak_rtol)
MATERIAL = 1e-7


@dataclass(frozen=True, kw_only=True)
class SweepOptions:
    """``points``: default grid size; ``peak_rounds``: bisection rounds around the peak;
    ``coverage``: run the interval test; ``coverage_margin``: gamma = (1 + margin) * peak;
    ``max_insertions``: grid points the coverage refinement may add; ``tighten_ratio``: points
    whose balanced (Osborne) bound exceeds this fraction of the peak get the BFGS D bound;
    ``peak_rtol``: tolerance of the lazy refinement of the peak (see ``settle_peak``)."""

    points: int = 200
    peak_rounds: int = 6
    coverage: bool = True
    coverage_margin: float = 1e-3
    max_insertions: int = 200
    tighten_ratio: float = 0.7
    peak_rtol: float = 1e-4
    mu: MuOptions = field(default_factory=MuOptions)


def mu_sweep(system: StateSpace, structure: BlockStructure, frequencies: np.ndarray | None = None,
             options: SweepOptions = SweepOptions()) -> MuSweep:
    """Bounds of mu(M(jw)) on a grid refined around the peak, with coverage of the intervals."""
    structure.check_matrix(np.zeros(system.shape))
    grid = np.asarray(frequencies if frequencies is not None else system.default_grid(options.points), float)
    if grid.size == 0 or not np.all(np.isfinite(grid)) or grid.min() < 0 or grid.max() > system.nyquist:
        raise BadInputError(f"frequencies must be finite, in [0, {system.nyquist}] rad/s", key="frequencies")
    ends = [] if system.has_axis_poles() else [0.0] + ([system.nyquist] if system.dt is not None else [])
    grid = np.unique(np.concatenate([grid, ends]))  # the axis ends are grid points: no open end at 0 or pi/dt
    state = _State(system, structure, options)
    state.add_many(grid)
    if structure.has_real and 0.0 in state.points:
        state._full_lower(0.0)  # M(0) is real: the full search includes real perturbations of every scalar block
    state.tighten()
    for _ in range(options.peak_rounds):
        state.refine_peak()
        state.tighten()
    state.settle_peak()
    intervals = state.cover() if options.coverage else []
    return state.result(intervals)


class _State:
    def __init__(self, system: StateSpace, structure: BlockStructure, options: SweepOptions):
        self.system, self.structure, self.options = system.balanced(), structure, options
        self.points: dict[float, SweepPoint] = {}
        self._responses: dict[float, tuple[np.ndarray, float]] = {}
        self._precise: set[float] = set()
        self.refined: set[float] = set()
        self.full_lower: set[float] = set()
        self._warm: dict = {}

    def add_many(self, omegas: np.ndarray) -> None:
        fresh = [float(w) for w in np.unique(omegas) if float(w) not in self.points]
        if not fresh:
            return
        try:
            responses, errors = response_with_error(self.system, np.array(fresh))
        except np.linalg.LinAlgError:
            raise BadInputError("M(jw) has a pole at one of the frequencies", key="frequencies") from None
        for w, m, e in zip(fresh, responses, errors):
            self._responses[w] = (m, float(e))
            self.points[w] = self._fast_point(w, m)

    def response(self, omega: float) -> np.ndarray:
        """M at a grid point (balanced realisation, error bounded by sweep_response.py)."""
        return self._responses[omega][0]

    def valid_upper(self, omega: float, value: float, scalings: Scalings) -> tuple[float, Scalings]:
        """``value``, proven by ``scalings`` on the computed M(omega), raised to hold for every
        M within the response's error bound (sweep_response.inflated_upper). Nearly singular
        D-G scalings (D -> 0 where the infimum is not attained) can make that raise large; then
        D_L + tI, D_R + tI (still commuting with the structure) are tried for a few t, and the
        scalings giving the smallest raised bound are returned with it."""
        m, error = self._responses[omega]
        best = inflated_upper(value, scalings, m, error), scalings
        if best[0] > value * (1.0 + MATERIAL) and omega not in self._precise:
            # the response's error moves this bound: re-evaluate M in ball arithmetic
            self._precise.add(omega)
            m, error = ball_response(self.system, omega, 1e-15)
            self._responses[omega] = (m, error)
            value = certified_upper(m, scalings)
            best = inflated_upper(value, scalings, m, error), scalings
        if not best[0] > value * (1.0 + MATERIAL) or not np.isfinite(error):
            return best
        size = max(float(np.linalg.norm(scalings.d_left, 2)), float(np.linalg.norm(scalings.d_right, 2)),
                   float(np.linalg.norm(scalings.g, 2)))
        for t in size * 10.0 ** np.arange(-12.0, 3.0, 1.0):
            shifted = Scalings(d_left=scalings.d_left + t * np.eye(scalings.d_left.shape[0]),
                               d_right=scalings.d_right + t * np.eye(scalings.d_right.shape[0]), g=scalings.g)
            candidate = inflated_upper(certified_upper(m, shifted), shifted, m, error)
            if candidate < best[0]:
                best = candidate, shifted
        return best

    def _fast_point(self, omega: float, m: np.ndarray) -> SweepPoint:
        cb = complex_upper_bound(m, self.structure, optimise=False)
        upper, scalings = self.valid_upper(omega, cb.upper, cb.scalings)
        m, error = self._responses[omega]  # re-evaluated if its error moved the bound
        if not np.isfinite(error):
            low = LowerBound(lower=0.0, perturbation=None, residual=0.0)
        else:
            low = cheap_lower_bound(m, self.structure, self._warm)
        return SweepPoint(frequency=omega, upper=upper, lower=min(low.lower, upper), perturbation=low.perturbation,
                          scalings=scalings, upper_method="complex-D", refined=False, complex_bound=cb,
                          lower_bound=low)

    def _refine(self, omega: float, target: float | None = None) -> None:
        point = self.points[omega]
        m = self.response(omega)
        full = mu_bounds(m, self.structure, self.options.mu, complex_start=point.complex_bound, lower=point.lower_bound,
                         target=target, initial=self._neighbour_scalings(omega))
        lower = point.lower_bound if point.lower_bound.lower >= full.lower else None
        if not np.isfinite(self._responses[omega][1]):
            lower = LowerBound(lower=0.0, perturbation=None, residual=0.0)
        self.points[omega] = _from_bounds(omega, full, point.complex_bound, lower,
                                          *self.valid_upper(omega, full.upper, full.scalings))
        self.refined.add(omega)

    def sorted(self) -> list[SweepPoint]:
        return [self.points[w] for w in sorted(self.points)]

    def peak(self) -> SweepPoint:
        return max(self.points.values(), key=lambda p: p.upper)

    def refine_peak(self) -> None:
        """Add the geometric midpoints on both sides of the current arg-max."""
        omegas = sorted(self.points)
        k = omegas.index(self.peak().frequency)
        new = [np.sqrt(omegas[k - 1] * omegas[k]) if omegas[k - 1] > 0 else 0.5 * omegas[k]] if k > 0 else []
        new += [np.sqrt(omegas[k] * omegas[k + 1])] if k + 1 < len(omegas) else []
        self.add_many(np.array(new))

    def settle_peak(self) -> None:
        """Refine the arg-max until it is a refined point or exceeds the best refined value by at
        most ``peak_rtol`` (lazy refinement: the reported peak is then within that factor of what
        refining every grid point would give); then the full lower-bound search at the peak."""
        while (top := self.peak()).frequency not in self.refined:
            best = max((self.points[w].upper for w in self.refined), default=0.0)
            if top.upper <= (1.0 + self.options.peak_rtol) * best:
                break
            target = (1.0 + self.options.peak_rtol) * best
            if not self._borrow(top.frequency, target):
                self._refine(top.frequency, target if best > 0 else None)
                self._lend(top.frequency)
        top = self.peak()
        if top.frequency not in self.full_lower:
            self._full_lower(top.frequency)

    def _neighbour_scalings(self, omega: float) -> Scalings | None:
        """D-G scalings of the nearest LMI-refined grid point (a warm start; re-certified)."""
        donors = [w for w in self.refined if self.points[w].upper_method == "mixed-DG"]
        return self.points[min(donors, key=lambda w: abs(np.log(max(w, 1e-300) / max(omega, 1e-300))))].scalings \
            if donors else None

    def _lend(self, omega: float) -> None:
        """Try a freshly refined point's scalings at every grid point still above the best
        refined value (one generalised eigenvalue solve each, re-certified there); keep them
        where they give a lower upper bound."""
        scalings = self.points[omega].scalings
        best = max(self.points[w].upper for w in self.refined)
        above = [w for w, p in self.points.items() if p.upper > best and w not in self.refined]
        for w in above:
            point = self.points[w]
            value = certified_upper(self.response(w), scalings)
            if value >= point.upper:
                continue
            value, proof = self.valid_upper(w, value, scalings)
            if value < point.upper:
                self.points[w] = SweepPoint(**{**point.__dict__, "upper": value, "scalings": proof,
                                               "upper_method": "mixed-DG (neighbour's scalings)"})

    def _borrow(self, omega: float, target: float) -> bool:
        """Try the D-G scalings of the nearest grid points that have them: their certified value
        at this frequency (scalings.py, re-checked here) is a valid upper bound; keep it if it
        reaches ``target``."""
        omegas = sorted(self.points)
        k = omegas.index(omega)
        m = self.response(omega)
        point = self.points[omega]
        for j in (k - 1, k + 1):
            if 0 <= j < len(omegas) and self.points[omegas[j]].upper_method != "complex-D":
                scalings = self.points[omegas[j]].scalings
                value, proof = self.valid_upper(omega, certified_upper(m, scalings), scalings)
                if value <= target and value < point.upper:
                    self.points[omega] = SweepPoint(**{**point.__dict__, "upper": value, "scalings": proof,
                                                       "upper_method": "mixed-DG (neighbour's scalings)"})
                    return True
        return False

    def _full_lower(self, omega: float) -> None:
        point = self.points[omega]
        m = self.response(omega)
        self.full_lower.add(omega)
        if not np.isfinite(self._responses[omega][1]):
            return
        low = mixed_lower_bound(m, self.structure, rng=np.random.default_rng(self.options.mu.seed))
        if low.lower > point.lower:
            self.points[omega] = SweepPoint(**{**point.__dict__, "lower": min(low.lower, point.upper),
                                               "perturbation": low.perturbation, "lower_bound": low})

    def level(self) -> float:
        return (1.0 + self.options.coverage_margin) * self.peak().upper

    def tighten(self) -> None:
        """BFGS on D at the points whose balanced bound is within ``tighten_ratio`` of the peak
        (complex structures only: with real blocks the D-G solutions lent by ``_lend`` supersede it)."""
        if self.structure.has_real:
            return
        threshold = self.options.tighten_ratio * self.peak().upper
        for omega, point in list(self.points.items()):
            if point.upper >= threshold and not point.complex_bound.optimised:
                cb = complex_upper_bound(self.response(omega), self.structure, start=point.complex_bound.factors)
                upper, proof = self.valid_upper(omega, cb.upper, cb.scalings)
                self.points[omega] = SweepPoint(**{**point.__dict__, "upper": upper, "scalings": proof,
                                                   "complex_bound": cb})

    def cover(self) -> list[Interval]:
        return cover(self)

    def reverify_lower(self) -> None:
        """Every lower bound's witness re-verified on the final response of its frequency (which
        may have been re-evaluated in ball arithmetic since); a witness that fails, or a response
        of unbounded error, gives lower bound 0 there."""
        for omega, point in list(self.points.items()):
            m, error = self._responses[omega]
            if point.perturbation is None:
                continue
            if not (np.isfinite(error) and verify_witness(m, self.structure, point.perturbation, rtol=1e-7)):
                self.points[omega] = SweepPoint(**{**point.__dict__, "lower": 0.0, "perturbation": None,
                                                   "lower_bound": LowerBound(lower=0.0, perturbation=None, residual=0.0)})

    def result(self, intervals: list[Interval]) -> MuSweep:
        self.reverify_lower()
        levels = [i.level for i in intervals if i.proven]
        return MuSweep(points=tuple(self.sorted()), peak=self.peak(), intervals=tuple(intervals),
                       level=max(levels) if levels else None, structure=self.structure,
                       dt=self.system.dt, nominally_stable=self.system.stable())


def _from_bounds(omega: float, full: MuBounds, cb: ComplexBound, lower: LowerBound | None, upper: float,
                 scalings: Scalings) -> SweepPoint:
    low = lower.lower if lower is not None else full.lower
    pert = lower.perturbation if lower is not None else full.perturbation
    return SweepPoint(frequency=omega, upper=upper, lower=min(low, upper), perturbation=pert,
                      scalings=scalings, upper_method=full.upper_method, refined=True, complex_bound=cb,
                      lower_bound=lower or LowerBound(lower=full.lower, perturbation=full.perturbation, residual=0.0))


__all__ = ["SweepOptions", "mu_sweep"]
